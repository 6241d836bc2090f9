//! Kinematic terms the model-based controllers share: J̇(η,ν)ν and the
//! derivatives of T(Θ) and T(Θ)⁻¹. The kinetic terms n(ν, η) come from the
//! model itself ([`hmauv_model::Vehicle::forcing`]).

use hmauv_model::EulerTrig;
use hmauv_model::{Body, BodyVelocity, Ned, Rotation};
use nalgebra::{Matrix3, Vector3, Vector6};

/// Ṫ(Θ, Θ̇), the time derivative of T(Θ) (Fossen 2021 Eq. 2.41) along Θ̇,
/// entry by entry (t_θ = tan θ, valid for cos θ ≠ 0):
///
/// ```text
/// Ṫ₁₂ = φ̇ cφ tθ + θ̇ sφ / cθ²        Ṫ₁₃ = −φ̇ sφ tθ + θ̇ cφ / cθ²
/// Ṫ₂₂ = −φ̇ sφ                       Ṫ₂₃ = −φ̇ cφ
/// Ṫ₃₂ = φ̇ cφ / cθ + θ̇ sφ sθ / cθ²    Ṫ₃₃ = −φ̇ sφ / cθ + θ̇ cφ sθ / cθ²
/// ```
///
/// (first column zero). The caller guarantees cos θ ≠ 0 (it holds a valid
/// T(Θ) from [`hmauv_model::Jacobian::new`]).
#[inline]
pub fn t_dot(trig: &EulerTrig, phi_dot: f64, theta_dot: f64) -> Matrix3<f64> {
    let ((sphi, cphi), (sth, cth)) = (trig.roll(), trig.pitch());
    let tth = sth / cth;
    let c2 = cth * cth;
    Matrix3::new(
        0.0,
        phi_dot * cphi * tth + theta_dot * sphi / c2,
        -phi_dot * sphi * tth + theta_dot * cphi / c2,
        0.0,
        -phi_dot * sphi,
        -phi_dot * cphi,
        0.0,
        phi_dot * cphi / cth + theta_dot * sphi * sth / c2,
        -phi_dot * sphi / cth + theta_dot * cphi * sth / c2,
    )
}

/// d/dt T(Θ)⁻¹ along Θ̇ (Fossen 2021 Eq. 2.42 differentiated), defined
/// everywhere:
///
/// ```text
///            ⎡0     0          −cθ θ̇                 ⎤
/// d/dt T⁻¹ = ⎢0  −sφ φ̇    −sθ sφ θ̇ + cθ cφ φ̇        ⎥
///            ⎣0  −cφ φ̇    −sθ cφ θ̇ − cθ sφ φ̇        ⎦
/// ```
#[inline]
pub fn t_inv_dot(trig: &EulerTrig, phi_dot: f64, theta_dot: f64) -> Matrix3<f64> {
    let ((sphi, cphi), (sth, cth)) = (trig.roll(), trig.pitch());
    Matrix3::new(
        0.0,
        0.0,
        -cth * theta_dot,
        0.0,
        -sphi * phi_dot,
        -sth * sphi * theta_dot + cth * cphi * phi_dot,
        0.0,
        -cphi * phi_dot,
        -sth * cphi * theta_dot - cth * sphi * phi_dot,
    )
}

/// J̇(η, ν)ν, the velocity-dependent part of η̈ = J(η)ν̇ + J̇(η,ν)ν
/// (differentiating η̇ = J(η)ν, paper Eq. 5–6):
///
/// ```text
/// linear:  d/dt R = R S(ω)        ⇒ J̇₁ν₁ = R (ω × ν₁)
/// angular: Θ̇ = T(Θ) ω             ⇒ J̇₂ω  = Ṫ(Θ, Θ̇) ω,  Θ̇ = T(Θ) ω
/// ```
///
/// with Ṫ from [`t_dot`]. `t_matrix` is T(Θ) at the same attitude.
#[inline]
pub fn j_dot_nu(
    trig: &EulerTrig,
    ned_from_body: &Rotation<Ned, Body>,
    t_matrix: &Matrix3<f64>,
    nu: &BodyVelocity,
) -> Vector6<f64> {
    let v1 = Vector3::new(nu.0[0], nu.0[1], nu.0[2]);
    let w = Vector3::new(nu.0[3], nu.0[4], nu.0[5]);
    let lin = ned_from_body.matrix() * w.cross(&v1);
    let theta_dot = t_matrix * w;
    let ang = t_dot(trig, theta_dot[0], theta_dot[1]) * w;
    Vector6::new(lin[0], lin[1], lin[2], ang[0], ang[1], ang[2])
}

/// The body motion a reference asks for, defined at every attitude (no
/// Euler singularity: only T⁻¹(Θ_d) is used, Fossen 2021 Eq. 2.42):
///
/// ```text
/// ν₁ = Rᵀ ṗ_d,                ν̇₁ = −ω × ν₁ + Rᵀ p̈_d
/// ω  = T⁻¹(Θ_d) Θ̇_d,          ω̇  = T⁻¹(Θ_d) Θ̈_d + (d/dt T⁻¹) Θ̇_d
/// ```
///
/// with R = R(Θ_d) (d/dt Rᵀ = −S(ω) Rᵀ). Returns (ν_d, ν̇_d), body frame.
pub fn reference_body_motion(
    reference: &crate::interface::Reference,
) -> (BodyVelocity, Vector6<f64>) {
    let att = reference.eta_d.attitude();
    let trig = EulerTrig::new(&att);
    let r = *hmauv_model::rotation_from_trig(&trig).matrix();
    let t_inv = hmauv_model::t_inv_from_trig(&trig);
    let v3 = |v: &Vector6<f64>, k: usize| Vector3::new(v[k], v[k + 1], v[k + 2]);
    let (rate, accel) = (&reference.eta_d_dot.0, &reference.eta_d_ddot.0);
    let theta_dot = v3(rate, 3);
    let w = t_inv * theta_dot;
    let w_dot = t_inv * v3(accel, 3) + t_inv_dot(&trig, theta_dot[0], theta_dot[1]) * theta_dot;
    let v1 = r.transpose() * v3(rate, 0);
    let v1_dot = -w.cross(&v1) + r.transpose() * v3(accel, 0);
    (
        BodyVelocity(Vector6::new(v1[0], v1[1], v1[2], w[0], w[1], w[2])),
        Vector6::new(
            v1_dot[0], v1_dot[1], v1_dot[2], w_dot[0], w_dot[1], w_dot[2],
        ),
    )
}

#[cfg(test)]
// Tests index several parallel arrays per DOF.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use hmauv_model::{EulerZyx, Jacobian, NedPose, Vec3};
    use hmauv_model::{body_rate_from_euler_rate, euler_rate_from_body_rate};

    #[test]
    fn val_j_dot_nu_matches_central_difference() {
        // Along the flow η̇ = J(η)ν at constant ν, d/dt (J(η)ν) = J̇(η,ν)ν;
        // compare with a central difference of J(η(t))ν over ±h.
        let att = EulerZyx::new(0.4, -0.7, 2.1);
        let eta = NedPose::new(Vec3::new(1.0, -2.0, 3.0), att);
        let nu = BodyVelocity(Vector6::new(0.8, -0.3, 0.5, 0.6, -0.9, 0.4));
        let j = Jacobian::new(&att).unwrap();
        let eta_dot = j.pose_rate(&nu).0;
        let trig = EulerTrig::new(&att);
        let got = j_dot_nu(&trig, j.ned_from_body(), j.euler_rate_from_body_rate(), &nu);
        let h = 1e-5;
        let at = |s: f64| {
            let e = eta.0 + eta_dot * s;
            let js = Jacobian::new(&EulerZyx::new(e[3], e[4], e[5])).unwrap();
            js.pose_rate(&nu).0
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        // Central difference: truncation O(h²·|J⃛|) ≈ 1e-10, rounding
        // O(ε/h) ≈ 1e-11; 1e-8 leaves margin.
        for i in 0..6 {
            assert!(
                (got[i] - fd[i]).abs() < 1e-8,
                "{i}: {} vs {}",
                got[i],
                fd[i]
            );
        }
    }

    #[test]
    fn val_t_inv_dot_matches_central_difference() {
        let att = EulerZyx::new(-1.1, 1.3, 0.2);
        let rate = Vector3::new(0.7, -0.4, 1.5);
        let trig = EulerTrig::new(&att);
        let got = t_inv_dot(&trig, rate[0], rate[1]);
        let h = 1e-6;
        let at = |s: f64| {
            body_rate_from_euler_rate(&EulerZyx::new(
                att.roll_rad + rate[0] * s,
                att.pitch_rad + rate[1] * s,
                att.yaw_rad + rate[2] * s,
            ))
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        // Same error budget as above.
        assert!((got - fd).abs().max() < 1e-8);
        // And Ṫ against T⁻¹'s derivative: d/dt (T T⁻¹) = 0 ⇒ Ṫ = −T (d/dt T⁻¹) T.
        let t = euler_rate_from_body_rate(&att).unwrap();
        let want = -t * got * t;
        let td = t_dot(&trig, rate[0], rate[1]);
        for (a, b) in td.iter().zip(want.iter()) {
            assert_relative_eq!(*a, *b, epsilon = 1e-10, max_relative = 1e-10);
        }
    }
}
