//! What a run produces: one log row per control period, the result, or the
//! error that stopped it.

use hmauv_alloc::{ActuatorState, ThrusterError};
use hmauv_control::ControlError;
use hmauv_model::frames::EulerSingularity;
use hmauv_model::{BodyVelocity, BodyWrench, NedPose};

use crate::metrics::Metrics;

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The state became non-finite or left the stated bounds.
    #[error("diverged at t = {t_s} s: {what}")]
    Diverged {
        /// Time, s.
        t_s: f64,
        /// Which quantity, with its value and the bound it broke.
        what: String,
    },
    /// The Euler-angle state reached θ = ±90°.
    #[error("at t = {t_s} s: {source}; set simulation.attitude = \"quaternion\"")]
    Singularity {
        /// Time, s.
        t_s: f64,
        /// Details.
        source: EulerSingularity,
    },
    /// The controller failed.
    #[error("{0}")]
    Control(#[from] ControlError),
    /// The thruster stage refused the period (allocation, NaN policy,
    /// actuators).
    #[error("at t = {t_s} s: {source}")]
    Thrusters {
        /// Time, s.
        t_s: f64,
        /// Details.
        source: ThrusterError,
    },
    /// The controller commanded thrusters that the plant does not have.
    #[error("at t = {t_s} s: the controller commands thrusters, but the plant has none")]
    NoThrusters {
        /// Time, s.
        t_s: f64,
    },
    /// The wrench to be applied is not finite.
    #[error("at t = {t_s} s: applied wrench component {index} is {value}")]
    NonFiniteWrench {
        /// Time, s.
        t_s: f64,
        /// X Y Z K M N index.
        index: usize,
        /// Value.
        value: f64,
    },
}

impl From<hmauv_model::dynamics::DynamicsError> for RunError {
    fn from(e: hmauv_model::dynamics::DynamicsError) -> Self {
        match e {
            hmauv_model::dynamics::DynamicsError::Singularity { t, source } => {
                RunError::Singularity { t_s: t, source }
            }
        }
    }
}

/// One row of the time-series log: the state at a control instant t, the
/// demand of the period that starts there, and the thrusters' wrench and
/// state at t (dynamic actuators then move on within the period).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow {
    /// t, s.
    pub t_s: f64,
    /// η (Euler angles; from the quaternion in quaternion mode).
    pub eta: NedPose,
    /// η_d.
    pub eta_d: NedPose,
    /// ν.
    pub nu: BodyVelocity,
    /// The wrench the controller asked for (for a controller that commands
    /// the thrusters, B u of its commands).
    pub tau_cmd: BodyWrench,
    /// The wrench the thrusters apply at t (ideal actuators or no
    /// thrusters: held over [t, t + T_c)).
    pub tau_applied: BodyWrench,
    /// Actual thrusts (N) and tilts (rad); zeros without thrusters.
    pub actuators: ActuatorState,
}

/// What a run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Tracking metrics.
    pub metrics: Metrics,
    /// Control periods in which the allocator gave NaN (held instead).
    pub alloc_nan_periods: u64,
    /// Control periods in which `constrained` hit a limit.
    pub alloc_limited_periods: u64,
    /// Mean relative wrench residual ‖τ̄_applied − τ_cmd‖/‖τ_cmd‖ over the
    /// control periods with τ_cmd ≠ 0, τ̄_applied the period's mean applied
    /// wrench.
    pub mean_wrench_residual: f64,
    /// Control periods run.
    pub control_steps: u64,
    /// Integration steps run.
    pub integration_steps: u64,
    /// Final η.
    pub final_eta: NedPose,
    /// Final ν.
    pub final_nu: BodyVelocity,
}
