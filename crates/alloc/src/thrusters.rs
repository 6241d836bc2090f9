//! What the closed loop's thruster stage ([`crate::GeneralThrusters`])
//! is configured with and reports, shared with its callers: the
//! [`ActuatorModel`] (ideal or dynamic actuators), the [`NanPolicy`] for
//! the as-published Eq. 19–20, the three-thruster [`Demand`] (a wrench or
//! [`ActuatorCommand`]s in thruster order, as an outside agent such as the
//! Gymnasium environments gives it to the closed loop) and the stage's
//! error, [`ThrusterError`].

use hmauv_model::BodyWrench;

use crate::actuator::{ActuatorCommand, ActuatorError};
use crate::allocation::AllocError;

/// How the thrusters respond to their commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActuatorModel {
    /// Commands take effect at once, unsaturated: τ = B u(commands).
    #[default]
    Ideal,
    /// Thrust lag, tilt-rate limit and saturation
    /// ([`crate::GeneralActuators`]).
    Dynamic,
}

/// What to do when the allocator returns NaN (only the as-published
/// Eq. 19–20 can).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NanPolicy {
    /// Refuse the period with [`ThrusterError::AllocationNan`]: the NaN would
    /// otherwise propagate into the state.
    #[default]
    Fail,
    /// Keep the previous command for the period and count it.
    HoldLast,
}

/// What the controller asks of the three thrusters for one control period
/// (the closed loop turns it into a [`crate::GeneralDemand`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Demand {
    /// A body wrench [X Y Z K M N], N and N·m, to be allocated.
    Wrench(BodyWrench),
    /// Thrust and tilt commands, applied without allocation.
    Commands(ActuatorCommand),
}

/// Why the thruster stage refused a period.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThrusterError {
    /// The allocator refused its input.
    #[error("allocation: {0}")]
    Allocation(#[from] AllocError),
    /// The allocator returned NaN under [`NanPolicy::Fail`].
    #[error(
        "allocation: the as-published formulas gave NaN (negative radicand in Eq. 19); \
         set allocation.nan_policy = \"hold_last\" to count such periods instead"
    )]
    AllocationNan,
    /// The actuators refused a command or the period.
    #[error("actuators: {0}")]
    Actuator(#[from] ActuatorError),
}
