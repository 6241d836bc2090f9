//! Integrators against independent references (diffsol-style: each test
//! problem returns the system, a reference solution and a tolerance, and one
//! harness runs them).

use crate::common;

use approx::assert_relative_eq;
use hmauv_model::OdeSystem;
use hmauv_model::{AdaptiveError, step_time};
use hmauv_model::{
    BodyVelocity, BodyWrench, DormandPrince45, EulerDynamics, EulerState, EulerZyx, FixedStep,
    NedPose, Vec3,
};
use nalgebra::{SVector, Vector2, Vector6};

/// ẍ = −ω²x as a first-order system; exact solution x = cos ωt.
struct Oscillator {
    omega: f64,
}

impl OdeSystem<2> for Oscillator {
    type Error = ();
    fn derivative(&self, _t: f64, x: &Vector2<f64>) -> Result<Vector2<f64>, ()> {
        Ok(Vector2::new(x[1], -self.omega * self.omega * x[0]))
    }
}

/// ẋ = −x + sin t: a non-autonomous problem (exercises the stage times);
/// exact x = (sin t − cos t)/2 + (x₀ + ½)e^{−t}.
struct Forced;

impl OdeSystem<1> for Forced {
    type Error = ();
    fn derivative(&self, t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, ()> {
        Ok(SVector::<f64, 1>::new(-x[0] + t.sin()))
    }
}

/// One test problem: the final-time error of `scheme` at step h.
type Problem = (
    &'static str,
    Box<dyn Fn(FixedStep, f64) -> f64>,
    Box<dyn Fn(&DormandPrince45) -> f64>,
);

fn problems() -> Vec<Problem> {
    vec![
        (
            "oscillator",
            Box::new(|s, h| {
                let sys = Oscillator { omega: 2.0 };
                let n = (10.0 / h).round() as u64;
                let x = s
                    .integrate(&sys, 0.0, h, n, &Vector2::new(1.0, 0.0))
                    .unwrap();
                (x[0] - (2.0 * 10.0_f64).cos()).abs()
            }),
            Box::new(|dp| {
                let sys = Oscillator { omega: 2.0 };
                let (x, _) = dp
                    .integrate(&sys, 0.0, 10.0, &Vector2::new(1.0, 0.0))
                    .unwrap();
                (x[0] - (20.0_f64).cos()).abs()
            }),
        ),
        (
            "forced",
            Box::new(|s, h| {
                let n = (5.0 / h).round() as u64;
                let x = s
                    .integrate(&Forced, 0.0, h, n, &SVector::<f64, 1>::new(1.0))
                    .unwrap();
                let exact = (5.0_f64.sin() - 5.0_f64.cos()) / 2.0 + 1.5 * (-5.0_f64).exp();
                (x[0] - exact).abs()
            }),
            Box::new(|dp| {
                let (x, _) = dp
                    .integrate(&Forced, 0.0, 5.0, &SVector::<f64, 1>::new(1.0))
                    .unwrap();
                let exact = (5.0_f64.sin() - 5.0_f64.cos()) / 2.0 + 1.5 * (-5.0_f64).exp();
                (x[0] - exact).abs()
            }),
        ),
    ]
}

/// Halving h divides the error by 2^order: 2× for Euler, 16× for RK4, on
/// problems with exact solutions. Accepted band: within a factor 1.5 of the
/// ideal ratio (the asymptotic regime is reached at these steps).
#[test]
fn val_convergence_order_on_exact_problems() {
    for (name, fixed, _) in problems() {
        for (scheme, h) in [(FixedStep::Euler, 1e-3), (FixedStep::Rk4, 2e-2)] {
            let ratio = fixed(scheme, h) / fixed(scheme, h / 2.0);
            let ideal = 2f64.powi(scheme.order() as i32);
            assert!(
                ratio > ideal / 1.5 && ratio < ideal * 1.5,
                "{name} {scheme:?}: ratio {ratio}"
            );
        }
    }
}

/// The adaptive reference meets its tolerance on the exact problems
/// (global error within 100× the requested rtol: errors accumulate over
/// the steps).
#[test]
fn val_dormand_prince_is_accurate() {
    let dp = DormandPrince45 {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    for (name, _, adaptive) in problems() {
        let err = adaptive(&dp);
        assert!(err < 1e-8, "{name}: DP45 error {err:e}");
    }
}

/// On the full vehicle (no exact solution) the adaptive integrator is the
/// reference: RK4 converges to it at fourth order and Euler at first order.
#[test]
fn val_vehicle_convergence_against_adaptive_reference() {
    let v = common::hm_auv();
    let tau = BodyWrench(Vector6::new(8.0, 3.0, -4.0, 0.1, 0.6, -0.5));
    let sys = EulerDynamics {
        vehicle: &v,
        tau,
        current: None,
    };
    let x0 = EulerState {
        eta: NedPose::new(Vec3::zeros(), EulerZyx::new(0.1, 0.2, 0.3)),
        nu: BodyVelocity(Vector6::new(0.5, 0.1, 0.0, 0.2, 0.1, -0.1)),
    }
    .to_vector();
    let t_end = 4.0;
    let dp = DormandPrince45 {
        rtol: 1e-12,
        atol: 1e-14,
        ..Default::default()
    };
    let (reference, stats) = dp.integrate(&sys, 0.0, t_end, &x0).unwrap();
    assert!(stats.accepted > 10);
    let err = |s: FixedStep, h: f64| {
        let n = (t_end / h).round() as u64;
        (s.integrate(&sys, 0.0, h, n, &x0).unwrap() - reference).norm()
    };
    let rk = err(FixedStep::Rk4, 0.04) / err(FixedStep::Rk4, 0.02);
    let eu = err(FixedStep::Euler, 0.002) / err(FixedStep::Euler, 0.001);
    assert!((10.0..24.0).contains(&rk), "RK4 ratio {rk}");
    assert!((1.6..2.5).contains(&eu), "Euler ratio {eu}");
}

/// Time comes from the step index: after 10⁷ steps of 0.1 ms it is exactly
/// representable t = 1000 s (accumulating `t += h` would be off by ~1e-9).
#[test]
fn val_time_from_step_index() {
    assert_relative_eq!(
        step_time(0.0, 1e-4, 10_000_000),
        1000.0,
        max_relative = 1e-15
    );
    let mut acc = 0.0;
    for _ in 0..10_000_000 {
        acc += 1e-4;
    }
    assert!(
        (acc - 1000.0_f64).abs() > 1e-10,
        "the accumulation drift this avoids: {}",
        acc - 1000.0
    );
}

/// A system that blows up in finite time (ẋ = x², x₀ = 1, singular at
/// t = 1) makes the adaptive integrator stop with an error naming the time,
/// not return garbage.
#[test]
fn val_adaptive_reports_failure_with_time() {
    struct Blowup;
    impl OdeSystem<1> for Blowup {
        type Error = ();
        fn derivative(&self, _t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, ()> {
            Ok(SVector::<f64, 1>::new(x[0] * x[0]))
        }
    }
    let dp = DormandPrince45 {
        h_min: 1e-9,
        ..Default::default()
    };
    match dp.integrate(&Blowup, 0.0, 2.0, &SVector::<f64, 1>::new(1.0)) {
        Err(AdaptiveError::StepTooSmall { t, .. }) | Err(AdaptiveError::NonFinite { t }) => {
            assert!(t > 0.99 && t <= 1.0, "stopped at t = {t}");
        }
        other => panic!("expected a failure, got {other:?}"),
    }
}

/// On the non-autonomous problem ([`Forced`], x₀ = 0) the adaptive
/// integrator meets its tolerance
/// (x(10) within 1e-8 of the exact value, as above) in no more accepted steps than a
/// fifth-order method needs: 390, against 260 measured with the tableau of
/// Hairer–Nørsett–Wanner Table 5.2. A wrong stage time or stage weight
/// drops the order, and the step control then buys the same accuracy with
/// many more steps (the accuracy test above cannot see it). Rejected
/// attempts are counted. Catches a stage coefficient or time changed and
/// the rejection count not kept. The bound is 1.5× the measured count: step
/// counts of a fifth-order method scale as tol^(−1/5), so the margin is
/// that of a tolerance 7.6× tighter.
#[test]
fn val_dormand_prince_order_on_a_time_dependent_problem() {
    let dp = DormandPrince45 {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    let (x, stats) = dp
        .integrate(&Forced, 0.0, 10.0, &SVector::<f64, 1>::new(0.0))
        .unwrap();
    let exact = 0.5 * (10.0_f64.sin() - 10.0_f64.cos() + (-10.0_f64).exp());
    assert!(
        (x[0] - exact).abs() < 1e-8,
        "x(10) = {}, exact {exact}",
        x[0]
    );
    assert!(stats.accepted <= 390, "{stats:?}");
    // h_init = 1 ms is too long for this tolerance: the first attempts
    // are rejected (3 measured), and counted.
    assert!((1..=10).contains(&stats.rejected), "{stats:?}");
}

/// The attempt limit: 8 attempts of h = 0.125 (exact in binary) reach
/// t = 1 (ẋ = 0 has zero error, so every attempt is accepted and h stays
/// at h_max) within max_steps = 8, and max_steps = 7 stops with
/// TooManySteps. Catches the
/// count not incremented and the limit test off by one.
#[test]
fn val_dormand_prince_attempt_limit() {
    struct Still;
    impl OdeSystem<1> for Still {
        type Error = ();
        fn derivative(&self, _t: f64, _x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, ()> {
            Ok(SVector::<f64, 1>::new(0.0))
        }
    }
    let dp = |max_steps| DormandPrince45 {
        h_init: 0.125,
        h_max: 0.125,
        max_steps,
        ..Default::default()
    };
    let x0 = SVector::<f64, 1>::new(1.0);
    let (_, stats) = dp(8).integrate(&Still, 0.0, 1.0, &x0).unwrap();
    assert_eq!(stats.accepted, 8);
    match dp(7).integrate(&Still, 0.0, 1.0, &x0) {
        Err(AdaptiveError::TooManySteps { max_steps: 7, .. }) => {}
        other => panic!("expected TooManySteps, got {other:?}"),
    }
}

/// The error is scaled by atol + rtol·|x| (Hairer–Nørsett–Wanner
/// Eq. II.4.10), relative for large states: on ẋ = x from 1 to e¹⁰ ≈ 22026
/// the step count stays that of a relative tolerance (at most 400, 1.5×
/// the 267 measured, as above) and x(10) is within 1e-8 relative; and a
/// zero error is accepted at any state (x₀ = 0.5 with rtol 0.5,
/// atol 0.25, where atol − rtol·|x| would be 0 and the error 0/0).
/// Catches the scale's sum made a difference and its product a quotient.
#[test]
fn val_dormand_prince_error_scale() {
    struct Growth;
    impl OdeSystem<1> for Growth {
        type Error = ();
        fn derivative(&self, _t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, ()> {
            Ok(*x)
        }
    }
    let dp = DormandPrince45 {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    let (x, stats) = dp
        .integrate(&Growth, 0.0, 10.0, &SVector::<f64, 1>::new(1.0))
        .unwrap();
    let exact = 10.0_f64.exp();
    assert!(((x[0] - exact) / exact).abs() < 1e-8, "x(10) = {}", x[0]);
    assert!(stats.accepted <= 400, "{stats:?} (267 measured)");
    struct Still;
    impl OdeSystem<1> for Still {
        type Error = ();
        fn derivative(&self, _t: f64, _x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, ()> {
            Ok(SVector::<f64, 1>::new(0.0))
        }
    }
    let loose = DormandPrince45 {
        rtol: 0.5,
        atol: 0.25,
        h_init: 0.125,
        h_max: 0.125,
        max_steps: 100,
        ..Default::default()
    };
    let (_, stats) = loose
        .integrate(&Still, 0.0, 1.0, &SVector::<f64, 1>::new(0.5))
        .unwrap();
    assert_eq!(stats.accepted, 8);
}

/// The error norm is the RMS over the components (Hairer–Nørsett–Wanner
/// Eq. II.4.11): 64 identical copies of ẋ = −x + sin t take exactly the
/// steps of one. Catches the mean's division by N made a product or a
/// remainder (errors N or √N times too large, so more steps).
#[test]
fn val_dormand_prince_error_norm_is_rms() {
    struct Copies;
    impl OdeSystem<64> for Copies {
        type Error = ();
        fn derivative(&self, t: f64, x: &SVector<f64, 64>) -> Result<SVector<f64, 64>, ()> {
            Ok(x.map(|v| -v + t.sin()))
        }
    }
    let dp = DormandPrince45::default();
    let (_, one) = dp
        .integrate(&Forced, 0.0, 10.0, &SVector::<f64, 1>::new(0.0))
        .unwrap();
    let (_, many) = dp
        .integrate(&Copies, 0.0, 10.0, &SVector::<f64, 64>::zeros())
        .unwrap();
    assert_eq!(one, many);
}

/// The step floor is strict and applies only before t₁: h = h_min is
/// allowed (h_min = h_max fixes the step), a last step shortened to land on
/// t₁ below h_min is not a failure, and a problem that needs steps below
/// h_min fails with `StepTooSmall` at its start. A floor of `h <= h_min`
/// (or `==`) fails the first; a check at t = t₁ (`t <= t₁`) the second; one
/// never applied (`t > t₁`, `t == t₁`) the third.
#[test]
fn val_dormand_prince_step_floor() {
    let fixed = DormandPrince45 {
        h_init: 0.3,
        h_min: 0.3,
        h_max: 0.3,
        rtol: 1e-2,
        atol: 1e-2,
        ..Default::default()
    };
    let x0 = SVector::<f64, 1>::new(0.0);
    fixed
        .integrate(&Forced, 0.0, 0.9, &x0)
        .expect("steps of exactly h_min are allowed");
    let shortened = DormandPrince45 {
        h_init: 0.3,
        h_min: 0.05,
        h_max: 0.3,
        rtol: 1e-2,
        atol: 1e-2,
        ..Default::default()
    };
    // Steps of 0.3 to 0.9, then 0.005 to land on 0.905: the grown step
    // after it, at most 5 × 0.005, is below h_min, but the run is done.
    shortened
        .integrate(&Forced, 0.0, 0.905, &x0)
        .expect("a shortened last step is no failure");
    /// ẋ = −10⁶ x: stable steps are below 3e-6 s.
    struct Stiff;
    impl OdeSystem<1> for Stiff {
        type Error = ();
        fn derivative(&self, _t: f64, x: &SVector<f64, 1>) -> Result<SVector<f64, 1>, ()> {
            Ok(SVector::<f64, 1>::new(-1e6 * x[0]))
        }
    }
    let floor = DormandPrince45 {
        h_init: 1e-2,
        h_min: 1e-3,
        rtol: 1e-8,
        atol: 1e-10,
        ..Default::default()
    };
    match floor.integrate(&Stiff, 0.0, 1.0, &SVector::<f64, 1>::new(1.0)) {
        Err(AdaptiveError::StepTooSmall { t, h }) => {
            assert_eq!(t.to_bits(), 0.0_f64.to_bits(), "fails before any step");
            assert!(h < 1e-3, "h = {h}");
        }
        other => panic!("expected StepTooSmall, got {other:?}"),
    }
}
