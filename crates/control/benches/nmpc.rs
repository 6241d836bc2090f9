//! Criterion benchmark of one NMPC solve (1 s horizon, ten 0.1 s stages,
//! the settings of `scenarios/spiral_nmpc.toml`) on the spiral's reference:
//!
//! * `solve_warm`: the closed loop's case. Each iteration plans, then
//!   moves a plant on by the 10 ms control period (the nominal model, RK4
//!   at 1 kHz, the thrusters' lag exact, the servos on their commands), so
//!   every solve is warm-started from the last one on a state that
//!   followed its commands. The plant's 10 RK4 steps (about 5 µs) are
//!   inside the timing.
//! * `solve_cold`: from a zero plan on one problem (the first solve's case).
//! * `cost_gradient`: one rollout and adjoint, the solver's unit of work.
//!
//! Criterion reports the mean per call; the closed loop's own median, p99
//! and max per solve are in `summary.json` of `scenarios/spiral_nmpc.toml`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hmauv_control::nmpc::prediction::NU_STAGE;
use hmauv_control::{
    Measurement, Nmpc, NmpcConfig, Reference, ReferencePreview, ThrusterCommand, ThrusterModel,
    ThrusterState,
};
use hmauv_model::hydro::{SpheroidSpec, from_spheroid};
use hmauv_model::{
    BodyWrench, EulerDynamics, EulerState, FixedStep, Jacobian, NedPose, NedPoseAccel, NedPoseRate,
    Vehicle,
};
use nalgebra::{Matrix6, Vector6};

/// Paper Eq. 22, ω = π/10 (as `hmauv_scenarios::trajectory::LogSpiral`).
struct Spiral;

impl ReferencePreview for Spiral {
    fn reference_at(&self, t: f64) -> Reference {
        let (a, w) = (0.01, std::f64::consts::PI / 10.0);
        let e = (-a * t).exp();
        let (s, c) = (w * t).sin_cos();
        let (ar, ap) = (std::f64::consts::PI, std::f64::consts::PI / 3.0);
        Reference {
            eta_d: NedPose(Vector6::new(
                e * c,
                e * s,
                0.25 * t,
                ar * s,
                ap * c,
                0.25 * t,
            )),
            eta_d_dot: NedPoseRate(Vector6::new(
                e * (-a * c - w * s),
                e * (-a * s + w * c),
                0.25,
                ar * w * c,
                -ap * w * s,
                0.25,
            )),
            eta_d_ddot: NedPoseAccel(Vector6::zeros()),
        }
    }
}

/// The NMPC's thruster model of `scenarios/spiral_nmpc.toml`'s vehicle,
/// built as the scenarios build it (B and the limits from the vehicle
/// file's thruster table), so the benchmark solves the shipped problem.
fn model() -> ThrusterModel {
    let setup = hmauv_testkit::load::setup(&hmauv_testkit::load::scenario("spiral_nmpc.toml"));
    let layout = setup
        .plant()
        .thrusters()
        .expect("spiral_nmpc.toml has thrusters");
    hmauv_scenarios::autopilot::nmpc_thruster_model(layout).expect("continuous servos")
}

/// The plant: η, ν and the thrusters.
struct Plant {
    x: EulerState,
    thr: ThrusterState,
}

impl Plant {
    /// On the spiral at `t`, a little off it, thrusters at rest.
    fn on_spiral(t: f64) -> Self {
        let r = Spiral.reference_at(t);
        let nu = Jacobian::new(&r.eta_d.attitude())
            .unwrap()
            .body_velocity(&r.eta_d_dot);
        let off = Vector6::new(0.005, -0.004, 0.003, 0.004, -0.003, 0.002);
        Self {
            x: EulerState {
                eta: NedPose(r.eta_d.0 + off),
                nu,
            },
            thr: ThrusterState::default(),
        }
    }

    fn measurement(&self) -> Measurement {
        Measurement::from_euler(self.x.eta, self.x.nu)
    }

    /// 10 ms under `cmd`: thrust lag 0.1 s exact, servos on their command
    /// (within the rate limit by construction), RK4 at 1 kHz under the
    /// wrench of the thrusters' state at each step's start.
    fn advance(&mut self, v: &Vehicle, b: &Matrix6<f64>, cmd: &ThrusterCommand, t: f64) {
        let decay = (-0.001_f64 / 0.1).exp();
        let mut x = self.x.to_vector();
        for k in 0..10 {
            let mut u = Vector6::zeros();
            for i in 0..3 {
                let (s, c) = self.thr.tilt_rad[i].sin_cos();
                u[2 * i] = self.thr.thrust_n[i] * c;
                u[2 * i + 1] = self.thr.thrust_n[i] * s;
            }
            let sys = EulerDynamics {
                vehicle: v,
                tau: BodyWrench(b * u),
                current: None,
            };
            x = FixedStep::Rk4
                .step(&sys, t + k as f64 * 0.001, 0.001, &x)
                .unwrap();
            for i in 0..3 {
                self.thr.thrust_n[i] =
                    cmd.thrust_n[i] + (self.thr.thrust_n[i] - cmd.thrust_n[i]) * decay;
            }
            self.thr.tilt_rad = cmd.tilt_rad;
        }
        self.x = EulerState::from_vector(&x);
    }
}

fn bench(c: &mut Criterion) {
    let v = Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap();
    let bm = model().configuration;
    let mut nmpc = Nmpc::new(v.clone(), model(), NmpcConfig::default()).unwrap();
    let dt = 0.01;
    // Run in: 5 s along the spiral so the plan and thrusters are settled.
    let mut t = 20.0;
    let mut plant = Plant::on_spiral(t);
    for _ in 0..500 {
        let cmd = nmpc
            .plan(t, dt, &Spiral, &plant.measurement(), &plant.thr)
            .unwrap();
        plant.advance(&v, &bm, &cmd, t);
        t += dt;
    }
    c.bench_function("nmpc/solve_warm", |b| {
        b.iter(|| {
            let cmd = nmpc
                .plan(t, dt, &Spiral, black_box(&plant.measurement()), &plant.thr)
                .unwrap();
            plant.advance(&v, &bm, &cmd, t);
            t += dt;
            black_box(cmd)
        })
    });
    let log = nmpc.solve_log();
    let mut it: Vec<u32> = log.iterations.clone();
    it.sort_unstable();
    eprintln!(
        "solve_warm: {} solves, iterations median {} max {}, not converged {}",
        it.len(),
        it[it.len() / 2],
        it[it.len() - 1],
        log.not_converged
    );
    let n = nmpc.stages() * NU_STAGE;
    let zero = vec![0.0; n];
    nmpc.set_problem(t, &Spiral, &plant.measurement(), &plant.thr)
        .unwrap();
    c.bench_function("nmpc/solve_cold", |b| {
        b.iter(|| black_box(nmpc.solve_from(black_box(&zero)).unwrap()))
    });
    // Two plans in turn, so that every call rolls out (the workspace keeps
    // the rollout of the last plan).
    let mut grad = vec![0.0; n];
    let z = nmpc.plan_scaled().to_vec();
    let z2: Vec<f64> = z.iter().map(|v| v * 0.999).collect();
    let mut flip = false;
    c.bench_function("nmpc/cost_gradient", |b| {
        b.iter(|| {
            flip = !flip;
            let zz = if flip { &z } else { &z2 };
            black_box(nmpc.cost_gradient(black_box(zz), &mut grad).unwrap())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
