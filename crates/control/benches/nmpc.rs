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
//! * `nmpc_bluerov2/solve_warm`, `nmpc_bluerov2/cost_gradient`: the same
//!   on the BlueROV2 Heavy's eight fixed thrusters (8 decision variables
//!   per stage instead of 6), with the settings and thruster model of
//!   `scenarios/bluerov2_spiral_nmpc.toml` on the same spiral.
//!
//! Criterion reports the mean per call; the closed loop's own median, p99
//! and max per solve are in `summary.json` of `scenarios/spiral_nmpc.toml`
//! and `scenarios/bluerov2_spiral_nmpc.toml`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hmauv_alloc::{ActuatorState, Command, Layout};
use hmauv_control::{
    Measurement, Nmpc, NmpcConfig, Reference, ReferencePreview, ThrusterKind, ThrusterModel,
};
use hmauv_model::{
    BodyWrench, EulerDynamics, EulerState, FixedStep, Jacobian, NedPose, NedPoseAccel, NedPoseRate,
    Vehicle,
};
use hmauv_model::{SpheroidSpec, from_spheroid};
use nalgebra::Vector6;

/// Paper Eq. 22, ω = π/10 (as `hmauv_scenarios::LogSpiral`).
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

/// The NMPC's thruster model of a bundled vehicle, built as the scenarios
/// build it (B and the limits from the vehicle file's thruster table), so
/// the benchmark solves the shipped problem.
fn model(vehicle: &str) -> ThrusterModel {
    let v = Vehicle::load(&hmauv_testkit::paths::vehicle(vehicle)).expect("a bundled vehicle");
    let layout = Layout::from_vehicle(v.params(), vehicle).expect("its thrusters");
    ThrusterModel::from_layout(&layout).expect("continuous servos")
}

/// The `[controller]` of a bundled NMPC scenario as the NMPC's settings
/// (the keys the scenario file names; the rest at their defaults).
fn scenario_config(file: &str) -> NmpcConfig {
    let text = std::fs::read_to_string(hmauv_testkit::paths::scenario(file)).expect("bundled");
    let doc: toml::Table = toml::from_str(&text).expect("valid TOML");
    let c = doc["controller"].as_table().expect("a [controller] table");
    let f = |k: &str| c[k].as_float().expect("a number");
    let six = |k: &str| -> [f64; 6] {
        let a = c[k].as_array().expect("six numbers");
        std::array::from_fn(|i| a[i].as_float().expect("a number"))
    };
    let int = |k: &str| usize::try_from(c[k].as_integer().expect("an integer")).expect(">= 0");
    NmpcConfig {
        horizon_s: f("horizon_s"),
        stage_s: f("stage_s"),
        substeps: int("substeps"),
        eta_weight: six("eta_weight"),
        nu_weight: six("nu_weight"),
        thrust_rate_weight: f("thrust_rate_weight"),
        tilt_rate_weight: f("tilt_rate_weight"),
        terminal_factor: f("terminal_factor"),
        max_iterations: int("max_iterations"),
        tolerance: f("tolerance"),
        lbfgs_memory: int("lbfgs_memory"),
    }
}

/// The plant: η, ν and the thrusters.
struct Plant {
    x: EulerState,
    thrusters: ActuatorState,
}

impl Plant {
    /// On the spiral at `t`, a little off it, `m` thrusters at rest.
    fn on_spiral(t: f64, m: usize) -> Self {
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
            thrusters: ActuatorState::zeros(m).expect("at most MAX_THRUSTERS"),
        }
    }

    fn thrusters(&self) -> &ActuatorState {
        &self.thrusters
    }

    fn measurement(&self) -> Measurement {
        Measurement::from_euler(self.x.eta, self.x.nu)
    }

    /// 10 ms under `cmd`: each thrust lag exact, servos on their command
    /// (within the rate limit by construction), RK4 at 1 kHz under the
    /// wrench B u of the thrusters' state at each step's start.
    fn advance(&mut self, v: &Vehicle, model: &ThrusterModel, cmd: &Command, t: f64) {
        let mut x = self.x.to_vector();
        let mut u = nalgebra::DVector::zeros(model.configuration.ncols());
        for k in 0..10 {
            let mut j = 0;
            for (i, th) in model.thrusters.iter().enumerate() {
                if matches!(th.kind, ThrusterKind::Tilting { .. }) {
                    let (s, c) = self.thrusters.tilt_rad[i].sin_cos();
                    u[j] = self.thrusters.thrust_n[i] * c;
                    u[j + 1] = self.thrusters.thrust_n[i] * s;
                    j += 2;
                } else {
                    u[j] = self.thrusters.thrust_n[i];
                    j += 1;
                }
            }
            let tau = &model.configuration * &u;
            let sys = EulerDynamics {
                vehicle: v,
                tau: BodyWrench(Vector6::from_column_slice(tau.as_slice())),
                current: None,
            };
            x = FixedStep::Rk4
                .step(&sys, t + k as f64 * 0.001, 0.001, &x)
                .unwrap();
            for (i, th) in model.thrusters.iter().enumerate() {
                let tc = th.thrust_time_constant_s;
                let decay = if tc > 0.0 { (-0.001 / tc).exp() } else { 0.0 };
                let f = cmd.thrust_n[i];
                self.thrusters.thrust_n[i] = f + (self.thrusters.thrust_n[i] - f) * decay;
            }
            self.thrusters.tilt_rad.copy_from_slice(&cmd.tilt_rad);
        }
        self.x = EulerState::from_vector(&x);
    }
}

/// Warm solves along the spiral (5 s run in first) and rollouts with
/// their adjoint, named `{group}/solve_warm` and `{group}/cost_gradient`;
/// returns the NMPC and plant where they stopped.
fn bench_layout(
    c: &mut Criterion,
    group: &str,
    v: &Vehicle,
    model: &ThrusterModel,
    config: NmpcConfig,
) -> (Nmpc, Plant, f64) {
    let mut nmpc = Nmpc::new(v.clone(), model.clone(), config).unwrap();
    let dt = 0.01;
    let mut t = 20.0;
    let mut plant = Plant::on_spiral(t, model.thrusters.len());
    for _ in 0..500 {
        let cmd = nmpc
            .plan(t, dt, &Spiral, &plant.measurement(), plant.thrusters())
            .unwrap();
        plant.advance(v, model, &cmd, t);
        t += dt;
    }
    c.bench_function(&format!("{group}/solve_warm"), |b| {
        b.iter(|| {
            let cmd = nmpc
                .plan(
                    t,
                    dt,
                    &Spiral,
                    black_box(&plant.measurement()),
                    plant.thrusters(),
                )
                .unwrap();
            plant.advance(v, model, &cmd, t);
            t += dt;
            black_box(cmd)
        })
    });
    let log = nmpc.solve_log();
    let mut it: Vec<u32> = log.iterations.clone();
    it.sort_unstable();
    eprintln!(
        "{group}/solve_warm: {} solves, iterations median {} max {}, not converged {}",
        it.len(),
        it[it.len() / 2],
        it[it.len() - 1],
        log.not_converged
    );
    // Two plans in turn, so that every call rolls out (the workspace keeps
    // the rollout of the last plan).
    let n = nmpc.stages() * nmpc.vars_per_stage();
    let mut grad = vec![0.0; n];
    let z = nmpc.plan_scaled().to_vec();
    let z2: Vec<f64> = z.iter().map(|v| v * 0.999).collect();
    let mut flip = false;
    c.bench_function(&format!("{group}/cost_gradient"), |b| {
        b.iter(|| {
            flip = !flip;
            let zz = if flip { &z } else { &z2 };
            black_box(nmpc.cost_gradient(black_box(zz), &mut grad).unwrap())
        })
    });
    (nmpc, plant, t)
}

fn bench(c: &mut Criterion) {
    let v = Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap();
    let (mut nmpc, plant, t) =
        bench_layout(c, "nmpc", &v, &model("hm_auv.toml"), NmpcConfig::default());
    let n = nmpc.stages() * nmpc.vars_per_stage();
    let zero = vec![0.0; n];
    nmpc.set_problem(t, &Spiral, &plant.measurement(), plant.thrusters())
        .unwrap();
    c.bench_function("nmpc/solve_cold", |b| {
        b.iter(|| black_box(nmpc.solve_from(black_box(&zero)).unwrap()))
    });
    let rov = Vehicle::load(&hmauv_testkit::paths::vehicle("bluerov2_heavy.toml")).unwrap();
    let config = scenario_config("bluerov2_spiral_nmpc.toml");
    bench_layout(
        c,
        "nmpc_bluerov2",
        &rov,
        &model("bluerov2_heavy.toml"),
        config,
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
