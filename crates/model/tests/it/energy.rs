//! Energy statements of M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ, checked along RK4
//! trajectories (T = ½νᵀMν, Fossen 2021 §3.3 and §4.1). The quaternion
//! state is used throughout: free tumbling passes θ = ±90° within seconds.

use crate::common::{arb_euler, arb_nu, arb_params, undamped};
use hmauv_model::QuatStateVector;
use hmauv_model::step_time;
use hmauv_model::{
    AttitudeQuat, BodyVelocity, BodyWrench, CoriolisModel, EulerZyx, FixedStep, QuatDynamics,
    QuatState, Vec3, Vehicle,
};
use nalgebra::Vector6;
use proptest::prelude::*;

fn state(att: EulerZyx, nu: Vector6<f64>) -> QuatStateVector {
    QuatState {
        position_ned_m: Vec3::zeros(),
        attitude: AttitudeQuat::from_euler(&att),
        nu: BodyVelocity(nu),
    }
    .to_vector()
}

fn kinetic(v: &Vehicle, x: &QuatStateVector) -> f64 {
    v.kinetic_energy_j(&QuatState::from_vector(x).nu)
}

fn potential(v: &Vehicle, x: &QuatStateVector) -> f64 {
    let s = QuatState::from_vector(x);
    v.hydrostatic()
        .potential_energy_j(s.position_ned_m.xyz[2], &s.attitude.down_in_body())
}

fn total(v: &Vehicle, x: &QuatStateVector) -> f64 {
    kinetic(v, x) + potential(v, x)
}

/// Unforced RK4 over `t_end` seconds: the trajectory's states.
fn run(v: &Vehicle, x0: &QuatStateVector, h: f64, t_end: f64) -> Vec<QuatStateVector> {
    let sys = QuatDynamics {
        vehicle: v,
        tau: BodyWrench::zeros(),
        current: None,
    };
    let n = (t_end / h).round() as u64;
    let mut xs = vec![*x0];
    for k in 0..n {
        let x = FixedStep::Rk4
            .step(&sys, step_time(0.0, h, k), h, xs.last().unwrap())
            .unwrap();
        xs.push(x);
    }
    xs
}

/// Relative drift of T over `t_end` seconds of unforced RK4.
fn drift(v: &Vehicle, x0: &QuatStateVector, h: f64, t_end: f64) -> f64 {
    let xs = run(v, x0, h, t_end);
    let (e0, e1) = (kinetic(v, x0), kinetic(v, xs.last().unwrap()));
    (e1 - e0).abs() / e0.abs().max(1e-300)
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(24))]

    /// Undamped, unforced, g = 0: T is a first integral (C skew-symmetric),
    /// so RK4's drift is its truncation error, O(h⁴). The generated vehicles
    /// are stiff: with inertias down to 0.05 kg·m² the Munk moment spins them
    /// up to ~50 rad/s, so h must be ~1 ms for h·ω ≲ 0.05. Over 5 s at
    /// h = 2 ms the drift stays below 1e-5 relative, and halving h must cut
    /// it by at least 8× (16× ideal). Below 1e-10 the ratio is not asked
    /// for: there the energy error oscillates and its h⁴ term can nearly
    /// cancel at the end time, and 1e-10 is already conservation for any use.
    #[test]
    fn prop_rk4_conserves_kinetic_energy_at_fourth_order(p in arb_params(), nu in arb_nu(), att in arb_euler()) {
        let v = Vehicle::new(undamped(p), "<random>").unwrap();
        let x0 = state(att, nu);
        let d1 = drift(&v, &x0, 0.002, 5.0);
        let d2 = drift(&v, &x0, 0.001, 5.0);
        prop_assert!(d1 < 1e-5, "drift {d1:e} at h = 2 ms");
        prop_assert!(d2 * 8.0 <= d1 || d2 < 1e-10, "drift {d1:e} -> {d2:e}: not fourth order");
    }

    /// With damping, dT/dt = −νᵀD(ν)ν ≤ 0: T must not rise over any step.
    /// The allowance per step is RK4's local error, bounded by 1e-9·T.
    #[test]
    fn prop_damping_never_adds_energy(p in arb_params(), nu in arb_nu()) {
        let v = Vehicle::new(p, "<random>").unwrap();
        let sys = QuatDynamics { vehicle: &v, tau: BodyWrench::zeros(), current: None };
        let mut x = state(EulerZyx::default(), nu);
        let h = 0.005;
        for k in 0..1000 {
            let t_before = kinetic(&v, &x);
            x = FixedStep::Rk4.step(&sys, step_time(0.0, h, k), h, &x).unwrap();
            let t_after = kinetic(&v, &x);
            prop_assert!(t_after <= t_before * (1.0 + 1e-9) + 1e-300, "T rose at step {k}: {t_before} -> {t_after}");
        }
    }

    /// Forced and damped: dT/dt = νᵀτ − νᵀD(ν)ν. The centred difference of T
    /// along an RK4 trajectory matches the power at the midpoint to
    /// (h²/6)|T‴|. With h = 0.1 ms, light bodies (inertia ≥ 0.05 kg·m²) under
    /// 20 N·m and damping time constants ≥ 0.25 s, |T‴| stays below ~1e4
    /// times the power scale, so the error is ≤ 2e-5 of it: tolerance 1e-4
    /// relative to the largest power term (rounding is ~1e-10 here).
    #[test]
    fn prop_power_balance(p in arb_params(), nu in arb_nu(), tau in prop::array::uniform6(-20.0..20.0_f64)) {
        let v = Vehicle::new(p, "<random>").unwrap();
        let tau = BodyWrench(Vector6::from_column_slice(&tau));
        let sys = QuatDynamics { vehicle: &v, tau, current: None };
        let h = 1e-4;
        let x0 = state(EulerZyx::default(), nu);
        let x1 = FixedStep::Rk4.step(&sys, 0.0, h, &x0).unwrap();
        let x2 = FixedStep::Rk4.step(&sys, h, h, &x1).unwrap();
        let dt_dt = (kinetic(&v, &x2) - kinetic(&v, &x0)) / (2.0 * h);
        let nu1 = QuatState::from_vector(&x1).nu.0;
        let input = nu1.dot(&tau.0);
        let dissipated = nu1.dot(&v.damping().times(&nu1));
        let scale = input.abs() + dissipated.abs() + 1.0;
        prop_assert!((dt_dt - (input - dissipated)).abs() < 1e-4 * scale,
            "dT/dt = {dt_dt}, power = {}", input - dissipated);
    }

    /// Undamped with restoring forces (W ≠ B, r_g ≠ r_b): T + U is conserved
    /// (νᵀg(η) = dU/dt). Same O(h⁴) argument and bound as for T alone, over
    /// 5 s at h = 2 ms, relative to the energy scale of the motion (the
    /// largest T reached plus |U₀|: E itself may pass through 0).
    #[test]
    fn prop_total_energy_conserved_with_restoring(p in arb_params(), nu in arb_nu(), db in -0.1..0.1_f64, cb in prop::array::uniform3(-0.05..0.05_f64)) {
        let mut p = undamped(p);
        p.hydrostatics.buoyancy_n = Some(p.weight_n() * (1.0 + db));
        p.hydrostatics.cb_m = Some(cb);
        let v = Vehicle::new(p, "<random>").unwrap();
        let x0 = state(EulerZyx::new(0.2, 0.1, 0.3), nu * 0.5);
        let xs = run(&v, &x0, 0.002, 5.0);
        let drift_j = (total(&v, xs.last().unwrap()) - total(&v, &x0)).abs();
        let scale = xs.iter().map(|x| kinetic(&v, x)).fold(0.0, f64::max) + potential(&v, &x0).abs();
        // Finite first: a U that is infinite at z = 0 makes both the drift
        // and the scale infinite, and inf ≤ inf would pass.
        prop_assert!(drift_j.is_finite() && scale.is_finite(), "drift {drift_j:e} J, scale {scale:e} J");
        prop_assert!(drift_j <= 1e-5 * scale, "drift {drift_j:e} J on a scale of {scale:e} J");
    }
}

/// g(η) vanishes exactly when W = B and r_g = r_b (the paper's neutral
/// vehicle), and not when either differs; a check that answered `false`
/// always, or joined the two conditions with `or`, or compared with `!=`,
/// fails one of the three cases.
#[test]
fn val_restoring_vanishes_only_when_balanced() {
    let neutral = hmauv_model::from_spheroid(&hmauv_model::SpheroidSpec::hm_auv()).unwrap();
    let v = Vehicle::new(neutral.clone(), "<spheroid>").unwrap();
    assert!(v.hydrostatic().vanishes(), "W = B, r_g = r_b");
    let mut heavy = neutral.clone();
    heavy.hydrostatics.buoyancy_n = Some(0.9 * heavy.weight_n());
    assert!(
        !Vehicle::new(heavy, "<heavy>")
            .unwrap()
            .hydrostatic()
            .vanishes(),
        "W ≠ B"
    );
    let mut offset = neutral;
    offset.hydrostatics.cb_m = Some([0.0, 0.0, -0.02]);
    assert!(
        !Vehicle::new(offset, "<offset>")
            .unwrap()
            .hydrostatic()
            .vanishes(),
        "r_b ≠ r_g"
    );
}

/// The defect of paper Eq. 10, measured: with the printed C_RB the undamped,
/// unforced HM-AUV does not conserve T. Over the same 10 s at h = 1 ms the
/// correct model drifts by less than 1e-9 (RK4 truncation), the printed one
/// by more than 1e-4 (measured 7e-4: the defect, five orders above).
#[test]
fn val_printed_c_rb_breaks_energy_conservation() {
    let p = undamped(hmauv_model::from_spheroid(&hmauv_model::SpheroidSpec::hm_auv()).unwrap());
    let good = Vehicle::new(p, "<spheroid>").unwrap();
    let bad = good.clone().with_coriolis(CoriolisModel::AsPublishedEq10);
    let x0 = state(
        EulerZyx::default(),
        Vector6::new(0.5, 0.2, 0.1, 0.3, 0.2, 0.4),
    );
    let d_good = drift(&good, &x0, 0.001, 10.0);
    let d_bad = drift(&bad, &x0, 0.001, 10.0);
    assert!(d_good < 1e-9, "correct model drift {d_good:e}");
    assert!(d_bad > 1e-4, "printed model drift {d_bad:e}");
}
