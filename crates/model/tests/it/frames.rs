//! Kinematics: R(Θ), T(Θ), J(η), quaternions (paper Eq. 3–6; Fossen 2021 §2.2).

use crate::common::{arb_euler, arb_nu, hm_auv};
use approx::assert_relative_eq;
use hmauv_model::step_time;
use hmauv_model::{
    AttitudeQuat, BodyVelocity, BodyWrench, EulerDynamics, EulerState, EulerZyx, FixedStep,
    Jacobian, NedGeneralizedForce, NedPose, QuatDynamics, QuatState, Vec3,
};
use hmauv_model::{
    PITCH_SINGULARITY_MARGIN_RAD, body_rate_from_euler_rate, euler_rate_from_body_rate,
    rotation_ned_from_body, wrap_angle,
};
use nalgebra::{Matrix3, Vector6};
use proptest::prelude::*;

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// RᵀR = I and det R = 1. Nine products of unit-bounded terms: rounding
    /// of a few ulps, so 1e-14.
    #[test]
    fn prop_rotation_orthonormal(att in arb_euler()) {
        let r = *rotation_ned_from_body(&att).matrix();
        assert_relative_eq!(r.transpose() * r, Matrix3::identity(), epsilon = 1e-14);
        assert_relative_eq!(r.determinant(), 1.0, epsilon = 1e-14);
    }

    /// R is R_z(ψ)R_y(θ)R_x(φ) of paper Eq. 3, built here from the three
    /// elementary matrices as printed (independent of the expanded Eq. 4).
    #[test]
    fn val_rotation_is_product_of_eq3(att in arb_euler()) {
        let (sf, cf) = att.roll_rad.sin_cos();
        let (st, ct) = att.pitch_rad.sin_cos();
        let (sp, cp) = att.yaw_rad.sin_cos();
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cf, -sf, 0.0, sf, cf);
        let ry = Matrix3::new(ct, 0.0, st, 0.0, 1.0, 0.0, -st, 0.0, ct);
        let rz = Matrix3::new(cp, -sp, 0.0, sp, cp, 0.0, 0.0, 0.0, 1.0);
        assert_relative_eq!(*rotation_ned_from_body(&att).matrix(), rz * ry * rx, epsilon = 1e-14);
    }

    /// T·T⁻¹ = I away from the singularity. |θ| ≤ 80° so ‖T‖ ≤ 1/cos 80° ≈ 6;
    /// rounding ~6 ulps: 1e-13.
    #[test]
    fn prop_t_times_t_inverse(att in arb_euler()) {
        let t = euler_rate_from_body_rate(&att).unwrap();
        assert_relative_eq!(t * body_rate_from_euler_rate(&att), Matrix3::identity(), epsilon = 1e-13);
    }

    /// J(η)⁻¹J(η)ν = ν and power is preserved by Jᵀ: τᵀν = τ_ηᵀ η̇ (the
    /// reason paper Eq. 16 maps the PID output with Jᵀ). 1e-12 relative.
    #[test]
    fn prop_jacobian_inverse_and_power(att in arb_euler(), nu in arb_nu(), f in prop::array::uniform6(-10.0..10.0_f64)) {
        let j = Jacobian::new(&att).unwrap();
        let nu = BodyVelocity(nu);
        let eta_dot = j.pose_rate(&nu);
        assert_relative_eq!(j.body_velocity(&eta_dot).0, nu.0, epsilon = 1e-12);
        assert_relative_eq!(j.matrix() * nu.0, eta_dot.0, epsilon = 1e-12);
        let tau_eta = NedGeneralizedForce(Vector6::from_column_slice(&f));
        let tau = j.body_wrench(&tau_eta);
        assert_relative_eq!(tau.0.dot(&nu.0), tau_eta.0.dot(&eta_dot.0), epsilon = 1e-11);
    }

    /// Euler → quaternion → Euler is the identity for |θ| < 90° (atan2/asin
    /// branches), and R(q) = R(Θ). 1e-12: asin near θ = 80° amplifies
    /// rounding by 1/cos θ ≈ 6.
    #[test]
    fn prop_quaternion_euler_round_trip(att in arb_euler()) {
        let q = AttitudeQuat::from_euler(&att);
        assert_relative_eq!(q.quaternion().norm(), 1.0, epsilon = 1e-15);
        let back = q.to_euler();
        assert_relative_eq!(wrap_angle(back.roll_rad - att.roll_rad), 0.0, epsilon = 1e-12);
        assert_relative_eq!(back.pitch_rad, att.pitch_rad, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(back.yaw_rad - att.yaw_rad), 0.0, epsilon = 1e-12);
        assert_relative_eq!(q.rotation_ned_from_body().matrix(), rotation_ned_from_body(&att).matrix(), epsilon = 1e-14);
        let down = q.down_in_body();
        assert_relative_eq!(down.xyz, rotation_ned_from_body(&att).matrix().row(2).transpose(), epsilon = 1e-14);
    }

    /// Against an independent reference: nalgebra's own zyx Euler
    /// conversion (same convention, R = R_z R_y R_x), q up to sign.
    #[test]
    fn val_quaternion_matches_nalgebra(att in arb_euler()) {
        let ours = *AttitudeQuat::from_euler(&att).quaternion();
        let theirs = *nalgebra::UnitQuaternion::from_euler_angles(att.roll_rad, att.pitch_rad, att.yaw_rad).quaternion();
        let s = if ours.dot(&theirs) < 0.0 { -1.0 } else { 1.0 };
        assert_relative_eq!(ours.coords * s, theirs.coords, epsilon = 1e-14);
    }

    /// Wrapping lands in (−π, π] and changes the angle by a multiple of 2π.
    #[test]
    fn prop_wrap_angle(a in -100.0..100.0_f64) {
        let w = wrap_angle(a);
        prop_assert!(w > -std::f64::consts::PI && w <= std::f64::consts::PI);
        let turns = (a - w) / std::f64::consts::TAU;
        assert_relative_eq!(turns, turns.round(), epsilon = 1e-12);
    }
}

/// T(Θ) refuses θ within the documented margin of ±90° (and NaN), instead of
/// returning inf or NaN; just outside the margin it is finite.
#[test]
fn val_t_singularity_is_an_error() {
    let half_pi = std::f64::consts::FRAC_PI_2;
    for pitch in [
        half_pi,
        -half_pi,
        half_pi - 0.5 * PITCH_SINGULARITY_MARGIN_RAD,
        f64::NAN,
    ] {
        let e = euler_rate_from_body_rate(&EulerZyx::new(0.1, pitch, 0.2));
        assert!(e.is_err(), "pitch {pitch} accepted");
    }
    let ok = euler_rate_from_body_rate(&EulerZyx::new(
        0.1,
        half_pi - 2.0 * PITCH_SINGULARITY_MARGIN_RAD,
        0.2,
    ))
    .unwrap();
    assert!(ok.iter().all(|x| x.is_finite()));
    let msg = Jacobian::new(&EulerZyx::new(0.0, half_pi, 0.0))
        .unwrap_err()
        .to_string();
    // The model names the pitch and the margin; what to do about it is said
    // by the layer that knows where the angles come from (the attitude
    // state or a controller).
    assert!(msg.contains("pitch") && msg.contains("±90°"), "{msg}");
}

/// J(η)ν agrees with the finite difference of η along a simulated
/// trajectory (centred, h = 1 ms, so O(h²) ≈ 1e-6 of the η̈ scale; 1e-5).
#[test]
fn val_jacobian_matches_finite_difference_of_eta() {
    let v = hm_auv();
    let tau = BodyWrench(Vector6::new(5.0, 2.0, -3.0, 0.3, 0.5, -0.4));
    let sys = EulerDynamics {
        vehicle: &v,
        tau,
        current: None,
    };
    let h = 1e-3;
    let x0 = EulerState {
        eta: NedPose::new(Vec3::new(1.0, 2.0, 3.0), EulerZyx::new(0.3, -0.4, 1.0)),
        nu: BodyVelocity(Vector6::new(0.5, -0.2, 0.1, 0.4, -0.3, 0.2)),
    }
    .to_vector();
    let mut xs = vec![x0];
    for k in 0..2000 {
        xs.push(
            FixedStep::Rk4
                .step(&sys, step_time(0.0, h, k), h, xs.last().unwrap())
                .unwrap(),
        );
    }
    for k in (1..1999).step_by(97) {
        let s = EulerState::from_vector(&xs[k]);
        let j = Jacobian::new(&s.eta.attitude()).unwrap();
        let analytic = j.pose_rate(&s.nu).0;
        let fd = (xs[k + 1].fixed_rows::<6>(0) - xs[k - 1].fixed_rows::<6>(0)) / (2.0 * h);
        assert_relative_eq!(analytic, fd.into_owned(), epsilon = 1e-5);
    }
}

/// The Euler-angle and quaternion states integrate the same motion: 5 s of
/// RK4 at 1 ms under a constant wrench, |θ| well below 90°. Both schemes are
/// O(h⁴) accurate with different truncation errors: agreement to 1e-8.
#[test]
fn val_euler_and_quaternion_states_agree() {
    let v = hm_auv();
    let tau = BodyWrench(Vector6::new(4.0, 1.0, -2.0, 0.05, 0.2, -0.1));
    let e0 = EulerState {
        eta: NedPose::new(Vec3::zeros(), EulerZyx::new(0.2, 0.1, -0.3)),
        nu: BodyVelocity(Vector6::new(0.3, 0.0, 0.1, 0.1, 0.05, 0.0)),
    };
    let h = 1e-3;
    let xe = FixedStep::Rk4
        .integrate(
            &EulerDynamics {
                vehicle: &v,
                tau,
                current: None,
            },
            0.0,
            h,
            5000,
            &e0.to_vector(),
        )
        .unwrap();
    let xq = FixedStep::Rk4
        .integrate(
            &QuatDynamics {
                vehicle: &v,
                tau,
                current: None,
            },
            0.0,
            h,
            5000,
            &QuatState::from_euler(&e0).to_vector(),
        )
        .unwrap();
    let se = EulerState::from_vector(&xe);
    let sq = QuatState::from_vector(&xq).to_euler();
    assert!(se.eta.0[4].abs() < 1.2, "stays clear of the singularity");
    assert_relative_eq!(
        se.eta.0.fixed_rows::<3>(0),
        sq.eta.0.fixed_rows::<3>(0),
        epsilon = 1e-8
    );
    for i in 3..6 {
        assert_relative_eq!(wrap_angle(se.eta.0[i] - sq.eta.0[i]), 0.0, epsilon = 1e-8);
    }
    assert_relative_eq!(se.nu.0, sq.nu.0, epsilon = 1e-8);
}

/// At the Euler singularity J(η) is refused with the pitch that caused it,
/// signed: nose up (θ = +90°) reports +π/2 (an error that dropped the
/// minus of θ = asin(−R₃₁) reports −π/2).
#[test]
fn val_jacobian_singularity_reports_the_signed_pitch() {
    for pitch in [std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2] {
        let r = hmauv_model::rotation_ned_from_body(&hmauv_model::EulerZyx::new(0.2, pitch, -0.4));
        let e = hmauv_model::Jacobian::from_rotation(&r).expect_err("singular");
        assert!(
            (e.pitch_rad - pitch).abs() < 1e-6,
            "{} for {pitch}",
            e.pitch_rad
        );
    }
}
