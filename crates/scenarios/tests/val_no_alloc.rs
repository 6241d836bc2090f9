//! The runner's inner loop allocates nothing per step: a counting global
//! allocator sees the same number of allocations for a 1 s and a 20 s run
//! (set-up allocations are per run, not per step).

// A `GlobalAlloc` must be `unsafe impl`; this test file alone opts out of
// the workspace's `unsafe_code = "deny"`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use hmauv_scenarios::Scenario;
use hmauv_scenarios::config::{ActuatorChoice, AllocatorChoice, AttitudeMode};
use hmauv_scenarios::{Setup, run};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_for(duration_s: f64, attitude: AttitudeMode, file: &str) -> usize {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    let mut sc = Scenario::load(&p).unwrap();
    sc.spec.scenario.duration_s = duration_s;
    sc.spec.simulation.attitude = attitude;
    sc.spec.allocation.actuators = ActuatorChoice::Dynamic;
    // Constrained allocation solves QPs when limits bind, and Clarabel
    // allocates there; the loop itself is checked with exact allocation.
    sc.spec.allocation.allocator = AllocatorChoice::Exact;
    let setup = Setup::from_scenario(&sc).unwrap();
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    run(&setup, None).unwrap();
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

/// One test function, so no other test thread allocates meanwhile.
#[test]
fn val_inner_loop_does_not_allocate() {
    for file in [
        "spiral.toml",
        "spiral_feedforward.toml",
        "spiral_sliding_mode.toml",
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
