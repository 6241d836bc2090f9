//! The closed-loop runs of the report: the spiral ablations, the Eq. 18
//! ablation and the per-DOF steps of claim 1. Every run starts from a
//! bundled scenario file and changes one thing; a run that fails (diverges,
//! NaN, singularity) is kept as a finding with its error message.

use std::path::Path;

use hmauv_alloc::{AllocError, AsPublished, BoxedAllocator, PaperCorrected};
use hmauv_model::{FixedStep, PerDof};
use hmauv_scenarios::CurrentSpec;
use hmauv_scenarios::Step;
use hmauv_scenarios::{
    ActuatorChoice, AllocatorChoice, AttitudeMode, ControllerSpec, CoriolisChoice,
    DerivativeChoice, GainsSpec, InitialCondition, NanPolicyChoice, PidLawChoice, ScenarioFile,
};
use hmauv_scenarios::{
    LogRow, RunError, RunResult, Scenario, ScenarioError, Setup, SetupError, TrajectorySpec,
};
use rayon::prelude::*;

/// An allocator the scenario files cannot name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AllocOverride {
    /// `AsPublished::with_eq18(false)`.
    AsPublishedWithoutEq18,
    /// `PaperCorrected::with_eq18(false)`.
    PaperCorrectedWithoutEq18,
}

/// One run: a base scenario and a change.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Identifier (CSV key, snapshot key).
    pub id: &'static str,
    /// Ablation group (table section).
    pub group: &'static str,
    /// What differs from the base, for the table.
    pub label: &'static str,
    /// Base scenario file, relative to the workspace root.
    pub base: &'static str,
    /// The change.
    pub modify: fn(&mut ScenarioFile),
    /// An allocator built here instead of the scenario's.
    pub alloc_override: Option<AllocOverride>,
    /// Keep the time series (for figures).
    pub keep_log: bool,
}

/// What a run gave.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// Finished.
    Done(Box<RunResult>),
    /// Stopped with this error (a finding, not a crash).
    Failed(RunFailure),
}

/// Why a run gave no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunFailure {
    /// The base scenario could not be loaded.
    #[error("scenario: {0}")]
    Scenario(#[source] ScenarioError),
    /// The changed scenario could not be set up.
    #[error("set-up: {0}")]
    SetUp(#[source] ScenarioError),
    /// The replacement allocator could not be built.
    #[error("set-up: {0}")]
    Allocator(#[source] AllocError),
    /// The replacement allocator does not fit the plant.
    #[error("set-up: {0}")]
    Replace(#[source] SetupError),
    /// The run stopped early (diverged, NaN, singularity).
    #[error(transparent)]
    Run(#[from] RunError),
}

/// A run and its outcome.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// What was run.
    pub spec: RunSpec,
    /// Scenario as run (for the conditions columns).
    pub scenario: Option<ScenarioFile>,
    /// Outcome.
    pub outcome: Outcome,
    /// Time series, when asked for and the run finished.
    pub log: Vec<LogRow>,
}

impl RunRecord {
    /// The result, if the run finished.
    pub fn result(&self) -> Option<&RunResult> {
        match &self.outcome {
            Outcome::Done(r) => Some(r),
            Outcome::Failed(_) => None,
        }
    }
}

/// The NMPC's tracking cost put on y: the other DOFs' η weights 1/4000 of
/// y's (small but not zero, so that the other DOFs stay bounded and away
/// from the Euler singularity) and the ν weights but v's zero.
fn sway_first(f: &mut ScenarioFile) {
    if let ControllerSpec::Nmpc {
        eta_weight,
        nu_weight,
        ..
    } = &mut f.controller
    {
        let y = eta_weight[1];
        for (i, w) in eta_weight.iter_mut().enumerate() {
            if i != 1 {
                *w = y / 4000.0;
            }
        }
        for (i, w) in nu_weight.iter_mut().enumerate() {
            if i != 1 {
                *w = 0.0;
            }
        }
    }
}

/// The vehicle of every run, relative to the workspace root.
pub const VEHICLE: &str = "vehicles/hm_auv.toml";
/// The primary spiral (the paper's ω = π/10).
pub const SPIRAL: &str = "scenarios/spiral.toml";
/// Everything as printed.
pub const SPIRAL_AS_PUBLISHED: &str = "scenarios/spiral_as_published.toml";

fn nothing(_: &mut ScenarioFile) {}

fn as_published_alloc(s: &mut ScenarioFile) {
    s.allocation.allocator = AllocatorChoice::AsPublished;
    s.allocation.nan_policy = NanPolicyChoice::HoldLast;
}

/// The in-sample tuned gains (tuned on the judged spiral) in place of a
/// PID's.
fn in_sample_gains(f: &mut ScenarioFile) {
    if let ControllerSpec::Pid { gains, .. } = &mut f.controller {
        *gains = GainsSpec::File {
            path: "../gains/spiral_pid_tuned_in_sample.toml".into(),
        };
    }
}

/// The spiral ablations, one factor at a time from `scenarios/spiral.toml`,
/// plus the all-as-printed loop.
pub fn ablation_specs() -> Vec<RunSpec> {
    let s = |id, group, label, modify: fn(&mut ScenarioFile)| RunSpec {
        id,
        group,
        label,
        base: SPIRAL,
        modify,
        alloc_override: None,
        keep_log: false,
    };
    let mut v = vec![
        RunSpec {
            keep_log: true,
            ..s(
                "baseline",
                "baseline",
                "baseline: corrected PID, exact allocation, dynamic actuators, RK4, Euler angles",
                nothing,
            )
        },
        s(
            "alloc_as_published",
            "allocation",
            "allocation: Eq. 17–20 as printed (NaN periods hold the last command)",
            as_published_alloc,
        ),
        s(
            "alloc_paper_corrected",
            "allocation",
            "allocation: paper's superposition corrected",
            |f| f.allocation.allocator = AllocatorChoice::PaperCorrected,
        ),
        s(
            "alloc_constrained",
            "allocation",
            "allocation: constrained (thrust and tilt-rate limits)",
            |f| f.allocation.allocator = AllocatorChoice::Constrained,
        ),
        s(
            "actuators_ideal",
            "actuators",
            "actuators: ideal (no lag, no limits)",
            |f| f.allocation.actuators = ActuatorChoice::Ideal,
        ),
        s(
            "pid_eq16_as_printed",
            "PID law",
            "PID: Eq. 16 as printed (K_p twice, no derivative)",
            |f| {
                if let ControllerSpec::Pid { law, .. } = &mut f.controller {
                    *law = PidLawChoice::AsPublishedEq16;
                }
            },
        ),
        s(
            "pid_eq15_derivative",
            "PID law",
            "PID: derivative of Eq. 15 (ė = −Jν)",
            |f| {
                if let ControllerSpec::Pid { derivative, .. } = &mut f.controller {
                    *derivative = DerivativeChoice::PaperEq15;
                }
            },
        ),
        RunSpec {
            base: "scenarios/spiral_pi16.toml",
            ..s(
                "omega_pi16",
                "ω",
                "ω = π/16 (the other reading of Eq. 22)",
                nothing,
            )
        },
        s(
            "control_period_1ms",
            "control period",
            "control period: T_c = 1 ms in place of 10 ms (the integrator's step)",
            |f| f.simulation.control_period_s = 0.001,
        ),
        s(
            "integrator_euler",
            "integrator",
            "integrator: explicit Euler (Eq. 21), h = 1 ms",
            |f| f.simulation.integrator = FixedStep::Euler,
        ),
        s(
            "integrator_euler_quaternion",
            "integrator",
            "integrator: explicit Euler, h = 1 ms, with the quaternion attitude state",
            |f| {
                f.simulation.integrator = FixedStep::Euler;
                f.simulation.attitude = AttitudeMode::Quaternion;
            },
        ),
        s(
            "initial_on_trajectory",
            "initial state",
            "initial state: on the trajectory (η = η_d(0), ν = J⁻¹η̇_d(0)) instead of at rest",
            |f| f.simulation.initial = InitialCondition::OnTrajectory,
        ),
        s(
            "attitude_quaternion",
            "attitude",
            "attitude state: unit quaternion",
            |f| f.simulation.attitude = AttitudeMode::Quaternion,
        ),
        RunSpec {
            base: "scenarios/spiral_feedforward.toml",
            ..s(
                "controller_pid_ff",
                "controller",
                "controller: PID + computed-torque feedforward",
                nothing,
            )
        },
        RunSpec {
            base: "scenarios/spiral_tuned.toml",
            ..s(
                "controller_pid_tuned",
                "controller",
                "controller: PID with Nelder–Mead-tuned gains, tuned held out (on the spiral at ω = π/16, r_ψ = 0.15 rad/s, scenarios/tuning/spiral_held_out.toml) with the constrained allocator they fly with (gains/spiral_pid_tuned.toml; the paper tuned with Simulink's tuner)",
                nothing,
            )
        },
        RunSpec {
            base: "scenarios/spiral_tuned.toml",
            ..s(
                "controller_pid_tuned_in_sample",
                "controller",
                "controller: the same PID with gains tuned in sample, on this spiral itself (scenarios/tuning/spiral_in_sample.toml, gains/spiral_pid_tuned_in_sample.toml): what tuning on the judged trajectory adds",
                in_sample_gains,
            )
        },
        RunSpec {
            base: "scenarios/spiral_sliding_mode.toml",
            ..s(
                "controller_smc",
                "controller",
                "controller: sliding mode (quaternion state, constrained allocation)",
                nothing,
            )
        },
        RunSpec {
            base: "scenarios/spiral_nmpc.toml",
            keep_log: true,
            ..s(
                "controller_nmpc",
                "controller",
                "controller: nonlinear MPC of the thrusters (no allocator in its loop; horizon and weights in scenarios/spiral_nmpc.toml)",
                nothing,
            )
        },
        RunSpec {
            base: "scenarios/spiral_nmpc.toml",
            ..s(
                "controller_nmpc_sway_first",
                "controller",
                "controller: the NMPC with its tracking cost on y (the other η weights 1/4000 of y's, the ν weights but v's 0): how far y alone comes down from rest",
                sway_first,
            )
        },
        s(
            "current_constant",
            "current",
            "current: constant 0.2 m/s towards north",
            |f| {
                f.current = CurrentSpec::Constant {
                    velocity_ned_m_s: [0.2, 0.0, 0.0],
                }
            },
        ),
        s(
            "coriolis_eq10",
            "model",
            "model: C_RB of Eq. 10 as printed",
            |f| f.simulation.coriolis = CoriolisChoice::AsPublishedEq10,
        ),
        RunSpec {
            base: SPIRAL_AS_PUBLISHED,
            keep_log: true,
            ..s(
                "all_as_published",
                "as printed",
                "everything as printed: Eq. 10, 15, 16, 17–20, 21",
                nothing,
            )
        },
    ];
    v.extend(eq18_specs());
    // Every spiral run keeps its time series: the figures need some, and
    // the t ≥ 20 s window of the table is computed from them.
    for r in &mut v {
        r.keep_log = true;
    }
    v
}

/// The Eq. 18 ablation: the allocation with and without its sway–yaw term,
/// as printed and corrected, all else the baseline.
pub fn eq18_specs() -> Vec<RunSpec> {
    let base = RunSpec {
        id: "",
        group: "Eq. 18",
        label: "",
        base: SPIRAL,
        modify: as_published_alloc,
        alloc_override: None,
        keep_log: true,
    };
    vec![
        RunSpec {
            id: "eq18_as_published_without",
            label: "allocation: Eq. 17–20 as printed without the Eq. 18 term",
            alloc_override: Some(AllocOverride::AsPublishedWithoutEq18),
            ..base.clone()
        },
        // The printed allocation's run with the term stops on the Euler
        // singularity, as its message says; the pair again with the
        // quaternion state, which the message advises, defines claim 5
        // as printed, both runs in the same state.
        RunSpec {
            id: "eq18_as_published_quaternion",
            label: "allocation: Eq. 17–20 as printed, with the quaternion attitude state",
            modify: |f| {
                as_published_alloc(f);
                f.simulation.attitude = AttitudeMode::Quaternion;
            },
            ..base.clone()
        },
        RunSpec {
            id: "eq18_as_published_without_quaternion",
            label: "allocation: Eq. 17–20 as printed without the Eq. 18 term, with the quaternion attitude state",
            modify: |f| {
                as_published_alloc(f);
                f.simulation.attitude = AttitudeMode::Quaternion;
            },
            alloc_override: Some(AllocOverride::AsPublishedWithoutEq18),
            ..base.clone()
        },
        RunSpec {
            id: "eq18_corrected_without",
            label: "allocation: corrected superposition without its sway–yaw couple",
            modify: |f| f.allocation.allocator = AllocatorChoice::PaperCorrected,
            alloc_override: Some(AllocOverride::PaperCorrectedWithoutEq18),
            ..base
        },
    ]
}

/// Step amplitudes of claim 1: 1 m in x, y, z; 0.5 rad in φ, θ, ψ.
pub const STEP_AMPLITUDE: PerDof<f64> = PerDof([1.0, 1.0, 1.0, 0.5, 0.5, 0.5]);

/// Start of claim 1's steps, s.
pub const STEP_START_S: f64 = 1.0;
/// Rise time of claim 1's smoothed steps, s.
pub const STEP_RISE_S: f64 = 2.0;
/// Length of claim 1's step runs, s.
pub const STEP_DURATION_S: f64 = 20.0;
/// Start of claim 1's metric window, s.
pub const STEP_TRANSIENT_S: f64 = 10.0;

/// One smoothed step per DOF ([`STEP_START_S`], [`STEP_RISE_S`],
/// [`STEP_DURATION_S`] long, metrics after [`STEP_TRANSIENT_S`]), the
/// baseline's controller, allocation and actuators.
pub fn step_specs() -> Vec<RunSpec> {
    fn step(f: &mut ScenarioFile, dof: usize) {
        f.trajectory = Some(TrajectorySpec::Step(Step {
            dof,
            amplitude: STEP_AMPLITUDE.0[dof],
            start_s: STEP_START_S,
            rise_s: STEP_RISE_S,
        }));
        f.scenario.duration_s = STEP_DURATION_S;
        f.scenario.transient_s = STEP_TRANSIENT_S;
    }
    let s = |id, label, modify: fn(&mut ScenarioFile)| RunSpec {
        id,
        group: "step",
        label,
        base: SPIRAL,
        modify,
        alloc_override: None,
        // The step responses are drawn.
        keep_log: true,
    };
    vec![
        s("step_x", "x step 1 m", |f| step(f, 0)),
        s("step_y", "y step 1 m", |f| step(f, 1)),
        s("step_z", "z step 1 m", |f| step(f, 2)),
        s("step_phi", "φ step 0.5 rad", |f| step(f, 3)),
        s("step_theta", "θ step 0.5 rad", |f| step(f, 4)),
        s("step_psi", "ψ step 0.5 rad", |f| step(f, 5)),
    ]
}

fn execute(root: &Path, spec: &RunSpec) -> RunRecord {
    let mut scenario = None;
    let mut log = Vec::new();
    let outcome = match attempt(root, spec, &mut scenario, &mut log) {
        Ok(r) => Outcome::Done(Box::new(r)),
        Err(e) => Outcome::Failed(e),
    };
    RunRecord {
        spec: spec.clone(),
        scenario,
        outcome,
        log,
    }
}

/// Loads, changes, sets up and runs `spec`; the scenario as run and the
/// time series (when kept) go to `scenario` and `log` even if it fails.
fn attempt(
    root: &Path,
    spec: &RunSpec,
    scenario: &mut Option<ScenarioFile>,
    log: &mut Vec<LogRow>,
) -> Result<RunResult, RunFailure> {
    let mut sc = Scenario::load(&root.join(spec.base)).map_err(RunFailure::Scenario)?;
    (spec.modify)(&mut sc.spec);
    *scenario = Some(sc.spec.clone());
    // `from_scenario` checks the changed scenario first.
    let mut setup = Setup::from_scenario(&sc).map_err(RunFailure::SetUp)?;
    if let (Some(o), Some(layout)) = (spec.alloc_override, setup.plant().layout().cloned()) {
        let allocator: BoxedAllocator = match o {
            AllocOverride::AsPublishedWithoutEq18 => Box::new(
                AsPublished::new(&layout)
                    .map_err(RunFailure::Allocator)?
                    .with_eq18(false),
            ),
            AllocOverride::PaperCorrectedWithoutEq18 => Box::new(
                PaperCorrected::new(&layout)
                    .map_err(RunFailure::Allocator)?
                    .with_eq18(false),
            ),
        };
        setup = setup
            .with_allocator(allocator)
            .map_err(RunFailure::Replace)?;
    }
    Ok(hmauv_scenarios::run(&setup, spec.keep_log.then_some(log))?)
}

/// Runs every spec (in parallel; the order of the result is the order of
/// `specs`, and each run is independent, so the output is deterministic).
pub fn run_all(root: &Path, specs: &[RunSpec]) -> Vec<RunRecord> {
    specs.par_iter().map(|s| execute(root, s)).collect()
}
