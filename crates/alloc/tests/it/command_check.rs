//! Commands checked before the actuators (`command_check`), by hand, and
//! the thruster stage's two autopilot-side outputs: the counts of commands
//! beyond the nominal limits, and the wrench the autopilot's own thruster
//! model predicts for its commands.

// The prediction must be its parts bit for bit: exact comparisons.
#![allow(clippy::float_cmp)]

use crate::common;

use hmauv_alloc::{
    ActuatorModel, Actuators, CommandLimitCounts, Demand, Layout, NanPolicy, ThrusterStage,
    count_beyond,
};
use hmauv_model::PerThruster;

/// The HM-AUV's control period in the bundled scenarios, s: a servo of
/// 2π rad/s reaches 0.0628 rad within it.
const PERIOD_S: f64 = 0.01;

fn counts(thrust: u64, tilt_rate: u64, tilt_range: u64) -> CommandLimitCounts {
    CommandLimitCounts {
        thrust,
        tilt_rate,
        tilt_range,
    }
}

/// The HM-AUV (±40 N, 2π rad/s continuous servos), by hand: 40 N and
/// −40 N are within, 60 N (1.5× the limit) beyond; a tilt step of exactly
/// ω_max·T_c is within, 0.07 rad beyond, and 3.13 → −3.133 rad is 0.0202
/// rad the short way round (within). Catches a check that reads only one
/// limit, measures the tilt step without wrapping, or lets a NaN through.
#[test]
fn val_count_beyond_by_hand_on_the_hm_auv() {
    let layout = Layout::hm_auv();
    let now = PerThruster::from_slice(&[0.0, 3.13, 0.0]).unwrap();
    let reach = std::f64::consts::TAU * PERIOD_S;
    let within = common::command(&[40.0, -40.0, 0.0], &[reach, -3.133, -reach]);
    assert_eq!(
        count_beyond(&layout, PERIOD_S, &now, &within),
        counts(0, 0, 0)
    );
    let thrust = common::command(&[60.0, -40.0, -40.0001], &[0.0, 3.13, 0.0]);
    assert_eq!(
        count_beyond(&layout, PERIOD_S, &now, &thrust),
        counts(2, 0, 0)
    );
    let tilt = common::command(&[0.0, 0.0, 0.0], &[0.07, 3.13, -0.07]);
    assert_eq!(
        count_beyond(&layout, PERIOD_S, &now, &tilt),
        counts(0, 2, 0)
    );
    let nan = common::command(&[f64::NAN, 0.0, 0.0], &[0.0, f64::NAN, 0.0]);
    assert_eq!(count_beyond(&layout, PERIOD_S, &now, &nan), counts(1, 1, 0));
}

/// A servo with a limited range [−1, 1] rad: a command of 1.2 rad is beyond
/// the range, and from 1.0 rad beyond the rate too (0.2 rad); a servo
/// outside its range is taken where the actuators hold it (clamped).
#[test]
fn val_count_beyond_with_a_limited_tilt_range() {
    let layout = common::modified(|_, s| {
        s.tilt_range_rad = Some([-1.0, 1.0]);
    });
    let now = PerThruster::from_slice(&[1.0, 1.5, -1.0]).unwrap();
    let cmd = common::command(&[0.0; 3], &[1.2, 0.95, -1.0]);
    assert_eq!(count_beyond(&layout, PERIOD_S, &now, &cmd), counts(0, 1, 1));
}

/// The BlueROV2's fixed T200s: a fixed thruster's tilt command is ignored
/// (the actuators ignore it), its forward and reverse limits differ.
#[test]
fn val_count_beyond_on_fixed_thrusters() {
    let layout = common::bluerov2();
    let t = &layout.thrusters()[0];
    let (max, min) = (t.thrust_max_n(), t.thrust_min_n());
    assert!(max != -min, "the T200's limits are asymmetric");
    let now = PerThruster::filled(8).unwrap();
    let mut thrust = [0.0; 8];
    thrust[0] = max;
    thrust[1] = min;
    thrust[2] = -max; // beyond the reverse limit, which is smaller
    let cmd = common::command(&thrust, &[1.0; 8]);
    assert_eq!(count_beyond(&layout, PERIOD_S, &now, &cmd), counts(1, 0, 0));
}

/// The stage counts the commands it holds, before its actuators clip them:
/// commands of 1.5× the thrust limit are counted every period while the
/// actuators' thrust never exceeds 40 N; without `checking_commands` there
/// are no counts. Catches a check on the clipped states.
#[test]
fn val_stage_counts_commands_before_the_actuators() {
    let mut th =
        common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail).checking_commands(PERIOD_S);
    let over = common::command(&[60.0, 60.0, 0.0], &[0.0, 0.0, 0.0]);
    for _ in 0..5 {
        th.command(&Demand::Commands(over)).unwrap();
        for _ in 0..10 {
            th.advance(PERIOD_S / 10.0).unwrap();
            assert!(th.state().thrust_n.iter().all(|f| f.abs() <= 40.0));
        }
    }
    assert_eq!(th.command_limit_counts(), Some(counts(10, 0, 0)));
    let plain = common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    assert_eq!(plain.command_limit_counts(), None);
}

/// The same wrench beyond the thrusters' authority: `exact` (B⁻¹τ, the
/// limits left to the actuators) commands beyond them, `constrained` does
/// not.
#[test]
fn val_exact_commands_beyond_constrained_within() {
    let tau = common::wrench([0.0, 0.0, 0.0, 30.0, 0.0, 0.0]);
    let mut exact =
        common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail).checking_commands(PERIOD_S);
    let mut constrained = common::stage(
        common::constrained(),
        ActuatorModel::Dynamic,
        NanPolicy::Fail,
    )
    .checking_commands(PERIOD_S);
    for th in [&mut exact, &mut constrained] {
        th.command(&Demand::Wrench(tau)).unwrap();
    }
    assert!(exact.command_limit_counts().unwrap().total() > 0);
    assert_eq!(constrained.command_limit_counts(), Some(counts(0, 0, 0)));
}

/// The prediction is the commands driven through actuators of the
/// allocator's (nominal) layout: with a plant whose thrusters lag twice
/// as long, the predicted wrench is, step by step, that of
/// `Actuators` on the nominal layout driven by hand, and not the
/// plant's; with the nominal plant it is the plant's wrench bit for bit.
/// Catches a prediction that reads the plant's actuators.
#[test]
fn val_prediction_runs_the_nominal_thrusters() {
    let nominal = Layout::hm_auv();
    let slow = (0..3).fold(nominal.clone(), |l, i| {
        l.with_dynamics(i, 0.2, std::f64::consts::TAU).unwrap()
    });
    let alloc = || common::exact() as _;
    let mut perturbed = ThrusterStage::new(alloc(), slow, ActuatorModel::Dynamic, NanPolicy::Fail)
        .unwrap()
        .with_prediction();
    let mut same = ThrusterStage::new(
        alloc(),
        nominal.clone(),
        ActuatorModel::Dynamic,
        NanPolicy::Fail,
    )
    .unwrap()
    .with_prediction();
    let mut by_hand = Actuators::new(nominal);
    let cmd = common::command(&[20.0, -10.0, 5.0], &[0.3, -0.2, 0.1]);
    let mut differs = false;
    for _ in 0..3 {
        perturbed.command(&Demand::Commands(cmd)).unwrap();
        same.command(&Demand::Commands(cmd)).unwrap();
        for _ in 0..10 {
            perturbed.advance(PERIOD_S / 10.0).unwrap();
            same.advance(PERIOD_S / 10.0).unwrap();
            by_hand.step(&cmd, PERIOD_S / 10.0).unwrap();
            assert_eq!(
                perturbed.predicted_wrench(),
                Some(by_hand.produced_wrench())
            );
            assert_eq!(same.predicted_wrench(), Some(same.wrench()));
            differs |= perturbed.predicted_wrench() != Some(perturbed.wrench());
        }
    }
    assert!(
        differs,
        "the slow plant's wrench differs from the prediction"
    );
    let plain = common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    assert_eq!(plain.predicted_wrench(), None);
}

/// Ideal actuators: the prediction is the commands' B u on the nominal
/// layout, the plant's wrench bit for bit.
#[test]
fn val_prediction_with_ideal_actuators_is_b_u() {
    let tau = common::wrench([3.0, -1.0, 2.0, 0.1, -0.4, 0.2]);
    let mut th = common::exact_stage(ActuatorModel::Ideal, NanPolicy::Fail).with_prediction();
    th.command(&Demand::Wrench(tau)).unwrap();
    assert_eq!(th.predicted_wrench(), Some(th.wrench()));
    let cmd = common::command(&[20.0, -10.0, 5.0], &[0.3, -0.2, 0.1]);
    th.command(&Demand::Commands(cmd)).unwrap();
    assert_eq!(th.predicted_wrench(), Some(th.wrench()));
}
