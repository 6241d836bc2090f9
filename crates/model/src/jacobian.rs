//! The kinematic Jacobian J(η) = diag(R(Θ), T(Θ)) (paper Eq. 5–6, Fossen
//! 2021 Eq. 2.53): body velocities to pose rates and back, and generalised
//! forces between the body and the NED frame.

use nalgebra::{Matrix3, Matrix6};

use crate::frames::{
    Body, BodyVelocity, BodyWrench, EulerSingularity, EulerTrig, EulerZyx, Ned,
    NedGeneralizedForce, NedPoseRate, Rotation, rotation_from_trig, stack, t_from_trig,
    t_inv_from_trig,
};

/// The kinematic Jacobian J(η) = diag(R(Θ), T(Θ)) of Fossen 2021 Eq. 2.53,
/// with η̇ = J(η) ν (paper Eq. 5–6 and the `J(η)` of Eq. 15–16).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobian {
    // Private: the three blocks belong to one attitude (T⁻¹ is T's
    // inverse); only the constructors build them together.
    /// R(Θ), body → NED.
    ned_from_body: Rotation<Ned, Body>,
    /// T(Θ), body rates → Euler-angle rates.
    euler_rate_from_body_rate: Matrix3<f64>,
    /// T(Θ)⁻¹, Euler-angle rates → body rates (closed form, Fossen Eq. 2.42).
    body_rate_from_euler_rate: Matrix3<f64>,
}

impl Jacobian {
    /// R(Θ), body → NED (paper Eq. 4; Fossen Eq. 2.18).
    #[inline(always)]
    pub fn ned_from_body(&self) -> &Rotation<Ned, Body> {
        &self.ned_from_body
    }

    /// T(Θ), body rates → Euler-angle rates (paper Eq. 6; Fossen Eq. 2.41).
    #[inline(always)]
    pub fn euler_rate_from_body_rate(&self) -> &Matrix3<f64> {
        &self.euler_rate_from_body_rate
    }

    /// T(Θ)⁻¹, Euler-angle rates → body rates (Fossen Eq. 2.42).
    #[inline(always)]
    pub fn body_rate_from_euler_rate(&self) -> &Matrix3<f64> {
        &self.body_rate_from_euler_rate
    }

    /// J(η) at the pose's attitude; fails near θ = ±90° (see
    /// [`crate::frames::euler_rate_from_body_rate`]).
    #[inline]
    pub fn new(att: &EulerZyx) -> Result<Self, EulerSingularity> {
        let trig = EulerTrig::new(att);
        Ok(Self {
            ned_from_body: rotation_from_trig(&trig),
            euler_rate_from_body_rate: t_from_trig(&trig, att.pitch_rad)?,
            body_rate_from_euler_rate: t_inv_from_trig(&trig),
        })
    }

    /// J(η) from the rotation matrix itself (for example R(q) of a
    /// quaternion): R is used as given and T(Θ), T(Θ)⁻¹ come from
    /// [`EulerTrig::from_rotation`], so no trigonometric function is called.
    /// Equal to [`Jacobian::new`] of R's Euler angles to a few ulps; fails
    /// near θ = ±90° in the same way.
    #[inline]
    pub fn from_rotation(ned_from_body: &Rotation<Ned, Body>) -> Result<Self, EulerSingularity> {
        let trig = EulerTrig::from_rotation(ned_from_body);
        // The pitch angle itself is needed only for the error message.
        let t = t_from_trig(&trig, f64::NAN).map_err(|e| EulerSingularity {
            pitch_rad: (-ned_from_body.matrix()[(2, 0)]).clamp(-1.0, 1.0).asin(),
            ..e
        })?;
        Ok(Self {
            ned_from_body: *ned_from_body,
            euler_rate_from_body_rate: t,
            body_rate_from_euler_rate: t_inv_from_trig(&trig),
        })
    }

    /// η̇ = J(η) ν.
    #[inline]
    pub fn pose_rate(&self, nu: &BodyVelocity) -> NedPoseRate {
        let lin = self.ned_from_body.matrix() * nu.0.fixed_rows::<3>(0);
        let ang = self.euler_rate_from_body_rate * nu.0.fixed_rows::<3>(3);
        NedPoseRate(stack(&lin, &ang))
    }

    /// ν = J(η)⁻¹ η̇, with J⁻¹ = diag(Rᵀ, T⁻¹).
    pub fn body_velocity(&self, eta_dot: &NedPoseRate) -> BodyVelocity {
        let lin = self.ned_from_body.matrix().transpose() * eta_dot.0.fixed_rows::<3>(0);
        let ang = self.body_rate_from_euler_rate * eta_dot.0.fixed_rows::<3>(3);
        BodyVelocity(stack(&lin, &ang))
    }

    /// τ = J(η)ᵀ τ_η: maps an earth-frame generalised force to the body
    /// wrench (paper Eq. 16). Power is preserved: τᵀν = τ_ηᵀ η̇.
    #[inline]
    pub fn body_wrench(&self, tau_eta: &NedGeneralizedForce) -> BodyWrench {
        let f = self.ned_from_body.matrix().transpose() * tau_eta.0.fixed_rows::<3>(0);
        let m = self.euler_rate_from_body_rate.transpose() * tau_eta.0.fixed_rows::<3>(3);
        BodyWrench(stack(&f, &m))
    }

    /// The full 6×6 matrix diag(R, T).
    pub fn matrix(&self) -> Matrix6<f64> {
        let mut j = Matrix6::zeros();
        j.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(self.ned_from_body.matrix());
        j.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.euler_rate_from_body_rate);
        j
    }
}
