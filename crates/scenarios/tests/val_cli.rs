//! The `hmauv` command: outputs and error paths.

use std::path::PathBuf;
use std::process::Command;

use hmauv_testkit::paths::workspace_root as root;

fn hmauv(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmauv-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn val_run_writes_csv_and_summary() {
    let out = tmpdir("run");
    let o = hmauv(&[
        "run",
        "scenarios/step_yaw.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with(
        "t,x,y,z,phi,theta,psi,u,v,w,p,q,r,x_d,y_d,z_d,phi_d,theta_d,psi_d,tau_x,tau_y,tau_z,tau_k,tau_m,tau_n,thrust_1"
    ), "{header}");
    assert_eq!(csv.lines().count(), 1 + 2000);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "integrator",
        "dt_s",
        "control_period_s",
        "vehicle_file",
        "controller",
        "allocator",
        "metrics",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
}

fn expect_failure(scenario_text: &str, needles: &[&str]) {
    let dir = tmpdir("bad");
    let f = dir.join("bad.toml");
    std::fs::write(&f, scenario_text).unwrap();
    let out = dir.join("out");
    let o = hmauv(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    assert!(
        err.contains("bad.toml") || needles.iter().any(|n| n.ends_with(".toml")),
        "no file named: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
    assert!(!out.exists(), "partial output left behind");
}

fn base() -> String {
    let v = root().join("vehicles/hm_auv.toml");
    format!(
        "[scenario]\nname = \"t\"\nvehicle = \"{}\"\nduration_s = 1.0\n\n[trajectory]\nkind = \"station_keeping\"\npose = [0,0,0,0,0,0]\n\n[controller]\nkind = \"pid\"\ngains = {{ source = \"pole_placement\", omega_n_rad_s = 2.0 }}\n",
        v.display()
    )
}

#[test]
fn val_bad_scenarios_fail_cleanly() {
    expect_failure(
        &format!("{}\n[simulation]\ndt_s = -0.001\n", base()),
        &["simulation.dt_s"],
    );
    expect_failure(
        &format!("{}\n[simulation]\ncontrol_period_s = 0.0015\n", base()),
        &["control_period_s", "multiple"],
    );
    expect_failure(
        &format!("{}\n[simulation]\ndt_sec = 0.001\n", base()),
        &["dt_sec"],
    );
    expect_failure(
        &base().replace("hm_auv.toml", "missing.toml"),
        &["missing.toml", "cannot read"],
    );
    expect_failure(
        &base().replace("duration_s = 1.0", "duration_s = nan"),
        &["scenario.duration_s"],
    );
    expect_failure(
        &base().replace("omega_n_rad_s = 2.0", "omega_n_rad_s = 0.5"),
        &["pole placement"],
    );
}

#[test]
fn val_vehicle_show_and_list() {
    let o = hmauv(&["vehicle", "show", "vehicles/hm_auv.toml", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "m_rb",
        "m_a",
        "m",
        "damping_linear",
        "damping_quadratic",
        "weight_n",
        "buoyancy_n",
        "r_g_m",
        "r_b_m",
        "thrusters",
    ] {
        assert!(v.get(key).is_some(), "vehicle show lacks {key}");
    }
    let m00 = v["m"][0][0].as_f64().unwrap();
    approx::assert_relative_eq!(m00, 21.4675 + 1.26919, epsilon = 1e-3);
    let o = hmauv(&["vehicle", "show", "vehicles/none.toml"]);
    assert!(!o.status.success());
    let o = hmauv(&["list"]);
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(
        s.contains("spiral.toml") && s.contains("acrobatic_loop.toml"),
        "{s}"
    );
    assert!(!s.contains("invalid"), "{s}");
}

/// `hmauv sweep FILE --out DIR [--shard i/n]` keeps its positional form
/// beside `hmauv sweep merge DIR... --out DIR`; the merge of the shards
/// equals the unsharded sweep byte for byte, a missing shard is refused
/// with one line naming it and no output, `--allow-partial` says PARTIAL.
#[test]
fn val_sweep_shards_and_merge_from_the_command_line() {
    let dir = tmpdir("merge");
    let sweep = dir.join("yaw.toml");
    std::fs::write(
        &sweep,
        format!(
            "[sweep]\nname = \"yaw\"\nscenario = \"{}\"\nruns = 6\nseed = 2\n\n[uncertainty]\ndamping_rel = 0.2\nthrust_limit_rel = 0.3\n",
            root().join("scenarios/step_yaw.toml").display()
        ),
    )
    .unwrap();
    let s = sweep.to_str().unwrap();
    let path = |name: &str| dir.join(name).to_str().unwrap().to_owned();
    let ok = |o: &std::process::Output| {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    ok(&hmauv(&["sweep", s, "--out", &path("whole"), "--quiet"]));
    for i in 0..3 {
        let shard = format!("{i}/3");
        let out = path(&format!("shard-{i}"));
        ok(&hmauv(&[
            "sweep", s, "--shard", &shard, "--out", &out, "--quiet",
        ]));
    }
    let (s0, s1, s2) = (path("shard-0"), path("shard-1"), path("shard-2"));
    let line = ok(&hmauv(&[
        "sweep",
        "merge",
        &s0,
        &s1,
        &s2,
        "--out",
        &path("merged"),
    ]));
    assert!(line.contains("3 shards, 6 runs merged"), "{line}");
    for f in ["runs.csv", "summary.json"] {
        assert!(
            std::fs::read(dir.join("whole").join(f)).unwrap()
                == std::fs::read(dir.join("merged").join(f)).unwrap(),
            "merged {f} differs"
        );
    }
    let o = hmauv(&["sweep", "merge", &s0, &s2, "--out", &path("refused")]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    assert!(
        err.contains("shard 1/3") && err.contains("missing"),
        "{err}"
    );
    assert!(
        !dir.join("refused").exists(),
        "a refused merge wrote output"
    );
    let line = ok(&hmauv(&[
        "sweep",
        "merge",
        &s0,
        &s2,
        "--out",
        &path("partial"),
        "--allow-partial",
    ]));
    assert!(
        line.contains("PARTIAL") && line.contains("1/3 (runs 2..4)"),
        "{line}"
    );
    // Neither form without its arguments.
    assert!(!hmauv(&["sweep"]).status.success());
    assert!(
        !hmauv(&["sweep", "merge", "--out", &path("none")])
            .status
            .success()
    );
    assert!(!hmauv(&["sweep", s]).status.success());
}
