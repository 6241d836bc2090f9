//! The hot paths allocate nothing: a counting global allocator around
//! `Exact`, `PaperCorrected`, `AsPublished`, the general layout's
//! allocators and `Actuators::step`.

use hmauv_alloc::{Actuators, Allocator, AsPublished, Command, Exact, Layout, PaperCorrected};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

use crate::common;

#[test]
fn val_hot_paths_do_not_allocate() {
    let layout = Layout::hm_auv();
    let mut ex = Exact::new(layout.clone()).unwrap();
    let mut pc = PaperCorrected::new(&layout).unwrap();
    let mut ap = AsPublished::new(&layout).unwrap();
    let mut act = Actuators::new(layout.clone());
    let tau = BodyWrench(Vector6::new(3.0, -2.0, 5.0, 0.4, -0.3, 0.2));
    assert!(hmauv_testkit::alloc_count::counting_is_installed());
    let (sink, allocations) = hmauv_testkit::alloc_count::allocations_in(|| {
        let mut sink = 0.0;
        for _ in 0..100 {
            let a = ex.allocate(&tau, &[0.0; 3]).unwrap();
            sink += a.thrust_n[0];
            sink += pc.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[1];
            sink += ap.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[2];
            let cmd = Command::from(&a);
            act.step(&cmd, 0.01).unwrap();
            sink += act.produced_wrench().0[0];
        }
        sink
    });
    assert!(sink.is_finite());
    assert_eq!(allocations, 0, "hot paths allocated {allocations} times");
}

/// The general layout's `exact` (the BlueROV2's 6×8 B), `constrained`
/// within the limits (its fast path), its actuators, and the
/// three-thruster layout's general path allocate nothing either.
#[test]
fn val_hot_paths_do_not_allocate_on_any_layout() {
    use hmauv_alloc::{AllocStatus, Allocator, Constrained, Exact};
    let rov = common::bluerov2();
    let three = Layout::hm_auv();
    let mut ex8 = Exact::new(rov.clone()).unwrap();
    let mut ex3 = Exact::new(three).unwrap();
    let mut con = Constrained::new(rov.clone(), 0.01).unwrap();
    let mut act = Actuators::new(rov);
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
            act.step(&Command::from(&a), 0.01).unwrap();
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

/// `constrained` beyond the limits — the active-set QP — allocates
/// nothing on either vehicle: the BlueROV2 (box constraints, ε > 0) and
/// the HM-AUV (sectors, discs active, so Newton on their multipliers
/// runs), with the QP confirmed to have run and not fallen back to
/// Clarabel (which allocates). Catches a `Vec` in the saturated path (the
/// pieces, the linear term, the projection, or the solver's workspace).
#[test]
fn val_saturated_constrained_does_not_allocate() {
    use hmauv_alloc::{AllocStatus, Constrained};
    let tau = BodyWrench(Vector6::new(300.0, -200.0, 150.0, 20.0, -30.0, 25.0));
    for (layout, tilts) in [
        (common::bluerov2(), vec![0.0; 8]),
        (Layout::hm_auv(), vec![0.3, -0.4, 2.0]),
    ] {
        let mut con = Constrained::new(layout, 0.01).unwrap();
        let (sink, allocations) = hmauv_testkit::alloc_count::allocations_in(|| {
            let mut sink = 0.0;
            for k in 0..100 {
                let t = BodyWrench(tau.0 * (1.0 + 0.01 * f64::from(k)));
                let c = con.allocate(&t, &tilts).unwrap();
                assert_eq!(c.status, AllocStatus::Optimized);
                sink += c.thrust_n[1];
            }
            sink
        });
        assert!(sink.is_finite());
        assert_eq!(con.qp_solves(), 100);
        assert_eq!(con.clarabel_solves(), 0);
        assert_eq!(
            allocations, 0,
            "the saturated path allocated {allocations} times"
        );
    }
}
