//! Criterion benchmarks of one `Controller::update` call per controller, at a
//! non-trivial attitude on the spiral's reference.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hmauv_control::{
    Controller, Measurement, Pid, PidConfig, PidFeedforward, PidGains, PoleDesign, Reference,
    SlidingMode, SlidingModeGains,
};
use hmauv_model::{BodyVelocity, NedPose, NedPoseAccel, NedPoseRate, Vehicle};
use hmauv_model::{SpheroidSpec, from_spheroid};
use nalgebra::Vector6;

fn inputs() -> (Reference, Measurement) {
    let r = Reference {
        eta_d: NedPose(Vector6::new(1.0, 0.5, 2.0, 0.8, -0.4, 1.1)),
        eta_d_dot: NedPoseRate(Vector6::new(0.1, 0.3, 0.25, 0.9, -0.2, 0.25)),
        eta_d_ddot: NedPoseAccel(Vector6::new(-0.1, 0.02, 0.0, -0.3, -0.1, 0.0)),
    };
    let m = Measurement::from_euler(
        NedPose(Vector6::new(0.98, 0.52, 1.99, 0.75, -0.38, 1.12)),
        BodyVelocity(Vector6::new(0.3, -0.05, 0.1, 0.85, -0.15, 0.3)),
    );
    (r, m)
}

fn bench(c: &mut Criterion) {
    let v = Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap();
    let gains = PidGains::pole_placement(&v, &PoleDesign::uniform(2.0, 1.0, 5.0)).unwrap();
    let pid = Pid::new(PidConfig {
        gains,
        ..PidConfig::default()
    })
    .unwrap();
    let (r, m) = inputs();
    let mut ctrls: Vec<Box<dyn Controller>> = vec![
        Box::new(pid.clone()),
        Box::new(PidFeedforward::new(pid, v.clone())),
        Box::new(SlidingMode::new(SlidingModeGains::design(&v, 1.0, 0.5, 0.1), v).unwrap()),
    ];
    for ctrl in ctrls.iter_mut() {
        let name = format!("update/{}", ctrl.name());
        let mut t = 0.0;
        c.bench_function(&name, |b| {
            b.iter(|| {
                t += 0.01;
                black_box(ctrl.update(t, 0.01, black_box(&r), black_box(&m)).unwrap())
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
