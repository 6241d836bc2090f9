//! The `hmauv` command: outputs and error paths.

use std::path::PathBuf;
use std::process::Command;

use crate::kit::cli::hmauv;
use hmauv_testkit::paths::workspace_root as root;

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

/// `hmauv plot` writes each figure as PNG and SVG and the GIF, drawn from
/// the run; a frame step that is not positive, or that asks for too many
/// frames, is a one-line error before the run and writes nothing.
#[test]
fn val_plot_writes_figures_and_refuses_bad_steps() {
    let out = tmpdir("plot");
    let o = hmauv(&[
        "plot",
        "scenarios/step_yaw.toml",
        "--out",
        out.to_str().unwrap(),
        "--frame-step-s",
        "2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stem in ["trajectory", "translation", "rotation", "actuators"] {
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG"), "{stem}");
        assert!(out.join(format!("{stem}.svg")).is_file(), "{stem}");
    }
    let gif = std::fs::read(out.join("roll.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    for bad in ["0", "-1", "nan", "0.0001"] {
        let dir = tmpdir(&format!("plot-bad-{}", bad.replace(['.', '-'], "_")));
        let o = hmauv(&[
            "plot",
            "scenarios/step_yaw.toml",
            "--out",
            dir.to_str().unwrap(),
            "--frame-step-s",
            bad,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{bad}");
        assert!(
            err.contains("--frame-step-s") && err.lines().count() == 1,
            "{bad}: {err}"
        );
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "{bad}");
    }
}

fn expect_failure(scenario_text: &str, needles: &[&str]) {
    // One folder per call: the tests run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = tmpdir(&format!("bad-{k}"));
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
        "[scenario]\nname = \"t\"\nvehicle = \"{}\"\nduration_s = 1.0\ntransient_s = 0.5\n\n[trajectory]\nkind = \"station_keeping\"\npose = [0,0,0,0,0,0]\n\n[controller]\nkind = \"pid\"\ngains = {{ source = \"pole_placement\", omega_n_rad_s = 2.0 }}\n",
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
    // A duration between two control instants was rounded to one of them
    // (5 s at 10 s periods integrated 10 s; 5.5 s at 2 s periods, 6 s).
    expect_failure(
        &format!(
            "{}\n[simulation]\ncontrol_period_s = 10.0\n",
            base().replace("duration_s = 1.0", "duration_s = 5.0")
        ),
        &[
            "scenario.duration_s",
            "whole number of control periods",
            "give 10 s",
        ],
    );
    expect_failure(
        &format!(
            "{}\n[simulation]\ncontrol_period_s = 2.0\n",
            base().replace("duration_s = 1.0", "duration_s = 5.5")
        ),
        &["scenario.duration_s", "2.7500 periods", "give 4 s or 6 s"],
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

/// Rows of the bad-input table of the robustness-of-the-CLI work: each
/// gets the one-line error it should, or ends quietly.
#[test]
fn val_bad_inputs_tell_the_truth() {
    // A metric window that starts at or after the end.
    expect_failure(
        &base().replace("transient_s = 0.5", "transient_s = 1.0"),
        &["scenario.transient_s", "below scenario.duration_s"],
    );
    // A singular Euler-angle law in the controller, in a quaternion-state
    // run (the station-keeping pose has θ = 90°, which the quaternion state
    // holds without trouble): the message names the controller, and does
    // not advise the quaternion state the run already uses.
    let text = base().replace(
        "pose = [0,0,0,0,0,0]",
        "pose = [0,0,0,0,1.5707963267948966,0]",
    ) + "\n[simulation]\nattitude = \"quaternion\"\n";
    let dir = tmpdir("gimbal");
    let f = dir.join("gimbal.toml");
    std::fs::write(&f, &text).unwrap();
    let o = hmauv(&[
        "run",
        f.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("Euler-angle kinematics singular"), "{err}");
    assert!(err.contains("controller's Euler-angle law"), "{err}");
    assert!(!err.contains("set simulation.attitude"), "{err}");
    // A negative shard index gets the shard error, not clap's.
    let o = hmauv(&[
        "sweep",
        "deploy/slurm/spiral_40.toml",
        "--out",
        "/nonexistent",
        "--shard",
        "-1/2",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("--shard: expected i/n"),
        "{err}"
    );
    // An empty shard says so.
    let d = tmpdir("empty-shard");
    let o = hmauv(&[
        "sweep",
        "deploy/slurm/spiral_40.toml",
        "--out",
        d.to_str().unwrap(),
        "--shard",
        "0/100",
        "--quiet",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && out.contains("an empty shard"),
        "{out}"
    );
    assert!(!out.contains("NaN"), "{out}");
}

/// A closed pipe (`hmauv list | head`) ends the program quietly: exit 0,
/// no panic. The reading end is closed before the program writes.
#[test]
fn val_closed_pipe_ends_quietly() {
    for args in [
        &["list"][..],
        &["vehicle", "show", "vehicles/hm_auv.toml"][..],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_hmauv"))
            .args(args)
            .current_dir(root())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{args:?}: {:?} {err}", o.status);
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// A station-keeping scenario of `duration_s` (quick: nothing moves).
fn long_run(dir: &std::path::Path, duration_s: &str) -> PathBuf {
    let f = dir.join("long.toml");
    let text = base().replace("duration_s = 1.0", &format!("duration_s = {duration_s}"))
        + "\n[allocation]\nallocator = \"exact\"\n";
    std::fs::write(&f, text).unwrap();
    f
}

/// A run larger than the stated limit is refused up front, naming the
/// field, and leaves no folder behind.
#[test]
fn val_absurd_duration_is_refused_up_front() {
    let dir = tmpdir("absurd");
    let f = long_run(&dir, "1e9");
    let out = dir.join("out");
    let o = hmauv(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("scenario.duration_s") && err.contains("max_integration_steps"),
        "{err}"
    );
    assert!(!out.exists());
}

/// Peak resident memory (VmHWM, kB) of a running process, from /proc.
fn peak_kb(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The time series is streamed to its file: a 1e4 s run (1e6 rows, a
/// ~150 MB CSV) stays under 100 MB resident. VmHWM is the peak so far, read
/// every 5 ms until the process ends, so the last reading is within a few
/// ms of the run's end.
#[test]
fn val_long_run_memory_is_bounded() {
    let dir = tmpdir("long");
    let f = long_run(&dir, "1e4");
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let mut peak = 0;
    while child.try_wait().unwrap().is_none() {
        if let Some(kb) = peak_kb(child.id()) {
            peak = peak.max(kb);
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(child.wait().unwrap().success());
    assert!(peak > 0, "no reading of the process's memory");
    assert!(peak < 100 * 1024, "peak resident {peak} kB");
    let rows = std::fs::read_to_string(out.join("timeseries.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 1_000_000);
    let _ = std::fs::remove_dir_all(&dir);
}

/// SIGINT during a run into a new folder: it ends non-zero and leaves
/// neither the folder nor its staging folder beside it.
#[test]
fn val_interrupted_run_leaves_nothing() {
    let dir = tmpdir("interrupt");
    let f = long_run(&dir, "1e4");
    let out = dir.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the staging folder exists beside `out`: the run is under
    // way.
    let staged = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .any(|e| e.file_name().to_string_lossy().starts_with(".out.tmp-"))
    };
    let started = std::time::Instant::now();
    while !staged() {
        assert!(started.elapsed().as_secs() < 30, "the run did not start");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(
        !out.exists(),
        "output folder left: {:?}",
        std::fs::read_dir(&out).map(|d| d.count())
    );
    assert!(!staged(), "the staging folder is left");
}

/// A run that fails into a folder holding an earlier result keeps that
/// result as it was (the folder is replaced only by a complete run), and
/// says so.
#[test]
fn val_failed_run_keeps_the_earlier_result() {
    let dir = tmpdir("stale");
    let out = dir.join("out");
    let ok = long_run(&dir, "1.0");
    assert!(
        hmauv(&["run", ok.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .status
            .success()
    );
    let read = |name: &str| std::fs::read(out.join(name)).unwrap();
    let earlier = (read("timeseries.csv"), read("summary.json"));
    let bad = dir.join("bad.toml");
    // Fails while running: a 1 m step in x against a 1 cm divergence bound.
    std::fs::write(
        &bad,
        base().replace(
            "kind = \"station_keeping\"\npose = [0,0,0,0,0,0]",
            "kind = \"step\"\ndof = 0\namplitude = 1.0\nstart_s = 0.1\nrise_s = 0.2",
        ) + "\n[allocation]\nallocator = \"exact\"\n\n[simulation]\nmax_position_error_m = 0.01\n",
    )
    .unwrap();
    let o = hmauv(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("max_position_error_m")
            && err.contains("the earlier result (if any) is kept"),
        "{err}"
    );
    assert!(earlier == (read("timeseries.csv"), read("summary.json")));
}

#[test]
fn val_reference_beyond_authority_is_warned_and_saturation_counted() {
    // The spiral at ω = 10⁶ rad/s with ω_n = 1000 rad/s pole placement: the
    // reference's own wrench needs more thrust than the thrusters have at
    // every instant. The run still completes (it is a valid experiment), but
    // it says so on stderr and in summary.json, and the thrusters' clipping
    // is counted where it happens: the exact allocator never limits itself,
    // the actuators limit every period.
    let dir = tmpdir("authority");
    let text = std::fs::read_to_string(root().join("scenarios/spiral.toml"))
        .unwrap()
        .replace("../vehicles/", &format!("{}/vehicles/", root().display()))
        .replacen("omega_rad_s = 0.3141592653589793", "omega_rad_s = 1e6", 1)
        .replacen("omega_n_rad_s = 2.0", "omega_n_rad_s = 1000.0", 1);
    assert!(text.contains("omega_rad_s = 1e6") && text.contains("omega_n_rad_s = 1000.0"));
    let f = dir.join("fast.toml");
    std::fs::write(&f, text).unwrap();
    let out = dir.join("out");
    let o = hmauv(&["run", f.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning") && err.contains("needs more thrust than the thrusters have"),
        "{err}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let w = &s["authority_warning"];
    assert_eq!(w["periods_over"], w["periods"], "{w}");
    assert_eq!(s["alloc_limited_periods"], 0);
    assert_eq!(s["actuator_limited_periods"], 8000);
    // The bundled spiral is within reach: no warning, no field.
    let out = dir.join("spiral");
    let o = hmauv(&[
        "run",
        "scenarios/spiral.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("warning"));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(s.get("authority_warning").is_none(), "{s}");
}

/// `hmauv vehicle migrate`: the first files' named thruster tables (the
/// committed copy of the HM-AUV's file before the generator wrote the
/// list) become the list; `--out` writes a new file and refuses an
/// existing one; `--in-place` replaces the file; the vehicle then loads to
/// the same thrusters as the bundled file, and the run's warning names the
/// old form only before.
#[test]
fn val_vehicle_migrate() {
    let dir = tmpdir("migrate");
    let old = dir.join("old.toml");
    std::fs::copy(
        root().join("crates/scenarios/tests/fixtures/hm_auv_before_generator.toml"),
        &old,
    )
    .unwrap();
    let o = hmauv(&["vehicle", "show", old.to_str().unwrap()]);
    assert!(o.status.success());
    let warning = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(warning.contains("[[thrusters.thruster]] list"), "{warning}");
    assert!(warning.contains("hmauv vehicle migrate"), "{warning}");

    let new = dir.join("new.toml");
    let o = hmauv(&[
        "vehicle",
        "migrate",
        old.to_str().unwrap(),
        "--out",
        new.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let load = |p: &std::path::Path| {
        hmauv_alloc::Layout::from_toml_str(&std::fs::read_to_string(p).unwrap(), "x").unwrap()
    };
    assert_eq!(
        load(&new).thrusters(),
        load(&root().join("vehicles/hm_auv.toml")).thrusters()
    );
    let o = hmauv(&["vehicle", "show", new.to_str().unwrap()]);
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );

    // --out never replaces a file; printing to stdout writes nothing.
    let o = hmauv(&[
        "vehicle",
        "migrate",
        old.to_str().unwrap(),
        "--out",
        new.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("exists"));
    let o = hmauv(&["vehicle", "migrate", old.to_str().unwrap()]);
    assert!(o.status.success());
    assert_eq!(o.stdout, std::fs::read(&new).unwrap());

    // --in-place: the file itself, once (a list is refused after).
    let o = hmauv(&["vehicle", "migrate", old.to_str().unwrap(), "--in-place"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&old).unwrap(), std::fs::read(&new).unwrap());
    let o = hmauv(&["vehicle", "migrate", old.to_str().unwrap(), "--in-place"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("already a [[thrusters.thruster]] list"));
}

/// `tune --max-evals N` makes exactly N optimiser runs (3 once made 19, a
/// whole first simplex), 0 is refused by the parser, and a scenario where
/// every run diverges fails without writing a gains file (it once wrote one
/// noting "inf -> inf" and exited 0).
#[test]
fn val_tune_honours_its_budget_and_fails_when_nothing_flies() {
    let dir = tmpdir("tune-budget");
    let f = long_run(&dir, "1.0");
    let gains = dir.join("g.toml");
    let g = gains.to_str().unwrap();
    let o = hmauv(&["tune", f.to_str().unwrap(), "--out", g, "--max-evals", "3"]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        said.contains("in 3 optimiser runs (of --max-evals 3)"),
        "{said}"
    );
    let o = hmauv(&["tune", f.to_str().unwrap(), "--out", g, "--max-evals", "0"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // Diverges at once: a 1 m step against a 1 mm position bound.
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        base().replace(
            "kind = \"station_keeping\"\npose = [0,0,0,0,0,0]",
            "kind = \"step\"\ndof = 0\namplitude = 1.0\nstart_s = 0.0\nrise_s = 0.01",
        ) + "\n[allocation]\nallocator = \"exact\"\n\n[simulation]\nmax_position_error_m = 0.001\n",
    )
    .unwrap();
    let none = dir.join("none.toml");
    let o = hmauv(&[
        "tune",
        bad.to_str().unwrap(),
        "--out",
        none.to_str().unwrap(),
        "--max-evals",
        "5",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("none of the 6 runs finished"), "{err}");
    assert!(!none.exists(), "a gains file was written");
}

/// A newline in `vehicle spheroid --name` or `--description` is refused as
/// that flag's error, and nothing is written; it once came back as a TOML
/// parse error of a file that was never written.
#[test]
fn val_spheroid_text_flags_are_one_line() {
    let dir = tmpdir("spheroid-newline");
    let out = dir.join("v.toml");
    for flag in ["--name", "--description"] {
        let o = hmauv(&[
            "vehicle",
            "spheroid",
            "--length-m",
            "1",
            "--diameter-m",
            "0.2",
            flag,
            "two\nlines",
            "--out",
            out.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{err}");
        assert!(
            err.contains(&format!(
                "vehicle spheroid: {flag}: must be one line of text"
            )),
            "{err}"
        );
        assert!(!out.exists());
    }
}
