//! The hot paths allocate nothing: a counting global allocator around
//! `Exact`, `PaperCorrected`, `AsPublished` and `Actuators::step`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use hmauv_alloc::{
    ActuatorCommand, Actuators, Allocator, AsPublished, Exact, PaperCorrected, ThrusterLayout,
};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn val_hot_paths_do_not_allocate() {
    let layout = ThrusterLayout::hm_auv();
    let mut ex = Exact::new(layout.clone());
    let mut pc = PaperCorrected::new(layout.clone()).unwrap();
    let mut ap = AsPublished::new(layout.clone()).unwrap();
    let mut act = Actuators::new(layout);
    let tau = BodyWrench(Vector6::new(3.0, -2.0, 5.0, 0.4, -0.3, 0.2));
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut sink = 0.0;
    for _ in 0..100 {
        let a = ex.allocate(&tau, &[0.0; 3]).unwrap();
        sink += a.thrust_n[0];
        sink += pc.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[1];
        sink += ap.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[2];
        act.step(&ActuatorCommand::from(&a), 0.01).unwrap();
        sink += act.produced_wrench().0[0];
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(sink.is_finite());
    assert_eq!(
        after - before,
        0,
        "hot paths allocated {} times",
        after - before
    );
}
