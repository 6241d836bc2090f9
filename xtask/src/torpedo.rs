//! The torpedo AUV runs of the report: the REMUS 100's two bundled
//! scenarios under each pairing of the pitch (depth) and heading laws, and
//! the lawnmower sweep of current and added mass flown by both heading laws
//! on the same draws (the draws depend only on the seed and the run).

use std::path::Path;

use hmauv_control::PitchLaw;
use hmauv_model::Files;
use hmauv_scenarios::{
    ControllerSpec, CurrentSpec, Overrides, RunResult, Scenario, ScenarioError, Setup, Sweep,
    SweepSummary, Trajectory, run, run_indices, summarize,
};
use rayon::prelude::*;

/// The bundled torpedo scenarios, under `scenarios/`.
pub const SCENARIOS: [&str; 2] = [
    "remus100_depth_heading.toml",
    "remus100_lawnmower_ilos.toml",
];

/// The pairings of the laws: (pitch, heading), the files' own first.
pub const LAWS: [(&str, &str); 4] = [
    ("pid", "sliding_mode"),
    ("pid", "pid"),
    ("sliding_mode", "sliding_mode"),
    ("sliding_mode", "pid"),
];

/// The sweep of current and added mass.
pub const SWEEP: &str = "sweeps/torpedo/remus100_lawnmower_current_added_mass.toml";

/// The heading laws the sweep is flown with, the file's own first.
pub const SWEEP_HEADING: [&str; 2] = ["sliding_mode", "pid"];

/// One run of a bundled scenario under one pairing of the laws.
#[derive(Debug, Clone)]
pub struct TorpedoRun {
    /// The scenario file, under `scenarios/`.
    pub file: &'static str,
    /// The pitch law.
    pub pitch: &'static str,
    /// The heading law.
    pub heading: &'static str,
    /// The reference at the run's end, η_d(T) (what the steps command).
    pub reference_end: [f64; 6],
    /// The constant current's speed, m/s (0: none).
    pub current_m_s: f64,
    /// The result, or why the run stopped.
    pub result: Result<RunResult, String>,
}

/// The sweep under one heading law.
#[derive(Debug, Clone)]
pub struct TorpedoSweep {
    /// The heading law.
    pub heading: &'static str,
    /// The pitch law of the sweep's scenario.
    pub pitch: String,
    /// What the sweep draws.
    pub uncertainty: hmauv_scenarios::Uncertainty,
    /// The summary (criteria, outcomes, Wilson intervals).
    pub summary: SweepSummary,
    /// Per run, in run order: whether it passed (`None`: it stopped).
    pub passes: Vec<Option<bool>>,
}

/// Everything the section reports.
#[derive(Debug, Clone)]
pub struct Torpedo {
    /// Each scenario under each pairing, scenario by scenario.
    pub runs: Vec<TorpedoRun>,
    /// The sweep under each heading law.
    pub sweeps: Vec<TorpedoSweep>,
}

/// `--set` lines of one pairing of the laws.
fn laws_set(pitch: &str, heading: &str) -> Vec<String> {
    vec![
        format!("controller.pitch={{law=\"{pitch}\"}}"),
        format!("controller.heading={{law=\"{heading}\"}}"),
    ]
}

fn overrides(set: &[String]) -> Result<Overrides, ScenarioError> {
    Overrides::parse(None, set).map_err(|why| {
        ScenarioError::from(hmauv_model::Field::new("<report>", "--set").invalid(why))
    })
}

/// Every run and both sweeps (module docs), the runs in parallel.
pub fn run_torpedo(root: &Path) -> Result<Torpedo, ScenarioError> {
    let jobs: Vec<(&'static str, &'static str, &'static str)> = SCENARIOS
        .iter()
        .flat_map(|f| LAWS.iter().map(move |(p, h)| (*f, *p, *h)))
        .collect();
    let runs = jobs
        .par_iter()
        .map(|&(file, pitch, heading)| {
            let sc = Scenario::load_with(
                &root.join("scenarios").join(file),
                &Files::disk(),
                &overrides(&laws_set(pitch, heading))?,
            )?;
            let setup = Setup::from_scenario(&sc)?;
            let end = setup.trajectory().reference(sc.spec.scenario.duration_s);
            let current_m_s = match sc.spec.current {
                CurrentSpec::Constant {
                    velocity_ned_m_s: v,
                } => (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                _ => f64::NAN,
            };
            Ok(TorpedoRun {
                file,
                pitch,
                heading,
                reference_end: end.eta_d.0.into(),
                current_m_s,
                result: run(&setup, None).map_err(|e| e.to_string()),
            })
        })
        .collect::<Result<Vec<_>, ScenarioError>>()?;
    let sweeps = SWEEP_HEADING
        .iter()
        .map(|&heading| {
            let set = vec![format!("controller.heading={{law=\"{heading}\"}}")];
            let sweep = Sweep::load_with(&root.join(SWEEP), &Files::disk(), &overrides(&set)?)?;
            let n = sweep.spec().sweep.runs;
            let rows = run_indices(&sweep, 0..n, &|| {})?;
            let judge = sweep.judge();
            let summary = summarize(&sweep.spec().sweep.name, &rows, &judge);
            let passes = rows
                .iter()
                .map(|r| {
                    r.outcome.as_ref().ok().map(|res| {
                        let values = judge.values(res);
                        let lost = res.loss_of_control.as_ref().map(|l| l.line());
                        judge
                            .outcome(
                                res.metrics.rotational_nrmse_range_max(),
                                &values,
                                lost.as_deref(),
                            )
                            .holds()
                    })
                })
                .collect();
            let pitch = match &sweep.scenario().spec.controller {
                ControllerSpec::Torpedo(t) => pitch_name(&t.pitch).to_owned(),
                other => other.name().to_owned(),
            };
            Ok(TorpedoSweep {
                heading,
                pitch,
                uncertainty: sweep.spec().uncertainty,
                summary,
                passes,
            })
        })
        .collect::<Result<Vec<_>, ScenarioError>>()?;
    Ok(Torpedo { runs, sweeps })
}

/// The file's name of a pitch law.
fn pitch_name(p: &PitchLaw) -> &'static str {
    match p {
        PitchLaw::Pid { .. } => "pid",
        PitchLaw::SlidingMode { .. } => "sliding_mode",
    }
}
