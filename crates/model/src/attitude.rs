//! Unit-quaternion attitude (Fossen 2021, §2.2.2).
//!
//! The quaternion q = (η, ε₁, ε₂, ε₃) (scalar first; nalgebra stores it as
//! `w, i, j, k`) represents `ned_from_body`. It has no singularity, so it is
//! the attitude state for motions through θ = ±90°.

use nalgebra::{Matrix3, Quaternion, Vector3};

use crate::frames::{Body, EulerSingularity, EulerZyx, Ned, Rotation, Vec3};
use crate::jacobian::Jacobian;

/// Unit quaternion for the rotation body → NED.
///
/// The components are private: a value is built from Euler angles, by
/// normalising ([`AttitudeQuat::new_normalize`]), or — where the caller
/// holds a quaternion that is unit up to integration drift, as inside an
/// RK4 stage — with [`AttitudeQuat::from_quaternion_unchecked`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeQuat {
    /// Components, `w` scalar; ‖q‖ = 1 up to integration drift.
    q: Quaternion<f64>,
}

impl AttitudeQuat {
    /// Wraps a quaternion the caller guarantees to be of unit norm (up to
    /// integration drift, which [`AttitudeQuat::renormalize`] removes).
    #[inline(always)]
    pub const fn from_quaternion_unchecked(q: Quaternion<f64>) -> Self {
        Self { q }
    }

    /// q/‖q‖; `None` for a zero or non-finite quaternion.
    pub fn new_normalize(q: Quaternion<f64>) -> Option<Self> {
        let n = q.norm();
        (n.is_finite() && n > 0.0).then(|| Self { q: q / n })
    }

    /// The components (`w` scalar first).
    #[inline(always)]
    pub fn quaternion(&self) -> &Quaternion<f64> {
        &self.q
    }

    /// The identity attitude (body axes aligned with NED).
    pub fn identity() -> Self {
        Self {
            q: Quaternion::new(1.0, 0.0, 0.0, 0.0),
        }
    }

    /// From zyx Euler angles (Fossen 2021 Eq. 2.87 with half angles):
    ///
    /// ```text
    /// η  = cφ/2 cθ/2 cψ/2 + sφ/2 sθ/2 sψ/2
    /// ε₁ = sφ/2 cθ/2 cψ/2 − cφ/2 sθ/2 sψ/2
    /// ε₂ = cφ/2 sθ/2 cψ/2 + sφ/2 cθ/2 sψ/2
    /// ε₃ = cφ/2 cθ/2 sψ/2 − sφ/2 sθ/2 cψ/2
    /// ```
    pub fn from_euler(att: &EulerZyx) -> Self {
        let (sr, cr) = (0.5 * att.roll_rad).sin_cos();
        let (sp, cp) = (0.5 * att.pitch_rad).sin_cos();
        let (sy, cy) = (0.5 * att.yaw_rad).sin_cos();
        let w = cr * cp * cy + sr * sp * sy;
        let x = sr * cp * cy - cr * sp * sy;
        let y = cr * sp * cy + sr * cp * sy;
        let z = cr * cp * sy - sr * sp * cy;
        Self {
            q: Quaternion::new(w, x, y, z),
        }
    }

    /// R(q) = I₃ + 2η S(ε) + 2 S(ε)² (Fossen 2021 Eq. 2.72), written out;
    /// assumes ‖q‖ = 1.
    #[inline]
    pub fn rotation_ned_from_body(&self) -> Rotation<Ned, Body> {
        let (w, x, y, z) = (self.q.w, self.q.i, self.q.j, self.q.k);
        let (xx, yy, zz) = (x * x, y * y, z * z);
        let (xy, xz, yz) = (x * y, x * z, y * z);
        let (wx, wy, wz) = (w * x, w * y, w * z);
        Rotation::from_matrix_unchecked(Matrix3::new(
            1.0 - 2.0 * (yy + zz),
            2.0 * (xy - wz),
            2.0 * (xz + wy),
            2.0 * (xy + wz),
            1.0 - 2.0 * (xx + zz),
            2.0 * (yz - wx),
            2.0 * (xz - wy),
            2.0 * (yz + wx),
            1.0 - 2.0 * (xx + yy),
        ))
    }

    /// J(η) at this attitude from R(q) ([`Jacobian::from_rotation`]): no
    /// trigonometric call; fails near θ = ±90° like [`Jacobian::new`].
    #[inline]
    pub fn jacobian(&self) -> Result<Jacobian, EulerSingularity> {
        Jacobian::from_rotation(&self.rotation_ned_from_body())
    }

    /// The body-frame unit vector pointing down in NED, Rᵀ e_z = third row of
    /// R(q); what the restoring forces need, cheaper than the full R.
    #[inline]
    pub fn down_in_body(&self) -> Vec3<Body> {
        let (w, x, y, z) = (self.q.w, self.q.i, self.q.j, self.q.k);
        Vec3::new(
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        )
    }

    /// zyx Euler angles from R(q) (Fossen 2021 Eq. 2.78–2.80):
    /// φ = atan2(R₃₂, R₃₃), θ = −asin(R₃₁), ψ = atan2(R₂₁, R₁₁).
    /// R₃₁ is clamped to [−1, 1] so rounding near θ = ±90° gives ±90°, not NaN.
    pub fn to_euler(&self) -> EulerZyx {
        let r = *self.rotation_ned_from_body().matrix();
        EulerZyx::new(
            r[(2, 1)].atan2(r[(2, 2)]),
            -r[(2, 0)].clamp(-1.0, 1.0).asin(),
            r[(1, 0)].atan2(r[(0, 0)]),
        )
    }

    /// q̇ = ½ q ⊗ (0, ω), ω the body angular rate (Fossen 2021 Eq. 2.93,
    /// T_q(q) ω written as a quaternion product).
    #[inline]
    pub fn rate(&self, omega_body_rad_s: &Vec3<Body>) -> Quaternion<f64> {
        let o: &Vector3<f64> = &omega_body_rad_s.xyz;
        let (w, x, y, z) = (self.q.w, self.q.i, self.q.j, self.q.k);
        Quaternion::new(
            0.5 * (-x * o[0] - y * o[1] - z * o[2]),
            0.5 * (w * o[0] + y * o[2] - z * o[1]),
            0.5 * (w * o[1] + z * o[0] - x * o[2]),
            0.5 * (w * o[2] + x * o[1] - y * o[0]),
        )
    }

    /// Rescales to ‖q‖ = 1 (the usual remedy for integration drift, Fossen
    /// 2021 §2.2.2). A zero or non-finite quaternion is left as it is; the
    /// runner's divergence check reports it.
    #[inline]
    pub fn renormalize(&mut self) {
        let n = self.q.norm();
        if n > 0.0 && n.is_finite() {
            self.q /= n;
        }
    }
}
