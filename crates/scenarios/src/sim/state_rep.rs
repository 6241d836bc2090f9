//! The attitude states the closed loop integrates: zyx Euler angles (12
//! states, singular at θ = ±90°) or a unit quaternion (13 states), each
//! with its ODE system and what the controller measures of it.

use hmauv_control::Measurement;
use hmauv_model::{
    BodyVelocity, BodyWrench, CurrentSample, EulerDynamics, EulerState, NedPose, OdeSystem,
    QuatDynamics, QuatState, Vehicle,
};
use hmauv_model::{DynamicsError, EulerStateVector, QuatStateVector};
use nalgebra::SVector;

/// How the integrator's state vector maps to what the controller sees, and
/// which ODE system integrates it.
pub trait StateRep<const N: usize> {
    /// The dynamics under a held wrench and current.
    type Sys<'a>: OdeSystem<N, Error = DynamicsError>;
    /// The state vector of η and ν.
    fn initial(eta: &NedPose, nu: &BodyVelocity) -> SVector<f64, N>;
    /// What the controller measures of the state.
    fn measure(x: &SVector<f64, N>) -> Measurement;
    /// The dynamics with τ and the current held.
    fn system(vehicle: &Vehicle, tau: BodyWrench, current: Option<CurrentSample>) -> Self::Sys<'_>;
    /// The name of state component `i` for messages.
    fn state_name(i: usize) -> &'static str;
}

/// Zyx Euler angles in the state (12 states; singular at θ = ±90°).
#[derive(Debug, Clone, Copy)]
pub struct EulerRep;

impl StateRep<12> for EulerRep {
    type Sys<'a> = EulerDynamics<'a>;
    fn initial(eta: &NedPose, nu: &BodyVelocity) -> EulerStateVector {
        EulerState { eta: *eta, nu: *nu }.to_vector()
    }
    #[inline]
    fn measure(x: &EulerStateVector) -> Measurement {
        let s = EulerState::from_vector(x);
        Measurement::from_euler(s.eta, s.nu)
    }
    #[inline]
    fn system(
        vehicle: &Vehicle,
        tau: BodyWrench,
        current: Option<CurrentSample>,
    ) -> EulerDynamics<'_> {
        EulerDynamics {
            vehicle,
            tau,
            current,
        }
    }
    fn state_name(i: usize) -> &'static str {
        [
            "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
        ][i.min(11)]
    }
}

/// A unit quaternion in the state (13 states; no singularity).
#[derive(Debug, Clone, Copy)]
pub struct QuatRep;

impl StateRep<13> for QuatRep {
    type Sys<'a> = QuatDynamics<'a>;
    fn initial(eta: &NedPose, nu: &BodyVelocity) -> QuatStateVector {
        QuatState::from_euler(&EulerState { eta: *eta, nu: *nu }).to_vector()
    }
    #[inline]
    fn measure(x: &QuatStateVector) -> Measurement {
        let s = QuatState::from_vector(x);
        Measurement::from_quaternion(s.position_ned_m, s.attitude, s.nu)
    }
    #[inline]
    fn system(
        vehicle: &Vehicle,
        tau: BodyWrench,
        current: Option<CurrentSample>,
    ) -> QuatDynamics<'_> {
        QuatDynamics {
            vehicle,
            tau,
            current,
        }
    }
    fn state_name(i: usize) -> &'static str {
        [
            "x", "y", "z", "q_w", "q_x", "q_y", "q_z", "u", "v", "w", "p", "q", "r",
        ][i.min(12)]
    }
}
