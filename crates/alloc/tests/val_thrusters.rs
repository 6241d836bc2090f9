//! The thruster stage against its parts: what it applies must be what the
//! allocator and the actuators give on their own, for wrench and command
//! demands, ideal and dynamic actuators, and the NaN policy.

// The stage must reproduce its parts bit for bit: exact comparisons.
#![allow(clippy::float_cmp)]

mod common;

use hmauv_alloc::{
    ActuatorCommand, ActuatorModel, Actuators, Allocator, AsPublished, Demand, Exact, NanPolicy,
    ThrustComponents, ThrusterError, ThrusterLayout, Thrusters,
};

const PERIOD_S: f64 = 0.01;

fn stage(model: ActuatorModel, nan: NanPolicy) -> Thrusters {
    let layout = ThrusterLayout::hm_auv();
    Thrusters::new(Box::new(Exact::new(layout.clone())), layout, model, nan)
}

/// Ideal actuators apply exactly the allocation's own B u (bit for bit).
#[test]
fn val_ideal_wrench_is_the_allocation() {
    let tau = common::wrench([3.0, -1.0, 2.0, 0.1, -0.4, 0.2]);
    let mut th = stage(ActuatorModel::Ideal, NanPolicy::Fail);
    let applied = th.apply(&Demand::Wrench(tau), PERIOD_S).unwrap();
    let mut exact = Exact::new(ThrusterLayout::hm_auv());
    let a = exact.allocate(&tau, &[0.0; 3]).unwrap();
    assert_eq!(applied.wrench, a.produced);
    assert_eq!(applied.demanded, tau);
    assert_eq!(applied.state.thrust_n, a.thrust_n);
    assert_eq!(applied.state.tilt_rad, a.tilt_rad);
}

/// Dynamic actuators apply the wrench of their states after one period,
/// the same as driving `Actuators` by hand with the allocation.
#[test]
fn val_dynamic_wrench_is_the_actuator_states() {
    let tau = common::wrench([3.0, -1.0, 2.0, 0.1, -0.4, 0.2]);
    let mut th = stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    let layout = ThrusterLayout::hm_auv();
    let mut exact = Exact::new(layout.clone());
    let mut act = Actuators::new(layout);
    for _ in 0..5 {
        let applied = th.apply(&Demand::Wrench(tau), PERIOD_S).unwrap();
        let a = exact.allocate(&tau, &act.state().tilt_rad).unwrap();
        act.step_allocation(&a, PERIOD_S).unwrap();
        assert_eq!(applied.wrench, act.produced_wrench());
        assert_eq!(applied.state, *act.state());
    }
}

/// A command demand skips allocation: ideal actuators apply B u(commands),
/// which is also what is reported as demanded.
#[test]
fn val_command_demand_applies_b_u() {
    let cmd = ActuatorCommand {
        thrust_n: [5.0, 4.0, -2.0],
        tilt_rad: [0.3, -0.2, 1.0],
    };
    let mut th = stage(ActuatorModel::Ideal, NanPolicy::Fail);
    let applied = th.apply(&Demand::Commands(cmd), PERIOD_S).unwrap();
    let expected = ThrusterLayout::hm_auv()
        .matrix()
        .wrench(&ThrustComponents::from_polar(&cmd.thrust_n, &cmd.tilt_rad));
    assert_eq!(applied.wrench, expected);
    assert_eq!(applied.demanded, expected);
    assert_eq!(th.nan_periods(), 0);
}

/// A non-finite command is refused by the actuators, not applied.
#[test]
fn val_non_finite_command_is_refused() {
    let cmd = ActuatorCommand {
        thrust_n: [f64::NAN, 0.0, 0.0],
        tilt_rad: [0.0; 3],
    };
    let mut th = stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    let err = th.apply(&Demand::Commands(cmd), PERIOD_S).unwrap_err();
    assert!(matches!(err, ThrusterError::Actuator(_)), "{err}");
}

/// The as-published Eq. 19 gives NaN for a pure heave demand with negative
/// surge (negative radicand): `fail` refuses the period, `hold_last` holds
/// the previous command and counts the period.
#[test]
fn val_nan_policy() {
    let layout = ThrusterLayout::hm_auv();
    let nan_tau = common::wrench([-5.0, 0.0, 0.0, 0.0, 3.0, 0.0]);
    let mut probe = AsPublished::new(layout.clone()).unwrap();
    assert!(
        probe.allocate(&nan_tau, &[0.0; 3]).unwrap().is_nan(),
        "the test wrench must make Eq. 19 give NaN"
    );
    let make = |nan| {
        Thrusters::new(
            Box::new(AsPublished::new(layout.clone()).unwrap()),
            layout.clone(),
            ActuatorModel::Ideal,
            nan,
        )
    };
    let mut fail = make(NanPolicy::Fail);
    assert_eq!(
        fail.apply(&Demand::Wrench(nan_tau), PERIOD_S).unwrap_err(),
        ThrusterError::AllocationNan
    );
    let mut hold = make(NanPolicy::HoldLast);
    let good = common::wrench([5.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let first = hold.apply(&Demand::Wrench(good), PERIOD_S).unwrap();
    let held = hold.apply(&Demand::Wrench(nan_tau), PERIOD_S).unwrap();
    assert_eq!(hold.nan_periods(), 1);
    assert_eq!(held.state, first.state);
    assert!(held.wrench.0.iter().all(|v| v.is_finite()));
}
