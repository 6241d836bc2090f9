//! The thruster stage against its parts: what it applies must be what the
//! allocator and the actuators give on their own, for wrench and command
//! demands, ideal and dynamic actuators, the NaN policy, the counts and the
//! timing within a control period — on the HM-AUV's three thrusters and on
//! the BlueROV2's eight.

// The stage must reproduce its parts bit for bit: exact comparisons.
#![allow(clippy::float_cmp)]

use crate::common;

use hmauv_alloc::{
    ActuatorModel, Actuators, Allocator, AsPublished, Command, Demand, Exact, Layout, NanPolicy,
    ThrusterError, ThrusterStage, TiltDirections,
};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

const STEP_S: f64 = 0.001;

/// Ideal actuators apply exactly the allocation's own B u (bit for bit),
/// from the moment of the command, and advancing changes nothing.
#[test]
fn val_ideal_wrench_is_the_allocation() {
    let tau = common::wrench([3.0, -1.0, 2.0, 0.1, -0.4, 0.2]);
    let mut th = common::exact_stage(ActuatorModel::Ideal, NanPolicy::Fail);
    let demanded = th.command(&Demand::Wrench(tau)).unwrap();
    let mut exact = Exact::new(Layout::hm_auv()).unwrap();
    let a = exact.allocate(&tau, &[0.0; 3]).unwrap();
    assert_eq!(demanded, tau);
    assert_eq!(th.wrench(), a.produced);
    assert_eq!(th.state().thrust_n, a.thrust_n);
    assert_eq!(th.state().tilt_rad, a.tilt_rad);
    th.advance(STEP_S).unwrap();
    assert_eq!(th.wrench(), a.produced);
}

/// Dynamic actuators: the wrench at the start of the period is that of the
/// states before they respond (at rest: zero); after each integration step
/// it is that of `Actuators` driven by hand toward the same
/// allocation (its directions reused) over the same steps.
#[test]
fn val_dynamic_wrench_follows_the_states_within_the_period() {
    let tau = common::wrench([3.0, -1.0, 2.0, 0.1, -0.4, 0.2]);
    let mut th = common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    let layout = Layout::hm_auv();
    let mut exact = Exact::new(Layout::hm_auv()).unwrap();
    let mut act = Actuators::new(layout.clone());
    for period in 0..3 {
        th.command(&Demand::Wrench(tau)).unwrap();
        if period == 0 {
            assert_eq!(th.wrench().0.norm(), 0.0, "at rest nothing is applied yet");
        }
        let tilt: [f64; 3] = act.state().tilt_rad.as_slice().try_into().unwrap();
        let a = exact.allocate(&tau, &tilt).unwrap();
        let dirs = TiltDirections::of(&a, &layout);
        for _ in 0..10 {
            th.advance(STEP_S).unwrap();
            act.step_toward(&Command::from(&a), &dirs, STEP_S).unwrap();
            assert_eq!(th.wrench(), act.produced_wrench());
            assert_eq!(th.state(), *act.state());
        }
    }
}

/// A command demand skips allocation: ideal actuators apply B u(commands)
/// (here from `Layout::commanded_wrench`, the same arithmetic), which is
/// also what is reported as demanded.
#[test]
fn val_command_demand_applies_b_u() {
    let (thrust, tilt) = ([5.0, 4.0, -2.0], [0.3, -0.2, 1.0]);
    let mut th = common::exact_stage(ActuatorModel::Ideal, NanPolicy::Fail);
    let demanded = th
        .command(&Demand::Commands(common::command(&thrust, &tilt)))
        .unwrap();
    let expected = Layout::hm_auv().commanded_wrench(&thrust, &tilt);
    assert_eq!(th.wrench(), expected);
    assert_eq!(demanded, expected);
    assert_eq!(th.nan_periods(), 0);
}

/// A non-finite command is refused when it is given, not applied.
#[test]
fn val_non_finite_command_is_refused() {
    let cmd = common::command(&[f64::NAN, 0.0, 0.0], &[0.0; 3]);
    let mut th = common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    let err = th.command(&Demand::Commands(cmd)).unwrap_err();
    assert!(matches!(err, ThrusterError::Actuator(_)), "{err}");
    assert_eq!(th.state().thrust_n.as_slice(), &[0.0; 3]);
}

/// The as-published Eq. 19 gives NaN for this wrench (negative radicand):
/// `fail` refuses the period, `hold_last` holds the previous command and
/// counts the period.
#[test]
fn val_nan_policy() {
    let nan_tau = common::wrench([-5.0, 0.0, 0.0, 0.0, 3.0, 0.0]);
    let mut probe = AsPublished::new(&Layout::hm_auv()).unwrap();
    assert!(
        probe.allocate(&nan_tau, &[0.0; 3]).unwrap().is_nan(),
        "the test wrench must make Eq. 19 give NaN"
    );
    let make = |nan| common::stage(common::as_published(), ActuatorModel::Ideal, nan);
    let mut fail = make(NanPolicy::Fail);
    assert_eq!(
        fail.command(&Demand::Wrench(nan_tau)).unwrap_err(),
        ThrusterError::AllocationNan
    );
    let mut hold = make(NanPolicy::HoldLast);
    let good = common::wrench([5.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    hold.command(&Demand::Wrench(good)).unwrap();
    let (first, first_wrench) = (hold.state(), hold.wrench());
    hold.command(&Demand::Wrench(nan_tau)).unwrap();
    assert_eq!(hold.nan_periods(), 1);
    assert_eq!(hold.state(), first);
    // The held commands' wrench is B u(commands), the allocation's was B u of
    // its own components: equal to rounding (a few ulps of the 5 N wrench).
    let d = (hold.wrench().0 - first_wrench.0).norm();
    assert!(
        d <= 1e-13 * first_wrench.0.norm(),
        "held wrench moved by {d}"
    );
}

/// The as-published formulas do give NaN on the stage sequence's demands
/// (`common::demand`, the sequence `stage_pinned` pins),
/// so the NaN policy is exercised by the pinned runs, not assumed; and every
/// NaN period is one the allocator alone reports as NaN.
#[test]
fn val_the_demands_reach_the_nan_policy() {
    let mut th = common::stage(
        common::as_published(),
        ActuatorModel::Ideal,
        NanPolicy::HoldLast,
    );
    let mut probe = AsPublished::new(&Layout::hm_auv()).unwrap();
    let mut nan = 0;
    for k in 0..400 {
        let tilt: [f64; 3] = th.state().tilt_rad.as_slice().try_into().unwrap();
        nan += u64::from(probe.allocate(&common::demand(k), &tilt).unwrap().is_nan());
        th.command(&Demand::Wrench(common::demand(k))).unwrap();
    }
    assert!(th.nan_periods() > 0);
    assert_eq!(th.nan_periods(), nan);
}

/// Actuator-limited periods count the periods in which the actuators
/// themselves clipped: none for a demand the exact allocator meets within
/// the thrust limits (tilts kept, so no servo moves), every period for a
/// demand beyond them; the period under way is included.
#[test]
fn val_actuator_limited_periods_count_clipping() {
    // Pure surge: the horizontal thrusters share X at zero tilt.
    let within = common::wrench([10.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let beyond = common::wrench([500.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let mut th = common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    let run = |th: &mut ThrusterStage, tau, periods| {
        for _ in 0..periods {
            th.command(&Demand::Wrench(tau)).unwrap();
            for _ in 0..10 {
                th.advance(STEP_S).unwrap();
            }
        }
    };
    run(&mut th, within, 3);
    assert_eq!(th.actuator_limited_periods(), 0);
    run(&mut th, beyond, 4);
    assert_eq!(th.actuator_limited_periods(), 4);
    // The allocator's own count stays 0: `exact` ignores the limits.
    assert_eq!(th.limited_periods(), 0);
    // Ideal actuators take the commands as they are: nothing is clipped.
    let mut ideal = common::exact_stage(ActuatorModel::Ideal, NanPolicy::Fail);
    run(&mut ideal, beyond, 2);
    assert_eq!(ideal.actuator_limited_periods(), 0);
}

/// The stage refuses an allocator built for another number of thrusters.
#[test]
fn val_stage_refuses_mismatched_layouts() {
    let rov = common::bluerov2();
    assert!(
        ThrusterStage::new(
            Box::new(Exact::new(rov).unwrap()),
            Layout::hm_auv(),
            ActuatorModel::Ideal,
            NanPolicy::Fail,
        )
        .is_none()
    );
}

/// On the BlueROV2 the stage applies B u(states) of its actuators: after a
/// long hold of a wrench within limits the states have settled on the
/// commands and the wrench equals the demand (1e-9 relative: e^{−t/T} at
/// t = 1 s, T = 0.0287 s, is far below; the rest is rounding).
#[test]
fn val_stage_flies_the_bluerov2_thrusters() {
    let rov = common::bluerov2();
    let mut g = ThrusterStage::new(
        Box::new(Exact::new(rov.clone()).unwrap()),
        rov,
        ActuatorModel::Dynamic,
        NanPolicy::Fail,
    )
    .unwrap();
    let tau = BodyWrench(Vector6::new(10.0, -5.0, 8.0, 0.5, -0.4, 1.0));
    g.command(&Demand::Wrench(tau)).unwrap();
    assert_eq!(
        g.wrench().0,
        Vector6::zeros(),
        "at rest the thrusters push nothing"
    );
    for _ in 0..1000 {
        g.advance(0.001).unwrap();
    }
    let rel = (g.wrench().0 - tau.0).norm() / tau.0.norm();
    assert!(rel <= 1e-9, "{rel:e}");
    assert!(
        g.command(&Demand::Commands(Command::zeros(3).unwrap()))
            .is_err()
    );
}

/// Saturation counted where it happens: `exact` on the BlueROV2 asked for
/// more than a T200 gives (a 200 N surge: 200/(4/√2) = 70.7 N per
/// horizontal thruster > 50.01 N) has its thrust commands clipped by the
/// actuators in every period; a wrench within the limits in none; ideal
/// actuators never count.
#[test]
fn val_stage_counts_actuator_saturation() {
    let rov = common::bluerov2();
    let stage = |model| {
        ThrusterStage::new(
            Box::new(Exact::new(rov.clone()).unwrap()),
            rov.clone(),
            model,
            NanPolicy::Fail,
        )
        .unwrap()
    };
    let big = BodyWrench(Vector6::new(200.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    let small = BodyWrench(Vector6::new(20.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    for (tau, model, want) in [
        (big, ActuatorModel::Dynamic, 5),
        (small, ActuatorModel::Dynamic, 0),
        (big, ActuatorModel::Ideal, 0),
    ] {
        let mut g = stage(model);
        for _ in 0..5 {
            g.command(&Demand::Wrench(tau)).unwrap();
            for _ in 0..10 {
                g.advance(0.001).unwrap();
            }
        }
        assert_eq!(g.actuator_limited_periods(), want, "{tau:?} {model:?}");
    }
}
