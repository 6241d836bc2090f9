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
//! cg_cb_stability = "any"                # or "bottom_heavy" / "top_heavy" (see `draw`)
//! thrust_time_constant_rel = 0.2
//! tilt_rate_rel = 0.2
//! thrust_limit_rel = 0.2
//! current_speed_m_s = [0.0, 0.3]         # U(lo, hi), horizontal, constant
//! current_direction_rad = [0.0, 6.283185307179586]
//! mass_rel = 0.1                         # mass and inertia × (1 + U(−a, a)), CG kept, B nominal
//! inertia_rel = 0.2                      # the mass distribution's second moment along x, y, z × (1 + U(−a, a))
//! payload_mass_kg = [0.0, 2.0]           # a point mass U(lo, hi) (CG and inertia follow)
//! payload_offset_m = 0.1                 # at U(−c, c) per body axis
//! ```
//!
//! The per-thruster spreads give one multiplier per thruster of the base
//! scenario's layout (any layout, [`draw`]).
//!
//! The CSV has a column per drawn parameter of [`Parameter::all`] (three
//! per per-thruster field), then, on a layout of m > 3 thrusters, those of
//! thrusters 3..m, then one per rigid-body parameter the sweep draws
//! ([`Parameter::columns`]).

use std::path::{Path, PathBuf};

use hmauv_model::{Field, Files};
use serde::{Deserialize, Serialize};

use crate::config::{
    ControllerSpec, GainsSpec, NavigationMode, Overrides, Scenario, ScenarioError, folder_of,
    parse_with,
};
pub use crate::study::draw::{Parameter, Stability, Uncertainty};

mod criteria;
mod fault;
mod journal;
mod results;
mod runs;
pub use criteria::{Combine, Criterion, CriterionMetric, Judge, MAX_CRITERIA};
pub use fault::{FAULT_STREAM_BASE, SweepFault, SweepFaultSpec};
pub use journal::JournalError;
use journal::{Expect, Journal, KeptRun, journal_head, record_tally};
pub use results::{
    CriterionShare, Outcomes, RowFault, RunTally, SWEEP_FORMAT_VERSION, Share, SweepSummary,
    check_record, csv_header, pass_rate_text, rows_csv, summarize, summarize_tallies, summary_json,
};
use runs::run_each;
pub use runs::{SweepRow, run_draw, run_indices, run_indices_until, with_drawn_fault};

/// The workspace's version (`Cargo.toml`), part of a sweep's inputs hash.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The build of the simulation code: its git commit, with `+dirty.HASH`
/// when the code differed from the commit, or `unknown` outside a git
/// checkout (this crate's `build.rs`). Part of a sweep's inputs hash, so
/// shards of different builds never merge.
pub const BUILD: &str = env!("HMAUV_BUILD");

/// The most runs a sweep file may ask for.
pub const MAX_RUNS: usize = 10_000_000;

/// `[sweep]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// What the autopilot sees in every run, in place of the scenario's
    /// `navigation.mode` (absent: the scenario's). With `estimated`, run
    /// i's sensors and filter draw from the scenario's `navigation.seed`,
    /// on streams of run i ([`hmauv_nav::Suite::for_run`]): the plants are
    /// the sweep seed's, so a truth and an estimated sweep of one seed fly
    /// the same plants, run by run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub navigation: Option<NavigationMode>,
    /// How `[[criteria]]` combine into a run's pass: `all` (the default) or
    /// `any`. Without criteria a run passes by the claim.
    #[serde(default, skip_serializing_if = "is_all")]
    pub combine: Combine,
}

fn is_all(c: &Combine) -> bool {
    *c == Combine::All
}

fn default_threshold() -> f64 {
    0.05
}

/// A whole sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// `[sweep]`.
    pub sweep: SweepInfo,
    /// `[uncertainty]`.
    #[serde(default)]
    pub uncertainty: Uncertainty,
    /// `[fault]`: one fault per run, its thruster and time drawn (none
    /// when absent; [`SweepFaultSpec`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fault: Option<SweepFaultSpec>,
    /// `[[criteria]]`: what a run must meet to pass, in place of the claim
    /// (absent: the claim, rotational NRMSE(range) below
    /// `sweep.claim_threshold`); each is reported with its own pass rate.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub criteria: Vec<Criterion>,
}

/// A loaded sweep. Its contents were validated when it was read, so they
/// are read through accessors; the base scenario may be changed
/// ([`Sweep::scenario_mut`]): it is checked again when the set-up is built.
#[derive(Debug, Clone)]
pub struct Sweep {
    spec: SweepFile,
    scenario: Scenario,
    file: String,
    /// Thrusters of the base scenario's plant as loaded (0: none).
    thrusters: usize,
    /// The `[fault]` table checked against the plant's thrusters.
    fault: Option<SweepFault>,
}

impl Sweep {
    /// The parameters of its CSV ([`Parameter::columns`]).
    pub fn columns(&self) -> Vec<Parameter> {
        Parameter::columns(&self.spec.uncertainty, self.thrusters, self.fault.is_some())
    }

    /// The `[fault]` table, checked against the base scenario's thrusters
    /// (`None` without one).
    pub fn fault(&self) -> Option<&SweepFault> {
        self.fault.as_ref()
    }

    /// The number of thrusters of the base scenario's plant, as loaded (0:
    /// no thrusters): what each run draws per-thruster multipliers for. A
    /// scenario changed to a vehicle of another size
    /// ([`Sweep::scenario_mut`]) has its runs refused naming the field
    /// ([`crate::PerturbError::ThrusterCount`]).
    pub fn thrusters(&self) -> usize {
        self.thrusters
    }

    /// How its runs are judged: the claim, or its `[[criteria]]`.
    pub fn judge(&self) -> Judge {
        Judge {
            claim_threshold: self.spec.sweep.claim_threshold,
            criteria: self.spec.criteria.clone(),
            combine: self.spec.sweep.combine,
        }
    }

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
        Self::from_toml_str_in(text, file, base_dir, &Files::disk(), &Overrides::default())
    }

    /// [`Sweep::from_toml_str`], its files (the base scenario and what it
    /// names) read through `files`, and `overrides` applied to the base
    /// scenario.
    pub fn from_toml_str_in(
        text: &str,
        file: &str,
        base_dir: &Path,
        files: &Files,
        overrides: &Overrides,
    ) -> Result<Self, ScenarioError> {
        let spec = parse_with(text, file, &Overrides::default())?;
        Self::from_spec(spec, file.to_owned(), base_dir, files, overrides)
    }

    /// Reads a sweep file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::load_with(path, &Files::disk(), &Overrides::default())
    }

    /// Reads a sweep file through `files`, `overrides` applied to its base
    /// scenario (`hmauv sweep --vehicle --set`).
    pub fn load_with(
        path: &Path,
        files: &Files,
        overrides: &Overrides,
    ) -> Result<Self, ScenarioError> {
        let (text, file) = files.read_text(path)?;
        let spec = parse_with(&text, &file, &Overrides::default())?;
        Self::from_spec(spec, file, &folder_of(path), files, overrides)
    }

    /// Validates a parsed file and loads its base scenario.
    fn from_spec(
        spec: SweepFile,
        file: String,
        base_dir: &Path,
        files: &Files,
        overrides: &Overrides,
    ) -> Result<Self, ScenarioError> {
        let field = |name: &str| Field::new(&file, name);
        field("sweep.runs").require(spec.sweep.runs >= 1, || "must be ≥ 1".into())?;
        field("sweep.runs").require(spec.sweep.runs <= MAX_RUNS, || {
            format!(
                "at most {MAX_RUNS} (a sweep's rows are held in memory until written; split a larger study into sweep files with other seeds), got {}",
                spec.sweep.runs
            )
        })?;
        field("sweep.claim_threshold").positive(spec.sweep.claim_threshold)?;
        Judge {
            claim_threshold: spec.sweep.claim_threshold,
            criteria: spec.criteria.clone(),
            combine: spec.sweep.combine,
        }
        .validate(&file)?;
        let u = &spec.uncertainty;
        for (name, v, max) in [
            ("added_mass_rel", u.added_mass_rel, 0.9),
            ("damping_rel", u.damping_rel, 0.9),
            ("cg_offset_m", u.cg_offset_m, 1.0),
            ("cb_offset_m", u.cb_offset_m, 1.0),
            ("thrust_time_constant_rel", u.thrust_time_constant_rel, 0.9),
            ("tilt_rate_rel", u.tilt_rate_rel, 0.9),
            ("thrust_limit_rel", u.thrust_limit_rel, 0.9),
            ("mass_rel", u.mass_rel, 0.9),
            ("inertia_rel", u.inertia_rel, 0.9),
            ("payload_offset_m", u.payload_offset_m, 1.0),
        ] {
            field(&format!("uncertainty.{name}")).in_range(v, 0.0, max)?;
        }
        field("uncertainty.cg_cb_stability").require(
            // Ordering two draws keeps each uniform on its half only when both
            // have the same law: the same number, bit for bit.
            u.cg_cb_stability == Stability::Any || u.cg_offset_m.to_bits() == u.cb_offset_m.to_bits(),
            || {
                format!(
                    "{} needs cg_offset_m = cb_offset_m (the two vertical draws are ordered), got {} and {}",
                    u.cg_cb_stability.name(),
                    u.cg_offset_m,
                    u.cb_offset_m
                )
            },
        )?;
        field("uncertainty.current_speed_m_s").finite_range(u.current_speed_m_s)?;
        field("uncertainty.current_direction_rad").finite_range(u.current_direction_rad)?;
        field("uncertainty.current_speed_m_s").require(u.current_speed_m_s[0] >= 0.0, || {
            "speeds must be ≥ 0".into()
        })?;
        for (name, r) in [
            ("sensor_noise_scale", u.sensor_noise_scale),
            ("sensor_bias_scale", u.sensor_bias_scale),
        ] {
            let f = field(&format!("uncertainty.{name}"));
            f.finite_range(r)?;
            f.require(r[0] >= 0.0, || "factors must be ≥ 0".into())?;
        }
        field("uncertainty.payload_mass_kg").finite_range(u.payload_mass_kg)?;
        field("uncertainty.payload_mass_kg")
            .require(u.payload_mass_kg[0] >= 0.0, || "masses must be ≥ 0".into())?;
        let mut scenario =
            Scenario::load_with(&base_dir.join(&spec.sweep.scenario), files, overrides)?;
        if let Some(mode) = spec.sweep.navigation {
            scenario.spec.navigation.mode = mode;
            scenario.validate()?;
        }
        let (layout, fault) = fault::resolve(spec.fault.as_ref(), &file, &scenario)?;
        Ok(Self {
            spec,
            scenario,
            file,
            thrusters: layout.map_or(0, |l| l.len()),
            fault,
        })
    }
}

/// The shard `i` of `n` (0-based): runs ⌊i·N/n⌋ .. ⌊(i+1)·N/n⌋.
pub fn shard_range(total: usize, shard: usize, shards: usize) -> std::ops::Range<usize> {
    (shard * total / shards)..((shard + 1) * total / shards)
}

/// Where a shard's summary comes from: which part of which sweep. A merge
/// refuses shards whose `inputs_sha256` differ (they are not parts of one
/// sweep) and checks that the shards cover every run exactly once.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardInfo {
    /// i of `--shard i/n`.
    pub index: usize,
    /// n of `--shard i/n`.
    pub count: usize,
    /// Runs of the whole sweep.
    pub sweep_runs: usize,
    /// The shard's runs, `[start, end)` ([`shard_range`]).
    pub runs: [usize; 2],
    /// [`inputs_sha256`] of the sweep (its files, seed, version and build).
    pub inputs_sha256: String,
    /// [`VERSION`] of the workspace that ran the shard.
    pub version: String,
    /// [`BUILD`] of the code that ran the shard.
    pub build: String,
    /// SHA-256 (lowercase hex) of the shard's CSV file as written: a merge
    /// refuses a CSV edited after the sweep.
    pub runs_csv_sha256: String,
    /// The parameter columns of the sweep's CSV after [`Parameter::all`]'s,
    /// by name: those of thrusters beyond three, then the rigid-body ones
    /// (the merge rebuilds the header from them; absent when there are
    /// none, as in three-thruster sweeps without rigid-body draws). The
    /// name is the one earlier shard summaries were written with.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rigid_body_columns: Vec<String>,
    /// The sweep's `[[criteria]]` (absent without: the claim judges), so
    /// that a merge re-derives each row's verdicts.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub criteria: Vec<Criterion>,
    /// How they combine (absent: `all`).
    #[serde(default, skip_serializing_if = "is_all")]
    pub combine: Combine,
}

/// `summary-IIII-of-NNNN.json`: the shard's own summary and where it comes
/// from. The unsharded `summary.json` is the bare [`SweepSummary`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShardSummary {
    /// The summary of the shard's runs.
    #[serde(flatten)]
    pub summary: SweepSummary,
    /// Which part of which sweep.
    pub shard: ShardInfo,
}

/// `runs-IIII-of-NNNN.csv`, shard `i` of `n`'s rows.
pub fn shard_csv_name(i: usize, n: usize) -> String {
    format!("runs-{i:04}-of-{n:04}.csv")
}

/// `summary-IIII-of-NNNN.json`, shard `i` of `n`'s [`ShardSummary`].
pub fn shard_summary_name(i: usize, n: usize) -> String {
    format!("summary-{i:04}-of-{n:04}.json")
}

/// SHA-256 (lowercase hex) of everything that decides a sweep's rows: its
/// files and seed ([`sweep_files_sha256`]), and the code that runs them,
/// [`VERSION`] and [`BUILD`], so that shards of different builds are not
/// parts of one sweep.
pub fn inputs_sha256(path: &Path, sweep: &Sweep) -> Result<String, ScenarioError> {
    sha256_of_inputs(path, sweep, true)
}

/// SHA-256 (lowercase hex) of a sweep's files and seed alone: the texts of
/// the sweep file at `path`, its base scenario, the scenario's
/// vehicle file, its model vehicle, its gains file and its trajectory
/// tables (when it names them), and the seed. The same for every build,
/// so what it chooses (the report's spot-checked runs) does not move with
/// the code. The
/// texts are hashed, not the paths, so the same inputs checked out in
/// different folders (cluster nodes, workstations) hash alike. Each part is
/// hashed with its label and length, so no two different sets of texts
/// share a byte stream.
pub fn sweep_files_sha256(path: &Path, sweep: &Sweep) -> Result<String, ScenarioError> {
    sha256_of_inputs(path, sweep, false)
}

fn sha256_of_inputs(path: &Path, sweep: &Sweep, build: bool) -> Result<String, ScenarioError> {
    use sha2::Digest;
    let scenario_path = folder_of(path).join(&sweep.spec.sweep.scenario);
    let scenario = &sweep.scenario;
    let mut files: Vec<(&str, PathBuf)> = vec![
        ("sweep", path.to_path_buf()),
        ("scenario", scenario_path),
        ("vehicle", scenario.vehicle_path()),
    ];
    // Only when there is one, so that the hash of every sweep without a
    // model vehicle is what it was.
    if scenario.spec.scenario.model_vehicle.is_some() {
        files.push(("model_vehicle", scenario.model_vehicle_path()));
    }
    if let ControllerSpec::Pid { gains, .. } | ControllerSpec::PidFeedforward { gains, .. } =
        &scenario.spec.controller
        && let GainsSpec::File { path: gains } = gains
    {
        files.push(("gains", scenario.base_dir.join(gains)));
    }
    // A trajectory table is an input as the vehicle is (none for the
    // analytic trajectories, so their sweeps hash as they always did).
    if let Some(t) = &scenario.spec.trajectory {
        for f in t.data_files() {
            files.push(("trajectory", scenario.base_dir.join(f)));
        }
    }
    let mut hash = sha2::Sha256::new();
    let mut part = |label: &str, bytes: &[u8]| {
        hash.update((label.len() as u64).to_le_bytes());
        hash.update(label.as_bytes());
        hash.update((bytes.len() as u64).to_le_bytes());
        hash.update(bytes);
    };
    for (label, file) in &files {
        let (text, _) = scenario.files.read_text(file)?;
        part(label, text.as_bytes());
    }
    part("seed", &sweep.spec.sweep.seed.to_le_bytes());
    // Only when there are some, so that every sweep run as its files say
    // hashes as it always did.
    if !scenario.overrides.is_empty() {
        part("overrides", scenario.overrides.hash_text().as_bytes());
    }
    if build {
        part("version", VERSION.as_bytes());
        part("build", BUILD.as_bytes());
    }
    Ok(hex(&hash.finalize()))
}

/// Lowercase hex.
fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of `bytes`, lowercase hex.
pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    hex(&sha2::Sha256::digest(bytes))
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
    /// Stopped before its runs were done (a signal): the runs finished are
    /// kept in the partial results, and nothing else is written.
    #[error(
        "sweep {name}: stopped after {done} runs; {kept} of its {runs} runs are kept in {} \
         (--resume runs only the other {}); runs.csv and summary.json not written",
        journal.display(),
        runs - kept
    )]
    Stopped {
        /// The sweep's name.
        name: String,
        /// Runs completed by this invocation.
        done: usize,
        /// Runs kept in the partial results (those of earlier invocations
        /// resumed included).
        kept: usize,
        /// Runs of the shard.
        runs: usize,
        /// The partial results.
        journal: PathBuf,
    },
    /// The partial results could not be kept or taken back.
    #[error(transparent)]
    Journal(#[from] JournalError),
    /// The sweep's own row failed its own check: a defect of this code.
    #[error("run {run}: the sweep wrote a row its own check refuses ({why}); please report this")]
    SelfCheck {
        /// The run.
        run: usize,
        /// The check's message.
        why: String,
    },
    /// The output folder cannot be one (a file, a device, a dangling link).
    #[error(transparent)]
    Folder(#[from] crate::output::FolderError),
}

/// How [`run_to_dir`] runs a sweep.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SweepOptions {
    /// Shard (i, n) of the sweep, or all of it.
    pub shard: Option<(usize, usize)>,
    /// An indicatif progress bar (ETA) on the terminal.
    pub progress: bool,
    /// Take back the runs kept by an interrupted sweep of the same inputs
    /// and shard, and make only the others (`journal` module); without it
    /// such partial results are refused, never silently dropped.
    pub resume: bool,
    /// Changes to the base scenario (`--vehicle`, `--set`), part of the
    /// inputs hash and recorded in the summary.
    pub overrides: Overrides,
}

/// What [`run_to_dir`] did.
#[derive(Debug, Clone)]
pub struct SweepDone {
    /// The summary of the runs done.
    pub summary: SweepSummary,
    /// Runs taken back from an interrupted sweep's partial results.
    pub resumed: usize,
    /// Wall-clock time of the runs, s.
    pub elapsed_s: f64,
    /// A one-line account for the terminal.
    pub line: String,
}

/// Loads a sweep file, runs it (or shard (i, n) of it) in parallel with an
/// indicatif progress bar (ETA) when `options.progress`, and writes
/// `runs.csv` and `summary.json` to `out` — with a shard,
/// `runs-IIII-of-NNNN.csv` (header only in shard 0, so the shards
/// concatenate to the whole sweep's CSV) and `summary-IIII-of-NNNN.json` (a
/// [`ShardSummary`], which [`crate::merge_to_dir`] checks). While it runs,
/// each finished run is kept in `CSV.partial` beside them, so that an
/// interrupted sweep resumes (`options.resume`) and gives the bytes an
/// uninterrupted one gives. Files are written atomically, the CSV first: a
/// shard interrupted between the two has no summary and counts as missing.
pub fn run_to_dir(
    path: &Path,
    out: &Path,
    options: &SweepOptions,
) -> Result<SweepDone, SweepError> {
    run_to_dir_until(path, out, options, &|| false)
}

/// [`run_to_dir`], stopping when `stop` returns true (a signal): then
/// [`SweepError::Stopped`] with the runs completed and kept.
pub fn run_to_dir_until(
    path: &Path,
    out: &Path,
    options: &SweepOptions,
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<SweepDone, SweepError> {
    let sweep = Sweep::load_with(path, &Files::disk(), &options.overrides)?;
    let total = sweep.spec.sweep.runs;
    let (i, n) = options.shard.unwrap_or((0, 1));
    if n == 0 || i >= n {
        return Err(SweepError::Shard {
            shard: i,
            shards: n,
        });
    }
    let range = shard_range(total, i, n);
    let judge = sweep.judge();
    let columns = sweep.columns();
    let header = csv_header(&columns, &judge);
    let (csv_name, json_name) = match options.shard {
        Some(_) => (shard_csv_name(i, n), shard_summary_name(i, n)),
        None => ("runs.csv".to_owned(), "summary.json".to_owned()),
    };
    // The output folder is checked before the runs, not after them.
    crate::output::ensure_folder(out)?;
    let hash = inputs_sha256(path, &sweep)?;
    let head = journal_head(&hash, (i, n), &range);
    let expect = Expect {
        head: &head,
        header: &header,
        judge: &judge,
        runs: &range,
    };
    let journal_path = out.join(format!("{csv_name}.partial"));
    let (journal, kept) = Journal::open(&journal_path, &expect, options.resume)?;
    let resumed = kept.len();
    let todo: Vec<usize> = {
        let mut taken = kept.iter().map(|(run, ..)| *run).peekable();
        range
            .clone()
            .filter(|&run| {
                let was = taken.peek() == Some(&run);
                if was {
                    taken.next();
                }
                !was
            })
            .collect()
    };
    let bar = if options.progress {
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
    bar.set_position(resumed as u64);
    let started = std::time::Instant::now();
    let finished = std::sync::atomic::AtomicUsize::new(0);
    // The first failure to keep a run stops the sweep: a run that is not
    // kept would be lost to a resume.
    let failed: std::sync::Mutex<Option<JournalError>> = std::sync::Mutex::new(None);
    let each = |row: SweepRow| {
        let run = row.draw.run;
        let record = rows_csv(std::slice::from_ref(&row), &columns, &judge, false);
        if let Err(e) = journal.append(run, &record) {
            failed
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .get_or_insert(e);
        }
        finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        bar.inc(1);
        (run, record)
    };
    let halted = || stop() || failed.lock().unwrap_or_else(|e| e.into_inner()).is_some();
    let fresh = run_each(&sweep, &todo, &each, &halted)?;
    if let Some(e) = failed.into_inner().unwrap_or_else(|e| e.into_inner()) {
        bar.abandon();
        return Err(e.into());
    }
    let Some(fresh) = fresh else {
        bar.abandon();
        let done = finished.into_inner();
        return Err(SweepError::Stopped {
            name: sweep.spec.sweep.name.clone(),
            done,
            kept: resumed + done,
            runs: range.len(),
            journal: journal.path().to_path_buf(),
        });
    };
    bar.finish_and_clear();
    let elapsed_s = started.elapsed().as_secs_f64();
    // Every row, kept or fresh, is summarised from its CSV record as a
    // merge reads it, so a resumed sweep and an uninterrupted one (and a
    // merge of either's shards) summarise the same values.
    let mut rows: Vec<KeptRun> = kept;
    for (run, record) in fresh {
        let tally = record_tally(&record, run, &expect)
            .map_err(|why| SweepError::SelfCheck { run, why })?;
        rows.push((run, record, tally));
    }
    rows.sort_by_key(|(run, ..)| *run);
    let mut csv_bytes = if i == 0 {
        rows_csv(&[], &columns, &judge, true)
    } else {
        Vec::new()
    };
    for (_, record, _) in &rows {
        csv_bytes.extend_from_slice(record);
    }
    let mut summary = summarize_tallies(
        &sweep.spec.sweep.name,
        rows.into_iter().map(|(run, _, tally)| (run, tally)),
        &judge,
    );
    let overrides = &sweep.scenario.overrides;
    summary.overrides = (!overrides.is_empty()).then(|| overrides.command_text());
    let text = match options.shard {
        Some(_) => {
            let doc = ShardSummary {
                summary: summary.clone(),
                shard: ShardInfo {
                    index: i,
                    count: n,
                    sweep_runs: total,
                    runs: [range.start, range.end],
                    inputs_sha256: hash,
                    version: VERSION.to_owned(),
                    build: BUILD.to_owned(),
                    runs_csv_sha256: sha256_hex(&csv_bytes),
                    rigid_body_columns: columns
                        .iter()
                        .skip(Parameter::all().len())
                        .map(|p| p.name())
                        .collect(),
                    criteria: judge.criteria.clone(),
                    combine: judge.combine,
                },
            };
            serde_json::to_string_pretty(&doc).expect("serialisable")
        }
        None => summary_json(&summary),
    };
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Write { path, source }
    };
    let csv_path = out.join(csv_name);
    crate::output::write_atomic(&csv_path, &csv_bytes).map_err(io(&csv_path))?;
    let json_path = out.join(json_name);
    crate::output::write_atomic(&json_path, text.as_bytes()).map_err(io(&json_path))?;
    journal.remove()?;
    let empty = if range.is_empty() {
        format!(" (an empty shard: {n} shards of {total} runs leave shard {i} none)")
    } else {
        String::new()
    };
    let resumed_text = if resumed > 0 {
        format!(", {resumed} of them resumed from an interrupted sweep")
    } else if options.resume {
        ", none to resume".to_owned()
    } else {
        String::new()
    };
    let line = format!(
        "{}: runs {}..{} of {total}{empty}{resumed_text}: {} completed, pass rate {} (pass: {}), {:.1} s -> {}",
        sweep.spec.sweep.name,
        range.start,
        range.end,
        summary.completed,
        pass_rate_text(&summary),
        judge.describe(),
        elapsed_s,
        out.display()
    );
    Ok(SweepDone {
        summary,
        resumed,
        elapsed_s,
        line,
    })
}
