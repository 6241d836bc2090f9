//! The optimised evaluations of the hot path equal the straightforward ones
//!: trigonometry shifted by the addition theorems or read off a
//! rotation matrix, J(η) from R, ν̇ without forming C(ν) and D(ν), and the
//! Euler-angle RK4 step that evaluates sin/cos once.

use crate::common::{arb_euler, arb_nu, arb_params};
use approx::assert_relative_eq;
use hmauv_model::rk4_step_classical;
use hmauv_model::{
    AttitudeQuat, BodyVelocity, BodyWrench, CoriolisModel, CurrentSample, EulerDynamics,
    EulerState, EulerZyx, Evaluation, Jacobian, NedPose, OdeSystem, Vec3, Vehicle,
};
use hmauv_model::{EulerTrig, SERIES_MAX_RAD, SHIFT_MAX_RAD, rotation_from_trig, sin_cos_series};
use hmauv_model::{c_rb_as_published_eq10, coriolis_matrix};
use nalgebra::Vector6;
use proptest::prelude::*;

fn trig_values(t: &EulerTrig) -> [f64; 6] {
    [
        t.roll().0,
        t.roll().1,
        t.pitch().0,
        t.pitch().1,
        t.yaw().0,
        t.yaw().1,
    ]
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// sin/cos of a + δ from those of a (addition theorems, truncated
    /// series) equal the direct evaluation at the same angle: the series
    /// error is below 1e-20 and each value takes two products and a sum of
    /// values ≤ 1, so 4 ulps of 1 (8.9e-16) bound the difference. The
    /// shifted angle is formed first and δ taken back from it, so both sides
    /// see exactly the same angle.
    #[test]
    fn prop_shifted_trig_matches_direct(
        a in arb_euler(),
        d in prop::array::uniform3(-SHIFT_MAX_RAD..SHIFT_MAX_RAD),
    ) {
        let b = EulerZyx::new(a.roll_rad + d[0], a.pitch_rad + d[1], a.yaw_rad + d[2]);
        let delta = [b.roll_rad - a.roll_rad, b.pitch_rad - a.pitch_rad, b.yaw_rad - a.yaw_rad];
        let shifted = EulerTrig::new(&a).shifted(delta).expect("within the bound");
        let direct = EulerTrig::new(&b);
        for (s, t) in trig_values(&shifted).iter().zip(trig_values(&direct)) {
            prop_assert!((s - t).abs() <= 4.0 * f64::EPSILON, "{s} vs {t}");
        }
    }

    /// The series (sin δ, cos δ) for |δ| ≤ 2⁻² equals `sin_cos`: its
    /// truncation is below 2.4e-18 and its Horner products of values ≤ 1
    /// round to a few ulps of 1, so 4 ulps (8.9e-16) bound the difference.
    /// A wrong or missing term through sin's δ¹¹ (≥ 6e-15 at |δ| = 2⁻²)
    /// fails it; cos's δ¹² term (1.2e-16 there) is below what it resolves.
    #[test]
    fn prop_series_sin_cos_matches_direct(d in -SERIES_MAX_RAD..=SERIES_MAX_RAD) {
        let (s, c) = sin_cos_series(d).expect("within the bound");
        let (sd, cd) = d.sin_cos();
        prop_assert!((s - sd).abs() <= 4.0 * f64::EPSILON, "sin {d}: {s} vs {sd}");
        prop_assert!((c - cd).abs() <= 4.0 * f64::EPSILON, "cos {d}: {c} vs {cd}");
    }

    /// Turned by any δ (series within 2⁻², `sin_cos` beyond), the
    /// trigonometry equals the direct evaluation at the turned angle to
    /// 4 ulps of 1, as for [`EulerTrig::shifted`] (the same two products
    /// and a sum per value).
    #[test]
    fn prop_turned_trig_matches_direct(
        a in arb_euler(),
        d in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let b = EulerZyx::new(a.roll_rad + d[0], a.pitch_rad + d[1], a.yaw_rad + d[2]);
        let delta = [b.roll_rad - a.roll_rad, b.pitch_rad - a.pitch_rad, b.yaw_rad - a.yaw_rad];
        let turned = EulerTrig::new(&a).turned(delta);
        let direct = EulerTrig::new(&b);
        for (s, t) in trig_values(&turned).iter().zip(trig_values(&direct)) {
            prop_assert!((s - t).abs() <= 4.0 * f64::EPSILON, "{s} vs {t}");
        }
    }

    /// The sines and cosines read off R(Θ) equal the direct ones for
    /// |θ| ≤ 80°: each is an entry of R (≤ 2 ulps from its products) divided
    /// by cos θ computed as a root of a sum of squares (≤ 2 ulps relative), so
    /// 1e-15 absolute covers it with room.
    #[test]
    fn prop_trig_from_rotation_matches_direct(a in arb_euler()) {
        let direct = EulerTrig::new(&a);
        let read = EulerTrig::from_rotation(&rotation_from_trig(&direct));
        for (s, t) in trig_values(&read).iter().zip(trig_values(&direct)) {
            prop_assert!((s - t).abs() <= 1e-15, "{s} vs {t}");
        }
    }

    /// J(η) from R(q) of the quaternion (what the controllers use) equals
    /// J(η) from sin/cos of the angles. R(q) and R(Θ) agree to a few ulps;
    /// T(Θ) holds 1/cos θ ≤ 5.8 at |θ| ≤ 80°, which scales those ulps, so
    /// 1e-14 relative to the entries' magnitude.
    #[test]
    fn prop_jacobian_from_quaternion_matches_euler(a in arb_euler()) {
        let from_q = AttitudeQuat::from_euler(&a).jacobian().unwrap();
        let from_angles = Jacobian::new(&a).unwrap();
        assert_relative_eq!(from_q.matrix(), from_angles.matrix(), epsilon = 1e-14 * from_angles.matrix().abs().max());
        assert_relative_eq!(from_q.body_rate_from_euler_rate(), from_angles.body_rate_from_euler_rate(), epsilon = 1e-14);
    }

    /// ν̇ on the fast path equals the textbook evaluation (C_RB, C_A, D
    /// formed as matrices, dense products) for random vehicles with full
    /// inertia tensors, with and without a current, for both C_RB models.
    /// The two evaluate the same terms in another summation order, so the
    /// right-hand sides differ by a few ulps of the largest term, and ν̇ by
    /// at most six times ‖M⁻¹‖_max that: the bound is
    /// 6‖M⁻¹‖_max · S · 1e-12 with S the sum of the terms' largest
    /// components (|τ|, |C_RB(ν)ν|, |C_A(ν_r)ν_r|, |D(ν_r)ν_r|, |g|,
    /// |M_A ν̇_c|, evaluated here from the model's own matrices), 1e-12 being
    /// ~4500 ε of headroom over "a few ulps".
    #[test]
    fn prop_fast_acceleration_matches_reference(
        p in arb_params(),
        nu in arb_nu(),
        tau in arb_nu(),
        att in arb_euler(),
        vc in prop::array::uniform3(-0.5..0.5_f64),
        with_current in any::<bool>(),
        printed in any::<bool>(),
    ) {
        let model = if printed { CoriolisModel::AsPublishedEq10 } else { CoriolisModel::SkewSymmetric };
        let fast = Vehicle::new(p, "<random>").unwrap().with_coriolis(model);
        let reference = fast.clone().with_evaluation(Evaluation::Reference);
        let r = hmauv_model::rotation_ned_from_body(&att);
        let current = CurrentSample {
            velocity_ned_m_s: Vec3::new(vc[0], vc[1], vc[2]),
            acceleration_ned_m_s2: Vec3::new(0.1 * vc[2], -0.1 * vc[0], 0.1 * vc[1]),
        };
        let cur = with_current.then_some(&current);
        let (nu, tau) = (BodyVelocity(nu), BodyWrench(tau * 10.0));
        let a = fast.acceleration(&nu, &r, &tau, cur);
        let b = reference.acceleration(&nu, &r, &tau, cur);
        // The terms' magnitudes (Fossen 2021 §10.3 for the current terms).
        let body_from_ned = r.inverse();
        let (nu_c, nu_c_dot) = match cur {
            None => (Vector6::zeros(), Vector6::zeros()),
            Some(c) => {
                let vc = (body_from_ned * c.velocity_ned_m_s).xyz;
                let w = nalgebra::Vector3::new(nu.0[3], nu.0[4], nu.0[5]);
                let vc_dot = -w.cross(&vc) + (body_from_ned * c.acceleration_ned_m_s2).xyz;
                (
                    Vector6::new(vc[0], vc[1], vc[2], 0.0, 0.0, 0.0),
                    Vector6::new(vc_dot[0], vc_dot[1], vc_dot[2], 0.0, 0.0, 0.0),
                )
            }
        };
        let nu_r = nu.0 - nu_c;
        let c_rb = match model {
            CoriolisModel::SkewSymmetric => coriolis_matrix(fast.m_rb(), &nu.0),
            CoriolisModel::AsPublishedEq10 => c_rb_as_published_eq10(fast.params(), &nu.0),
        };
        let down = Vec3::from_vector(r.matrix().row(2).transpose());
        let terms = tau.0.abs().max()
            + (c_rb * nu.0).abs().max()
            + (coriolis_matrix(fast.m_a(), &nu_r) * nu_r).abs().max()
            + (fast.damping().matrix(&nu_r) * nu_r).abs().max()
            + fast.hydrostatic().g(&down).abs().max()
            + (fast.m_a() * nu_c_dot).abs().max();
        let bound = 6.0 * fast.mass_matrix_inverse().abs().max() * terms * 1e-12;
        assert_relative_eq!(a, b, epsilon = bound);
    }

    /// The Euler-angle RK4 step with sin/cos once per step equals the
    /// classical step (sin/cos in every stage) to rounding: the stage
    /// trigonometry differs by ≤ 4 ulps, which enters the update multiplied
    /// by h, so 1e-14 relative to the state's magnitude.
    #[test]
    fn prop_euler_rk4_shared_trig_matches_classical(
        p in arb_params(),
        att in arb_euler(),
        nu in arb_nu(),
        tau in arb_nu(),
    ) {
        let v = Vehicle::new(p, "<random>").unwrap();
        let sys = EulerDynamics { vehicle: &v, tau: BodyWrench(tau), current: None };
        let x = EulerState { eta: NedPose::new(Vec3::new(1.0, -2.0, 3.0), att), nu: BodyVelocity(nu) }.to_vector();
        for h in [1e-3, 1e-2] {
            let shared = sys.rk4_step(0.0, h, &x).unwrap();
            let classical = rk4_step_classical(&sys, 0.0, h, &x).unwrap();
            assert_relative_eq!(shared, classical, epsilon = 1e-14 * x.abs().max());
        }
    }
}

/// Shifts beyond the series' range are refused (the caller evaluates
/// directly), as are NaN shifts.
#[test]
fn val_shift_outside_range_refused() {
    let t = EulerTrig::new(&EulerZyx::new(0.1, 0.2, 0.3));
    assert!(t.shifted([0.0, 2.0 * SHIFT_MAX_RAD, 0.0]).is_none());
    assert!(t.shifted([f64::NAN, 0.0, 0.0]).is_none());
    assert!(t.shifted([SHIFT_MAX_RAD, -SHIFT_MAX_RAD, 0.0]).is_some());
    assert!(sin_cos_series(SERIES_MAX_RAD).is_some());
    assert!(sin_cos_series(-SERIES_MAX_RAD).is_some());
    assert!(sin_cos_series(1.0001 * SERIES_MAX_RAD).is_none());
    assert!(sin_cos_series(f64::NAN).is_none());
}

/// J(η) from a quaternion refuses the singularity like J(η) from angles,
/// and reports the pitch.
#[test]
fn val_jacobian_from_quaternion_singularity() {
    let q = AttitudeQuat::from_euler(&EulerZyx::new(0.2, core::f64::consts::FRAC_PI_2, -0.4));
    let e = q.jacobian().unwrap_err();
    assert!(
        (e.pitch_rad - core::f64::consts::FRAC_PI_2).abs() < 1e-6,
        "{e}"
    );
    let ok = AttitudeQuat::from_euler(&EulerZyx::new(0.2, 1.5, -0.4));
    assert!(ok.jacobian().is_ok());
}

/// A step whose stage angles pass through zero: θ = ψ = 0.01 rad with
/// q = r = −2 rad/s and h = 10 ms bring both to about 0 at the half step,
/// so each stage shift is −0.01 rad, inside the series' range. The shared
/// step equals the classical one as in the property above (surge 1 m/s
/// makes the position rate depend on R). Catches a stage shift formed as
/// y/x instead of y − x, which near an angle's zero crossing is a small
/// number accepted as a shift (random states almost never cross zero
/// within a step, so the property test cannot).
#[test]
fn val_euler_rk4_stage_angles_crossing_zero() {
    let v = crate::common::hm_auv();
    let sys = EulerDynamics {
        vehicle: &v,
        tau: BodyWrench(Vector6::zeros()),
        current: None,
    };
    let x = EulerState {
        eta: NedPose::new(Vec3::new(1.0, -2.0, 3.0), EulerZyx::new(0.0, 0.01, 0.01)),
        nu: BodyVelocity(Vector6::new(1.0, 0.0, 0.0, 0.0, -2.0, -2.0)),
    }
    .to_vector();
    let h = 0.01;
    let shared = sys.rk4_step(0.0, h, &x).unwrap();
    let classical = rk4_step_classical(&sys, 0.0, h, &x).unwrap();
    assert_relative_eq!(shared, classical, epsilon = 1e-14 * x.abs().max());
}

/// A step whose first failing stage is the second, third or fourth reports
/// that stage's time t + h/2, t + h/2 or t + h: the expected stage is
/// found by evaluating the stages one by one with the (checked) derivative.
/// θ starts 1.5 mrad short of the 1 mrad margin's edge; the pitch rate (and
/// for the third stage a pitch torque that raises it between stages)
/// carries the stage state into the margin. Catches a stage time formed
/// with −, × or anything but t + h/2 and t + h.
#[test]
fn val_euler_rk4_singular_stage_reports_its_time() {
    let v = crate::common::hm_auv();
    let theta0 = core::f64::consts::FRAC_PI_2 - 2.5e-3;
    let (t0, h) = (10.0, 4e-3);
    // (pitch rate, pitch torque): stage 2 fails; stage 3 fails (q raised
    // by the torque); only stage 4 fails.
    let cases = [(1.0, 0.0), (0.6, 450.0), (0.6, 0.0)];
    let mut seen = Vec::new();
    for (q, m) in cases {
        let sys = EulerDynamics {
            vehicle: &v,
            tau: BodyWrench(Vector6::new(0.0, 0.0, 0.0, 0.0, m, 0.0)),
            current: None,
        };
        let x = EulerState {
            eta: NedPose::new(Vec3::zeros(), EulerZyx::new(0.0, theta0, 0.0)),
            nu: BodyVelocity(Vector6::new(0.0, 0.0, 0.0, 0.0, q, 0.0)),
        }
        .to_vector();
        let k1 = sys.derivative(t0, &x).unwrap();
        let x2 = x + k1 * (0.5 * h);
        let expected = match sys.derivative(t0 + 0.5 * h, &x2) {
            Err(_) => t0 + 0.5 * h,
            Ok(k2) => match sys.derivative(t0 + 0.5 * h, &(x + k2 * (0.5 * h))) {
                Err(_) => t0 + 0.5 * h,
                Ok(k3) => {
                    sys.derivative(t0 + h, &(x + k3 * h)).unwrap_err();
                    t0 + h
                }
            },
        };
        let hmauv_model::DynamicsError::Singularity { t, .. } =
            sys.rk4_step(t0, h, &x).unwrap_err();
        assert_eq!(t.to_bits(), expected.to_bits(), "q = {q}, M = {m}");
        seen.push(expected);
    }
    assert_eq!(
        seen,
        [t0 + 0.5 * h, t0 + 0.5 * h, t0 + h],
        "the cases reach the stages meant"
    );
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(64))]

    /// Under [`Evaluation::Reference`] the RK4 step is the classical one,
    /// bit for bit. Catches the evaluation test turned round (the fast
    /// step's trigonometry differs from sin/cos by a few ulps, which shows
    /// in the bits of a random state).
    #[test]
    fn prop_reference_rk4_is_classical_bit_for_bit(
        att in arb_euler(),
        nu in arb_nu(),
        tau in arb_nu(),
    ) {
        let v = crate::common::hm_auv().with_evaluation(Evaluation::Reference);
        let sys = EulerDynamics { vehicle: &v, tau: BodyWrench(tau), current: None };
        let x = EulerState { eta: NedPose::new(Vec3::new(1.0, -2.0, 3.0), att), nu: BodyVelocity(nu) }.to_vector();
        let step = sys.rk4_step(0.0, 1e-2, &x).unwrap();
        let classical = rk4_step_classical(&sys, 0.0, 1e-2, &x).unwrap();
        prop_assert_eq!(step.map(f64::to_bits), classical.map(f64::to_bits));
    }
}

/// With restoring forces (W ≠ B, r_b ≠ r_g) the three evaluations of the
/// same equation agree: the fast ν̇, the reference ν̇ (term by term), and
/// M ν̇ = τ − n(ν, η) with the forcing the model-based controllers use.
/// A sign slip of g in any one of them moves ν̇ by M⁻¹ 2g, far above the
/// 1e-12 relative bound (rounding of a 6×6 solve).
#[test]
fn val_evaluations_agree_with_restoring() {
    let mut p = hmauv_model::from_spheroid(&hmauv_model::SpheroidSpec::hm_auv()).unwrap();
    p.hydrostatics.buoyancy_n = Some(0.9 * p.weight_n());
    p.hydrostatics.cb_m = Some([0.01, -0.02, -0.03]);
    let v = Vehicle::new(p, "<heavy>").unwrap();
    let reference = v.clone().with_evaluation(Evaluation::Reference);
    assert_eq!(reference.evaluation(), Evaluation::Reference);
    assert_eq!(v.evaluation(), Evaluation::Fast);
    let r = hmauv_model::rotation_ned_from_body(&EulerZyx::new(0.4, -0.3, 1.1));
    let nu = BodyVelocity(Vector6::new(0.5, -0.2, 0.1, 0.3, -0.4, 0.2));
    let tau = BodyWrench(Vector6::new(5.0, -3.0, 2.0, 0.4, -0.6, 0.3));
    let fast = v.acceleration(&nu, &r, &tau, None);
    let slow = v.acceleration_reference(&nu, &r, &tau, None);
    let scale = fast.norm().max(1.0);
    assert!((fast - slow).norm() <= 1e-12 * scale, "{fast} vs {slow}");
    let from_forcing = v.mass_matrix_inverse() * (tau.0 - v.forcing(&nu, &r));
    assert!(
        (fast - from_forcing).norm() <= 1e-12 * scale,
        "{fast} vs {from_forcing}"
    );
    let down = Vec3::from_vector(r.matrix().row(2).transpose());
    let g = v.hydrostatic().g(&down);
    assert!(g.norm() > 1.0, "the restoring term is large: {g}");
}

/// The Coriolis model set on a vehicle is the one it reports.
#[test]
fn val_coriolis_model_is_reported() {
    let v = crate::common::hm_auv();
    assert_eq!(v.coriolis_model(), CoriolisModel::SkewSymmetric);
    let printed = v.with_coriolis(CoriolisModel::AsPublishedEq10);
    assert_eq!(printed.coriolis_model(), CoriolisModel::AsPublishedEq10);
}
