//! What every controller shares: the reference and the measurement it is
//! given, the error it reports, and the [`Controller`] trait.

use hmauv_model::EulerSingularity;
use hmauv_model::{
    AttitudeQuat, BodyVelocity, BodyWrench, Jacobian, NedPose, NedPoseAccel, NedPoseRate,
};

/// Desired motion at one instant (from a trajectory): η_d, η̇_d, η̈_d in the
/// earth frame (NED position in m, zyx Euler angles in rad, and their first
/// and second time derivatives).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    /// η_d = [x_d y_d z_d φ_d θ_d ψ_d]ᵀ.
    pub eta_d: NedPose,
    /// η̇_d, m/s and rad/s.
    pub eta_d_dot: NedPoseRate,
    /// η̈_d, m/s² and rad/s².
    pub eta_d_ddot: NedPoseAccel,
}

impl Reference {
    /// A constant set point: η̇_d = η̈_d = 0.
    pub fn hold(eta_d: NedPose) -> Self {
        Self {
            eta_d,
            eta_d_dot: NedPoseRate(nalgebra::Vector6::zeros()),
            eta_d_ddot: NedPoseAccel(nalgebra::Vector6::zeros()),
        }
    }
}

/// What the controller measures (perfect state feedback).
///
/// `eta` carries zyx Euler angles (converted from the quaternion when the
/// runner integrates a quaternion state); `attitude` is the same attitude as
/// a unit quaternion. The two must describe the same attitude (the runner
/// builds both from the state). The Euler-angle controllers ([`crate::Pid`],
/// [`crate::PidFeedforward`]) take their errors from `eta` and J(η) from
/// `attitude` ([`Measurement::jacobian`], no trigonometric call);
/// [`crate::SlidingMode`] reads the position from `eta` and the attitude from
/// `attitude`.
///
/// The fields are private so that η's angles and the quaternion always
/// agree: a measurement is built from one of them and the other is derived.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    pub(crate) eta: NedPose,
    pub(crate) attitude: AttitudeQuat,
    pub(crate) nu: BodyVelocity,
}

impl Measurement {
    /// From η and ν, with the quaternion computed from η's Euler angles.
    #[inline]
    pub fn from_euler(eta: NedPose, nu: BodyVelocity) -> Self {
        Self {
            eta,
            attitude: AttitudeQuat::from_euler(&eta.attitude()),
            nu,
        }
    }

    /// From the NED position, the attitude quaternion and ν, with η's Euler
    /// angles read off R(q) ([`AttitudeQuat::to_euler`]).
    #[inline]
    pub fn from_quaternion(
        position_ned_m: hmauv_model::Vec3<hmauv_model::Ned>,
        attitude: AttitudeQuat,
        nu: BodyVelocity,
    ) -> Self {
        Self {
            eta: NedPose::new(position_ned_m, attitude.to_euler()),
            attitude,
            nu,
        }
    }

    /// η: NED position, m, and zyx Euler angles, rad.
    #[inline(always)]
    pub fn eta(&self) -> &NedPose {
        &self.eta
    }

    /// The attitude as a unit quaternion (body → NED).
    #[inline(always)]
    pub fn attitude(&self) -> &AttitudeQuat {
        &self.attitude
    }

    /// ν: body velocity, m/s and rad/s.
    #[inline(always)]
    pub fn nu(&self) -> &BodyVelocity {
        &self.nu
    }

    /// J(η) at the measured attitude, from the quaternion (R(q) and T(Θ)
    /// read off it, [`AttitudeQuat::jacobian`]): no trigonometric call.
    /// Equal to `Jacobian::new(&eta.attitude())` to a few ulps.
    #[inline]
    pub fn jacobian(&self) -> Result<Jacobian, EulerSingularity> {
        self.attitude.jacobian()
    }
}

/// Why a controller could not produce a wrench.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// The Euler-angle kinematics T(Θ) (needed for J(η)ᵀ and η̇ = J(η)ν) is
    /// singular at the measured pitch (θ within 1 mrad of ±90°).
    #[error(
        "control at t = {} s: the controller's Euler-angle law (J(η), T(Θ)) at the measured attitude: {source}; a quaternion attitude state does not remove it (the controller works in Euler angles)",
        hmauv_model::sig6(.t_s)
    )]
    Singularity {
        /// Time of the call, s.
        t_s: f64,
        /// The singularity, with the offending pitch.
        source: EulerSingularity,
    },
    /// An input (reference or measurement) or the computed wrench contains
    /// NaN or an infinity.
    #[error("control at t = {} s: {quantity}[{index}] = {value} is not finite", hmauv_model::sig6(.t_s))]
    NonFinite {
        /// Time of the call, s.
        t_s: f64,
        /// Which quantity: `eta_d`, `eta_d_dot`, `eta_d_ddot`, `eta`, `nu`,
        /// `attitude` or `tau` (the output).
        quantity: &'static str,
        /// Component index within that quantity.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// The NMPC's solver failed (a prediction that cannot be evaluated,
    /// or a non-finite iterate).
    #[error("control at t = {} s: nmpc solver: {reason}", hmauv_model::sig6(.t_s))]
    Solver {
        /// Time of the call, s.
        t_s: f64,
        /// What failed.
        reason: &'static str,
    },
    /// The NMPC was given the state of a different number of thrusters
    /// than it plans for.
    #[error(
        "control at t = {} s: nmpc: the thruster state has {got} entries, the NMPC plans {expected} thrusters",
        hmauv_model::sig6(.t_s)
    )]
    ThrusterCount {
        /// Time of the call, s.
        t_s: f64,
        /// Thrusters the NMPC plans.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// The control period is not finite and positive.
    #[error("control at t = {} s: control period dt_s = {dt_s} s must be finite and > 0", hmauv_model::sig6(.t_s))]
    InvalidPeriod {
        /// Time of the call, s.
        t_s: f64,
        /// The period given, s.
        dt_s: f64,
    },
}

/// A feedback controller called at a fixed control rate.
pub trait Controller: Send {
    /// A short name for logs and summaries (e.g. `pid`, `pid_ff`, `smc`).
    fn name(&self) -> &str;

    /// Clears integrators and every other memory; after `reset` the
    /// controller behaves bit-identically to a freshly constructed one.
    fn reset(&mut self);

    /// Called once per control period `dt_s` at time `t_s`; returns the
    /// commanded body wrench τ = [X Y Z K M N]ᵀ (N, N·m). Allocation-free.
    fn update(
        &mut self,
        t_s: f64,
        dt_s: f64,
        reference: &Reference,
        measured: &Measurement,
    ) -> Result<BodyWrench, ControlError>;
}

/// Checks that every component of `v` is finite.
#[inline]
pub(crate) fn check_finite<const N: usize>(
    t_s: f64,
    quantity: &'static str,
    v: &nalgebra::SVector<f64, N>,
) -> Result<(), ControlError> {
    for (index, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(ControlError::NonFinite {
                t_s,
                quantity,
                index,
                value,
            });
        }
    }
    Ok(())
}

/// Whether every value is finite, in one pass without a branch per value:
/// x · 0 is ±0 for a finite x and NaN for ±∞ or NaN, and a NaN survives
/// the sum (a sum of the values themselves could overflow to ∞ and read a
/// finite input as not finite).
#[inline(always)]
fn all_finite<'a>(values: impl Iterator<Item = &'a f64>) -> bool {
    values.fold(0.0_f64, |acc, &x| acc + x * 0.0) == 0.0
}

/// Validates the period and every input of an `update` call. Every input
/// is checked at once first; only when one is not finite are they checked
/// one by one, to name it.
#[inline]
pub(crate) fn check_inputs(
    t_s: f64,
    dt_s: f64,
    reference: &Reference,
    measured: &Measurement,
) -> Result<(), ControlError> {
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(ControlError::InvalidPeriod { t_s, dt_s });
    }
    let q = measured.attitude().quaternion();
    let quaternion = [q.w, q.i, q.j, q.k];
    let every = reference
        .eta_d
        .0
        .iter()
        .chain(reference.eta_d_dot.0.iter())
        .chain(reference.eta_d_ddot.0.iter())
        .chain(measured.eta().0.iter())
        .chain(measured.nu().0.iter())
        .chain(quaternion.iter());
    if all_finite(every) {
        return Ok(());
    }
    check_finite(t_s, "eta_d", &reference.eta_d.0)?;
    check_finite(t_s, "eta_d_dot", &reference.eta_d_dot.0)?;
    check_finite(t_s, "eta_d_ddot", &reference.eta_d_ddot.0)?;
    check_finite(t_s, "eta", &measured.eta().0)?;
    check_finite(t_s, "nu", &measured.nu().0)?;
    check_finite(t_s, "attitude", &nalgebra::Vector4::from(quaternion))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-pass check agrees with the one-by-one check: finite inputs
    /// pass (values near the largest double too); a NaN, +∞ or −∞ in any
    /// component is refused and named by its quantity and index. A one-pass
    /// test that let a non-finite value through (x · 0 replaced by 0, the
    /// comparison inverted) fails here.
    #[test]
    fn val_check_inputs_passes_finite_and_names_the_first_non_finite() {
        let big = NedPose(nalgebra::Vector6::new(1e308, 1e308, 1e308, 0.1, 0.2, 0.3));
        let m = Measurement::from_euler(big, BodyVelocity(nalgebra::Vector6::repeat(1e308)));
        let r = Reference::hold(big);
        assert_eq!(check_inputs(0.5, 0.01, &r, &m), Ok(()));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for index in 0..6 {
                let mut nu = BodyVelocity(nalgebra::Vector6::zeros());
                nu.0[index] = bad;
                let m = Measurement::from_euler(NedPose(nalgebra::Vector6::zeros()), nu);
                match check_inputs(
                    0.5,
                    0.01,
                    &Reference::hold(NedPose(nalgebra::Vector6::zeros())),
                    &m,
                ) {
                    Err(ControlError::NonFinite {
                        quantity, index: i, ..
                    }) => assert_eq!((quantity, i), ("nu", index)),
                    other => panic!("ν[{index}] = {bad}: {other:?}"),
                }
                let mut dd = NedPoseAccel(nalgebra::Vector6::zeros());
                dd.0[index] = bad;
                let r = Reference {
                    eta_d_ddot: dd,
                    ..Reference::hold(NedPose(nalgebra::Vector6::zeros()))
                };
                let m = Measurement::from_euler(
                    NedPose(nalgebra::Vector6::zeros()),
                    BodyVelocity(nalgebra::Vector6::zeros()),
                );
                assert!(matches!(
                    check_inputs(0.5, 0.01, &r, &m),
                    Err(ControlError::NonFinite {
                        quantity: "eta_d_ddot",
                        ..
                    })
                ));
            }
        }
    }
}
