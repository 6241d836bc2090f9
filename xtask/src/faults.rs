//! The report's runs on thruster faults: for each vehicle, the
//! single-failure analysis of its thrusters
//! ([`hmauv_scenarios::single_failures`]), each of its thrusters lost
//! halfway through the spiral (two controllers) and a station keeping,
//! the autopilot told half a second later, the two bundled fault
//! scenarios, and a sweep that draws the failed thruster and its time.

use std::path::Path;

use hmauv_alloc::Layout;
use hmauv_model::Vehicle;
use hmauv_scenarios::{
    FaultKindChoice, FaultSpec, RunResult, Scenario, ScenarioError, Setup, SingleFailure, Sweep,
    SweepSummary, run, run_indices, single_failures, summarize,
};
use rayon::prelude::*;

/// How long after a fault the autopilot is told, s.
pub const DETECTION_DELAY_S: f64 = 0.5;

/// One vehicle's files: (label, spiral or station-keeping file relative to
/// `scenarios/`), its fault sweep and its bundled fault scenario.
pub struct FaultFiles {
    /// The vehicle's label.
    pub vehicle: &'static str,
    /// The vehicle file, relative to the workspace.
    pub vehicle_file: &'static str,
    /// (controller, trajectory, scenario file).
    pub runs: [(&'static str, &'static str, &'static str); 3],
    /// The fault sweep, relative to the workspace.
    pub sweep: &'static str,
    /// The bundled fault scenario, relative to `scenarios/`.
    pub bundled: &'static str,
}

/// The two vehicles' files.
pub const VEHICLES: [FaultFiles; 2] = [
    FaultFiles {
        vehicle: "HM-AUV",
        vehicle_file: "vehicles/hm_auv.toml",
        runs: [
            ("PID (tuned)", "spiral", "spiral_tuned_quaternion.toml"),
            (
                "sliding mode (bounded)",
                "spiral",
                "spiral_sliding_mode.toml",
            ),
            ("PID", "station keeping", "station_keeping_current.toml"),
        ],
        sweep: "sweeps/faults/hm_auv_thruster_loss.toml",
        bundled: "hm_auv_tail_loss.toml",
    },
    FaultFiles {
        vehicle: "BlueROV2 Heavy",
        vehicle_file: "vehicles/bluerov2_heavy.toml",
        runs: [
            ("PID (tuned)", "spiral", "bluerov2_spiral_tuned.toml"),
            (
                "sliding mode (bounded)",
                "spiral",
                "bluerov2_spiral_sliding_mode.toml",
            ),
            (
                "PID",
                "station keeping",
                "bluerov2_station_keeping_current.toml",
            ),
        ],
        sweep: "sweeps/faults/bluerov2_thruster_loss.toml",
        bundled: "bluerov2_thruster_loss.toml",
    },
];

/// One closed-loop run of a vehicle with one thruster lost (or none).
#[derive(Debug, Clone)]
pub struct FaultRun {
    /// The controller's label.
    pub controller: &'static str,
    /// `spiral` or `station keeping`.
    pub trajectory: &'static str,
    /// The scenario file, relative to `scenarios/`.
    pub file: &'static str,
    /// The thruster lost (`None`: the intact vehicle).
    pub thruster: Option<String>,
    /// When it was lost, s.
    pub t_s: f64,
    /// The run (`Err`: why it stopped).
    pub result: Result<RunResult, String>,
}

/// What the report shows of one vehicle's faults.
#[derive(Debug, Clone)]
pub struct VehicleFaults {
    /// The vehicle's label.
    pub vehicle: &'static str,
    /// The vehicle file.
    pub vehicle_file: &'static str,
    /// Its thrusters.
    pub layout: Layout,
    /// Each single failure.
    pub failures: Vec<SingleFailure>,
    /// Every closed-loop run, file by file, the intact run first.
    pub runs: Vec<FaultRun>,
    /// The bundled fault scenario's run.
    pub bundled: (&'static str, Result<RunResult, String>),
    /// The fault sweep's file and summary.
    pub sweep: (&'static str, SweepSummary),
}

/// `file` with thruster `thruster` lost halfway through its run and
/// reported [`DETECTION_DELAY_S`] later (none for `None`).
fn with_loss(
    root: &Path,
    file: &str,
    thruster: Option<&str>,
) -> Result<(Scenario, f64), ScenarioError> {
    let mut sc = Scenario::load(&root.join("scenarios").join(file))?;
    let t_s = 0.5 * sc.spec.scenario.duration_s;
    if let Some(name) = thruster {
        sc.spec.faults.push(FaultSpec {
            thruster: name.to_owned(),
            kind: FaultKindChoice::Lost,
            t_s,
            thrust_n: None,
            efficiency: None,
            tilt_rad: None,
            rate_scale: None,
            reported: true,
            detection_delay_s: DETECTION_DELAY_S,
        });
    }
    sc.validate()?;
    Ok((sc, t_s))
}

/// One run of a scenario (`Err`: why it stopped).
fn fly(sc: &Scenario) -> Result<Result<RunResult, String>, ScenarioError> {
    let setup = Setup::from_scenario(sc)?;
    Ok(run(&setup, None).map_err(|e| e.to_string()))
}

/// Every vehicle's faults (module docs), the runs in parallel.
pub fn run_faults(root: &Path) -> Result<Vec<VehicleFaults>, ScenarioError> {
    VEHICLES
        .iter()
        .map(|v| {
            let vehicle_path = root.join(v.vehicle_file);
            let vehicle = Vehicle::load(&vehicle_path)?;
            let layout = Layout::from_vehicle(vehicle.params(), v.vehicle_file)?;
            let names: Vec<Option<String>> = std::iter::once(None)
                .chain(layout.thrusters().iter().map(|t| Some(t.name().to_owned())))
                .collect();
            let jobs: Vec<(usize, Option<String>)> = (0..v.runs.len())
                .flat_map(|k| names.iter().map(move |n| (k, n.clone())))
                .collect();
            let runs = jobs
                .par_iter()
                .map(|(k, name)| {
                    let (controller, trajectory, file) = v.runs[*k];
                    let (sc, t_s) = with_loss(root, file, name.as_deref())?;
                    Ok(FaultRun {
                        controller,
                        trajectory,
                        file,
                        thruster: name.clone(),
                        t_s,
                        result: fly(&sc)?,
                    })
                })
                .collect::<Result<Vec<_>, ScenarioError>>()?;
            let bundled = Scenario::load(&root.join("scenarios").join(v.bundled))?;
            let sweep = Sweep::load(&root.join(v.sweep))?;
            let rows = run_indices(&sweep, 0..sweep.spec().sweep.runs, &|| {})?;
            let s = &sweep.spec().sweep;
            Ok(VehicleFaults {
                vehicle: v.vehicle,
                vehicle_file: v.vehicle_file,
                failures: single_failures(&layout),
                layout,
                runs,
                bundled: (v.bundled, fly(&bundled)?),
                sweep: (
                    v.sweep,
                    summarize(
                        &s.name,
                        &rows,
                        &hmauv_scenarios::Judge::claim(s.claim_threshold),
                    ),
                ),
            })
        })
        .collect()
}
