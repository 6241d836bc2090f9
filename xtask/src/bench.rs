//! `cargo xtask bench`: the Rust closed loop timed on
//! one scenario with the quaternion and the Euler-angle attitude state (no
//! logging; median of repeated runs after a warm-up), the parallel
//! throughput (rayon over independent runs on all cores), and the numpy
//! reference (`bench/python/speed.py`) on the same scenario, with the
//! Rust/numpy speed ratio, and the instructions per step under callgrind
//! (exact, so comparable on a noisy machine).
//!
//! This is a wall-clock measurement on a shared machine for the terminal;
//! the criterion benchmarks of the crates are the reference medians.

use std::path::Path;
use std::time::Instant;

use hmauv_scenarios::AttitudeMode;
use hmauv_scenarios::{RunError, Scenario, ScenarioError, Setup};
use rayon::prelude::*;

/// Why a benchmark could not run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The benchmark scenario could not be loaded or set up.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A timed run stopped early.
    #[error(transparent)]
    Run(#[from] RunError),
    /// `python3` could not be started.
    #[error("python3 not runnable: {0}")]
    PythonNotRunnable(#[source] std::io::Error),
    /// The numpy reference exited with an error.
    #[error("speed.py exited with {status}: {last_line}")]
    PythonFailed {
        /// Its exit status.
        status: std::process::ExitStatus,
        /// The last line of its standard error.
        last_line: String,
    },
    /// `valgrind` could not be started (not installed).
    #[error("valgrind not runnable: {0}")]
    ValgrindNotRunnable(#[source] std::io::Error),
    /// `cargo` could not be started to build `profile_run`.
    #[error("cargo not runnable: {0}")]
    CargoNotRunnable(#[source] std::io::Error),
    /// A callgrind count failed.
    #[error("callgrind: {what}: {last_line}")]
    Callgrind {
        /// What went wrong.
        what: String,
        /// The last line valgrind printed.
        last_line: String,
    },
    /// The numpy reference printed no JSON line.
    #[error("speed.py output not JSON ({source}): {line}")]
    NotJson {
        /// The parser's error.
        #[source]
        source: serde_json::Error,
        /// The line it printed last.
        line: String,
    },
}

/// A configuration whose instructions per integration step `cargo xtask
/// bench` counts under callgrind (`profile_run`'s arguments).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Counted {
    /// What it is, for the output.
    pub label: &'static str,
    /// Scenario file, relative to the workspace root.
    pub scenario: &'static str,
    /// `euler` or `quaternion`.
    pub attitude: &'static str,
    /// `profile_run`'s flags.
    pub flags: &'static [&'static str],
}

/// The configurations counted: the 1 kHz runner on the spiral from on the
/// trajectory (control at every integration step), the 80 s spiral of the
/// timings at 100 Hz control (ideal actuators, as the numpy twin), each
/// state, and the bundled spiral with its dynamic actuators (criterion's
/// `spiral_80s`), where the actuators step at every integration step.
pub const COUNTED: [Counted; 4] = [
    Counted {
        label: "1 kHz runner, spiral from on the trajectory, Euler",
        scenario: "scenarios/spiral.toml",
        attitude: "euler",
        flags: &["--control-at-dt", "--on-trajectory"],
    },
    Counted {
        label: "80 s spiral, 100 Hz control, quaternion",
        scenario: BENCH_SCENARIO,
        attitude: "quaternion",
        flags: &[],
    },
    Counted {
        label: "80 s spiral, 100 Hz control, Euler",
        scenario: BENCH_SCENARIO,
        attitude: "euler",
        flags: &[],
    },
    Counted {
        label: "80 s spiral, 100 Hz control, dynamic actuators, quaternion",
        scenario: "scenarios/spiral.toml",
        attitude: "quaternion",
        flags: &[],
    },
];

/// Instructions of one configuration, per integration step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstructionCount {
    /// Instructions per integration step, set-up left out.
    pub per_step: f64,
    /// Integration steps of one run.
    pub steps: u64,
}

/// `valgrind --tool=callgrind` of `profile_run` with `runs` runs: (the
/// instructions it collected, the integration steps it printed).
fn callgrind(root: &Path, binary: &Path, c: &Counted, runs: u32) -> Result<(u64, u64), BenchError> {
    let out_file = std::env::temp_dir().join(format!("hmauv-callgrind-{}.out", std::process::id()));
    let out = std::process::Command::new("valgrind")
        .arg("--tool=callgrind")
        .arg(format!("--callgrind-out-file={}", out_file.display()))
        .arg(binary)
        .arg(root.join(c.scenario))
        .arg(runs.to_string())
        .arg(c.attitude)
        .args(c.flags)
        .output()
        .map_err(BenchError::ValgrindNotRunnable)?;
    let _ = std::fs::remove_file(&out_file);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let failed = |what: &str| BenchError::Callgrind {
        what: what.to_owned(),
        last_line: stderr.lines().last().unwrap_or("").to_owned(),
    };
    if !out.status.success() {
        return Err(failed("valgrind exited with an error"));
    }
    let collected = collected(&stderr).ok_or_else(|| failed("no instruction total"))?;
    let steps = integration_steps(&stdout).ok_or_else(|| failed("no step count"))?;
    Ok((collected, steps))
}

/// The total of callgrind's "==PID== Collected : N" line.
fn collected(stderr: &str) -> Option<u64> {
    stderr
        .lines()
        .find_map(|l| l.split_once("Collected :"))
        .and_then(|(_, n)| n.trim().parse().ok())
}

/// S of `profile_run`'s "R runs: S integration steps, C control steps".
fn integration_steps(stdout: &str) -> Option<u64> {
    stdout
        .lines()
        .find_map(|l| l.split_once(" runs: "))
        .and_then(|(_, rest)| rest.split_whitespace().next()?.parse().ok())
}

/// The executable cargo built for the target `name`, from the JSON lines of
/// `cargo build --message-format=json…` (its `compiler-artifact` message).
fn artifact_executable(stdout: &str, name: &str) -> Option<std::path::PathBuf> {
    stdout.lines().find_map(|line| {
        let v: serde_json::Value = serde_json::from_str(line).ok()?;
        if v["reason"] != "compiler-artifact" || v["target"]["name"] != name {
            return None;
        }
        v["executable"].as_str().map(std::path::PathBuf::from)
    })
}

/// Builds `profile_run` (profile `xtask`) and returns its path, as cargo
/// reports it: the target folder is not always `root/target`
/// (`CARGO_TARGET_DIR`, or a folder shared by several clones), and a
/// binary left there by another build would be counted instead.
pub fn build_profile_run(root: &Path) -> Result<std::path::PathBuf, BenchError> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = std::process::Command::new(cargo)
        .current_dir(root)
        .args([
            "build",
            "--quiet",
            "--message-format=json-render-diagnostics",
            "--profile",
            "xtask",
            "-p",
            "hmauv-scenarios",
            "--example",
            "profile_run",
        ])
        .stderr(std::process::Stdio::inherit())
        .output()
        .map_err(BenchError::CargoNotRunnable)?;
    if !out.status.success() {
        return Err(BenchError::Callgrind {
            what: "building profile_run failed".into(),
            last_line: out.status.to_string(),
        });
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    artifact_executable(&stdout, "profile_run").ok_or_else(|| BenchError::Callgrind {
        what: "cargo named no executable for profile_run".into(),
        last_line: stdout.lines().last().unwrap_or_default().to_owned(),
    })
}

/// Instructions per integration step of `c`: the difference of the counts
/// of two runs and of one, over the difference of their steps, so that the
/// process start and the set-up cancel. callgrind counts instructions
/// exactly, so the figure repeats on a noisy machine.
pub fn instructions(
    root: &Path,
    binary: &Path,
    c: &Counted,
) -> Result<InstructionCount, BenchError> {
    let (i1, s1) = callgrind(root, binary, c, 1)?;
    let (i2, s2) = callgrind(root, binary, c, 2)?;
    if s2 <= s1 || i2 <= i1 {
        return Err(BenchError::Callgrind {
            what: format!(
                "two runs counted no more than one ({i1} then {i2} instructions, {s1} then {s2} steps)"
            ),
            last_line: String::new(),
        });
    }
    Ok(InstructionCount {
        per_step: (i2 - i1) as f64 / (s2 - s1) as f64,
        steps: s2 - s1,
    })
}

/// The benchmark scenario (the numpy reference supports it).
pub const BENCH_SCENARIO: &str = "bench/python/spiral_check.toml";

/// Timing of one configuration of the serial loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopTiming {
    /// Median wall time of one whole run (set-up excluded), s.
    pub median_s: f64,
    /// Fastest run, s.
    pub min_s: f64,
    /// Integration steps of one run.
    pub steps: u64,
    /// Simulated time of one run, s.
    pub simulated_s: f64,
}

impl LoopTiming {
    /// Median ns per integration step (a step includes 1/(T_c/h) of a
    /// control update).
    pub fn ns_per_step(&self) -> f64 {
        self.median_s / self.steps as f64 * 1e9
    }
    /// Integration steps per second (median).
    pub fn steps_per_s(&self) -> f64 {
        self.steps as f64 / self.median_s
    }
    /// Simulated seconds per wall-clock second (median).
    pub fn real_time_factor(&self) -> f64 {
        self.simulated_s / self.median_s
    }
}

fn load(root: &Path, attitude: AttitudeMode) -> Result<Scenario, BenchError> {
    let mut sc = Scenario::load(&root.join(BENCH_SCENARIO))?;
    sc.spec.simulation.attitude = attitude;
    sc.validate()?;
    Ok(sc)
}

/// One run; returns (wall s, integration steps). With `csv_log`, every
/// control period is logged and the log is serialised to the CSV that
/// `hmauv run` writes (in memory: the disk is not timed).
fn timed_run(sc: &Scenario, csv_log: bool) -> Result<(f64, u64), BenchError> {
    let setup = Setup::from_scenario(sc)?;
    let t = Instant::now();
    let r = if csv_log {
        let mut log = Vec::new();
        let r = hmauv_scenarios::run(&setup, Some(&mut log))?;
        std::hint::black_box(hmauv_scenarios::timeseries_csv(&log));
        r
    } else {
        hmauv_scenarios::run(&setup, None)?
    };
    Ok((t.elapsed().as_secs_f64(), r.integration_steps))
}

/// The REMUS 100 benchmark scenario: the depth and heading steps as the
/// bundled file flies them (a 0.02 s control period, PythonVehicleSimulator's
/// sample time, of two RK4 steps of 0.01 s), for [`time_remus100`] and
/// criterion's `remus100_step`.
pub const REMUS100_SCENARIO: &str = "scenarios/remus100_depth_heading.toml";

/// The REMUS 100 closed loop's serial timing (median of `repeats` runs of
/// [`REMUS100_SCENARIO`] after a warm-up run, without logging). A control
/// period of 0.02 s is an autopilot update (depth and heading laws, their
/// reference models), and two integration steps, each the fins' and
/// propeller's wrench from the flow and one RK4 step with the hull's
/// terms, with the metrics and checks.
pub fn time_remus100(root: &Path, repeats: usize) -> Result<LoopTiming, BenchError> {
    time_scenario(
        &Scenario::load(&root.join(REMUS100_SCENARIO))?,
        repeats,
        false,
    )
}

/// PythonVehicleSimulator's REMUS 100 closed-loop step timed by
/// `bench/python/remus100_speed.py` (its JSON line), or why it was skipped.
pub fn pvs_remus100(root: &Path, repeats: usize) -> Result<serde_json::Value, BenchError> {
    python_json(
        root,
        &[
            root.join("bench/python/remus100_speed.py")
                .display()
                .to_string(),
            "--repeats".into(),
            repeats.max(1).to_string(),
        ],
    )
}

/// Median of `repeats` serial runs after one warm-up run, without logging.
pub fn time_loop(
    root: &Path,
    attitude: AttitudeMode,
    repeats: usize,
) -> Result<LoopTiming, BenchError> {
    time_runs(root, attitude, repeats, false)
}

/// [`time_loop`] with the CSV log written (in memory) as well.
pub fn time_logged_loop(
    root: &Path,
    attitude: AttitudeMode,
    repeats: usize,
) -> Result<LoopTiming, BenchError> {
    time_runs(root, attitude, repeats, true)
}

fn time_runs(
    root: &Path,
    attitude: AttitudeMode,
    repeats: usize,
    csv_log: bool,
) -> Result<LoopTiming, BenchError> {
    time_scenario(&load(root, attitude)?, repeats, csv_log)
}

/// Median and fastest of `repeats` serial runs of `sc` after one warm-up
/// run ([`timed_run`]).
fn time_scenario(sc: &Scenario, repeats: usize, csv_log: bool) -> Result<LoopTiming, BenchError> {
    let (_, steps) = timed_run(sc, csv_log)?;
    let mut walls = Vec::with_capacity(repeats.max(1));
    for _ in 0..repeats.max(1) {
        walls.push(timed_run(sc, csv_log)?.0);
    }
    walls.sort_by(f64::total_cmp);
    Ok(LoopTiming {
        median_s: walls[walls.len() / 2],
        min_s: walls[0],
        steps,
        simulated_s: sc.spec.scenario.duration_s,
    })
}

/// Parallel throughput: `runs` independent runs with rayon on all cores;
/// returns (total integration steps, wall s). As for the serial timing, the
/// set-up (vehicle file, gains, allocator) is excluded: the runs' setups are
/// built first, then only the runs are timed.
pub fn throughput(
    root: &Path,
    attitude: AttitudeMode,
    runs: usize,
) -> Result<(u64, f64), BenchError> {
    let sc = load(root, attitude)?;
    timed_run(&sc, false)?; // warm-up
    let mut setups = (0..runs)
        .map(|_| Setup::from_scenario(&sc))
        .collect::<Result<Vec<_>, _>>()?;
    let t = Instant::now();
    let steps: Result<Vec<u64>, RunError> = setups
        .par_iter_mut()
        .map(|s| hmauv_scenarios::run(s, None).map(|r| r.integration_steps))
        .collect();
    let wall = t.elapsed().as_secs_f64();
    Ok((steps?.iter().sum(), wall))
}

/// The numpy reference's JSON line, or why it was skipped.
pub fn numpy(root: &Path, repeats: usize) -> Result<serde_json::Value, BenchError> {
    python_json(
        root,
        &[
            root.join("bench/python/speed.py").display().to_string(),
            root.join(BENCH_SCENARIO).display().to_string(),
            "--repeats".into(),
            repeats.max(1).to_string(),
        ],
    )
}

/// `python3 ARGS`' last line of output as JSON.
fn python_json(root: &Path, args: &[String]) -> Result<serde_json::Value, BenchError> {
    let out = std::process::Command::new("python3")
        .args(args)
        .current_dir(root)
        .output()
        .map_err(BenchError::PythonNotRunnable)?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().last().unwrap_or("").trim().to_owned();
        return Err(BenchError::PythonFailed {
            status: out.status,
            last_line: last,
        });
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().unwrap_or("");
    serde_json::from_str(line).map_err(|source| BenchError::NotJson {
        source,
        line: line.to_owned(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The executable is read from cargo's `compiler-artifact` line of the
    /// target asked for (lines in the shape cargo prints): not from another
    /// target's line, not from a line without an executable (a library),
    /// and none when no line names it. Catches a path taken from the wrong
    /// line, or assumed to be under `root/target`.
    #[test]
    fn val_profile_run_path_is_read_from_cargo() {
        let lines = concat!(
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w/crates/model#0.1.0","target":{"kind":["lib"],"name":"hmauv_model"},"filenames":["/t/xtask/deps/libhmauv_model.rlib"],"executable":null,"fresh":true}"#,
            "\n",
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w/crates/scenarios#0.1.0","target":{"kind":["bin"],"name":"hmauv"},"filenames":["/t/xtask/hmauv"],"executable":"/t/xtask/hmauv","fresh":true}"#,
            "\n",
            r#"{"reason":"compiler-artifact","package_id":"path+file:///w/crates/scenarios#0.1.0","target":{"kind":["example"],"name":"profile_run"},"filenames":["/shared/target/xtask/examples/profile_run"],"executable":"/shared/target/xtask/examples/profile_run","fresh":false}"#,
            "\n",
            r#"{"reason":"build-finished","success":true}"#,
            "\n"
        );
        assert_eq!(
            artifact_executable(lines, "profile_run"),
            Some(std::path::PathBuf::from(
                "/shared/target/xtask/examples/profile_run"
            ))
        );
        assert_eq!(artifact_executable(lines, "hmauv_model"), None);
        assert_eq!(artifact_executable("not json\n{}\n", "profile_run"), None);
    }

    /// The counts read from callgrind's and `profile_run`'s real output
    /// lines (copied from a run), and nothing from lines without them: a
    /// parser that took the first number of any line (the PID) or the run
    /// count would fail here.
    #[test]
    fn val_callgrind_and_step_lines_parse() {
        let stderr = "==2217== Callgrind, a call-graph generating cache profiler\n==2217== \n==2217== Events    : Ir\n==2217== Collected : 1234567890\n==2217== \n==2217== I   refs:      1,234,567,890\n";
        assert_eq!(collected(stderr), Some(1_234_567_890));
        assert_eq!(collected("==2217== Events    : Ir\n"), None);
        let stdout = "2 runs: 160000 integration steps, 16000 control steps\n";
        assert_eq!(integration_steps(stdout), Some(160_000));
        assert_eq!(integration_steps("usage: profile_run SCENARIO\n"), None);
    }
}
