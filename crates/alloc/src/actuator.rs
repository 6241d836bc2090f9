//! The three-thruster command type and the actuators' errors: the
//! commands ([`ActuatorCommand`]) of the HM-AUV's three thrusters in
//! thruster order (right, left, tail), and [`ActuatorError`], the errors
//! of the actuator model of any layout. The dynamics themselves (thrust lag,
//! servo rate limit, saturation) are [`crate::GeneralActuators`]'s.

use crate::allocation::Allocation;

/// Commands to the three thrusters (right, left, tail).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorCommand {
    /// Signed thrust command, N.
    pub thrust_n: [f64; 3],
    /// Tilt command, rad.
    pub tilt_rad: [f64; 3],
}

impl ActuatorCommand {
    /// Every thrust and tilt is finite (the actuators refuse NaN and ∞).
    pub fn check_finite(&self) -> Result<(), ActuatorError> {
        for i in 0..3 {
            for (quantity, value) in [
                ("thrust_n", self.thrust_n[i]),
                ("tilt_rad", self.tilt_rad[i]),
            ] {
                if !value.is_finite() {
                    return Err(ActuatorError::NonFiniteCommand {
                        thruster: i,
                        quantity,
                        value,
                    });
                }
            }
        }
        Ok(())
    }
}

impl From<&Allocation> for ActuatorCommand {
    fn from(a: &Allocation) -> Self {
        Self {
            thrust_n: a.thrust_n,
            tilt_rad: a.tilt_rad,
        }
    }
}

/// Bad input to the actuator model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActuatorError {
    /// dt must be positive and finite.
    #[error("actuator step dt = {dt_s} s must be positive and finite")]
    BadStep {
        /// The step, s.
        dt_s: f64,
    },
    /// A command (e.g. NaN from the as-published allocator) is not finite.
    #[error("thruster {thruster}: {quantity} command is not finite: {value}")]
    NonFiniteCommand {
        /// Layout order (three thrusters: 0 = right, 1 = left, 2 = tail).
        thruster: usize,
        /// `thrust_n` or `tilt_rad`.
        quantity: &'static str,
        /// The value.
        value: f64,
    },
    /// A general layout's command lists do not have one entry per thruster.
    #[error("expected one thrust and one tilt command per thruster ({expected}), got {got}")]
    CommandCount {
        /// Thrusters of the layout.
        expected: usize,
        /// Entries given (the shorter list).
        got: usize,
    },
    /// A general layout's state lists do not have one entry per thruster.
    #[error("expected one thrust and one tilt state per thruster ({expected}), got {got}")]
    StateCount {
        /// Thrusters of the layout.
        expected: usize,
        /// Entries given (the shorter list).
        got: usize,
    },
    /// An initial state is not finite or outside the thruster's limits (a
    /// fixed thruster's tilt is 0).
    #[error("thruster {thruster}: initial {quantity} = {value} is not finite or out of limits")]
    BadState {
        /// Layout order (three thrusters: 0 = right, 1 = left, 2 = tail).
        thruster: usize,
        /// `thrust_n` or `tilt_rad`.
        quantity: &'static str,
        /// The value.
        value: f64,
    },
}
