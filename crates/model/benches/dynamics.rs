//! Criterion benchmarks: one derivative evaluation and one RK4 step, for the
//! Euler-angle and the quaternion state of the default HM-AUV.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hmauv_model::OdeSystem;
use hmauv_model::{
    BodyVelocity, BodyWrench, EulerDynamics, EulerState, EulerZyx, FixedStep, NedPose,
    QuatDynamics, QuatState, Vec3, Vehicle,
};
use hmauv_model::{SpheroidSpec, from_spheroid};
use nalgebra::Vector6;

fn bench(c: &mut Criterion) {
    let v = Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap();
    let tau = BodyWrench(Vector6::new(5.0, 2.0, -3.0, 0.3, 0.5, -0.4));
    let s = EulerState {
        eta: NedPose::new(Vec3::new(1.0, 2.0, 3.0), EulerZyx::new(0.3, -0.4, 1.0)),
        nu: BodyVelocity(Vector6::new(0.5, -0.2, 0.1, 0.4, -0.3, 0.2)),
    };
    let xe = s.to_vector();
    let xq = QuatState::from_euler(&s).to_vector();
    let se = EulerDynamics {
        vehicle: &v,
        tau,
        current: None,
    };
    let sq = QuatDynamics {
        vehicle: &v,
        tau,
        current: None,
    };
    c.bench_function("derivative/euler", |b| {
        b.iter(|| se.derivative(0.0, black_box(&xe)).unwrap())
    });
    c.bench_function("derivative/quaternion", |b| {
        b.iter(|| sq.derivative(0.0, black_box(&xq)).unwrap())
    });
    c.bench_function("rk4_step/euler", |b| {
        b.iter(|| FixedStep::Rk4.step(&se, 0.0, 1e-3, black_box(&xe)).unwrap())
    });
    c.bench_function("rk4_step/quaternion", |b| {
        b.iter(|| FixedStep::Rk4.step(&sq, 0.0, 1e-3, black_box(&xq)).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
