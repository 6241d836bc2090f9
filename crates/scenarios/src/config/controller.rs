//! `[controller]` and `[observer]` of a scenario file: the controller
//! specifications, their defaults and the checks the types cannot express.

use hmauv_model::{Field, num};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

use super::{AllocatorChoice, CoriolisChoice, Scenario, ScenarioError};

/// PID gains in a scenario: explicit, from a file, or by the design rule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "source", rename_all = "snake_case", deny_unknown_fields)]
pub enum GainsSpec {
    /// K_p, K_i, K_d given.
    Explicit {
        /// K_p per DOF.
        kp: [f64; 6],
        /// K_i per DOF.
        ki: [f64; 6],
        /// K_d per DOF.
        kd: [f64; 6],
    },
    /// A gains file (`hmauv_control::GainsFile`), relative to the scenario.
    File {
        /// Path.
        path: PathBuf,
    },
    /// Pole placement from the vehicle (`PidGains::pole_placement`).
    PolePlacement {
        /// ω_n, rad/s, for all DOF.
        omega_n_rad_s: f64,
        /// ζ.
        #[serde(default = "one")]
        zeta: f64,
        /// Integral pole at −ω_n/α.
        #[serde(default = "default_alpha")]
        integral_ratio: f64,
    },
}

fn one() -> f64 {
    1.0
}
fn default_alpha() -> f64 {
    5.0
}

/// `law` of the PID.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PidLawChoice {
    /// K_p e + K_i ∫e + K_d ė.
    #[default]
    Corrected,
    /// Eq. 16 as printed: K_p twice, no derivative.
    AsPublishedEq16,
}

/// `derivative` of the PID.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum DerivativeChoice {
    /// ė = −J(η)ν (Eq. 15).
    PaperEq15,
    /// ė = η̇_d − J(η)ν.
    #[default]
    Tracking,
}

/// `[controller]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// No controller (open-loop wrench schedule).
    None,
    /// The paper's PID (Eq. 15–16).
    Pid {
        /// Gains.
        gains: GainsSpec,
        /// Law.
        #[serde(default)]
        law: PidLawChoice,
        /// Derivative form.
        #[serde(default)]
        derivative: DerivativeChoice,
        /// |∫e_i| clamp (m·s, rad·s), with `anti_windup = "clamp"` (the
        /// default when it is given).
        #[serde(default)]
        integral_limit: Option<[f64; 6]>,
        /// Anti-windup rule; absent: `clamp` with `integral_limit`, else none.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        anti_windup: Option<AntiWindupChoice>,
    },
    /// PID + computed-torque feedforward.
    PidFeedforward {
        /// Gains of the PID part.
        gains: GainsSpec,
        /// Derivative form.
        #[serde(default)]
        derivative: DerivativeChoice,
        /// |∫e_i| clamp.
        #[serde(default)]
        integral_limit: Option<[f64; 6]>,
        /// Anti-windup rule (as for `pid`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        anti_windup: Option<AntiWindupChoice>,
    },
    /// Sliding mode with a boundary layer (quaternion attitude error).
    SlidingMode {
        /// λ, 1/s.
        lambda_rad_s: f64,
        /// Acceleration-level uncertainty the switching gain covers
        /// (K_sw,i = a·m_ii, plus the `switching_bound` term when given),
        /// m/s² and rad/s²; absent: 0.2.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        uncertainty_accel: Option<f64>,
        /// Boundary layer half-width (the smallest, with `switching_bound`).
        #[serde(default = "default_phi")]
        boundary_layer: f64,
        /// A stated disturbance bound (`hmauv_control::DisturbanceBound`)
        /// the switching gain covers in wrench units, on top of
        /// `uncertainty_accel`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        switching_bound: Option<SwitchingBoundSpec>,
    },
    /// Nonlinear model-predictive control of the thrusters
    /// (`hmauv_control::Nmpc`): plans every thruster's thrust command (and
    /// each tilting thruster's tilt rate) over the horizon, on any layout,
    /// and commands the thrusters directly (the allocator is not in its
    /// loop).
    Nmpc {
        /// Horizon, s (a whole multiple of `stage_s`).
        #[serde(default = "default_nmpc_horizon")]
        horizon_s: f64,
        /// Stage length, s.
        #[serde(default = "default_nmpc_stage")]
        stage_s: f64,
        /// Integration steps per stage.
        #[serde(default = "default_nmpc_substeps")]
        substeps: usize,
        /// Tracking weights on η (x y z φ θ ψ).
        eta_weight: [f64; 6],
        /// Tracking weights on ν (u v w p q r).
        nu_weight: [f64; 6],
        /// Weight on the change of the thrust command (scaled by the
        /// thrust limit) between stages.
        #[serde(default = "default_nmpc_thrust_rate")]
        thrust_rate_weight: f64,
        /// Weight on the tilt rate (scaled by the rate limit).
        #[serde(default = "default_nmpc_tilt_rate")]
        tilt_rate_weight: f64,
        /// Multiplier of the last stage's tracking weights.
        #[serde(default = "one")]
        terminal_factor: f64,
        /// PANOC iteration limit per solve.
        #[serde(default = "default_nmpc_iterations")]
        max_iterations: usize,
        /// PANOC tolerance.
        #[serde(default = "default_nmpc_tolerance")]
        tolerance: f64,
        /// L-BFGS memory (bounded by the loader: see the limits above).
        #[serde(default = "default_nmpc_lbfgs")]
        lbfgs_memory: usize,
        /// The most prediction steps (horizon_s / stage_s × substeps) the
        /// solver may keep: each holds the predicted state and its
        /// linearisation, and the loader's error says how much memory that
        /// is. Raise it for a longer or finer prediction.
        #[serde(default = "default_max_prediction_steps")]
        max_prediction_steps: usize,
    },
    /// The depth and heading autopilot of a vehicle steered by fins and a
    /// propeller (`hmauv_control::TorpedoAutopilot`): commands the fins'
    /// angles and the propeller's rpm, not a wrench (needs
    /// `[control_surfaces]` in the vehicle file and `allocation.allocator =
    /// "none"`).
    Torpedo(hmauv_control::TorpedoSpec),
}

/// The largest L-BFGS memory an NMPC may ask for: the solver keeps that
/// many pairs of vectors of every decision variable; PANOC's usual memory
/// is 5 to 20, so 1000 is no real limit but bounds what a typo can
/// allocate.
pub const MAX_LBFGS_MEMORY: usize = 1000;

fn default_max_prediction_steps() -> usize {
    100_000
}

fn default_nmpc_horizon() -> f64 {
    1.0
}
fn default_nmpc_stage() -> f64 {
    0.1
}
fn default_nmpc_substeps() -> usize {
    2
}
fn default_nmpc_thrust_rate() -> f64 {
    0.01
}
fn default_nmpc_tilt_rate() -> f64 {
    0.01
}
fn default_nmpc_iterations() -> usize {
    60
}
fn default_nmpc_tolerance() -> f64 {
    1e-5
}
fn default_nmpc_lbfgs() -> usize {
    20
}

/// `uncertainty_accel` when neither it nor `switching_bound` is given.
pub(crate) const DEFAULT_UNCERTAINTY_ACCEL: f64 = 0.2;

/// `anti_windup` of a PID.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum AntiWindupChoice {
    /// ∫e unbounded.
    None,
    /// |∫e_i| ≤ `integral_limit[i]`.
    Clamp,
    /// Conditional integration against the generalized force the thrusters
    /// can deliver per DOF (`hmauv_control::AntiWindup::Conditional`, the
    /// limits from B and the thrust limits: `authority::axis_authority`).
    Authority,
}

/// The anti-windup rule a PID's `[controller]` names, before the
/// thrusters are known (`autopilot::anti_windup` turns `Authority` into
/// limits from them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum WindupRule {
    /// ∫e unbounded.
    None,
    /// |∫e_i| ≤ the limits.
    Clamp([f64; 6]),
    /// Conditional integration against the thrusters' authority.
    Authority,
}

/// `anti_windup` (absent: `clamp` when `integral_limit` is given, else
/// none) with `integral_limit`; a combination that does not fit is refused
/// with the field to name and why.
pub(crate) fn windup_rule(
    choice: Option<AntiWindupChoice>,
    integral_limit: Option<[f64; 6]>,
) -> Result<WindupRule, (&'static str, &'static str)> {
    match (choice, integral_limit) {
        (Some(AntiWindupChoice::Clamp) | None, Some(l)) => Ok(WindupRule::Clamp(l)),
        (Some(AntiWindupChoice::None) | None, None) => Ok(WindupRule::None),
        (Some(AntiWindupChoice::Authority), None) => Ok(WindupRule::Authority),
        (Some(AntiWindupChoice::Clamp), None) => {
            Err(("integral_limit", "is needed for anti_windup = \"clamp\""))
        }
        (Some(AntiWindupChoice::None | AntiWindupChoice::Authority), Some(_)) => Err((
            "integral_limit",
            "is only used with anti_windup = \"clamp\"; remove it",
        )),
    }
}

/// `switching_bound` of a sliding-mode controller: the model error its
/// switching gain must exceed (`hmauv_control::DisturbanceBound`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SwitchingBoundSpec {
    /// Largest CG and CB offset per axis the model may have wrong, m.
    pub cg_cb_offset_m: f64,
    /// Largest relative error of every added-mass and damping coefficient.
    pub coefficient_rel: f64,
    /// K_sw = margin × bound (> 1: the sliding condition with room).
    #[serde(default = "default_switching_margin")]
    pub margin: f64,
}

fn default_switching_margin() -> f64 {
    1.25
}

/// `[observer]`: a disturbance observer whose estimate every wrench
/// controller subtracts from its demand (and the NMPC adds to its
/// prediction).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObserverSpec {
    /// λ_i, rad/s: d̂_i follows d_i through λ_i/(s + λ_i) (x y z φ θ ψ
    /// order of the body wrench: X Y Z K M N).
    pub bandwidth_rad_s: [f64; 6],
    /// The wrench the observer is told the thrusters delivered.
    #[serde(default, skip_serializing_if = "ObserverInput::is_default")]
    pub wrench_input: ObserverInput,
}

/// `observer.wrench_input`: what the observer takes for the wrench the
/// thrusters delivered over the period that ended.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum ObserverInput {
    /// The autopilot's own prediction (default): its commands through its
    /// nominal thruster model (the model vehicle's thrust limits, time
    /// constants and servo rates). No plant quantity enters it; thruster
    /// error (lag, limits) is then part of the disturbance it estimates.
    #[default]
    Model,
    /// The wrench the plant's thrusters delivered, as thrust sensing
    /// (thruster speed and servo angle feedback with an exact thrust map)
    /// would measure it: for vehicles that have it. The plant's thruster
    /// parameters then reach the observer.
    ThrustFeedback,
}

impl ObserverInput {
    fn is_default(&self) -> bool {
        *self == ObserverInput::Model
    }
}
fn default_phi() -> f64 {
    0.1
}

impl ControllerSpec {
    /// Short name for logs and summaries.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::None => "none",
            ControllerSpec::Pid {
                law: PidLawChoice::AsPublishedEq16,
                ..
            } => "pid_as_published_eq16",
            ControllerSpec::Pid { .. } => "pid",
            ControllerSpec::PidFeedforward { .. } => "pid_feedforward",
            ControllerSpec::SlidingMode { .. } => "sliding_mode",
            ControllerSpec::Nmpc { .. } => "nmpc",
            ControllerSpec::Torpedo(_) => "torpedo",
        }
    }

    /// The NMPC settings of a `kind = "nmpc"` controller.
    pub fn nmpc_config(&self) -> Option<hmauv_control::NmpcConfig> {
        match *self {
            ControllerSpec::Nmpc {
                horizon_s,
                stage_s,
                substeps,
                eta_weight,
                nu_weight,
                thrust_rate_weight,
                tilt_rate_weight,
                terminal_factor,
                max_iterations,
                tolerance,
                lbfgs_memory,
                ..
            } => Some(hmauv_control::NmpcConfig {
                horizon_s,
                stage_s,
                substeps,
                eta_weight,
                nu_weight,
                thrust_rate_weight,
                tilt_rate_weight,
                terminal_factor,
                max_iterations,
                tolerance,
                lbfgs_memory,
            }),
            _ => None,
        }
    }
}

impl Scenario {
    /// The checks of the anti-windup and sliding-mode settings.
    pub(super) fn validate_controller(&self) -> Result<(), ScenarioError> {
        let field = |name: &str| Field::new(&self.file, format!("controller.{name}"));
        let has_thrusters = self.spec.allocation.allocator != AllocatorChoice::None;
        match &self.spec.controller {
            ControllerSpec::Pid {
                integral_limit,
                anti_windup,
                ..
            }
            | ControllerSpec::PidFeedforward {
                integral_limit,
                anti_windup,
                ..
            } => {
                let rule = windup_rule(*anti_windup, *integral_limit)
                    .map_err(|(name, why)| field(name).invalid(why))?;
                if rule == WindupRule::Authority {
                    field("anti_windup").require(has_thrusters, || {
                        "\"authority\" needs thrusters (allocation.allocator is \"none\")".into()
                    })?;
                }
            }
            ControllerSpec::SlidingMode {
                lambda_rad_s,
                uncertainty_accel,
                boundary_layer,
                switching_bound,
            } => {
                field("lambda_rad_s").positive(*lambda_rad_s)?;
                field("boundary_layer").positive(*boundary_layer)?;
                if let Some(a) = uncertainty_accel {
                    field("uncertainty_accel").non_negative(*a)?;
                }
                if let Some(b) = switching_bound {
                    field("switching_bound.cg_cb_offset_m").non_negative(b.cg_cb_offset_m)?;
                    field("switching_bound.coefficient_rel").non_negative(b.coefficient_rel)?;
                    field("switching_bound.margin").require(b.margin >= 1.0, || {
                        format!(
                            "must be >= 1 (K_sw must exceed the bound), got {}",
                            b.margin
                        )
                    })?;
                }
            }
            ControllerSpec::Torpedo(_) => {
                Field::new(&self.file, "allocation.allocator").require(!has_thrusters, || {
                    "controller.kind = \"torpedo\" commands fins and propellers, which are not \
                     allocated: set it to \"none\""
                        .into()
                })?;
                Field::new(&self.file, "observer").require(self.spec.observer.is_none(), || {
                    "controller.kind = \"torpedo\" commands fin angles, not a wrench: it has no \
                     disturbance compensation"
                        .into()
                })?;
            }
            _ => {}
        }
        Ok(())
    }

    /// The checks of a `kind = "nmpc"` controller's settings.
    pub(super) fn validate_nmpc(&self, c: &hmauv_control::NmpcConfig) -> Result<(), ScenarioError> {
        let field = |name: &str| Field::new(&self.file, format!("controller.{name}"));
        field("horizon_s").positive(c.horizon_s)?;
        field("stage_s").positive(c.stage_s)?;
        let ratio = c.horizon_s / c.stage_s;
        field("horizon_s").require(
            (ratio - ratio.round()).abs() <= 1e-9 * ratio && ratio.round() >= 1.0,
            || {
                format!(
                    "must be a whole multiple of stage_s = {} s, got {} s",
                    c.stage_s, c.horizon_s
                )
            },
        )?;
        field("substeps").require(c.substeps >= 1, || "must be >= 1, got 0".into())?;
        // Checked before the solver is built: its memory grows with the
        // prediction steps.
        let cap = match self.spec.controller {
            ControllerSpec::Nmpc {
                max_prediction_steps,
                ..
            } => max_prediction_steps,
            _ => usize::MAX,
        };
        let steps = ratio.round() * c.substeps as f64;
        field("horizon_s").require(steps <= cap as f64, || {
            format!(
                "{} s at stage_s = {} s and {} substeps is {} prediction steps, above \
                 controller.max_prediction_steps = {cap} (the solver keeps every step, {} \
                 bytes each: {} GB here); shorten the horizon, lengthen stage_s, or raise that \
                 limit",
                num(c.horizon_s),
                num(c.stage_s),
                c.substeps,
                num(steps),
                hmauv_control::BYTES_PER_PREDICTION_STEP,
                num(steps * hmauv_control::BYTES_PER_PREDICTION_STEP as f64 / 1e9)
            )
        })?;
        field("max_iterations").require(c.max_iterations >= 1, || "must be >= 1, got 0".into())?;
        field("lbfgs_memory").require(
            (1..=MAX_LBFGS_MEMORY).contains(&c.lbfgs_memory),
            || {
                format!(
                    "must be between 1 and {MAX_LBFGS_MEMORY} (PANOC's usual memory is 5 to 20), got {}",
                    c.lbfgs_memory
                )
            },
        )?;
        field("tolerance").positive(c.tolerance)?;
        for (name, w) in [("eta_weight", &c.eta_weight), ("nu_weight", &c.nu_weight)] {
            for (i, v) in w.iter().enumerate() {
                field(&format!("{name}[{i}]")).non_negative(*v)?;
            }
        }
        field("thrust_rate_weight").non_negative(c.thrust_rate_weight)?;
        field("tilt_rate_weight").non_negative(c.tilt_rate_weight)?;
        field("terminal_factor").non_negative(c.terminal_factor)?;
        Field::new(&self.file, "allocation.allocator").require(
            self.spec.allocation.allocator != AllocatorChoice::None,
            || {
                "must name an allocator for controller.kind = \"nmpc\" (the NMPC commands the \
                 thrusters itself; the allocator only brings the vehicle's thruster layout)"
                    .into()
            },
        )?;
        Field::new(&self.file, "simulation.coriolis").require(
            self.spec.simulation.coriolis == CoriolisChoice::SkewSymmetric,
            || "must be \"skew_symmetric\" for controller.kind = \"nmpc\" (its prediction's gradient)".into(),
        )?;
        Ok(())
    }
}
