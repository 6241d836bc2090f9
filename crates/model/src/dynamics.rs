//! State vectors and the closed ODE systems ẋ = f(t, x) for a constant wrench
//! (zero-order hold over a control period).
//!
//! * Euler-angle state, 12 values: x = [η; ν], η̇ = J(η)ν (paper Eq. 5–6).
//! * Quaternion state, 13 values: x = [p_ned; q; ν], ṗ = R(q)ν₁,
//!   q̇ = ½ q ⊗ (0, ω), for motions through θ = ±90°.

use nalgebra::{Matrix3, Quaternion, SVector, Vector3, Vector6};

use crate::attitude::AttitudeQuat;
use crate::frames::{
    Body, BodyVelocity, BodyWrench, EulerSingularity, EulerTrig, EulerZyx, Ned, NedPose, Rotation,
    Vec3, euler_rate_from_body_rate, rotation_from_trig, rotation_ned_from_body, stack,
    t_from_trig,
};
pub use crate::integrate::OdeSystem;
use crate::integrate::{axpy, rk4_combine, rk4_step_classical};
use crate::vehicle::{CurrentSample, Evaluation, Vehicle};

/// The 12-value Euler-angle state [x y z φ θ ψ u v w p q r].
pub type EulerStateVector = SVector<f64, 12>;
/// The 13-value quaternion state [x y z q_w q_x q_y q_z u v w p q r].
pub type QuatStateVector = SVector<f64, 13>;

/// η and ν.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EulerState {
    /// η, NED position and zyx Euler angles.
    pub eta: NedPose,
    /// ν, body velocity.
    pub nu: BodyVelocity,
}

impl EulerState {
    /// Packs into the ODE vector.
    pub fn to_vector(&self) -> EulerStateVector {
        let mut x = EulerStateVector::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(&self.eta.0);
        x.fixed_rows_mut::<6>(6).copy_from(&self.nu.0);
        x
    }
    /// Unpacks the ODE vector.
    pub fn from_vector(x: &EulerStateVector) -> Self {
        Self {
            eta: NedPose(x.fixed_rows::<6>(0).into_owned()),
            nu: BodyVelocity(x.fixed_rows::<6>(6).into_owned()),
        }
    }
}

/// NED position, attitude quaternion and ν.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuatState {
    /// Position of CO in NED, m.
    pub position_ned_m: Vec3<Ned>,
    /// Attitude, body → NED.
    pub attitude: AttitudeQuat,
    /// ν, body velocity.
    pub nu: BodyVelocity,
}

impl QuatState {
    /// Packs into the ODE vector.
    pub fn to_vector(&self) -> QuatStateVector {
        let mut x = QuatStateVector::zeros();
        x.fixed_rows_mut::<3>(0).copy_from(&self.position_ned_m.xyz);
        let q = self.attitude.quaternion();
        x[3] = q.w;
        x[4] = q.i;
        x[5] = q.j;
        x[6] = q.k;
        x.fixed_rows_mut::<6>(7).copy_from(&self.nu.0);
        x
    }
    /// Unpacks the ODE vector.
    pub fn from_vector(x: &QuatStateVector) -> Self {
        Self {
            position_ned_m: Vec3::new(x[0], x[1], x[2]),
            attitude: AttitudeQuat::from_quaternion_unchecked(Quaternion::new(
                x[3], x[4], x[5], x[6],
            )),
            nu: BodyVelocity(x.fixed_rows::<6>(7).into_owned()),
        }
    }
    /// From an Euler-angle state.
    pub fn from_euler(s: &EulerState) -> Self {
        Self {
            position_ned_m: s.eta.position_ned_m(),
            attitude: AttitudeQuat::from_euler(&s.eta.attitude()),
            nu: s.nu,
        }
    }
    /// To an Euler-angle state (angles in (−π, π], θ in [−π/2, π/2]).
    pub fn to_euler(&self) -> EulerState {
        EulerState {
            eta: NedPose::new(self.position_ned_m, self.attitude.to_euler()),
            nu: self.nu,
        }
    }
}

/// Why a derivative could not be evaluated.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    /// θ reached ±90° in the Euler-angle state.
    #[error("at t = {} s: {source}", crate::sig6(.t))]
    Singularity {
        /// Simulation time, s.
        t: f64,
        /// The singularity.
        source: EulerSingularity,
    },
}

/// The vehicle under a constant body wrench and an optional current sample
/// (held constant over the step), Euler-angle state.
#[derive(Debug, Clone, Copy)]
pub struct EulerDynamics<'a> {
    /// The vehicle.
    pub vehicle: &'a Vehicle,
    /// τ, held over the step.
    pub tau: BodyWrench,
    /// Current seen over the step.
    pub current: Option<CurrentSample>,
}

impl EulerDynamics<'_> {
    /// The derivative of [`OdeSystem::derivative`] with the sines and
    /// cosines of x's Euler angles given (the pitch singularity is checked
    /// on x's θ).
    #[inline(always)]
    fn derivative_with_trig(
        &self,
        t: f64,
        x: &EulerStateVector,
        trig: &EulerTrig,
    ) -> Result<EulerStateVector, DynamicsError> {
        let r = rotation_from_trig(trig);
        let tm =
            t_from_trig(trig, x[4]).map_err(|source| DynamicsError::Singularity { t, source })?;
        Ok(self.derivative_with_kinematics(x, &r, &tm))
    }

    /// [R ν₁; T ν₂; ν̇] given R(Θ) and T(Θ) of x's angles.
    #[inline(always)]
    fn derivative_with_kinematics(
        &self,
        x: &EulerStateVector,
        r: &Rotation<Ned, Body>,
        tm: &Matrix3<f64>,
    ) -> EulerStateVector {
        let nu = BodyVelocity(x.fixed_rows::<6>(6).into_owned());
        let v1 = Vector3::new(nu.0[0], nu.0[1], nu.0[2]);
        let w = Vector3::new(nu.0[3], nu.0[4], nu.0[5]);
        let eta_dot = stack(&(r.matrix() * v1), &(tm * w));
        let nu_dot = self
            .vehicle
            .acceleration(&nu, r, &self.tau, self.current.as_ref());
        concat12(&eta_dot, &nu_dot)
    }

    /// The trigonometry of y's angles from that of x's (`base`), shifted
    /// by y − x ([`EulerTrig::shifted`]), or evaluated when the shift is
    /// too large.
    #[inline(always)]
    fn stage_trig(base: &EulerTrig, x: &EulerStateVector, y: &EulerStateVector) -> EulerTrig {
        base.shifted([y[3] - x[3], y[4] - x[4], y[5] - x[5]])
            .unwrap_or_else(|| EulerTrig::new(&EulerZyx::new(y[3], y[4], y[5])))
    }
}

impl OdeSystem<12> for EulerDynamics<'_> {
    type Error = DynamicsError;
    /// [η̇; ν̇] = [J(η)ν; M⁻¹(τ − C(ν)ν − D(ν)ν − g(η))] (paper Eq. 5, 6, 14).
    /// sin and cos of the three angles are evaluated once (twice, for R and
    /// T separately, under [`Evaluation::Reference`]).
    #[inline]
    fn derivative(&self, t: f64, x: &EulerStateVector) -> Result<EulerStateVector, DynamicsError> {
        let att = EulerZyx::new(x[3], x[4], x[5]);
        if self.vehicle.evaluation() == Evaluation::Reference {
            let r = rotation_ned_from_body(&att);
            let tm = euler_rate_from_body_rate(&att)
                .map_err(|source| DynamicsError::Singularity { t, source })?;
            return Ok(self.derivative_with_kinematics(x, &r, &tm));
        }
        self.derivative_with_trig(t, x, &EulerTrig::new(&att))
    }

    /// Classical RK4 with sin/cos of the Euler angles evaluated once, at the
    /// step's start: each stage's trigonometry follows from it by the
    /// addition theorems ([`EulerTrig::shifted`]), which saves nine of the
    /// twelve `sin_cos` calls. Equal to [`rk4_step_classical`] to a few ulps
    /// of the trigonometric values; the classical step under
    /// [`Evaluation::Reference`].
    #[inline]
    fn rk4_step(
        &self,
        t: f64,
        h: f64,
        x: &EulerStateVector,
    ) -> Result<EulerStateVector, DynamicsError> {
        if self.vehicle.evaluation() == Evaluation::Reference {
            return rk4_step_classical(self, t, h, x);
        }
        let half = 0.5 * h;
        let trig = EulerTrig::new(&EulerZyx::new(x[3], x[4], x[5]));
        let k1 = self.derivative_with_trig(t, x, &trig)?;
        let x2 = axpy(x, &k1, half);
        let k2 = self.derivative_with_trig(t + half, &x2, &Self::stage_trig(&trig, x, &x2))?;
        let x3 = axpy(x, &k2, half);
        let k3 = self.derivative_with_trig(t + half, &x3, &Self::stage_trig(&trig, x, &x3))?;
        let x4 = axpy(x, &k3, h);
        let k4 = self.derivative_with_trig(t + h, &x4, &Self::stage_trig(&trig, x, &x4))?;
        Ok(rk4_combine(x, &k1, &k2, &k3, &k4, h))
    }
}

#[inline]
fn concat12(a: &Vector6<f64>, b: &Vector6<f64>) -> EulerStateVector {
    let mut x = EulerStateVector::zeros();
    x.fixed_rows_mut::<6>(0).copy_from(a);
    x.fixed_rows_mut::<6>(6).copy_from(b);
    x
}

/// The vehicle under a constant body wrench, quaternion state.
#[derive(Debug, Clone, Copy)]
pub struct QuatDynamics<'a> {
    /// The vehicle.
    pub vehicle: &'a Vehicle,
    /// τ, held over the step.
    pub tau: BodyWrench,
    /// Current seen over the step.
    pub current: Option<CurrentSample>,
}

impl OdeSystem<13> for QuatDynamics<'_> {
    type Error = DynamicsError;
    /// [ṗ; q̇; ν̇] = [R(q)ν₁; ½ q ⊗ (0, ω); M⁻¹(τ − C(ν)ν − D(ν)ν − g)].
    /// R(q) is evaluated without renormalising q inside the stages; the step
    /// renormalises afterwards ([`OdeSystem::project`]).
    #[inline(always)]
    fn derivative(&self, _t: f64, x: &QuatStateVector) -> Result<QuatStateVector, DynamicsError> {
        let att = AttitudeQuat::from_quaternion_unchecked(Quaternion::new(x[3], x[4], x[5], x[6]));
        let r = att.rotation_ned_from_body();
        let nu = BodyVelocity(x.fixed_rows::<6>(7).into_owned());
        let v1 = Vector3::new(nu.0[0], nu.0[1], nu.0[2]);
        let w = Vec3::<Body>::new(nu.0[3], nu.0[4], nu.0[5]);
        let p_dot = r.matrix() * v1;
        let q_dot = att.rate(&w);
        let nu_dot = self
            .vehicle
            .acceleration(&nu, &r, &self.tau, self.current.as_ref());
        let mut d = QuatStateVector::zeros();
        d.fixed_rows_mut::<3>(0).copy_from(&p_dot);
        d[3] = q_dot.w;
        d[4] = q_dot.i;
        d[5] = q_dot.j;
        d[6] = q_dot.k;
        d.fixed_rows_mut::<6>(7).copy_from(&nu_dot);
        Ok(d)
    }

    fn project(&self, x: &mut QuatStateVector) {
        renormalize_quat_in_state(x);
    }
}

/// Renormalises the quaternion entries 3..7 of a quaternion state vector.
#[inline]
pub fn renormalize_quat_in_state(x: &mut QuatStateVector) {
    let n = (x[3] * x[3] + x[4] * x[4] + x[5] * x[5] + x[6] * x[6]).sqrt();
    if n > 0.0 && n.is_finite() {
        for i in 3..7 {
            x[i] /= n;
        }
    }
}
