//! PID plus model-based feedforward (computed torque), the first
//! controller beyond the paper:
//!
//! ```text
//! τ     = M ν̇_ref + C(ν)ν + D(ν)ν + g(η) + J(η)ᵀ τ_η,PID
//! ν̇_ref = J(η)⁻¹ (η̈_d − J̇(η,ν)ν),   J⁻¹ = diag(Rᵀ, T⁻¹)
//! ```
//!
//! with J̇(η,ν)ν from [`crate::model_terms::j_dot_nu`] (d/dt R = R S(ω),
//! Ṫ(Θ, Θ̇) written out) and the model terms from
//! [`hmauv_model::Vehicle::forcing`], the terms
//! [`hmauv_model::Vehicle::acceleration`] subtracts without a current.
//!
//! With a perfect model and ideal actuators, the plant M ν̇ = τ − n gives
//! ν̇ = ν̇_ref + M⁻¹Jᵀτ_η and, from η̈ = Jν̇ + J̇ν,
//!
//! ```text
//! ë = −J M⁻¹ Jᵀ (K_p e + K_i ∫e + K_d ė)
//! ```
//!
//! i.e. the PID acting on the earth-frame inertia M_η = J⁻ᵀ M J⁻¹ with no
//! trajectory-driven disturbance left (with [`crate::pid::DerivativeForm::Tracking`]
//! ė is the true error rate). The controller does not know the ocean current:
//! it evaluates C and D at ν, not at ν_r.

use hmauv_model::EulerTrig;
use hmauv_model::{BodyWrench, NedPoseRate, Vehicle};

use crate::interface::{ControlError, Controller, Measurement, Reference, check_finite};
use crate::model_terms::j_dot_nu;
use crate::pid::Pid;

/// PID + computed-torque feedforward (module docs). `model` is the
/// controller's copy of the vehicle; it may differ from the plant's.
#[derive(Debug, Clone)]
pub struct PidFeedforward {
    pid: Pid,
    model: Vehicle,
}

impl PidFeedforward {
    /// [`Pid::set_lost_directions`] of its PID.
    pub fn set_lost_directions(&mut self, directions: &[[f64; 6]]) {
        self.pid.set_lost_directions(directions);
    }

    /// From a PID (its integral is reset) and the controller's vehicle model.
    pub fn new(mut pid: Pid, model: Vehicle) -> Self {
        pid.reset();
        Self { pid, model }
    }

    /// The inner PID.
    pub fn pid(&self) -> &Pid {
        &self.pid
    }

    /// The controller's vehicle model.
    pub fn model(&self) -> &Vehicle {
        &self.model
    }

    /// The feedforward part alone, M ν̇_ref + n(ν, η), for the given
    /// reference and measurement (no state change). Fails at the Euler
    /// singularity (J⁻¹ needs T(Θ) through J̇).
    pub fn feedforward(
        &self,
        t_s: f64,
        reference: &Reference,
        measured: &Measurement,
    ) -> Result<BodyWrench, ControlError> {
        let att = measured.eta().attitude();
        let j = hmauv_model::Jacobian::new(&att)
            .map_err(|source| ControlError::Singularity { t_s, source })?;
        Ok(self.feedforward_with(&j, &EulerTrig::new(&att), reference, measured))
    }

    #[inline]
    fn feedforward_with(
        &self,
        j: &hmauv_model::Jacobian,
        trig: &EulerTrig,
        reference: &Reference,
        measured: &Measurement,
    ) -> BodyWrench {
        let jdn = j_dot_nu(
            trig,
            j.ned_from_body(),
            j.euler_rate_from_body_rate(),
            measured.nu(),
        );
        // J⁻¹ applied to η̈_d − J̇ν (Jacobian::body_velocity is that linear map).
        let nu_dot_ref = j
            .body_velocity(&NedPoseRate(reference.eta_d_ddot.0 - jdn))
            .0;
        BodyWrench(
            self.model.mass_matrix() * nu_dot_ref
                + self.model.forcing(measured.nu(), j.ned_from_body()),
        )
    }
}

impl Controller for PidFeedforward {
    fn name(&self) -> &str {
        "pid_ff"
    }

    fn reset(&mut self) {
        self.pid.reset();
    }

    fn update(
        &mut self,
        t_s: f64,
        dt_s: f64,
        reference: &Reference,
        measured: &Measurement,
    ) -> Result<BodyWrench, ControlError> {
        let ev = self.pid.eval(t_s, dt_s, reference, measured)?;
        let trig = EulerTrig::from_rotation(ev.jacobian.ned_from_body());
        let ff = self.feedforward_with(&ev.jacobian, &trig, reference, measured);
        let tau = BodyWrench(ff.0 + ev.tau.0);
        check_finite(t_s, "tau", &tau.0)?;
        Ok(tau)
    }
}
