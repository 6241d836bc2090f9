//! Criterion benchmarks of the closed loop:
//!
//! * `closed_loop_step/*`: one closed-loop step exactly as issue 7 defines
//!   it: PID, exact allocation, actuator update and one RK4 step, composed
//!   from the crates' parts, with the spiral's reference at one instant held
//!   (no trajectory evaluation, metrics or divergence checks);
//! * `closed_loop_1000_steps/*`: the runner with control at the integration
//!   rate (1 kHz) over 1 s, per 1000 steps: the same plus the trajectory,
//!   the metrics, the state checks and the run's set-up;
//! * `spiral_80s/*`: the whole 80 s spiral (100 Hz control, RK4 at 1 kHz)
//!   without logging.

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

/// The parts of issue 7's closed-loop step and the step count.
struct StepParts {
    reference: hmauv_control::Reference,
    pid: hmauv_control::Pid,
    alloc: hmauv_alloc::Exact,
    act: hmauv_alloc::Actuators,
    h: f64,
    k: u64,
}

impl StepParts {
    /// One closed-loop step from x: measure, PID, exact allocation,
    /// actuator update, one RK4 step; `measure` and `system` give the
    /// attitude representation. Every 200 steps the state restarts at `x0`
    /// so that it stays near the held reference instant.
    #[inline(always)]
    fn step<const N: usize, S>(
        &mut self,
        x: &nalgebra::SVector<f64, N>,
        x0: &nalgebra::SVector<f64, N>,
        measure: impl Fn(&nalgebra::SVector<f64, N>) -> hmauv_control::Measurement,
        system: impl Fn(hmauv_model::BodyWrench) -> S,
    ) -> nalgebra::SVector<f64, N>
    where
        S: hmauv_model::OdeSystem<N, Error = hmauv_model::dynamics::DynamicsError>,
    {
        use hmauv_alloc::Allocator;
        use hmauv_control::Controller;
        let t = self.k as f64 * self.h;
        let m = measure(x);
        let tau = self.pid.update(t, self.h, &self.reference, &m).unwrap();
        let a = self
            .alloc
            .allocate(&tau, &self.act.state().tilt_rad)
            .unwrap();
        self.act.step_allocation(&a, self.h).unwrap();
        let sys = system(self.act.produced_wrench());
        let next = hmauv_model::FixedStep::Rk4
            .step(&sys, t, self.h, black_box(x))
            .unwrap();
        self.k += 1;
        if self.k.is_multiple_of(200) {
            *x0
        } else {
            next
        }
    }
}

/// Issue 7's closed-loop step, composed from the parts.
fn step_parts(c: &mut Criterion) {
    use hmauv_alloc::{Actuators, Exact};
    use hmauv_control::Measurement;
    use hmauv_model::dynamics::{EulerDynamics, QuatDynamics};
    use hmauv_model::{EulerState, QuatState};
    use hmauv_scenarios::Trajectory;
    use hmauv_scenarios::runner::ControllerBox;

    let s = spiral(AttitudeMode::Euler, 0.001, 1.0);
    let layout = s.layout.clone().expect("spiral has thrusters");
    let ControllerBox::Pid(pid) = s.controller.clone() else {
        panic!("spiral.toml uses the PID")
    };
    let reference = s.trajectory.reference(30.0);
    // On the reference, moving with it.
    let start = EulerState {
        eta: reference.eta_d,
        nu: hmauv_model::Jacobian::new(&reference.eta_d.attitude())
            .unwrap()
            .body_velocity(&reference.eta_d_dot),
    };
    let parts = || StepParts {
        reference,
        pid: pid.clone(),
        alloc: Exact::new(layout.clone()),
        act: Actuators::new(layout.clone()),
        h: 0.001,
        k: 0,
    };
    let mut g = c.benchmark_group("closed_loop_step");
    let (mut p, x0) = (parts(), start.to_vector());
    let mut x = x0;
    g.bench_function("euler", |b| {
        b.iter(|| {
            let measure = |x: &_| {
                let st = EulerState::from_vector(x);
                Measurement::from_euler(st.eta, st.nu)
            };
            let system = |tau| EulerDynamics {
                vehicle: &s.vehicle,
                tau,
                current: None,
            };
            x = p.step(&x, &x0, measure, system);
        })
    });
    let (mut p, x0) = (parts(), QuatState::from_euler(&start).to_vector());
    let mut x = x0;
    g.bench_function("quaternion", |b| {
        b.iter(|| {
            let measure = |x: &_| {
                let st = QuatState::from_vector(x);
                let eta = st.to_euler().eta;
                Measurement {
                    eta,
                    attitude: st.attitude,
                    nu: st.nu,
                }
            };
            let system = |tau| QuatDynamics {
                vehicle: &s.vehicle,
                tau,
                current: None,
            };
            x = p.step(&x, &x0, measure, system);
        })
    });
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

criterion_group!(benches, step_parts, bench);
criterion_main!(benches);
