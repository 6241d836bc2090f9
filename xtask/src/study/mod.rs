//! The robustness study: the Monte Carlo sweeps of `sweeps/` that the
//! report reads — the controllers of [`CONTROLLERS`] × thirteen conditions, each condition
//! moving one group of parameters (coefficients, CG/CB offsets with the
//! sign of BG fixed, thruster parameters, currents) or a stated
//! combination — and a one-at-a-time run at each drawn parameter's bounds.
//!
//! The study costs minutes, more than `cargo xtask report`'s budget, so
//! `cargo xtask robustness` ([`run_study`]) runs it and writes its results
//! to [`STUDY_DIR`] (committed), and the report reads them back
//! ([`load_study`]). The report trusts them only after checking what it
//! reads: every sweep's `summary.json` must be the summary of its own
//! `runs.csv` (recomputed by the sweep's code, byte for byte), and a
//! sample of its runs — the first [`SPOT_CHECK_RUNS`] and
//! [`SPOT_CHECK_DRAWN`] more drawn from the hash of the sweep's inputs —
//! re-run must give the committed rows bit for bit. A change of code or
//! inputs that moves any of those runs, or an edited file, makes the
//! report fail with the command that brings the study up to date.

use std::path::{Path, PathBuf};

use hmauv_scenarios::Setup;
use hmauv_scenarios::{Draw, Parameter, RunTally, Sweep, SweepSummary, Uncertainty, run_draw};
use rayon::prelude::*;

mod load;

pub use load::{load_study, spot_check_runs};

/// Where the study's results live, relative to the workspace root.
pub const STUDY_DIR: &str = "reports/robustness";
/// The first runs of each sweep that the report re-runs to check the
/// committed rows.
pub const SPOT_CHECK_RUNS: usize = 2;
/// Further runs of each sweep the report re-runs, drawn from the hash of
/// the sweep's inputs ([`spot_check_runs`]): so that a change that moves
/// only later runs (a condition reached late in the draws) is caught too.
pub const SPOT_CHECK_DRAWN: usize = 3;

/// A controller of the study: the sweep files' prefix, the table label and
/// the conditions it is swept under.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Controller {
    /// File prefix (`pid`, `smc_dob`).
    pub prefix: &'static str,
    /// Table label.
    pub label: &'static str,
    /// The one condition (key) it is swept under, for a controller too
    /// costly for all of them; `None`: every condition.
    pub only: Option<&'static str>,
}

impl Controller {
    /// Whether it is swept under `condition`.
    pub fn covers(&self, condition: &Condition) -> bool {
        self.only.is_none_or(|k| k == condition.key)
    }
}

const fn ctl(prefix: &'static str, label: &'static str) -> Controller {
    Controller {
        prefix,
        label,
        only: None,
    }
}

/// The controllers, in table order: each without and with the disturbance
/// observer (`_dob`); the tuned PID also in the quaternion attitude state
/// (`pid_quat`), so that it can be compared with the sliding mode in one
/// state; the NMPC under the combined ±10 % + 5 mm condition only (its
/// runs cost about 30 times a PID run); and the PID and the sliding mode,
/// each without and with the observer, seeing the navigation filter's
/// estimate in place of the truth (`_est`, the sweep files'
/// `navigation = "estimated"`), under that condition only, on the same
/// plants as their truth sweeps.
pub const CONTROLLERS: [Controller; 11] = [
    ctl("pid", "PID (tuned)"),
    ctl("pid_quat", "PID (tuned), quaternion"),
    ctl("pid_dob", "PID + observer"),
    ctl("smc", "sliding mode (bounded)"),
    ctl("smc_dob", "sliding mode + observer"),
    Controller {
        prefix: "nmpc",
        label: "NMPC",
        only: Some("coef_10pct_cgcb_5mm"),
    },
    Controller {
        prefix: "nmpc_dob",
        label: "NMPC + observer",
        only: Some("coef_10pct_cgcb_5mm"),
    },
    estimated("pid_est", "PID (tuned), estimated state"),
    estimated("pid_est_dob", "PID + observer, estimated state"),
    estimated("smc_est", "sliding mode (bounded), estimated state"),
    estimated("smc_est_dob", "sliding mode + observer, estimated state"),
];

/// The condition of the estimated-state sweeps.
pub const ESTIMATED_CONDITION: &str = "coef_10pct_cgcb_5mm";

const fn estimated(prefix: &'static str, label: &'static str) -> Controller {
    Controller {
        prefix,
        label,
        only: Some(ESTIMATED_CONDITION),
    }
}

/// What a condition moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// Added-mass and damping derivatives only.
    Coefficients,
    /// CG and CB offsets only, with the sign of BG fixed.
    Offsets,
    /// Thruster time constants, servo rates and thrust limits only.
    Thrusters,
    /// A constant current only.
    Current,
    /// Coefficients and offsets together.
    Combined,
}

impl Group {
    /// Section label.
    pub fn label(self) -> &'static str {
        match self {
            Group::Coefficients => "hydrodynamic coefficients only",
            Group::Offsets => "CG/CB offsets only",
            Group::Thrusters => "thruster parameters only",
            Group::Current => "current only",
            Group::Combined => "combined",
        }
    }
}

/// A condition of the study: the sweep files' suffix, its label (naming all
/// it moves) and its group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Condition {
    /// File suffix.
    pub key: &'static str,
    /// Table label.
    pub label: &'static str,
    /// What it moves.
    pub group: Group,
}

const fn cond(key: &'static str, label: &'static str, group: Group) -> Condition {
    Condition { key, label, group }
}

/// The conditions, in table order.
pub const CONDITIONS: [Condition; 13] = [
    cond("coef_10pct", "±10 % coefficients", Group::Coefficients),
    cond("coef_20pct", "±20 % coefficients", Group::Coefficients),
    cond(
        "cgcb_2mm_bottom",
        "2 mm CG/CB, bottom-heavy",
        Group::Offsets,
    ),
    cond("cgcb_2mm_top", "2 mm CG/CB, top-heavy", Group::Offsets),
    cond(
        "cgcb_5mm_bottom",
        "5 mm CG/CB, bottom-heavy",
        Group::Offsets,
    ),
    cond("cgcb_5mm_top", "5 mm CG/CB, top-heavy", Group::Offsets),
    cond(
        "cgcb_10mm_bottom",
        "10 mm CG/CB, bottom-heavy",
        Group::Offsets,
    ),
    cond("cgcb_10mm_top", "10 mm CG/CB, top-heavy", Group::Offsets),
    cond(
        "thrusters_20pct",
        "±20 % thruster parameters",
        Group::Thrusters,
    ),
    cond("current_0p1", "current 0.1 m/s", Group::Current),
    cond("current_0p3", "current 0.3 m/s", Group::Current),
    cond(
        "coef_10pct_cgcb_5mm",
        "±10 % coefficients + 5 mm CG/CB",
        Group::Combined,
    ),
    cond(
        "coef_20pct_cgcb_10mm",
        "±20 % coefficients + 10 mm CG/CB",
        Group::Combined,
    ),
];

/// One sweep of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Case {
    /// Its controller.
    pub controller: Controller,
    /// Its condition.
    pub condition: Condition,
}

impl Case {
    /// The sweep's name (`pid_coef_10pct`), its file's stem and its results
    /// folder.
    pub fn name(&self) -> String {
        format!("{}_{}", self.controller.prefix, self.condition.key)
    }

    /// The sweep file, relative to the workspace root.
    pub fn file(&self) -> String {
        format!("sweeps/{}.toml", self.name())
    }

    /// The results folder, relative to the workspace root.
    pub fn dir(&self) -> String {
        format!("{STUDY_DIR}/{}", self.name())
    }
}

/// Every sweep, controller by controller, conditions in table order.
pub fn cases() -> Vec<Case> {
    CONTROLLERS
        .iter()
        .flat_map(|&controller| {
            CONDITIONS
                .iter()
                .filter(move |k| controller.covers(k))
                .map(move |&condition| Case {
                    controller,
                    condition,
                })
        })
        .collect()
}

/// Why the study could not be run, read or trusted.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// `cargo xtask robustness NAME` with a name that is no sweep of the study.
    #[error("no sweep `{name}` in the study; its sweeps are {known}")]
    UnknownSweep {
        /// As given.
        name: String,
        /// The study's sweep names.
        known: String,
    },
    /// A sweep file or its scenario was refused.
    #[error(transparent)]
    Scenario(#[from] hmauv_scenarios::ScenarioError),
    /// Running and writing a sweep failed.
    #[error(transparent)]
    Sweep(#[from] hmauv_scenarios::SweepError),
    /// A result file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A result file does not hold what the study writes.
    #[error("{}: {why}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The committed results no longer match what the code and inputs give.
    #[error(
        "{}: {why}; the committed robustness study is out of date: run `cargo xtask robustness`",
        path.display()
    )]
    Stale {
        /// The file.
        path: PathBuf,
        /// What differs.
        why: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn malformed(path: &Path, why: impl Into<String>) -> StudyError {
    StudyError::Malformed {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

/// One bar of a one-at-a-time study: the parameter at its two bounds,
/// everything else at the sweep's midpoint.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// The parameter.
    pub parameter: Parameter,
    /// Its bounds.
    pub bounds: [f64; 2],
    /// The largest rotational NRMSE (range) at each bound; `None` for a
    /// failed run.
    pub rot: [Option<f64>; 2],
}

/// A sweep's one-at-a-time study.
#[derive(Debug, Clone, PartialEq)]
pub struct Tornado {
    /// The rotational NRMSE at the midpoint ([`Draw::midpoint`]).
    pub mid: Option<f64>,
    /// One bar per drawn parameter with two distinct bounds.
    pub bars: Vec<Bar>,
}

/// One run of a sweep as its `runs.csv` row records it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRun {
    /// Run index.
    pub run: usize,
    /// Every drawn parameter, in [`Parameter::all`] order.
    pub params: Vec<f64>,
    /// Largest rotational NRMSE (range) after the transient; `None` when
    /// the run failed.
    pub rot: Option<f64>,
    /// Largest translational RMS, m; `None` when the run failed.
    pub trans_m: Option<f64>,
    /// NRMSE (range) of φ, θ, ψ; `None` when the run failed.
    pub rot_dof: Option<[f64; 3]>,
    /// What the sweep's summary counts of it.
    pub tally: RunTally,
}

/// What one sweep of the study gave.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// Which sweep.
    pub case: Case,
    /// Base scenario (as the sweep file names it).
    pub scenario: String,
    /// Its spreads.
    pub uncertainty: Uncertainty,
    /// Its summary.
    pub summary: SweepSummary,
    /// Every run, in run order.
    pub runs: Vec<SweepRun>,
    /// The one-at-a-time study.
    pub tornado: Tornado,
    /// What the sweep's observer is told the thrusters delivered (`None`:
    /// no observer).
    pub observer_input: Option<hmauv_scenarios::ObserverInput>,
    /// The attitude state its scenario integrates (`None` where a test
    /// builds a result by hand).
    pub attitude: Option<hmauv_scenarios::AttitudeMode>,
}

impl CaseResult {
    /// Median (nearest rank) NRMSE of φ, θ, ψ over the completed runs.
    pub fn median_rot_dof(&self) -> [f64; 3] {
        std::array::from_fn(|k| {
            let mut v: Vec<f64> = self
                .runs
                .iter()
                .filter_map(|r| r.rot_dof.map(|d| d[k]))
                .collect();
            v.sort_by(f64::total_cmp);
            if v.is_empty() {
                f64::NAN
            } else {
                v[v.len().div_ceil(2) - 1]
            }
        })
    }

    /// The rotational NRMSE of every completed run, in run order.
    pub fn rot(&self) -> Vec<f64> {
        self.runs.iter().filter_map(|r| r.rot).collect()
    }
}

/// The header of `tornado.csv`.
const TORNADO_HEADER: [&str; 6] = [
    "parameter",
    "low",
    "high",
    "rot_nrmse_low",
    "rot_nrmse_high",
    "rot_nrmse_mid",
];

/// The `parameter` of `tornado.csv`'s first row, which holds the
/// midpoint's error (a sweep may have no bar).
const MIDPOINT_ROW: &str = "midpoint";

/// Runs one sweep's one-at-a-time study (in parallel, fixed order).
fn run_tornado(sweep: &Sweep) -> Result<Tornado, StudyError> {
    let nominal = Setup::from_scenario(sweep.scenario())?;
    let u = sweep.spec().uncertainty;
    let mid = Draw::midpoint(&u, 0);
    let rot = |d: &Draw| {
        run_draw(&nominal, d)
            .ok()
            .map(|r| r.metrics.rotational_nrmse_range_max())
    };
    let params: Vec<(Parameter, [f64; 2])> = Parameter::all()
        .into_iter()
        .filter_map(|p| p.one_at_a_time_bounds(&u).map(|b| (p, b)))
        .collect();
    let bars = params
        .par_iter()
        .map(|&(parameter, bounds)| Bar {
            parameter,
            bounds,
            rot: bounds.map(|x| rot(&parameter.set(&mid, x))),
        })
        .collect();
    Ok(Tornado {
        mid: rot(&mid),
        bars,
    })
}

fn tornado_csv(t: &Tornado) -> Vec<u8> {
    let opt = |v: Option<f64>| v.map(|x| format!("{x:?}")).unwrap_or_default();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(TORNADO_HEADER).expect("in-memory");
    w.write_record([
        MIDPOINT_ROW.to_owned(),
        String::new(),
        String::new(),
        String::new(),
        String::new(),
        opt(t.mid),
    ])
    .expect("in-memory");
    for b in &t.bars {
        w.write_record([
            b.parameter.name(),
            format!("{:?}", b.bounds[0]),
            format!("{:?}", b.bounds[1]),
            opt(b.rot[0]),
            opt(b.rot[1]),
            opt(t.mid),
        ])
        .expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}

/// Runs the whole study and writes it to [`STUDY_DIR`]: per sweep
/// `runs.csv` and `summary.json` (as `hmauv sweep` writes them) and
/// `tornado.csv`. `progress` gets one line per finished sweep.
/// `only` names the sweeps to run (every one when empty); each name must
/// be one of [`cases`]. Returns how many sweeps ran.
pub fn run_study(
    root: &Path,
    only: &[String],
    progress: &dyn Fn(&str),
) -> Result<usize, StudyError> {
    let all = cases();
    if let Some(unknown) = only.iter().find(|n| !all.iter().any(|c| c.name() == **n)) {
        return Err(StudyError::UnknownSweep {
            name: unknown.clone(),
            known: all.iter().map(Case::name).collect::<Vec<_>>().join(", "),
        });
    }
    let chosen: Vec<Case> = all
        .into_iter()
        .filter(|c| only.is_empty() || only.contains(&c.name()))
        .collect();
    for case in &chosen {
        let started = std::time::Instant::now();
        let out = root.join(case.dir());
        // An interrupted study resumes each sweep where it stopped (the
        // result is byte-identical to an uninterrupted one).
        let options = hmauv_scenarios::SweepOptions {
            shard: None,
            progress: true,
            resume: true,
            ..Default::default()
        };
        let done = hmauv_scenarios::run_to_dir(&root.join(case.file()), &out, &options)?;
        let sweep = Sweep::load(&root.join(case.file()))?;
        let tornado = run_tornado(&sweep)?;
        let path = out.join("tornado.csv");
        hmauv_scenarios::write_atomic(&path, &tornado_csv(&tornado)).map_err(io(&path))?;
        progress(&format!(
            "{} + {} one-at-a-time runs in {:.1} s",
            done.line,
            2 * tornado.bars.len() + 1,
            started.elapsed().as_secs_f64()
        ));
    }
    Ok(chosen.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every sweep file of the study exists, is named controller_condition
    /// and runs at least 200 runs (the report's stated minimum, for a
    /// Wilson half-width of at most 7 points).
    #[test]
    fn val_cases_are_the_study_sweeps() {
        let root = crate::workspace_root().expect("the workspace");
        let c = cases();
        let expected: usize = CONTROLLERS
            .iter()
            .map(|k| CONDITIONS.iter().filter(|c| k.covers(c)).count())
            .sum();
        assert_eq!(c.len(), expected);
        // Every controller restricted to one condition names a real one.
        for k in &CONTROLLERS {
            if let Some(key) = k.only {
                assert!(CONDITIONS.iter().any(|c| c.key == key), "{key}");
            }
        }
        for k in &c {
            let s = Sweep::load(&root.join(k.file())).unwrap();
            assert_eq!(s.spec().sweep.name, k.name());
            assert!(s.spec().sweep.runs >= 200, "{}", k.file());
        }
    }

    /// A tornado survives its CSV bit for bit, with bars and without.
    #[test]
    fn regress_tornado_csv_round_trip() {
        let bare = Tornado {
            mid: Some(0.5),
            bars: Vec::new(),
        };
        let text = String::from_utf8(tornado_csv(&bare)).unwrap();
        assert_eq!(load::read_tornado(Path::new("t.csv"), &text).unwrap(), bare);
        let t = Tornado {
            mid: Some(0.031),
            bars: vec![
                Bar {
                    parameter: Parameter::CgOffset(2),
                    bounds: [0.0, 0.005],
                    rot: [Some(0.03), None],
                },
                Bar {
                    parameter: Parameter::Damping(3),
                    bounds: [0.9, 1.1],
                    rot: [Some(0.1), Some(0.2)],
                },
            ],
        };
        let text = String::from_utf8(tornado_csv(&t)).unwrap();
        assert_eq!(load::read_tornado(Path::new("t.csv"), &text).unwrap(), t);
    }
}
