//! Criterion benchmarks of the closed loop: one closed-loop step (PID,
//! exact allocation, actuator update, one RK4 step) for each attitude state,
//! and the whole 80 s spiral at 1 kHz without logging.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use hmauv_scenarios::Scenario;
use hmauv_scenarios::config::{ActuatorChoice, AttitudeMode};
use hmauv_scenarios::runner::{Setup, run};

fn spiral(attitude: AttitudeMode, control_period_s: f64, duration_s: f64) -> Setup {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spiral.toml");
    let mut sc = Scenario::load(&p).unwrap();
    sc.spec.simulation.attitude = attitude;
    sc.spec.simulation.control_period_s = control_period_s;
    sc.spec.scenario.duration_s = duration_s;
    sc.spec.allocation.actuators = ActuatorChoice::Dynamic;
    Setup::from_scenario(&sc).unwrap()
}

fn bench(c: &mut Criterion) {
    // One closed-loop step = control at the integration rate (1 kHz): the
    // cost of 1000 steps divided by 1000 (the run's fixed set-up is
    // amortised; see `spiral_80s` for the whole run).
    for (name, att) in [
        ("euler", AttitudeMode::Euler),
        ("quaternion", AttitudeMode::Quaternion),
    ] {
        let mut s = spiral(att, 0.001, 1.0);
        c.bench_function(&format!("closed_loop_1000_steps/{name}"), |b| {
            b.iter(|| black_box(run(&mut s, None).unwrap()))
        });
    }
    let mut g = c.benchmark_group("spiral_80s");
    g.sample_size(10);
    for (name, att) in [
        ("euler", AttitudeMode::Euler),
        ("quaternion", AttitudeMode::Quaternion),
    ] {
        let mut s = spiral(att, 0.01, 80.0);
        g.bench_function(name, |b| b.iter(|| black_box(run(&mut s, None).unwrap())));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
