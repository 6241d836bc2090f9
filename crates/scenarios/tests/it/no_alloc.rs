//! The runner's inner loop allocates nothing per step: a counting global
//! allocator sees the same number of allocations for a 1 s and a 20 s run
//! (set-up allocations are per run, not per step); the NMPC's solver
//! allocates once per solve, inside OpEn.

use crate::kit::load;
use hmauv_scenarios::run;
use hmauv_scenarios::{ActuatorChoice, AllocatorChoice, AttitudeMode};
use hmauv_testkit::alloc_count::{allocations_in, counting_is_installed};

fn allocations_for(
    duration_s: f64,
    attitude: AttitudeMode,
    file: &str,
    allocator: Option<AllocatorChoice>,
) -> usize {
    let mut sc = load::scenario(file);
    sc.spec.scenario.set_duration(duration_s);
    // The loss-of-control monitor watches every period, with bounds it
    // never reaches: a flag allocates its message once, which is not the
    // per-step loop counted here (and the shortened run's transient
    // would flag the spiral's start from rest).
    let m = &mut sc.spec.monitor;
    m.tilt_error_deg = 180.0;
    m.tilt_error_limit_deg = 180.0;
    m.position_error_m = 1e9;
    m.saturation_window_s = 1e9;
    m.servo_reversal_deg = 180.0;
    sc.spec.simulation.attitude = attitude;
    sc.spec.allocation.actuators = ActuatorChoice::Dynamic;
    if let Some(a) = allocator {
        sc.spec.allocation.allocator = a;
    }
    let setup = load::setup(&sc);
    allocations_in(|| run(&setup, None).unwrap()).1
}

/// The count is the measuring thread's own (the kit's allocator), so the
/// harness's threads cannot disturb it.
#[test]
fn val_inner_loop_does_not_allocate() {
    assert!(counting_is_installed());
    // Each file's own allocator: `exact`, or `constrained`, whose limits
    // bind in many periods of the HM-AUV's spirals from rest (the
    // active-set QP's path; `limited_periods_bind` checks it does); the
    // NMPC plans the thrusters itself; the BlueROV2 also with
    // `constrained` (its saturated path is covered in hmauv-alloc's
    // `no_heap`).
    let constrained = Some(AllocatorChoice::Constrained);
    for (file, allocator) in [
        ("spiral.toml", None),
        ("spiral_feedforward.toml", None),
        ("spiral_sliding_mode.toml", None),
        ("spiral_tuned.toml", None),
        ("spiral_tuned_observer.toml", None),
        // Eight fixed thrusters: the general stage and `Exact`.
        ("bluerov2_spiral.toml", None),
        ("bluerov2_spiral.toml", constrained),
        ("bluerov2_station_keeping_current.toml", None),
        // On the estimate: the sensors, their latency queues and the
        // filter, every step.
        ("spiral_estimated.toml", None),
        ("station_keeping_estimated.toml", None),
        // Fins and a propeller: the torpedo autopilot (and ILOS), the
        // fins' wrench from the flow, the hull's terms, the torpedo
        // metrics.
        ("remus100_depth_heading.toml", None),
        ("remus100_lawnmower_ilos.toml", None),
    ] {
        for att in [AttitudeMode::Euler, AttitudeMode::Quaternion] {
            let short = allocations_for(1.0, att, file, allocator);
            if file == "spiral_tuned.toml" {
                limited_periods_bind(att);
            }
            let long = allocations_for(20.0, att, file, allocator);
            assert_eq!(
                short, long,
                "{file} {allocator:?} {att:?}: {short} allocations in 1 s, {long} in 20 s"
            );
        }
    }
}

/// The NMPC's loop allocates only inside its solver: OpEn's PANOC builds
/// its Lipschitz estimator, with a workspace of the plan's size, at the
/// start of every solve (`PANOCEngine::init`), about one allocation per
/// control period (measured 1910 in the 1900 extra periods of 20 s against
/// 1 s, 100 Hz). Held to at most 1.05 per period: any allocation in the
/// runner's, the prediction's or the thruster stage's steps would add ten
/// per period (ten integration steps) or more.
#[test]
fn val_nmpc_loop_allocates_only_in_its_solver() {
    assert!(counting_is_installed());
    for att in [AttitudeMode::Euler, AttitudeMode::Quaternion] {
        let short = allocations_for(1.0, att, "spiral_nmpc.toml", None);
        let long = allocations_for(20.0, att, "spiral_nmpc.toml", None);
        let per_period = (long - short) as f64 / 1900.0;
        assert!(
            (0.9..=1.05).contains(&per_period),
            "{att:?}: {short} allocations in 1 s, {long} in 20 s: {per_period} per period"
        );
    }
}

/// The tuned PID's spiral from rest drives the constrained allocator to
/// its limits in its first second (so the check above covers the QP).
fn limited_periods_bind(attitude: AttitudeMode) {
    let mut sc = load::scenario("spiral_tuned.toml");
    sc.spec.scenario.set_duration(1.0);
    sc.spec.simulation.attitude = attitude;
    let r = run(&load::setup(&sc), None).unwrap();
    assert!(r.alloc_limited_periods > 10, "{}", r.alloc_limited_periods);
}
