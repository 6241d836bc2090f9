//! Monte Carlo robustness sweeps over model, actuator and current
//! uncertainty.
//!
//! A sweep file names a base scenario and the spread of each uncertain
//! quantity. Run i draws its parameters from a generator seeded by
//! (seed, i) alone, so any subset of runs — a shard — gives exactly the rows
//! the whole sweep gives for those runs, in any order of execution.
//!
//! The *plant* is perturbed; the controller and allocator keep the nominal
//! model (they were designed for it), which is what robustness means here.
//!
//! ```toml
//! [sweep]
//! name = "robustness"
//! scenario = "../scenarios/spiral.toml"  # relative to this file
//! runs = 1000
//! seed = 1
//! claim_threshold = 0.05                 # the paper's 5 %
//!
//! [uncertainty]                          # all optional, default 0
//! added_mass_rel = 0.1                   # each M_A entry × (1 + U(−a, a))
//! damping_rel = 0.1                      # each damping derivative × (1 + U(−a, a))
//! cg_offset_m = 0.005                    # r_g = nominal + U(−c, c) per axis
//! cb_offset_m = 0.005                    # r_b likewise (independent)
//! thrust_time_constant_rel = 0.2
//! tilt_rate_rel = 0.2
//! thrust_limit_rel = 0.2
//! current_speed_m_s = [0.0, 0.3]         # U(lo, hi), horizontal, constant
//! current_direction_rad = [0.0, 6.283185307179586]
//! ```

use std::path::{Path, PathBuf};

use hmauv_model::Dof;
use hmauv_model::input::{Field, parse_toml, read_toml};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::{Scenario, ScenarioError, folder_of};
use crate::plant::{PerturbError, PlantPerturbation};
use crate::random::SplitMix64;
use crate::record::{RunError, RunResult};
use crate::runner::run;
use crate::setup::{Setup, SetupError};

/// `[sweep]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepInfo {
    /// Identifier.
    pub name: String,
    /// Base scenario, relative to the sweep file.
    pub scenario: PathBuf,
    /// Number of runs.
    pub runs: usize,
    /// Generator seed.
    #[serde(default)]
    pub seed: u64,
    /// A run passes when its rotational NRMSE (range, after the transient)
    /// is below this.
    #[serde(default = "default_threshold")]
    pub claim_threshold: f64,
}

fn default_threshold() -> f64 {
    0.05
}

/// `[uncertainty]`: half-widths of uniform distributions.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// Relative spread of every added-mass derivative.
    #[serde(default)]
    pub added_mass_rel: f64,
    /// Relative spread of every damping derivative.
    #[serde(default)]
    pub damping_rel: f64,
    /// CG offset spread per axis, m.
    #[serde(default)]
    pub cg_offset_m: f64,
    /// CB offset spread per axis, m.
    #[serde(default)]
    pub cb_offset_m: f64,
    /// Relative spread of each thruster's time constant.
    #[serde(default)]
    pub thrust_time_constant_rel: f64,
    /// Relative spread of each servo's rate limit.
    #[serde(default)]
    pub tilt_rate_rel: f64,
    /// Relative spread of each thrust limit (both directions together).
    #[serde(default)]
    pub thrust_limit_rel: f64,
    /// Current speed range [lo, hi], m/s.
    #[serde(default)]
    pub current_speed_m_s: [f64; 2],
    /// Current direction range [lo, hi], rad from north.
    #[serde(default)]
    pub current_direction_rad: [f64; 2],
}

/// A whole sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// `[sweep]`.
    pub sweep: SweepInfo,
    /// `[uncertainty]`.
    #[serde(default)]
    pub uncertainty: Uncertainty,
}

/// A loaded sweep. Its contents were validated when it was read, so they
/// are read through accessors; the base scenario may be changed
/// ([`Sweep::scenario_mut`]): it is checked again when the set-up is built.
#[derive(Debug, Clone)]
pub struct Sweep {
    spec: SweepFile,
    scenario: Scenario,
    file: String,
}

impl Sweep {
    /// The sweep file's contents.
    pub fn spec(&self) -> &SweepFile {
        &self.spec
    }

    /// The base scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The base scenario, to change (checked again when the runs are set up).
    pub fn scenario_mut(&mut self) -> &mut Scenario {
        &mut self.scenario
    }

    /// The sweep file, for messages.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// Parses and validates; `base_dir` resolves the scenario path.
    pub fn from_toml_str(text: &str, file: &str, base_dir: &Path) -> Result<Self, ScenarioError> {
        Self::from_spec(parse_toml(text, file)?, file.to_owned(), base_dir)
    }

    /// Reads a sweep file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let (spec, file) = read_toml(path)?;
        Self::from_spec(spec, file, &folder_of(path))
    }

    /// Validates a parsed file and loads its base scenario.
    fn from_spec(spec: SweepFile, file: String, base_dir: &Path) -> Result<Self, ScenarioError> {
        let field = |name: &str| Field::new(&file, name);
        field("sweep.runs").require(spec.sweep.runs >= 1, || "must be ≥ 1".into())?;
        field("sweep.claim_threshold").positive(spec.sweep.claim_threshold)?;
        let u = &spec.uncertainty;
        for (name, v, max) in [
            ("added_mass_rel", u.added_mass_rel, 0.9),
            ("damping_rel", u.damping_rel, 0.9),
            ("cg_offset_m", u.cg_offset_m, 1.0),
            ("cb_offset_m", u.cb_offset_m, 1.0),
            ("thrust_time_constant_rel", u.thrust_time_constant_rel, 0.9),
            ("tilt_rate_rel", u.tilt_rate_rel, 0.9),
            ("thrust_limit_rel", u.thrust_limit_rel, 0.9),
        ] {
            field(&format!("uncertainty.{name}")).in_range(v, 0.0, max)?;
        }
        field("uncertainty.current_speed_m_s").finite_range(u.current_speed_m_s)?;
        field("uncertainty.current_direction_rad").finite_range(u.current_direction_rad)?;
        field("uncertainty.current_speed_m_s").require(u.current_speed_m_s[0] >= 0.0, || {
            "speeds must be ≥ 0".into()
        })?;
        let scenario = Scenario::load(&base_dir.join(&spec.sweep.scenario))?;
        Ok(Self {
            spec,
            scenario,
            file,
        })
    }
}

/// The parameters drawn for one run: the plant perturbation (multipliers
/// are 1 at nominal) and the current as drawn, speed and direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Draw {
    /// Run index.
    pub run: usize,
    /// The perturbation of the plant; its current is the drawn one (none
    /// when the drawn speed is 0).
    pub plant: PlantPerturbation,
    /// Current speed, m/s.
    pub current_speed_m_s: f64,
    /// Current direction, rad from north.
    pub current_direction_rad: f64,
}

/// Draws run `run`'s parameters: the generator is seeded by
/// SplitMix64(seed ⊕ golden·(run + 1)), independent of every other run.
pub fn draw(u: &Uncertainty, seed: u64, run: usize) -> Draw {
    let mut rng = SplitMix64::new(seed ^ (run as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let mut sym = |a: f64| rng.symmetric(a);
    let added_mass_scale = std::array::from_fn(|_| 1.0 + sym(u.added_mass_rel));
    let damping_scale = std::array::from_fn(|_| 1.0 + sym(u.damping_rel));
    let cg_offset_m = std::array::from_fn(|_| sym(u.cg_offset_m));
    let cb_offset_m = std::array::from_fn(|_| sym(u.cb_offset_m));
    let time_constant_scale = std::array::from_fn(|_| 1.0 + sym(u.thrust_time_constant_rel));
    let tilt_rate_scale = std::array::from_fn(|_| 1.0 + sym(u.tilt_rate_rel));
    let thrust_limit_scale = std::array::from_fn(|_| 1.0 + sym(u.thrust_limit_rel));
    let lerp = |r: [f64; 2], s: f64| r[0] + (r[1] - r[0]) * 0.5 * (s + 1.0);
    let s1 = sym(1.0);
    let s2 = sym(1.0);
    let speed = lerp(u.current_speed_m_s, s1);
    let direction = lerp(u.current_direction_rad, s2);
    Draw {
        run,
        plant: PlantPerturbation {
            added_mass_scale,
            damping_scale,
            cg_offset_m,
            cb_offset_m,
            time_constant_scale,
            tilt_rate_scale,
            thrust_limit_scale,
            current_ned_m_s: (speed > 0.0).then(|| {
                let (s, c) = direction.sin_cos();
                [speed * c, speed * s, 0.0]
            }),
        },
        current_speed_m_s: speed,
        current_direction_rad: direction,
    }
}

/// Why one sweep run gave no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepRunError {
    /// The drawn plant is not physical.
    #[error("{0}")]
    Perturb(#[from] PerturbError),
    /// The perturbed plant does not fit the autopilot.
    #[error("{0}")]
    Setup(#[from] SetupError),
    /// The run stopped early.
    #[error("{0}")]
    Run(#[from] RunError),
}

/// One run of a sweep: the nominal set-up with draw `d` applied to its plant.
pub fn run_draw(nominal: &Setup, d: &Draw) -> Result<RunResult, SweepRunError> {
    let plant = nominal.plant().perturbed(&d.plant)?;
    let setup = nominal.clone().with_plant(plant)?;
    Ok(run(&setup, None)?)
}

/// One run's outcome.
#[derive(Debug, Clone)]
pub struct SweepRow {
    /// The parameters drawn.
    pub draw: Draw,
    /// The result, or why the run failed.
    pub outcome: Result<RunResult, SweepRunError>,
}

/// Runs `runs` (indices into the sweep) in parallel, in index order.
/// `progress` is called once per finished run (from worker threads).
pub fn run_indices(
    sweep: &Sweep,
    runs: std::ops::Range<usize>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepRow>, ScenarioError> {
    // The files are read once; every run perturbs a copy of the nominal
    // plant.
    let nominal = Setup::from_scenario(&sweep.scenario)?;
    let u = sweep.spec.uncertainty;
    let seed = sweep.spec.sweep.seed;
    Ok(runs
        .into_par_iter()
        .map(|i| {
            let d = draw(&u, seed, i);
            let outcome = run_draw(&nominal, &d);
            progress();
            SweepRow { draw: d, outcome }
        })
        .collect())
}

/// The shard `i` of `n` (0-based): runs ⌊i·N/n⌋ .. ⌊(i+1)·N/n⌋.
pub fn shard_range(total: usize, shard: usize, shards: usize) -> std::ops::Range<usize> {
    (shard * total / shards)..((shard + 1) * total / shards)
}

fn fmt(x: f64) -> String {
    // Shortest round-trip form: deterministic and lossless.
    format!("{x:?}")
}

/// The CSV header.
pub fn csv_header() -> Vec<String> {
    let mut h: Vec<String> = vec!["run".into(), "status".into(), "error".into()];
    for (name, n) in [
        ("added_mass_scale", 6),
        ("damping_scale", 6),
        ("cg_offset_m", 3),
        ("cb_offset_m", 3),
        ("time_constant_scale", 3),
        ("tilt_rate_scale", 3),
        ("thrust_limit_scale", 3),
    ] {
        for k in 0..n {
            h.push(format!("{name}_{k}"));
        }
    }
    h.push("current_speed_m_s".into());
    h.push("current_direction_rad".into());
    for d in Dof::ALL {
        h.push(format!("rms_{d}"));
    }
    for d in Dof::ALL {
        h.push(format!("nrmse_range_{d}"));
    }
    h.push("rotational_nrmse_range_max".into());
    h.push("translational_rms_max_m".into());
    h.push("attitude_angle_rms_rad".into());
    h.push("pass".into());
    h
}

/// CSV text for rows; with `header` the header line first. Concatenating the
/// shard outputs (header only in shard 0) gives the whole sweep's CSV.
pub fn rows_csv(rows: &[SweepRow], threshold: f64, header: bool) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    if header {
        w.write_record(csv_header()).expect("in-memory");
    }
    for r in rows {
        let d = &r.draw;
        let p = &d.plant;
        let mut rec: Vec<String> = vec![d.run.to_string()];
        match &r.outcome {
            Ok(_) => {
                rec.push("ok".into());
                rec.push(String::new());
            }
            Err(e) => {
                rec.push("failed".into());
                rec.push(e.to_string());
            }
        }
        for v in p
            .added_mass_scale
            .iter()
            .chain(&p.damping_scale)
            .chain(&p.cg_offset_m)
            .chain(&p.cb_offset_m)
            .chain(&p.time_constant_scale)
            .chain(&p.tilt_rate_scale)
            .chain(&p.thrust_limit_scale)
        {
            rec.push(fmt(*v));
        }
        rec.push(fmt(d.current_speed_m_s));
        rec.push(fmt(d.current_direction_rad));
        match &r.outcome {
            Ok(res) => {
                let m = &res.metrics;
                for x in &m.after_transient {
                    rec.push(fmt(x.rms));
                }
                for x in &m.after_transient {
                    rec.push(fmt(x.nrmse_range));
                }
                let rot = m.rotational_nrmse_range_max();
                rec.push(fmt(rot));
                rec.push(fmt(m.translational_rms_max_m()));
                rec.push(fmt(m.attitude_angle_after_transient.rms));
                rec.push((rot < threshold).to_string());
            }
            Err(_) => {
                for _ in 0..15 {
                    rec.push(String::new());
                }
                rec.push("false".into());
            }
        }
        w.write_record(&rec).expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}

/// Sweep summary: pass rate of the claim and percentiles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSummary {
    /// Sweep name.
    pub name: String,
    /// Runs in this summary.
    pub runs: usize,
    /// Runs that completed.
    pub completed: usize,
    /// Runs that failed, with their reasons (run index, message).
    pub failures: Vec<(usize, String)>,
    /// The threshold of the claim.
    pub claim_threshold: f64,
    /// Fraction of all runs (failures count as fails) with rotational
    /// NRMSE(range) below the threshold.
    pub pass_rate: f64,
    /// Percentiles 5, 50, 95 and the max of the rotational NRMSE(range).
    pub rotational_nrmse_percentiles: [f64; 4],
    /// Percentiles 5, 50, 95 and the max of the translational RMS, m.
    pub translational_rms_percentiles_m: [f64; 4],
}

/// Nearest-rank percentile of sorted data.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[k.min(sorted.len()) - 1]
}

/// Summarises rows.
pub fn summarize(name: &str, rows: &[SweepRow], threshold: f64) -> SweepSummary {
    let mut rot = Vec::new();
    let mut tr = Vec::new();
    let mut failures = Vec::new();
    let mut pass = 0;
    for r in rows {
        match &r.outcome {
            Ok(res) => {
                let v = res.metrics.rotational_nrmse_range_max();
                if v < threshold {
                    pass += 1;
                }
                rot.push(v);
                tr.push(res.metrics.translational_rms_max_m());
            }
            Err(e) => failures.push((r.draw.run, e.to_string())),
        }
    }
    rot.sort_by(f64::total_cmp);
    tr.sort_by(f64::total_cmp);
    let pct = |v: &[f64]| {
        [
            percentile(v, 5.0),
            percentile(v, 50.0),
            percentile(v, 95.0),
            percentile(v, 100.0),
        ]
    };
    SweepSummary {
        name: name.to_owned(),
        runs: rows.len(),
        completed: rows.len() - failures.len(),
        failures,
        claim_threshold: threshold,
        pass_rate: if rows.is_empty() {
            f64::NAN
        } else {
            pass as f64 / rows.len() as f64
        },
        rotational_nrmse_percentiles: pct(&rot),
        translational_rms_percentiles_m: pct(&tr),
    }
}

/// Why [`run_to_dir`] wrote nothing (or not everything).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file, its scenario or its nominal set-up was refused.
    #[error("{0}")]
    Load(#[from] ScenarioError),
    /// The shard is not one of the sweep's shards.
    #[error("shard {shard}/{shards}: need 0 <= i < n")]
    Shard {
        /// i.
        shard: usize,
        /// n.
        shards: usize,
    },
    /// An output could not be written.
    #[error("{}: {source}", path.display())]
    Write {
        /// The folder or file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// What [`run_to_dir`] did.
#[derive(Debug, Clone)]
pub struct SweepDone {
    /// The summary of the runs done.
    pub summary: SweepSummary,
    /// Wall-clock time of the runs, s.
    pub elapsed_s: f64,
    /// A one-line account for the terminal.
    pub line: String,
}

/// Loads a sweep file, runs it (or shard (i, n) of it) in parallel with an
/// indicatif progress bar (ETA) when `progress`, and writes `runs.csv` and
/// `summary.json` to `out` — with a shard, `runs-IIII-of-NNNN.csv` (header
/// only in shard 0, so the shards concatenate to the whole sweep's CSV) and
/// `summary-IIII-of-NNNN.json`. Files are written atomically.
pub fn run_to_dir(
    path: &Path,
    out: &Path,
    shard: Option<(usize, usize)>,
    progress: bool,
) -> Result<SweepDone, SweepError> {
    let sweep = Sweep::load(path)?;
    let total = sweep.spec.sweep.runs;
    let (i, n) = shard.unwrap_or((0, 1));
    if n == 0 || i >= n {
        return Err(SweepError::Shard {
            shard: i,
            shards: n,
        });
    }
    let range = shard_range(total, i, n);
    let bar = if progress {
        indicatif::ProgressBar::new(range.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(sweep.spec.sweep.name.clone());
    let started = std::time::Instant::now();
    let rows = run_indices(&sweep, range.clone(), &|| bar.inc(1))?;
    bar.finish_and_clear();
    let elapsed_s = started.elapsed().as_secs_f64();
    let threshold = sweep.spec.sweep.claim_threshold;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Write { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    let (csv_name, json_name) = if shard.is_some() {
        (
            format!("runs-{i:04}-of-{n:04}.csv"),
            format!("summary-{i:04}-of-{n:04}.json"),
        )
    } else {
        ("runs.csv".to_owned(), "summary.json".to_owned())
    };
    let csv_path = out.join(csv_name);
    crate::output::write_atomic(&csv_path, &rows_csv(&rows, threshold, i == 0))
        .map_err(io(&csv_path))?;
    let summary = summarize(&sweep.spec.sweep.name, &rows, threshold);
    let json_path = out.join(json_name);
    let text = serde_json::to_string_pretty(&summary).expect("serialisable");
    crate::output::write_atomic(&json_path, text.as_bytes()).map_err(io(&json_path))?;
    let line = format!(
        "{}: runs {}..{} of {total}: {} completed, pass rate {:.3} (rotational NRMSE < {threshold}), {:.1} s -> {}",
        sweep.spec.sweep.name,
        range.start,
        range.end,
        summary.completed,
        summary.pass_rate,
        elapsed_s,
        out.display()
    );
    Ok(SweepDone {
        summary,
        elapsed_s,
        line,
    })
}
