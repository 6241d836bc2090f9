//! `cargo xtask bench`: the Rust closed loop timed on
//! one scenario with the quaternion and the Euler-angle attitude state (no
//! logging; median of repeated runs after a warm-up), the parallel
//! throughput (rayon over independent runs on all cores), and the numpy
//! reference (`bench/python/speed.py`) on the same scenario, with the
//! Rust/numpy speed ratio.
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
    let sc = load(root, attitude)?;
    let (_, steps) = timed_run(&sc, csv_log)?;
    let mut walls = Vec::with_capacity(repeats.max(1));
    for _ in 0..repeats.max(1) {
        walls.push(timed_run(&sc, csv_log)?.0);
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
    let out = std::process::Command::new("python3")
        .arg(root.join("bench/python/speed.py"))
        .arg(root.join(BENCH_SCENARIO))
        .arg("--repeats")
        .arg(repeats.max(1).to_string())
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
