//! One criterion benchmark per allocator, plus the actuator step
//! (`Actuators` on the HM-AUV's three thrusters).
//!
//! Each iteration allocates one wrench from a fixed set of 64 drawn from
//! `WrenchBox::default()` (ChaCha8 stream 0 of seed 1), cycling through the set.
//! `constrained/inside` uses wrenches scaled to 0.3× (nearly always within
//! the limits: the exact fast path); `constrained/saturated` 3× (QP, the
//! active-set method); `…/saturated/clarabel` the same with Clarabel, the
//! reference and fallback.
//! `bluerov2/*`: the same allocators on the BlueROV2 Heavy's eight
//! fixed thrusters (vehicles/bluerov2_heavy.toml), the same wrenches.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hmauv_alloc::{
    Actuators, Allocator, AsPublished, BoxedAllocator, Command, Constrained, Exact, Layout,
    PaperCorrected, QpSolver,
};
use hmauv_model::{BodyWrench, PerThruster};
use hmauv_random::WrenchBox;

fn wrenches(scale: f64) -> Vec<BodyWrench> {
    WrenchBox::default()
        .samples(1, 64)
        .map(|w| BodyWrench(w.0 * scale))
        .collect()
}

fn bench_allocator(c: &mut Criterion, name: &str, a: &mut dyn Allocator, scale: f64) {
    let ws = wrenches(scale);
    let exact = Exact::new(a.layout().clone()).expect("a full-rank layout");
    let tilts: Vec<PerThruster<f64>> = ws.iter().map(|w| exact.solve(w).tilt_rad).collect();
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) & 63;
            black_box(a.allocate(black_box(&ws[k]), &tilts[k]).unwrap())
        })
    });
}

fn benches(c: &mut Criterion) {
    let l = Layout::hm_auv();
    bench_allocator(c, "as_published", &mut AsPublished::new(&l).unwrap(), 1.0);
    bench_allocator(
        c,
        "paper_corrected",
        &mut PaperCorrected::new(&l).unwrap(),
        1.0,
    );
    bench_allocator(c, "exact", &mut Exact::new(l.clone()).unwrap(), 1.0);
    bench_allocator(
        c,
        "constrained/inside",
        &mut Constrained::new(l.clone(), 0.01).unwrap(),
        0.3,
    );
    bench_allocator(
        c,
        "constrained/saturated",
        &mut Constrained::new(l.clone(), 0.01).unwrap(),
        3.0,
    );
    bench_allocator(
        c,
        "constrained/saturated/clarabel",
        &mut Constrained::new(l.clone(), 0.01)
            .unwrap()
            .with_solver(QpSolver::Clarabel),
        3.0,
    );
    bench_bluerov2(c);
    let mut act = Actuators::new(l);
    let cmd = Command {
        thrust_n: PerThruster::from_slice(&[10.0, -5.0, 20.0]).expect("three"),
        tilt_rad: PerThruster::from_slice(&[1.0, -2.0, 3.0]).expect("three"),
    };
    c.bench_function("actuators/step+wrench", |b| {
        b.iter(|| {
            act.step(black_box(&cmd), 0.01).unwrap();
            black_box(act.produced_wrench())
        })
    });
}

fn bench_bluerov2(c: &mut Criterion) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/bluerov2_heavy.toml");
    let params = hmauv_model::VehicleParams::load(&path).expect("the BlueROV2 file");
    let rov = Layout::from_vehicle(&params, "bluerov2_heavy.toml").expect("its thrusters");
    let tilts = [0.0; 8];
    for (name, scale, mut a) in [
        (
            "bluerov2/exact",
            1.0,
            Box::new(Exact::new(rov.clone()).unwrap()) as BoxedAllocator,
        ),
        (
            "bluerov2/constrained/inside",
            0.3,
            Box::new(Constrained::new(rov.clone(), 0.01).unwrap()),
        ),
        (
            "bluerov2/constrained/saturated",
            3.0,
            Box::new(Constrained::new(rov.clone(), 0.01).unwrap()),
        ),
        (
            "bluerov2/constrained/saturated/clarabel",
            3.0,
            Box::new(
                Constrained::new(rov.clone(), 0.01)
                    .unwrap()
                    .with_solver(QpSolver::Clarabel),
            ),
        ),
    ] {
        let ws = wrenches(scale);
        let mut k = 0usize;
        c.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) & 63;
                black_box(a.allocate(black_box(&ws[k]), &tilts).unwrap())
            })
        });
    }
}

criterion_group!(alloc_benches, benches);
criterion_main!(alloc_benches);
