//! Criterion benchmark of one NMPC solve (1 s horizon, ten 0.1 s stages,
//! the settings of `scenarios/spiral_nmpc.toml`) on the spiral's reference:
//! warm-started along the trajectory (the closed loop's case: each call
//! 10 ms later, the state near the reference, the thrusters where the last
//! command put them), and cold (from a zero plan, the first solve's case).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use hmauv_control::nmpc::prediction::NU_STAGE;
use hmauv_control::{
    Measurement, Nmpc, NmpcConfig, Reference, ReferencePreview, ThrusterLimits, ThrusterModel,
    ThrusterState,
};
use hmauv_model::hydro::{SpheroidSpec, from_spheroid};
use hmauv_model::{Jacobian, NedPose, NedPoseAccel, NedPoseRate, Vehicle};
use nalgebra::{Matrix6, Vector3, Vector6};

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

/// B of the default layout (sides at (0.10, ±0.15, 0) about y, tail at
/// (−0.45, 0, 0) about x), columns [ê; r × ê].
fn model() -> ThrusterModel {
    let thrusters = [
        (Vector3::new(0.10, 0.15, 0.0), Vector3::x(), Vector3::z()),
        (Vector3::new(0.10, -0.15, 0.0), Vector3::x(), Vector3::z()),
        (Vector3::new(-0.45, 0.0, 0.0), Vector3::y(), Vector3::z()),
    ];
    let mut b = Matrix6::zeros();
    for (i, (r, ea, eb)) in thrusters.iter().enumerate() {
        for (k, e) in [ea, eb].iter().enumerate() {
            let m = r.cross(e);
            for j in 0..3 {
                b[(j, 2 * i + k)] = e[j];
                b[(j + 3, 2 * i + k)] = m[j];
            }
        }
    }
    let lim = ThrusterLimits {
        thrust_min_n: -40.0,
        thrust_max_n: 40.0,
        tilt_rate_max_rad_s: std::f64::consts::TAU,
        thrust_time_constant_s: 0.1,
    };
    ThrusterModel {
        configuration: b,
        thrusters: [lim; 3],
    }
}

fn measurement(t: f64) -> Measurement {
    let r = Spiral.reference_at(t);
    let nu = Jacobian::new(&r.eta_d.attitude())
        .unwrap()
        .body_velocity(&r.eta_d_dot);
    let off = Vector6::new(0.005, -0.004, 0.003, 0.004, -0.003, 0.002);
    Measurement::from_euler(NedPose(r.eta_d.0 + off), nu)
}

fn bench(c: &mut Criterion) {
    let v = Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap();
    let mut nmpc = Nmpc::new(v, model(), NmpcConfig::default()).unwrap();
    let dt = 0.01;
    // Run in: 2 s along the spiral so the plan and thrusters are settled.
    let mut t = 20.0;
    let mut thr = ThrusterState::default();
    for _ in 0..200 {
        let cmd = nmpc.plan(t, dt, &Spiral, &measurement(t), &thr).unwrap();
        thr = ThrusterState {
            thrust_n: cmd.thrust_n,
            tilt_rad: cmd.tilt_rad,
        };
        t += dt;
    }
    c.bench_function("nmpc/solve_warm", |b| {
        b.iter(|| {
            let cmd = nmpc
                .plan(t, dt, &Spiral, black_box(&measurement(t)), &thr)
                .unwrap();
            thr = ThrusterState {
                thrust_n: cmd.thrust_n,
                tilt_rad: cmd.tilt_rad,
            };
            t += dt;
            black_box(cmd)
        })
    });
    let n = nmpc.stages() * NU_STAGE;
    let zero = vec![0.0; n];
    nmpc.set_problem(t, &Spiral, &measurement(t), &thr).unwrap();
    c.bench_function("nmpc/solve_cold", |b| {
        b.iter(|| black_box(nmpc.solve_from(black_box(&zero)).unwrap()))
    });
    let mut grad = vec![0.0; n];
    let z = nmpc.plan_scaled().to_vec();
    c.bench_function("nmpc/cost_gradient", |b| {
        b.iter(|| black_box(nmpc.cost_gradient(black_box(&z), &mut grad).unwrap()))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
