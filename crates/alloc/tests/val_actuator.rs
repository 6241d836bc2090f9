//! Actuator dynamics against hand computation.

#![allow(clippy::needless_range_loop)] // index loops over the 3 thrusters / 6 DOF read best

mod common;

use approx::assert_relative_eq;
use core::f64::consts::{FRAC_PI_2, TAU};
use hmauv_alloc::{ActuatorCommand, ActuatorError, ActuatorState, Actuators, ThrusterLayout};

fn cmd(thrust: [f64; 3], tilt: [f64; 3]) -> ActuatorCommand {
    ActuatorCommand {
        thrust_n: thrust,
        tilt_rad: tilt,
    }
}

#[test]
fn val_thrust_lag_by_hand() {
    // T = 0.1 s, dt = 0.01 s, 0 → 10 N: f₁ = 10(1 − e^{−0.1}) = 0.951625819640404
    // and after ten steps f = 10(1 − e^{−1}) = 6.321205588285577 (exact ZOH).
    let mut act = Actuators::new(ThrusterLayout::hm_auv());
    let c = cmd([10.0, 10.0, 10.0], [0.0; 3]);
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
    let mut one = Actuators::new(ThrusterLayout::hm_auv());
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
    let mut act = Actuators::new(ThrusterLayout::hm_auv());
    act.step(&cmd([100.0, -100.0, 0.0], [0.0; 3]), 0.01)
        .unwrap();
    let k = 1.0 - (-0.1f64).exp();
    assert_relative_eq!(act.state().thrust_n[0], 40.0 * k, max_relative = 1e-13);
    assert_relative_eq!(act.state().thrust_n[1], -40.0 * k, max_relative = 1e-13);
    for _ in 0..2000 {
        act.step(&cmd([100.0, -100.0, 0.0], [0.0; 3]), 0.01)
            .unwrap();
    }
    assert!(act.state().thrust_n[0] <= 40.0);
    assert_relative_eq!(act.state().thrust_n[0], 40.0, max_relative = 1e-12);
}

#[test]
fn val_servo_rate_limit_by_hand() {
    // 2π rad/s, dt = 0.01 s → 0.0628318... rad per step. 0 → 1 rad: after 15
    // steps 15·0.02π = 0.942477796, the 16th step lands on 1 exactly.
    let mut act = Actuators::new(ThrusterLayout::hm_auv());
    let c = cmd([0.0; 3], [1.0, -1.0, 0.0]);
    for _ in 0..15 {
        act.step(&c, 0.01).unwrap();
    }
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
}

#[test]
fn val_servo_takes_shortest_way_and_wraps() {
    // From 3.0 to −3.0 rad: the short way is +0.2832 rad through π, not
    // −6 rad through 0. Step 1: 3.0 + 0.0628 = 3.0628; step 4:
    // 3.0 + 4·0.0628 − 2π = −3.0319 (wrapped); step 5: −3.0.
    let state = ActuatorState {
        thrust_n: [0.0; 3],
        tilt_rad: [3.0, 0.0, 0.0],
    };
    let mut act = Actuators::with_state(ThrusterLayout::hm_auv(), state).unwrap();
    let c = cmd([0.0; 3], [-3.0, 0.0, 0.0]);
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
    let layout = common::modified(|_, s| s.tilt_range_rad = Some([-0.5, 0.5]));
    let mut act = Actuators::new(layout);
    for _ in 0..100 {
        act.step(&cmd([0.0; 3], [3.0, -3.0, 0.2]), 0.01).unwrap();
    }
    assert_relative_eq!(act.state().tilt_rad[0], 0.5);
    assert_relative_eq!(act.state().tilt_rad[1], -0.5);
    assert_relative_eq!(act.state().tilt_rad[2], 0.2, max_relative = 1e-14);
}

#[test]
fn val_produced_wrench_from_states_not_commands() {
    // Right thruster at 8 N pointing down (tilt π/2): Z = 8, K = 0.15·8 = 1.2,
    // M = −0.1·8 = −0.8 (hand, from r₁ × F). The command (40 N forward) has
    // not been reached and must not appear.
    let state = ActuatorState {
        thrust_n: [8.0, 0.0, 0.0],
        tilt_rad: [FRAC_PI_2, 0.0, 0.0],
    };
    let act = Actuators::with_state(ThrusterLayout::hm_auv(), state).unwrap();
    let w = act.produced_wrench().0;
    let expected = [0.0, 0.0, 8.0, 1.2, -0.8, 0.0];
    for i in 0..6 {
        assert_relative_eq!(w[i], expected[i], epsilon = 1e-14);
    }
}

#[test]
fn val_actuator_errors() {
    let mut act = Actuators::new(ThrusterLayout::hm_auv());
    assert!(matches!(
        act.step(&cmd([f64::NAN, 0.0, 0.0], [0.0; 3]), 0.01),
        Err(ActuatorError::NonFiniteCommand { thruster: 0, .. })
    ));
    assert!(matches!(
        act.step(&cmd([0.0; 3], [0.0; 3]), 0.0),
        Err(ActuatorError::BadStep { .. })
    ));
    let bad = ActuatorState {
        thrust_n: [50.0, 0.0, 0.0],
        tilt_rad: [0.0; 3],
    };
    assert!(Actuators::with_state(ThrusterLayout::hm_auv(), bad).is_err());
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
    use hmauv_alloc::{Allocator, Exact};
    use hmauv_model::BodyWrench;
    use nalgebra::Vector6;
    let layout = ThrusterLayout::hm_auv();
    let mut exact = Exact::new(layout.clone());
    let mut by_cmd = Actuators::new(layout.clone());
    let mut by_alloc = Actuators::new(layout);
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
        let a = exact.allocate(&tau, &by_cmd.state().tilt_rad).unwrap();
        let before = by_cmd.state().tilt_rad;
        by_cmd.step(&ActuatorCommand::from(&a), 0.01).unwrap();
        by_alloc.step_allocation(&a, 0.01).unwrap();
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
