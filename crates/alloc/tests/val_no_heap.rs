//! The hot paths allocate nothing: a counting global allocator around
//! `Exact`, `PaperCorrected`, `AsPublished`, the general layout's
//! allocators and `GeneralActuators::step`.

use hmauv_alloc::{
    Allocator, AsPublished, Exact, GeneralActuators, GeneralAllocation, GeneralCommand,
    GeneralLayout, PaperCorrected, ThrusterLayout,
};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

mod common;

#[global_allocator]
static GLOBAL: hmauv_testkit::alloc_count::Counting = hmauv_testkit::alloc_count::Counting;

#[test]
fn val_hot_paths_do_not_allocate() {
    let layout = ThrusterLayout::hm_auv();
    let mut ex = Exact::new(layout.clone());
    let mut pc = PaperCorrected::new(layout.clone()).unwrap();
    let mut ap = AsPublished::new(layout.clone()).unwrap();
    let mut act = GeneralActuators::new(GeneralLayout::from_legacy(&layout));
    let tau = BodyWrench(Vector6::new(3.0, -2.0, 5.0, 0.4, -0.3, 0.2));
    assert!(hmauv_testkit::alloc_count::counting_is_installed());
    let (sink, allocations) = hmauv_testkit::alloc_count::allocations_in(|| {
        let mut sink = 0.0;
        for _ in 0..100 {
            let a = ex.allocate(&tau, &[0.0; 3]).unwrap();
            sink += a.thrust_n[0];
            sink += pc.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[1];
            sink += ap.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[2];
            let cmd = GeneralCommand::from(&GeneralAllocation::from_three(&a));
            act.step(&cmd, 0.01).unwrap();
            sink += act.produced_wrench().0[0];
        }
        sink
    });
    assert!(sink.is_finite());
    assert_eq!(allocations, 0, "hot paths allocated {allocations} times");
}

/// The general layout's `exact` (the BlueROV2's 6×8 B), `constrained`
/// within the limits (its fast path; the QP allocates, as the
/// three-thruster one does), its actuators, and the three-thruster
/// layout's general path allocate nothing either.
#[test]
fn val_general_hot_paths_do_not_allocate() {
    use hmauv_alloc::{AllocStatus, GeneralAllocator, GeneralConstrained, WeightedPinv};
    let rov = common::bluerov2();
    let three = GeneralLayout::from_legacy(&ThrusterLayout::hm_auv());
    let mut ex8 = WeightedPinv::new(rov.clone()).unwrap();
    let mut ex3 = WeightedPinv::new(three).unwrap();
    let mut con = GeneralConstrained::new(rov.clone(), 0.01).unwrap();
    let mut act = GeneralActuators::new(rov);
    let tau = BodyWrench(Vector6::new(3.0, -2.0, 5.0, 0.4, -0.3, 0.2));
    let tilts8 = [0.0; 8];
    let (sink, allocations) = hmauv_testkit::alloc_count::allocations_in(|| {
        let mut sink = 0.0;
        for _ in 0..100 {
            let a = ex8.allocate(&tau, &tilts8).unwrap();
            sink += a.thrust_n[0];
            sink += ex3.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[1];
            let c = con.allocate(&tau, &tilts8).unwrap();
            assert_eq!(c.status, AllocStatus::ExactWithinLimits);
            sink += c.thrust_n[2];
            act.step(&GeneralCommand::from(&a), 0.01).unwrap();
            sink += act.produced_wrench().0[0];
        }
        sink
    });
    assert!(sink.is_finite());
    assert_eq!(
        allocations, 0,
        "general hot paths allocated {allocations} times"
    );
}
