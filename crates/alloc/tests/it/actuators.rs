//! Actuator dynamics against hand computation: on the HM-AUV's three
//! tilting thrusters (thrust lag, saturation, the servo's rate limit,
//! shortest way and range, the wrench from the states, the refusals) and on
//! the BlueROV2's eight fixed T200s (the exact lag with asymmetric
//! saturation).

#![allow(clippy::needless_range_loop)] // index loops over the thrusters / 6 DOF read best

use crate::common;

use approx::assert_relative_eq;
use common::command;
use core::f64::consts::{FRAC_PI_2, TAU};
use hmauv_alloc::{
    ActuatorError, ActuatorState, Actuators, Allocator, Command, Exact, Layout, TiltDirections,
};
use hmauv_model::BodyWrench;
use hmauv_model::PerThruster;
use nalgebra::{DVector, Vector6};

fn state(thrust: [f64; 3], tilt: [f64; 3]) -> ActuatorState {
    ActuatorState {
        thrust_n: PerThruster::from_slice(&thrust).unwrap(),
        tilt_rad: PerThruster::from_slice(&tilt).unwrap(),
    }
}

#[test]
fn val_thrust_lag_by_hand() {
    // T = 0.1 s, dt = 0.01 s, 0 → 10 N: f₁ = 10(1 − e^{−0.1}) = 0.951625819640404
    // and after ten steps f = 10(1 − e^{−1}) = 6.321205588285577 (exact ZOH).
    let mut act = Actuators::new(Layout::hm_auv());
    let c = command(&[10.0, 10.0, 10.0], &[0.0; 3]);
    act.step(&c, 0.01).unwrap();
    assert_relative_eq!(
        act.state().thrust_n[0],
        0.951625819640404,
        max_relative = 1e-13
    );
    for _ in 0..9 {
        act.step(&c, 0.01).unwrap();
    }
    assert_relative_eq!(
        act.state().thrust_n[0],
        6.321205588285577,
        max_relative = 1e-13
    );
    // One 0.1 s step gives the same (exact discretisation).
    let mut one = Actuators::new(Layout::hm_auv());
    one.step(&c, 0.1).unwrap();
    assert_relative_eq!(
        one.state().thrust_n[1],
        act.state().thrust_n[1],
        max_relative = 1e-13
    );
}

#[test]
fn val_thrust_saturates() {
    // Command 100 N is clamped to 40 N: f₁ = 40(1 − e^{−0.1}); −100 → −40 N.
    let mut act = Actuators::new(Layout::hm_auv());
    let c = command(&[100.0, -100.0, 0.0], &[0.0; 3]);
    act.step(&c, 0.01).unwrap();
    assert!(act.saturated(), "a clipped thrust command is saturation");
    let k = 1.0 - (-0.1f64).exp();
    assert_relative_eq!(act.state().thrust_n[0], 40.0 * k, max_relative = 1e-13);
    assert_relative_eq!(act.state().thrust_n[1], -40.0 * k, max_relative = 1e-13);
    for _ in 0..2000 {
        act.step(&c, 0.01).unwrap();
    }
    assert!(act.state().thrust_n[0] <= 40.0);
    assert_relative_eq!(act.state().thrust_n[0], 40.0, max_relative = 1e-12);
}

#[test]
fn val_servo_rate_limit_by_hand() {
    // 2π rad/s, dt = 0.01 s → 0.0628318... rad per step. 0 → 1 rad: after 15
    // steps 15·0.02π = 0.942477796, the 16th step lands on 1 exactly.
    let mut act = Actuators::new(Layout::hm_auv());
    let c = command(&[0.0; 3], &[1.0, -1.0, 0.0]);
    for _ in 0..15 {
        act.step(&c, 0.01).unwrap();
    }
    assert!(act.saturated(), "a servo at its rate limit is saturation");
    assert_relative_eq!(
        act.state().tilt_rad[0],
        15.0 * 0.02 * core::f64::consts::PI,
        max_relative = 1e-13
    );
    assert_relative_eq!(
        act.state().tilt_rad[1],
        -15.0 * 0.02 * core::f64::consts::PI,
        max_relative = 1e-13
    );
    act.step(&c, 0.01).unwrap();
    assert_relative_eq!(act.state().tilt_rad[0], 1.0, max_relative = 1e-15);
    assert!(!act.saturated(), "landing on the command is not saturation");
}

#[test]
fn val_servo_takes_shortest_way_and_wraps() {
    // From 3.0 to −3.0 rad: the short way is +0.2832 rad through π, not
    // −6 rad through 0. Step 1: 3.0 + 0.0628 = 3.0628; step 4:
    // 3.0 + 4·0.0628 − 2π = −3.0319 (wrapped); step 5: −3.0.
    let mut act =
        Actuators::with_state(Layout::hm_auv(), state([0.0; 3], [3.0, 0.0, 0.0])).unwrap();
    let c = command(&[0.0; 3], &[-3.0, 0.0, 0.0]);
    let step = 0.02 * core::f64::consts::PI;
    act.step(&c, 0.01).unwrap();
    assert_relative_eq!(act.state().tilt_rad[0], 3.0 + step, max_relative = 1e-14);
    for _ in 0..3 {
        act.step(&c, 0.01).unwrap();
    }
    assert_relative_eq!(
        act.state().tilt_rad[0],
        3.0 + 4.0 * step - TAU,
        max_relative = 1e-13
    );
    act.step(&c, 0.01).unwrap();
    assert_relative_eq!(act.state().tilt_rad[0], -3.0, max_relative = 1e-14);
}

#[test]
fn val_limited_range_servo_clamps() {
    let layout = common::modified(|_, s| {
        s.tilt_range_rad = Some([-0.5, 0.5]);
    });
    let mut act = Actuators::new(layout);
    for _ in 0..100 {
        act.step(&command(&[0.0; 3], &[3.0, -3.0, 0.2]), 0.01)
            .unwrap();
    }
    assert_relative_eq!(act.state().tilt_rad[0], 0.5);
    assert_relative_eq!(act.state().tilt_rad[1], -0.5);
    assert_relative_eq!(act.state().tilt_rad[2], 0.2, max_relative = 1e-14);
    assert!(
        act.saturated(),
        "a tilt command beyond the range is saturation"
    );
}

#[test]
fn val_produced_wrench_from_states_not_commands() {
    // Right thruster at 8 N pointing down (tilt π/2): Z = 8, K = 0.15·8 = 1.2,
    // M = −0.1·8 = −0.8 (hand, from r₁ × F). No command has been given, and
    // one given now (40 N forward) does not appear until a step is taken.
    let act = Actuators::with_state(
        Layout::hm_auv(),
        state([8.0, 0.0, 0.0], [FRAC_PI_2, 0.0, 0.0]),
    )
    .unwrap();
    let w = act.produced_wrench().0;
    let expected = [0.0, 0.0, 8.0, 1.2, -0.8, 0.0];
    for i in 0..6 {
        assert_relative_eq!(w[i], expected[i], epsilon = 1e-14);
    }
}

#[test]
fn val_actuator_errors() {
    let mut act = Actuators::new(Layout::hm_auv());
    assert!(matches!(
        act.step(&command(&[f64::NAN, 0.0, 0.0], &[0.0; 3]), 0.01),
        Err(ActuatorError::NonFiniteCommand { thruster: 0, .. })
    ));
    assert!(matches!(
        act.step(&command(&[0.0; 3], &[0.0; 3]), 0.0),
        Err(ActuatorError::BadStep { .. })
    ));
    // 50 N is beyond the 40 N limit; a NaN tilt is no angle; a limited
    // range refuses a tilt outside it; a list of the wrong length is no
    // state of these thrusters.
    let bad = state([50.0, 0.0, 0.0], [0.0; 3]);
    assert!(matches!(
        Actuators::with_state(Layout::hm_auv(), bad),
        Err(ActuatorError::BadState {
            thruster: 0,
            quantity: "thrust_n",
            ..
        })
    ));
    let bad = state([0.0; 3], [0.0, f64::NAN, 0.0]);
    assert!(matches!(
        Actuators::with_state(Layout::hm_auv(), bad),
        Err(ActuatorError::BadState {
            thruster: 1,
            quantity: "tilt_rad",
            ..
        })
    ));
    let limited = common::modified(|_, s| {
        s.tilt_range_rad = Some([-0.5, 0.5]);
    });
    assert!(Actuators::with_state(limited, state([0.0; 3], [0.0, 0.0, 0.6])).is_err());
    let short = ActuatorState::zeros(2).unwrap();
    assert_eq!(
        Actuators::with_state(Layout::hm_auv(), short)
            .unwrap_err()
            .to_string(),
        "expected one thrust and one tilt state per thruster (3), got 2"
    );
    // A continuous servo's angle is wrapped into (−π, π].
    let wrapped =
        Actuators::with_state(Layout::hm_auv(), state([0.0; 3], [0.0, 0.0, 4.0])).unwrap();
    assert_relative_eq!(wrapped.state().tilt_rad[2], 4.0 - TAU, max_relative = 1e-15);
}

/// Stepping toward an allocation (direction reused from its components
/// where a servo lands on its command) gives the same states and wrench as
/// stepping toward its commands (direction from sin/cos), to rounding:
/// the states are bit-identical (same arithmetic), the wrench agrees to
/// 1e-14 relative (cos(atan2(b, a)) and a/√(a²+b²) differ by an ulp or two,
/// times cond(B) ≈ 9 in the sum). Exercised over a sequence of wrenches
/// with servos both landing and rate-limited.
#[test]
fn val_step_allocation_matches_step() {
    let layout = Layout::hm_auv();
    let mut exact = Exact::new(Layout::hm_auv()).unwrap();
    let mut by_cmd = Actuators::new(layout.clone());
    let mut by_alloc = Actuators::new(layout.clone());
    let mut landed_and_limited = (0, 0);
    for k in 0..400 {
        let t = k as f64 * 0.01;
        let tau = BodyWrench(Vector6::new(
            20.0 * (0.3 * t).sin(),
            8.0 * (0.7 * t).cos(),
            -5.0 + 3.0 * (1.3 * t).sin(),
            0.4 * (0.9 * t).sin(),
            1.5 * (0.5 * t).cos(),
            -0.8 * (2.1 * t).sin(),
        ));
        let tilt = by_cmd.state().tilt_rad;
        let a = exact.allocate(&tau, &tilt).unwrap();
        let before = by_cmd.state().tilt_rad;
        let cmd = Command::from(&a);
        by_cmd.step(&cmd, 0.01).unwrap();
        by_alloc
            .step_toward(&cmd, &TiltDirections::of(&a, &layout), 0.01)
            .unwrap();
        assert_eq!(by_cmd.state(), by_alloc.state(), "step {k}");
        // A servo that lands takes the command bit for bit.
        let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
        for i in 0..3 {
            let landed = same(by_cmd.state().tilt_rad[i], a.tilt_rad[i]);
            if landed && !same(before[i], a.tilt_rad[i]) {
                landed_and_limited.0 += 1;
            } else if !landed {
                landed_and_limited.1 += 1;
            }
        }
        let (w1, w2) = (by_cmd.produced_wrench().0, by_alloc.produced_wrench().0);
        assert_relative_eq!(w1, w2, epsilon = 1e-14 * w1.abs().max().max(1.0));
    }
    assert!(
        landed_and_limited.0 > 100 && landed_and_limited.1 > 10,
        "both servo regimes exercised: {landed_and_limited:?}"
    );
}

/// From rest, a held command c gives f(t) = c_sat (1 − e^{−t/T}) exactly at
/// every step (the discretisation is exact for a constant command), with
/// c_sat the command clamped to [−40.207265, 50.013915] N (the file's T200
/// limits): 60 N saturates forward, −60 N reverse, 10 N not. 1e-13
/// relative: the recursion rounds once or twice per step (≤ 2.2e-16 each),
/// so 100 steps stay below 2.2e-14; 4× margin.
#[test]
fn val_thrust_lag_and_asymmetric_saturation_by_hand() {
    let layout = common::bluerov2();
    let t_c = layout.thrusters()[0].thrust_time_constant_s();
    let mut act = Actuators::new(layout.clone());
    let cmd = command(&[60.0, -60.0, 10.0, 0.0, 0.0, 0.0, 0.0, -10.0], &[0.3; 8]);
    let sat = [50.013915, -40.207265, 10.0, 0.0, 0.0, 0.0, 0.0, -10.0];
    let dt = 0.001;
    for k in 1..=100 {
        act.step(&cmd, dt).unwrap();
        let t = k as f64 * dt;
        for i in 0..8 {
            let want = sat[i] * (1.0 - (-t / t_c).exp());
            let got = act.state().thrust_n[i];
            assert!(
                (got - want).abs() <= 1e-13 * sat[i].abs().max(1.0),
                "thruster {i} at t = {t}: {got} vs {want}"
            );
            // Fixed thrusters do not tilt, whatever the command says.
            assert_eq!(act.state().tilt_rad[i].to_bits(), 0f64.to_bits());
        }
    }
    // The wrench is B times the states (fixed: u = f).
    let u = DVector::from_column_slice(&act.state().thrust_n);
    let want = layout.b() * u;
    let got = act.produced_wrench();
    for k in 0..6 {
        assert!((got.0[k] - want[k]).abs() <= 1e-12, "τ[{k}]");
    }
}

#[test]
fn val_actuators_refuse_bad_commands() {
    let mut act = Actuators::new(common::bluerov2());
    let e = act.step(&command(&[0.0; 3], &[0.0; 3]), 0.01).unwrap_err();
    assert_eq!(
        e.to_string(),
        "expected one thrust and one tilt command per thruster (8), got 3"
    );
    let mut bad = [0.0; 8];
    bad[2] = f64::NAN;
    assert!(act.step(&command(&bad, &[0.0; 8]), 0.01).is_err());
    assert!(act.step(&command(&[0.0; 8], &[0.0; 8]), 0.0).is_err());
    assert_eq!(act.state().thrust_n.as_slice(), &[0.0; 8]);
    // A fixed thruster has no tilt to start from.
    let mut tilted = ActuatorState::zeros(8).unwrap();
    tilted.tilt_rad[0] = 0.1;
    assert!(matches!(
        Actuators::with_state(common::bluerov2(), tilted),
        Err(ActuatorError::BadState {
            thruster: 0,
            quantity: "tilt_rad",
            ..
        })
    ));
}
