//! `hmauv compare`: the digest of a run folder against the run itself (the
//! summary's metrics bit for bit; the effort figures against a hand
//! computation over the in-memory log), and the command's outputs and
//! errors.

// Exact comparisons are the point here: values bit for bit (or exactly
// zero by construction), not to a tolerance.
#![allow(clippy::float_cmp)]

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::kit::load::{scenario, setup};
use hmauv_model::Dof;
use hmauv_scenarios::{LogRow, RunResult, run};
use hmauv_scenarios::{Summary, timeseries_csv};
use hmauv_scenarios::{dof_triple, read_run};
use hmauv_testkit::paths::workspace_root as root;

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmauv-compare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs a bundled scenario for 12 s into `dir` as `hmauv run` writes it.
fn run_into(name: &str, dir: &Path) -> (Vec<LogRow>, RunResult, f64) {
    let mut sc = scenario(name);
    sc.spec.scenario.set_duration(12.0);
    let mut log = Vec::new();
    let r = run(&setup(&sc), Some(&mut log)).unwrap();
    std::fs::write(dir.join("timeseries.csv"), timeseries_csv(&log)).unwrap();
    std::fs::write(dir.join("summary.json"), Summary::new(&sc, &r).to_json()).unwrap();
    (log, r, sc.spec.simulation.control_period_s)
}

/// The digest holds the run's own after-transient metrics and claim
/// metrics bit for bit (JSON keeps shortest round-trip floats), and its
/// actuator work Σ τ·ν T_c and thrust impulse Σ |f| T_c equal those sums
/// over the log rows in memory (the same order of summation: to the last
/// bit, after the CSV's lossless round trip).
#[test]
fn val_digest_matches_the_run() {
    for name in [
        "spiral.toml",
        "spiral_sliding_mode.toml",
        "lawnmower_survey.toml",
        // Eight thrusters: the impulse sums every thrust column.
        "bluerov2_spiral.toml",
    ] {
        let dir = tmpdir(name);
        let (log, r, period) = run_into(name, &dir);
        let d = read_run(&dir).unwrap();
        for dof in Dof::ALL {
            assert_eq!(
                d.dof(dof),
                dof_triple(&r.metrics.after_transient[dof]),
                "{name} {dof:?}"
            );
        }
        assert_eq!(
            d.rotational_nrmse_range_max,
            r.metrics.rotational_nrmse_range_max()
        );
        assert_eq!(
            d.translational_rms_max_m,
            r.metrics.translational_rms_max_m()
        );
        assert_eq!(d.alloc_limited_periods, r.alloc_limited_periods);
        assert_eq!(d.actuator_limited_periods, Some(r.actuator_limited_periods));
        let mut work = 0.0;
        let mut impulse = 0.0;
        for row in &log {
            for j in 0..6 {
                work += row.tau_applied.0[j] * row.nu.0[j];
            }
            for f in row.actuators.thrust_n.iter() {
                impulse += f.abs();
            }
        }
        assert_eq!(d.actuator_work_j, work * period, "{name}");
        assert_eq!(d.thrust_impulse_n_s, impulse * period, "{name}");
        assert!(d.thrust_impulse_n_s > 0.0);
    }
}

/// The command on two runs prints a markdown row per run and writes
/// compare.csv (header and two rows, the run folders first, then claim 3's
/// verdict, then every column) and compare.md; a folder without a run is
/// one line naming its file.
#[test]
fn val_compare_command() {
    let (a, b) = (tmpdir("a"), tmpdir("b"));
    run_into("spiral.toml", &a);
    run_into("spiral_sliding_mode.toml", &b);
    let out = tmpdir("out");
    let o = Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args([
            "compare",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .current_dir(root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    // The default columns: the run, claim 3's verdict, the controller.
    for (dir, controller) in [(&a, "pid"), (&b, "sliding_mode")] {
        assert!(
            stdout.contains(&format!("| {} | ", dir.display()))
                && stdout.contains(&format!(" | {controller} | ")),
            "{stdout}"
        );
    }
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3);
    assert!(
        lines[0]
            .starts_with("run,pass: rotational_nrmse_range_max < 0.05,scenario,controller,allocator,attitude,rotational_nrmse_range_max")
    );
    assert!(lines[0].ends_with("psi_rms,psi_max,psi_nrmse"));
    assert!(lines[1].starts_with(a.to_str().unwrap()));
    assert_eq!(
        std::fs::read_to_string(out.join("compare.md"))
            .unwrap()
            .trim_end(),
        stdout.trim_end()
    );
    let missing = tmpdir("empty");
    let o = Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(["compare", a.to_str().unwrap(), missing.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("summary.json") && err.contains("cannot read"),
        "{err}"
    );
}

/// A folder whose time series is not its summary's run is refused, naming
/// the file and both counts: a header-only time series once gave
/// `actuator_work_j 0.0`, and a folder left by two runs paired one run's
/// summary with the other's time series.
#[test]
fn val_mismatched_pair_is_refused() {
    let dir = tmpdir("mismatch");
    run_into("spiral.toml", &dir);
    let csv = dir.join("timeseries.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap().to_owned();
    for (what, body) in [
        ("only the header", format!("{header}\n")),
        (
            "one row short",
            text.lines()
                .take(text.lines().count() - 1)
                .collect::<Vec<_>>()
                .join("\n")
                + "\n",
        ),
    ] {
        std::fs::write(&csv, &body).unwrap();
        let e = read_run(&dir).unwrap_err().to_string();
        assert!(
            e.contains("timeseries.csv")
                && e.contains("but summary.json has control_steps = 1200")
                && e.contains("not of one run"),
            "{what}: {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
