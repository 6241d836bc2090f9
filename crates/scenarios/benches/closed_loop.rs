//! Criterion benchmarks of the closed loop:
//!
//! * `closed_loop_step/*`: one `ClosedLoop::step` with control at the
//!   integration rate (1 kHz): the spiral's reference, PID, exact
//!   allocation, dynamic actuators, one RK4 step, the metrics and the state
//!   checks (the loop's set-up amortised over 60,000 steps);
//! * `closed_loop_1000_steps/*`: the runner with control at the integration
//!   rate (1 kHz) over 1 s from rest, per 1000 steps: the same steps plus
//!   the run's set-up; `bluerov2_*` the same on the BlueROV2 Heavy's
//!   eight fixed thrusters (`bluerov2_spiral.toml`: its tuned PID and its
//!   allocator);
//! * `spiral_80s/*`: the whole 80 s spiral (100 Hz control, RK4 at 1 kHz)
//!   without logging; `spiral_80s/estimated` the same seeing the
//!   navigation filter's estimate (`spiral_estimated.toml`: IMU at 100 Hz,
//!   every other sensor at its datasheet rate). 1,000× real time is 80 ms;
//! * `remus100_step/control_period`: one `ClosedLoop::step` of the REMUS
//!   100 as `remus100_depth_heading.toml` flies it: the depth and heading
//!   autopilot, then two RK4 steps of 0.01 s, each with the fins' and
//!   propeller's wrench from the flow and the hull's terms (0.02 s
//!   simulated: PythonVehicleSimulator's sample time, which `cargo xtask
//!   bench` times beside it).

use std::hint::black_box;
use std::path::Path;

use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, criterion_group, criterion_main};
use hmauv_scenarios::{ActuatorChoice, AllocatorChoice, AttitudeMode, InitialCondition};
use hmauv_scenarios::{ClosedLoop, EulerRep, QuatRep, StateRep};
use hmauv_scenarios::{Scenario, Setup, run};

fn spiral(attitude: AttitudeMode, control_period_s: f64, duration_s: f64) -> Setup {
    spiral_of("spiral.toml", attitude, control_period_s, duration_s)
}

/// The bundled scenario `file` with the attitude state, control period and
/// duration given, dynamic actuators.
fn spiral_of(file: &str, attitude: AttitudeMode, control_period_s: f64, duration_s: f64) -> Setup {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    let mut sc = Scenario::load(&p).unwrap();
    sc.spec.simulation.attitude = attitude;
    sc.spec.simulation.control_period_s = control_period_s;
    sc.spec.scenario.set_duration(duration_s);
    sc.spec.allocation.actuators = ActuatorChoice::Dynamic;
    Setup::from_scenario(&sc).unwrap()
}

/// Times `ClosedLoop::step` itself: one control period at the integration
/// rate. The loop runs the spiral from on the trajectory for 60 s (60,000
/// steps) and starts again when done, so its set-up is amortised.
fn steps<const N: usize, R: StateRep<N>>(
    c: &mut BenchmarkGroup<'_, WallTime>,
    name: &str,
    s: &Setup,
) {
    let fresh = || ClosedLoop::<N, R>::new(s).unwrap();
    let mut cl = fresh();
    c.bench_function(name, |b| {
        b.iter(|| {
            if cl.is_done() {
                cl = fresh();
            }
            black_box(cl.step().unwrap().t_s)
        })
    });
}

/// One closed-loop step (`ClosedLoop::step`): reference, PID, exact
/// allocation, dynamic actuators, one RK4 step, metrics and state checks.
fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop_step");
    let on_trajectory = |attitude| {
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/spiral.toml");
        let mut sc = Scenario::load(&p).unwrap();
        sc.spec.simulation.attitude = attitude;
        sc.spec.simulation.control_period_s = sc.spec.simulation.dt_s;
        sc.spec.simulation.initial = InitialCondition::OnTrajectory;
        sc.spec.scenario.duration_s = 60.0;
        sc.spec.allocation.actuators = ActuatorChoice::Dynamic;
        sc.spec.allocation.allocator = AllocatorChoice::Exact;
        Setup::from_scenario(&sc).unwrap()
    };
    steps::<12, EulerRep>(&mut g, "euler", &on_trajectory(AttitudeMode::Euler));
    steps::<13, QuatRep>(
        &mut g,
        "quaternion",
        &on_trajectory(AttitudeMode::Quaternion),
    );
    g.finish();
}

fn bench(c: &mut Criterion) {
    // One closed-loop step = control at the integration rate (1 kHz): the
    // cost of 1000 steps divided by 1000 (the run's fixed set-up is
    // amortised; see `spiral_80s` for the whole run).
    for (name, att) in [
        ("euler", AttitudeMode::Euler),
        ("quaternion", AttitudeMode::Quaternion),
    ] {
        let s = spiral(att, 0.001, 1.0);
        c.bench_function(&format!("closed_loop_1000_steps/{name}"), |b| {
            b.iter(|| black_box(run(&s, None).unwrap()))
        });
        let s = spiral_of("bluerov2_spiral.toml", att, 0.001, 1.0);
        c.bench_function(&format!("closed_loop_1000_steps/bluerov2_{name}"), |b| {
            b.iter(|| black_box(run(&s, None).unwrap()))
        });
    }
    let mut g = c.benchmark_group("spiral_80s");
    g.sample_size(10);
    for (name, att) in [
        ("euler", AttitudeMode::Euler),
        ("quaternion", AttitudeMode::Quaternion),
    ] {
        let s = spiral(att, 0.01, 80.0);
        g.bench_function(name, |b| b.iter(|| black_box(run(&s, None).unwrap())));
    }
    let s = spiral_of("spiral_estimated.toml", AttitudeMode::Euler, 0.01, 80.0);
    g.bench_function("estimated", |b| {
        b.iter(|| black_box(run(&s, None).unwrap()))
    });
    g.finish();
}

/// One closed-loop step of the REMUS 100 (module docs).
fn remus100(c: &mut Criterion) {
    let mut g = c.benchmark_group("remus100_step");
    let p =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/remus100_depth_heading.toml");
    let s = Setup::from_scenario(&Scenario::load(&p).unwrap()).unwrap();
    steps::<12, EulerRep>(&mut g, "control_period", &s);
    g.finish();
}

criterion_group!(benches, step, bench, remus100);
criterion_main!(benches);
