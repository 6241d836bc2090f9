//! The closed-loop runner: determinism, tracking with a perfect model,
//! divergence and singularity reporting.

use crate::kit::harness::{Expectation, check_run};
use crate::kit::load::scenario;
use hmauv_scenarios::Scenario;
use hmauv_scenarios::timeseries_csv;
use hmauv_scenarios::{
    ActuatorChoice, AllocatorChoice, AttitudeMode, ControllerSpec, NanPolicyChoice,
};
use hmauv_scenarios::{RunError, Setup, run};

fn run_csv(sc: &Scenario) -> Vec<u8> {
    let setup = Setup::from_scenario(sc).unwrap();
    let mut log = Vec::new();
    run(&setup, Some(&mut log)).unwrap();
    timeseries_csv(&log)
}

/// Same inputs, bit-identical output: two fresh runs, and a rerun of the same
/// setup (controller reset between runs).
#[test]
fn regress_runner_is_deterministic() {
    let mut sc = scenario("spiral.toml");
    sc.spec.scenario.duration_s = 20.0;
    let a = run_csv(&sc);
    let b = run_csv(&sc);
    assert!(a == b, "two runs differ");
    let setup = Setup::from_scenario(&sc).unwrap();
    let r1 = run(&setup, None).unwrap();
    let r2 = run(&setup, None).unwrap();
    // Debug output prints every float in shortest round-trip form, so equal
    // strings mean bit-identical results (NaN fields included, which `==`
    // would call unequal).
    assert!(
        format!("{r1:?}") == format!("{r2:?}"),
        "rerun after reset differs"
    );
    assert!(a.len() > 10_000);
}

/// With ideal actuators, exact allocation and the plant's own model, PID +
/// feedforward tracks the spiral (both ω) to within the zero-order-hold
/// error: measured 4.7e-4 m / 5.4e-4 rad at 100 Hz; asserted 2e-3 (4×).
#[test]
fn val_feedforward_tracks_spiral_with_ideal_actuators() {
    for omega in [std::f64::consts::PI / 10.0, std::f64::consts::PI / 16.0] {
        let mut sc = scenario("spiral_feedforward.toml");
        sc.spec.allocation.actuators = ActuatorChoice::Ideal;
        if let Some(hmauv_scenarios::TrajectorySpec::LogSpiral(s)) = &mut sc.spec.trajectory {
            s.omega_rad_s = omega;
        }
        sc.spec.simulation.initial = hmauv_scenarios::InitialCondition::OnTrajectory;
        check_run(
            &sc,
            &Expectation {
                max_abs_error: Some(2e-3),
                ..Expectation::completes(
                    "zero-order-hold error of a perfect model: measured 5.4e-4, bound 4x",
                )
            },
        );
    }
}

/// The acrobatic loop through θ = ±90° in the Euler-angle state stops with
/// an error that names the time and suggests the quaternion state; in the
/// quaternion state it completes.
#[test]
fn val_euler_singularity_is_reported() {
    // The sliding-mode controller works on quaternions and steers through
    // vertical; the Euler-angle integrator state cannot follow.
    let mut sc = scenario("acrobatic_loop.toml");
    sc.spec.simulation.attitude = AttitudeMode::Euler;
    assert!(matches!(
        sc.spec.controller,
        ControllerSpec::SlidingMode { .. }
    ));
    let setup = Setup::from_scenario(&sc).unwrap();
    let err = run(&setup, None).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("quaternion"), "{msg}");
    assert!(msg.contains("t = "), "{msg}");
    let sc = scenario("acrobatic_loop.toml");
    let setup = Setup::from_scenario(&sc).unwrap();
    let r = run(&setup, None).unwrap();
    assert!(
        r.metrics.attitude_angle.max_abs < 0.05,
        "loop attitude error {}",
        r.metrics.attitude_angle.max_abs
    );
}

/// A wrench that drives the vehicle past the stated bound stops the run
/// with the time and the state named.
#[test]
fn val_divergence_names_time_and_state() {
    let mut sc = scenario("open_loop_model_check.toml");
    sc.spec.simulation.max_speed = 0.5;
    let setup = Setup::from_scenario(&sc).unwrap();
    match run(&setup, None) {
        Err(RunError::Diverged { t_s, what }) => {
            assert!(t_s > 0.0 && t_s < 30.0);
            assert!(what.contains("max_speed"), "{what}");
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}

/// As-published allocation produces NaN; under `fail` the run stops naming
/// the time, under `hold_last` it completes and counts the periods, and the
/// log marks exactly those periods (`allocation_held`, which the figures
/// draw): a flag set a period late, or on every period after the first
/// hold, fails the count or the first-hold check.
#[test]
fn val_as_published_nan_is_counted_or_fatal() {
    let mut sc = scenario("spiral_as_published.toml");
    sc.spec.scenario.duration_s = 20.0;
    sc.spec.allocation.nan_policy = NanPolicyChoice::Fail;
    assert_eq!(sc.spec.allocation.allocator, AllocatorChoice::AsPublished);
    let setup = Setup::from_scenario(&sc).unwrap();
    let err = run(&setup, None).unwrap_err();
    assert!(
        matches!(
            err,
            RunError::Thrusters {
                source: hmauv_alloc::ThrusterError::AllocationNan,
                ..
            }
        ),
        "{err}"
    );
    sc.spec.allocation.nan_policy = NanPolicyChoice::HoldLast;
    let setup = Setup::from_scenario(&sc).unwrap();
    let mut log = Vec::new();
    let r = run(&setup, Some(&mut log)).unwrap();
    assert!(r.alloc_nan_periods > 0);
    let held = log.iter().filter(|row| row.allocation_held).count() as u64;
    assert_eq!(held, r.alloc_nan_periods);
    assert!(
        log.iter().any(|row| !row.allocation_held),
        "every period held"
    );
    // The first held period is the one the fatal run stopped at.
    let first = log.iter().find(|row| row.allocation_held).unwrap();
    assert!(
        err.to_string().contains(&format!("{}", first.t_s))
            || err.to_string().contains(&format!("{:.4}", first.t_s)),
        "first held at t = {} s, fatal: {err}",
        first.t_s
    );
}

/// The open-loop check scenario against an independent computation: pure
/// surge from rest under X = 10 N obeys (m − X_u̇) u̇ = X − d_l u − d_q u|u|,
/// whose terminal speed solves d_q u² + d_l u = X. After 60 s (30 time
/// constants: the slowest, near u_term, is (m − X_u̇)/(d_l + 2 d_q u) ≈ 2 s)
/// u matches it to 1e-6.
#[test]
fn val_open_loop_surge_terminal_speed() {
    let mut sc = scenario("open_loop_model_check.toml");
    sc.spec.scenario.duration_s = 60.0;
    sc.spec.open_loop.as_mut().unwrap().schedule.truncate(1);
    let setup = Setup::from_scenario(&sc).unwrap();
    let r = run(&setup, None).unwrap();
    let p = setup.plant().vehicle().params();
    let (dl, dq) = (-p.damping.linear[0], -p.damping.quadratic[0]);
    let u_term = (-dl + (dl * dl + 4.0 * dq * 10.0).sqrt()) / (2.0 * dq);
    approx::assert_relative_eq!(r.final_nu.0[0], u_term, max_relative = 1e-6);
}

/// The tuner never returns worse gains than it started from (Nelder–Mead
/// keeps its best vertex) and, on the yaw step, improves the normalised ISE.
#[test]
fn val_tuner_reduces_cost() {
    let sc = scenario("step_yaw.toml");
    let out = hmauv_scenarios::tune(&sc, 40).unwrap();
    assert!(
        out.result.optim.value < out.initial_cost,
        "{} !< {}",
        out.result.optim.value,
        out.initial_cost
    );
    // Exactly the budget: the optimiser once overshot it by a whole
    // simplex (19 runs for the 18 gains).
    assert_eq!(out.result.optim.evaluations, 40);
    let f = hmauv_scenarios::gains_file(&out, "hmauv tune …");
    assert!(f.produced_by.is_some());
}
