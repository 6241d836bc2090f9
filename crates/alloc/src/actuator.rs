//! The three-thruster actuator types and the actuators' errors: the
//! commands ([`ActuatorCommand`]) and states ([`ActuatorState`]) of the
//! HM-AUV's three thrusters in thruster order (right, left, tail), the
//! directions (cos α, sin α) of an allocation's tilts
//! ([`TiltDirections`]), and [`ActuatorError`], the errors of the
//! actuator model of any layout. The dynamics themselves (thrust lag,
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

/// (cos α, sin α) of an allocation's tilt commands, per thruster, read off
/// its Cartesian components as u/f (for f ≠ 0; the allocators return
/// u = (f cos α, f sin α) to rounding), so that a servo landing on its
/// command needs no trigonometry (for a layout of any size,
/// [`crate::GeneralTiltDirections`], which the actuators take).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TiltDirections([Option<(f64, f64)>; 3]);

impl TiltDirections {
    /// None known: every direction is evaluated from its angle.
    pub const NONE: Self = Self([None; 3]);

    /// The directions of an allocation's commands.
    #[inline]
    pub fn of(a: &Allocation) -> Self {
        Self(std::array::from_fn(|i| {
            let f = a.thrust_n[i];
            let (ua, ub) = a.components.pair(i);
            (f != 0.0 && f.is_finite()).then(|| (ua / f, ub / f))
        }))
    }
}

/// Actual thrusts and tilts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ActuatorState {
    /// Signed thrust, N.
    pub thrust_n: [f64; 3],
    /// Tilt angle, rad.
    pub tilt_rad: [f64; 3],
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
