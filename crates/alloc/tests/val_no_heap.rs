//! The hot paths allocate nothing: a counting global allocator around
//! `Exact`, `PaperCorrected`, `AsPublished` and `Actuators::step`.

use hmauv_alloc::{
    ActuatorCommand, Actuators, Allocator, AsPublished, Exact, PaperCorrected, ThrusterLayout,
};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

#[global_allocator]
static GLOBAL: hmauv_testkit::alloc_count::Counting = hmauv_testkit::alloc_count::Counting;

#[test]
fn val_hot_paths_do_not_allocate() {
    let layout = ThrusterLayout::hm_auv();
    let mut ex = Exact::new(layout.clone());
    let mut pc = PaperCorrected::new(layout.clone()).unwrap();
    let mut ap = AsPublished::new(layout.clone()).unwrap();
    let mut act = Actuators::new(layout);
    let tau = BodyWrench(Vector6::new(3.0, -2.0, 5.0, 0.4, -0.3, 0.2));
    assert!(hmauv_testkit::alloc_count::counting_is_installed());
    let (sink, allocations) = hmauv_testkit::alloc_count::allocations_in(|| {
        let mut sink = 0.0;
        for _ in 0..100 {
            let a = ex.allocate(&tau, &[0.0; 3]).unwrap();
            sink += a.thrust_n[0];
            sink += pc.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[1];
            sink += ap.allocate(&tau, &[0.0; 3]).unwrap().thrust_n[2];
            act.step(&ActuatorCommand::from(&a), 0.01).unwrap();
            sink += act.produced_wrench().0[0];
        }
        sink
    });
    assert!(sink.is_finite());
    assert_eq!(allocations, 0, "hot paths allocated {allocations} times");
}
