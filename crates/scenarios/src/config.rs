//! Scenario files (TOML): which vehicle, trajectory, controller, allocation,
//! actuators, current and simulation settings.
//!
//! ```toml
//! [scenario]    # name, description, vehicle (path, relative to this file), duration_s, transient_s
//! [trajectory]  # kind = "log_spiral" | "station_keeping" | "helix" | "step" | "acrobatic_loop" | "waypoints" | "csv" | "chain", …
//! [simulation]  # integrator, dt_s, control_period_s, attitude, initial, coriolis, bounds
//! [controller]  # kind = "none" | "pid" | "pid_feedforward" | "sliding_mode", gains …
//! [allocation]  # allocator, actuators, nan_policy
//! [current]     # kind = "none" | "constant" | "gauss_markov"
//! [open_loop]   # schedule = [{ start_s, tau }] (with controller.kind = "none")
//! [navigation]  # mode = "truth" | "estimated", seed, seabed_depth_m, initial deviations
//! [sensors]     # imu, dvl, depth, heading, usbl (absent: every sensor at its datasheet defaults)
//! [[faults]]    # thruster, kind = "lost" | "stuck" | "degraded" | "servo_stuck" | "servo_slowed", t_s, reported, …
//! [monitor]     # the loss-of-control monitor's bounds (every key has a default)
//! ```
//!
//! Errors name the file and the field.

use std::path::{Path, PathBuf};

use hmauv_model::FixedStep;
use hmauv_model::{Field, Files, InputError, num};
use serde::{Deserialize, Serialize};

use crate::current::CurrentSpec;

mod controller;
pub(crate) mod error;
mod faults;
mod guards;
mod monitor;
mod navigation;
mod overrides;
use crate::trajectory::TrajectorySpec;
pub use controller::*;
pub use faults::{FaultKindChoice, FaultSpec, ScheduledFault};
pub use monitor::MonitorSpec;
pub use navigation::{NavigationMode, NavigationSpec};
pub(crate) use overrides::parse_with;
pub use overrides::{Overrides, Setting};

pub use crate::config::error::ScenarioError;

/// `[scenario]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioInfo {
    /// Identifier.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Vehicle file, relative to the scenario file: the plant, the vehicle
    /// as it really is.
    pub vehicle: PathBuf,
    /// The vehicle file the controller and allocator believe (relative to
    /// the scenario file); absent: the plant's own. A fixed model mismatch
    /// (an unmodelled CG offset, a coefficient error) is run by naming a
    /// second file here. Its thrusters must have the plant's geometry.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model_vehicle: Option<PathBuf>,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Start of the after-transient metrics window, s.
    #[serde(default = "default_transient")]
    pub transient_s: f64,
}

impl ScenarioInfo {
    /// Sets the duration, keeping the metric window inside the run: a
    /// transient at or after the new end moves to half of it (the file's
    /// check `transient_s < duration_s` then holds). For callers that
    /// shorten a run (tests, benchmarks, environments), not for files,
    /// which are refused instead.
    pub fn set_duration(&mut self, duration_s: f64) {
        self.duration_s = duration_s;
        if self.transient_s >= duration_s {
            self.transient_s = 0.5 * duration_s;
        }
    }
}

fn default_transient() -> f64 {
    10.0
}

/// Attitude state of the integrator.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum AttitudeMode {
    /// η = [p; Θ] with zyx Euler angles (the paper's state); singular at
    /// θ = ±90°.
    #[default]
    Euler,
    /// Unit quaternion; no singularity.
    Quaternion,
}

/// Initial state.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum InitialCondition {
    /// At rest (ν = 0) at η_d(0): the paper's "initial condition" with no
    /// initial velocity.
    #[default]
    AtRest,
    /// On the trajectory: η = η_d(0), ν = J(η)⁻¹ η̇_d(0).
    OnTrajectory,
}

/// Which C_RB(ν).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum CoriolisChoice {
    /// Skew-symmetric (correct).
    #[default]
    SkewSymmetric,
    /// Paper Eq. 10 as printed.
    AsPublishedEq10,
}

/// `[simulation]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// `euler` (paper Eq. 21) or `rk4`.
    #[serde(default)]
    pub integrator: FixedStep,
    /// Integration step, s.
    #[serde(default = "default_dt")]
    pub dt_s: f64,
    /// Control period, s: a whole multiple of `dt_s`.
    #[serde(default = "default_control")]
    pub control_period_s: f64,
    /// `euler` or `quaternion`.
    #[serde(default)]
    pub attitude: AttitudeMode,
    /// `at_rest` or `on_trajectory`.
    #[serde(default)]
    pub initial: InitialCondition,
    /// Smooth entry, s: the reference starts at rest at η_d(0) and blends
    /// onto the trajectory over this time
    /// ([`crate::trajectory::Entry`]); absent: the trajectory as it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entry_s: Option<f64>,
    /// `skew_symmetric` or `as_published_eq10`.
    #[serde(default)]
    pub coriolis: CoriolisChoice,
    /// Divergence bound on |position − desired position|, m.
    #[serde(default = "default_pos_bound")]
    pub max_position_error_m: f64,
    /// Divergence bound on |ν| components, m/s and rad/s.
    #[serde(default = "default_vel_bound")]
    pub max_speed: f64,
    /// Integration steps a run may take (duration / dt_s): a larger run is
    /// refused up front; raise this to run it.
    #[serde(default = "default_max_steps")]
    pub max_integration_steps: f64,
    /// Whether the reference may rise above the surface (z < 0 in NED, z
    /// being depth): refused unless this is `true`, since a reference above
    /// the water is most often a sign error (z = −10 for a depth of 10 m).
    /// The model has no free surface: the vehicle is simulated as if
    /// submerged there.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub allow_surface: bool,
}

/// 1e9 steps: about 7 min of computation at 0.4 µs per closed-loop step.
fn default_max_steps() -> f64 {
    1e9
}

fn default_dt() -> f64 {
    0.001
}
fn default_control() -> f64 {
    0.01
}
fn default_pos_bound() -> f64 {
    1000.0
}
fn default_vel_bound() -> f64 {
    100.0
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            integrator: FixedStep::Rk4,
            dt_s: default_dt(),
            control_period_s: default_control(),
            attitude: AttitudeMode::Euler,
            initial: InitialCondition::AtRest,
            entry_s: None,
            coriolis: CoriolisChoice::SkewSymmetric,
            max_integration_steps: default_max_steps(),
            allow_surface: false,
            max_position_error_m: default_pos_bound(),
            max_speed: default_vel_bound(),
        }
    }
}

/// Allocator choice.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum AllocatorChoice {
    /// No thrusters: the commanded wrench is applied as it is (a fully
    /// actuated ideal vehicle; for checking the model and controllers).
    None,
    /// Eq. 17–20 as printed.
    AsPublished,
    /// The paper's superposition made consistent.
    PaperCorrected,
    /// u = B⁻¹τ.
    #[default]
    Exact,
    /// Within thrust and tilt-rate limits (QP).
    Constrained,
}

impl AllocatorChoice {
    /// The file's spelling.
    pub fn name(self) -> &'static str {
        match self {
            AllocatorChoice::None => "none",
            AllocatorChoice::AsPublished => "as_published",
            AllocatorChoice::PaperCorrected => "paper_corrected",
            AllocatorChoice::Exact => "exact",
            AllocatorChoice::Constrained => "constrained",
        }
    }
}

/// Actuator model.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ActuatorChoice {
    /// Commands take effect at once: applied wrench = B u(τ).
    #[default]
    Ideal,
    /// Thrust lag, tilt-rate limit and saturation (hmauv-alloc
    /// `Actuators`).
    Dynamic,
}

/// What to do when the allocator returns NaN (only `as_published` can).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum NanPolicyChoice {
    /// Stop the run with an error naming the time (the formula's NaN would
    /// propagate into the state).
    #[default]
    Fail,
    /// Keep the previous actuator command for that period and count it.
    HoldLast,
}

/// `[allocation]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AllocationSpec {
    /// Allocator.
    #[serde(default)]
    pub allocator: AllocatorChoice,
    /// Actuators.
    #[serde(default)]
    pub actuators: ActuatorChoice,
    /// NaN handling.
    #[serde(default)]
    pub nan_policy: NanPolicyChoice,
}

/// One piece of an open-loop schedule: τ from `start_s` until the next
/// piece starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WrenchSegment {
    /// Start, s.
    pub start_s: f64,
    /// Body wrench [X Y Z K M N], N and N·m.
    pub tau: [f64; 6],
}

/// `[open_loop]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OpenLoopSpec {
    /// Pieces, by increasing `start_s`.
    pub schedule: Vec<WrenchSegment>,
}

impl OpenLoopSpec {
    /// τ at time t (zero before the first piece).
    pub fn wrench_at(&self, t_s: f64) -> [f64; 6] {
        self.schedule
            .iter()
            .rev()
            .find(|s| s.start_s <= t_s)
            .map_or([0.0; 6], |s| s.tau)
    }
}

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `[scenario]`.
    pub scenario: ScenarioInfo,
    /// `[trajectory]`: the reference. For open-loop runs it is only the
    /// comparison signal of the metrics (station keeping at the origin when
    /// absent).
    #[serde(default)]
    pub trajectory: Option<TrajectorySpec>,
    /// `[simulation]`.
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// `[controller]`.
    pub controller: ControllerSpec,
    /// `[allocation]`.
    #[serde(default)]
    pub allocation: AllocationSpec,
    /// `[current]`.
    #[serde(default)]
    pub current: CurrentSpec,
    /// `[open_loop]`.
    #[serde(default)]
    pub open_loop: Option<OpenLoopSpec>,
    /// `[observer]`: a disturbance observer; absent: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer: Option<ObserverSpec>,
    /// `[navigation]`: what the autopilot sees (the truth when absent).
    #[serde(default, skip_serializing_if = "is_default_navigation")]
    pub navigation: NavigationSpec,
    /// `[sensors]`: the sensors of `navigation.mode = "estimated"`; absent:
    /// every sensor at its datasheet defaults
    /// ([`hmauv_nav::SensorsSpec::all_defaults`]); present: exactly the
    /// sensors it lists (the IMU always).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensors: Option<hmauv_nav::SensorsSpec>,
    /// `[[faults]]`: thrusters and servos that fail during the run
    /// (none when absent).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultSpec>,
    /// `[monitor]`: the loss-of-control monitor (on, with its defaults,
    /// when absent).
    #[serde(default, skip_serializing_if = "is_default_monitor")]
    pub monitor: MonitorSpec,
}

fn is_default_monitor(m: &MonitorSpec) -> bool {
    *m == MonitorSpec::default()
}

fn is_default_navigation(n: &NavigationSpec) -> bool {
    *n == NavigationSpec::default()
}

impl ScenarioFile {
    /// The sensors of the run: the `[sensors]` table, or every sensor at
    /// its datasheet defaults without one.
    pub fn sensors(&self) -> hmauv_nav::SensorsSpec {
        self.sensors
            .unwrap_or_else(hmauv_nav::SensorsSpec::all_defaults)
    }
}

/// The folder an input file's relative paths resolve against.
pub(crate) fn folder_of(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}

/// The checks of a run's settings that the types cannot express: positive
/// duration, non-negative metrics window, positive steps and bounds, and a
/// control period that is a whole multiple of the integration step. Shared
/// by scenario files and by set-ups built by hand; `file` names the source.
pub fn validate_run_settings(
    file: &str,
    sim: &SimulationSpec,
    duration_s: f64,
    transient_s: f64,
) -> Result<(), InputError> {
    let field = |name: &str| Field::new(file, name);
    field("scenario.duration_s").positive(duration_s)?;
    field("scenario.transient_s").non_negative(transient_s)?;
    field("scenario.transient_s").require(transient_s < duration_s, || {
        format!(
            "must be below scenario.duration_s = {} s (the metrics are taken after it), got {} s",
            num(duration_s),
            num(transient_s)
        )
    })?;
    field("simulation.dt_s").positive(sim.dt_s)?;
    field("simulation.control_period_s").positive(sim.control_period_s)?;
    field("simulation.max_position_error_m").positive(sim.max_position_error_m)?;
    field("simulation.max_speed").positive(sim.max_speed)?;
    if let Some(t) = sim.entry_s {
        field("simulation.entry_s").positive(t)?;
    }
    field("simulation.max_integration_steps").positive(sim.max_integration_steps)?;
    let steps = duration_s / sim.dt_s;
    field("scenario.duration_s").require(steps <= sim.max_integration_steps, || {
        format!(
            "{} s at dt_s = {} s is {steps:.3e} integration steps, above simulation.max_integration_steps = {:.3e}; raise that limit to run it",
            num(duration_s),
            num(sim.dt_s),
            sim.max_integration_steps
        )
    })?;
    let ratio = sim.control_period_s / sim.dt_s;
    field("simulation.control_period_s").require(is_whole_multiple(ratio), || {
        format!(
            "must be a whole multiple of dt_s = {} s, got {} s",
            num(sim.dt_s),
            num(sim.control_period_s)
        )
    })?;
    // A run is a whole number of control periods; a duration between two
    // would be rounded to one of them, so the run would not last what the
    // file says.
    let period_s = sim.dt_s * ratio.round();
    let periods = duration_s / period_s;
    field("scenario.duration_s").require(is_whole_multiple(periods), || {
        let (below, above) = (period_s * periods.floor(), period_s * periods.ceil());
        let suggestion = if periods >= 1.0 {
            format!("{} s or {} s", num(below), num(above))
        } else {
            format!("{} s", num(above))
        };
        format!(
            "must be a whole number of control periods (simulation.control_period_s = {} s), \
             got {} s = {periods:.4} periods; give {suggestion}",
            num(sim.control_period_s),
            num(duration_s),
        )
    })
}

/// Whether `ratio` is a whole number ≥ 1, to 1e-9 relative (the rounding
/// of decimal inputs such as 0.01 / 0.001, far below any real mismatch).
fn is_whole_multiple(ratio: f64) -> bool {
    (ratio - ratio.round()).abs() <= 1e-9 * ratio && ratio.round() >= 1.0
}

/// A parsed scenario with the folder its relative paths start from.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The file's contents.
    pub spec: ScenarioFile,
    /// Where it came from (for messages).
    pub file: String,
    /// Folder of the file (relative paths resolve against it).
    pub base_dir: PathBuf,
    /// Where the files it names are read from: the disk, and any held in
    /// memory (a scenario built in Python).
    pub files: Files,
    /// The changes made to the file where it was run (`--vehicle`,
    /// `--set`), recorded in `summary.json`.
    pub overrides: Overrides,
}

impl Scenario {
    /// Parses and validates TOML text from `file`, resolving paths against
    /// `base_dir`.
    pub fn from_toml_str(text: &str, file: &str, base_dir: &Path) -> Result<Self, ScenarioError> {
        Self::from_toml_str_in(text, file, base_dir, &Files::disk())
    }

    /// [`Scenario::from_toml_str`], the files it names (vehicle, gains,
    /// tables) read through `files`.
    pub fn from_toml_str_in(
        text: &str,
        file: &str,
        base_dir: &Path,
        files: &Files,
    ) -> Result<Self, ScenarioError> {
        let spec = parse_with(text, file, &Overrides::default())?;
        Self::from_spec(spec, file.to_owned(), base_dir, files, Overrides::default())
    }

    /// Reads a scenario file.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::load_with(path, &Files::disk(), &Overrides::default())
    }

    /// Reads a scenario file through `files` and applies `overrides` to it
    /// before it is parsed and checked.
    pub fn load_with(
        path: &Path,
        files: &Files,
        overrides: &Overrides,
    ) -> Result<Self, ScenarioError> {
        let (text, file) = files.read_text(path)?;
        let spec = parse_with(&text, &file, overrides)?;
        Self::from_spec(spec, file, &folder_of(path), files, overrides.clone())
    }

    /// Validates a parsed file.
    fn from_spec(
        spec: ScenarioFile,
        file: String,
        base_dir: &Path,
        files: &Files,
        overrides: Overrides,
    ) -> Result<Self, ScenarioError> {
        let mut s = Self {
            spec,
            file,
            base_dir: base_dir.to_owned(),
            files: files.clone(),
            overrides,
        };
        if let Some(t) = &mut s.spec.trajectory {
            t.resolve(&s.file, &s.base_dir, &s.files)?;
        }
        s.validate()?;
        Ok(s)
    }

    /// The vehicle file's path (the plant).
    pub fn vehicle_path(&self) -> PathBuf {
        self.base_dir.join(&self.spec.scenario.vehicle)
    }

    /// The path of the vehicle file the controller and allocator believe:
    /// `model_vehicle`, or the plant's own.
    pub fn model_vehicle_path(&self) -> PathBuf {
        match &self.spec.scenario.model_vehicle {
            Some(p) => self.base_dir.join(p),
            None => self.vehicle_path(),
        }
    }

    /// The `[[faults]]` checks that need no vehicle
    /// ([`FaultSpec::validate`]), and the allocation they need: thrusters
    /// to fail, and, for a reported fault, an allocator that can take a
    /// thruster out (`exact` or `constrained`).
    fn validate_faults(&self) -> Result<(), ScenarioError> {
        let alloc = self.spec.allocation.allocator;
        for (i, f) in self.spec.faults.iter().enumerate() {
            f.validate(
                &self.file,
                &format!("faults[{i}]"),
                self.spec.scenario.duration_s,
            )?;
            let field = |key: &str| Field::new(&self.file, format!("faults[{i}].{key}"));
            field("thruster").require(alloc != AllocatorChoice::None, || {
                "a fault needs thrusters (allocation.allocator is \"none\")".into()
            })?;
            field("reported").require(
                !f.reported
                    || matches!(alloc, AllocatorChoice::Exact | AllocatorChoice::Constrained),
                || {
                    format!(
                        "a reported fault reconfigures the allocator, and \"{}\" cannot take a \
                         thruster out: use allocation.allocator = \"constrained\" or \"exact\"",
                        alloc.name()
                    )
                },
            )?;
        }
        Ok(())
    }

    /// Range checks that the types cannot express.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        let field = |name: &str| Field::new(&self.file, name);
        let sc = &self.spec.scenario;
        validate_run_settings(
            &self.file,
            &self.spec.simulation,
            sc.duration_s,
            sc.transient_s,
        )?;
        if let Some(t) = &self.spec.trajectory {
            t.validate(&self.file)?;
            // Here, with the duration: every way a run starts (`hmauv run`,
            // a sweep, Python, a changed duration) validates the scenario.
            t.check_tables_cover(&self.file, sc.duration_s)?;
            self.check_surface(t)?;
        }
        self.spec.current.validate(&self.file)?;
        self.spec.navigation.validate(
            &self.file,
            &self.spec.sensors(),
            self.spec.simulation.dt_s,
        )?;
        match (
            &self.spec.controller,
            &self.spec.open_loop,
            &self.spec.trajectory,
        ) {
            (ControllerSpec::None, None, _) => {
                return Err(field("controller.kind")
                    .invalid("`none` needs an [open_loop] schedule")
                    .into());
            }
            (ControllerSpec::None, Some(ol), _) => {
                field("open_loop.schedule")
                    .require(!ol.schedule.is_empty(), || "is empty".into())?;
                for (i, s) in ol.schedule.iter().enumerate() {
                    field(&format!("open_loop.schedule[{i}]")).require(
                        s.start_s.is_finite() && s.tau.iter().all(|x| x.is_finite()),
                        || "values must be finite".into(),
                    )?;
                    field(&format!("open_loop.schedule[{i}].start_s"))
                        .require(i == 0 || s.start_s > ol.schedule[i - 1].start_s, || {
                            "must increase".into()
                        })?;
                }
            }
            (_, Some(_), _) => {
                return Err(field("open_loop")
                    .invalid("only with controller.kind = \"none\"")
                    .into());
            }
            (_, None, None) => {
                return Err(field("trajectory")
                    .invalid("a controller needs a [trajectory]")
                    .into());
            }
            _ => {}
        }
        self.validate_controller()?;
        self.spec.monitor.validate(&self.file)?;
        self.validate_faults()?;
        if let Some(o) = &self.spec.observer {
            for (i, &v) in o.bandwidth_rad_s.iter().enumerate() {
                field(&format!("observer.bandwidth_rad_s[{i}]")).positive(v)?;
            }
            field("observer").require(
                !matches!(self.spec.controller, ControllerSpec::None),
                || "needs a controller to compensate (controller.kind is \"none\")".into(),
            )?;
        }
        if let Some(c) = self.spec.controller.nmpc_config() {
            self.validate_nmpc(&c)?;
        }
        Ok(())
    }
}
