//! The runner's inner loop allocates nothing per step: a counting global
//! allocator sees the same number of allocations for a 1 s and a 20 s run
//! (set-up allocations are per run, not per step).

use crate::kit::load;
use hmauv_scenarios::run;
use hmauv_scenarios::{ActuatorChoice, AllocatorChoice, AttitudeMode};
use hmauv_testkit::alloc_count::{allocations_in, counting_is_installed};

fn allocations_for(duration_s: f64, attitude: AttitudeMode, file: &str) -> usize {
    let mut sc = load::scenario(file);
    sc.spec.scenario.set_duration(duration_s);
    sc.spec.simulation.attitude = attitude;
    sc.spec.allocation.actuators = ActuatorChoice::Dynamic;
    // Constrained allocation solves QPs when limits bind, and Clarabel
    // allocates there; the loop itself is checked with exact allocation.
    sc.spec.allocation.allocator = AllocatorChoice::Exact;
    let setup = load::setup(&sc);
    allocations_in(|| run(&setup, None).unwrap()).1
}

/// The count is the measuring thread's own (the kit's allocator), so the
/// harness's threads cannot disturb it.
#[test]
fn val_inner_loop_does_not_allocate() {
    assert!(counting_is_installed());
    for file in [
        "spiral.toml",
        "spiral_feedforward.toml",
        "spiral_sliding_mode.toml",
        // Eight fixed thrusters: the general stage and `Exact`.
        "bluerov2_spiral.toml",
        "bluerov2_station_keeping_current.toml",
    ] {
        for att in [AttitudeMode::Euler, AttitudeMode::Quaternion] {
            let short = allocations_for(1.0, att, file);
            let long = allocations_for(20.0, att, file);
            assert_eq!(
                short, long,
                "{file} {att:?}: {short} allocations in 1 s, {long} in 20 s"
            );
        }
    }
}
