//! Between the controller and the dynamics: the actuators (thrust lag,
//! servo rate limit, saturation), the closed loop's thruster stage that
//! allocates a demand and holds the commands over a control period, and
//! the check of commands against the limits the autopilot believes in,
//! and the faults of thrusters and servos.

mod actuators;
mod command_check;
mod faults;
mod thrusters;

pub use actuators::{ActuatorError, ActuatorState, Actuators, Command, TiltDirections};
pub use command_check::{CommandLimitCounts, LIMIT_SLACK, count_beyond};
pub use faults::{Fault, FaultError, FaultKind, FaultSet};
pub use thrusters::{ActuatorModel, Demand, NanPolicy, ThrusterError, ThrusterStage};
