//! The NMPC against independent references: its gradient against central
//! finite differences of its own cost (on the HM-AUV's three tilting
//! thrusters, on eight fixed thrusters and on a mix), its solver against a
//! problem whose optimum is known, and its commands against the limits.

use hmauv_control::{
    Measurement, Nmpc, NmpcConfig, Reference, ReferencePreview, ThrusterKind, ThrusterLimits,
    ThrusterModel,
};
use hmauv_model::{BodyVelocity, Jacobian, NedPose, NedPoseAccel, Vehicle, VehicleParams};
use nalgebra::{DMatrix, Vector3, Vector6};

use crate::common;

use crate::common::{Ramp, hm_auv_b, interior_plan, vehicle};

fn model() -> ThrusterModel {
    let lim = ThrusterLimits {
        thrust_min_n: -40.0,
        thrust_max_n: 40.0,
        thrust_time_constant_s: 0.1,
        kind: ThrusterKind::Tilting {
            tilt_rate_max_rad_s: std::f64::consts::TAU,
        },
    };
    ThrusterModel {
        configuration: hm_auv_b(),
        thrusters: vec![lim; 3],
    }
}

/// A reproducible number in [−1, 1) (a linear congruential generator; the
/// layouts below only need to be arbitrary, not random).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn unit(&mut self) -> Vector3<f64> {
        Vector3::new(self.next(), self.next(), self.next() + 0.1).normalize()
    }
}

/// An arbitrary layout: `tilting[i]` says whether thruster i tilts. Columns
/// [ê; r × ê] written out from positions and directions (Fossen 2021,
/// Eq. 11.3), one per fixed thruster, two (ê_a, ê_b = k̂ × ê_a) per tilting
/// one; asymmetric thrust limits (50 N forward, 40.2 N reverse, as the T200)
/// and unequal lags, one of them zero.
fn random_model(seed: u64, tilting: &[bool]) -> ThrusterModel {
    let mut rng = Lcg(seed);
    let mut cols: Vec<Vector6<f64>> = Vec::new();
    let mut thrusters = Vec::new();
    for (i, &tilts) in tilting.iter().enumerate() {
        let r = Vector3::new(0.3 * rng.next(), 0.3 * rng.next(), 0.2 * rng.next());
        let e_a = rng.unit();
        let dirs = if tilts {
            let k = e_a.cross(&rng.unit()).normalize();
            vec![e_a, k.cross(&e_a)]
        } else {
            vec![e_a]
        };
        for e in dirs {
            let m = r.cross(&e);
            cols.push(Vector6::new(e[0], e[1], e[2], m[0], m[1], m[2]));
        }
        thrusters.push(ThrusterLimits {
            thrust_min_n: -40.2,
            thrust_max_n: 50.0,
            thrust_time_constant_s: if i == 1 { 0.0 } else { 0.05 + 0.02 * i as f64 },
            kind: if tilts {
                ThrusterKind::Tilting {
                    tilt_rate_max_rad_s: 4.0 + i as f64,
                }
            } else {
                ThrusterKind::Fixed
            },
        });
    }
    ThrusterModel {
        configuration: DMatrix::from_fn(6, cols.len(), |r, j| cols[j][r]),
        thrusters,
    }
}

/// The default vehicle with its CG moved off the CB, so that g(η) and its
/// derivative take part.
fn vehicle_with_offset() -> Vehicle {
    let path = hmauv_testkit::paths::vehicle("hm_auv.toml");
    let mut p = VehicleParams::load(&path).expect("vehicle");
    p.hydrostatics.cb_m = Some([0.0, 0.0, 0.0]);
    p.rigid_body.cg_m = [0.003, -0.004, 0.01];
    Vehicle::new(p, "test").expect("valid")
}

/// Holds a pose.
struct Hold(Vector6<f64>);

impl ReferencePreview for Hold {
    fn reference_at(&self, _t: f64) -> Reference {
        Reference::hold(NedPose(self.0))
    }
}

/// Invariant: the adjoint gradient equals the derivative of the cost that
/// the solver minimises. Central differences with step 1e-6 on variables
/// scaled to O(1) have truncation error O(1e-12 · f''') and rounding error
/// O(1e-16 · |J| / 1e-6); 1e-6 relative to the gradient's norm covers both
/// with margin, while a wrong term (a sign, a missing factor h) shows as
/// O(1) relative.
#[test]
fn val_gradient_matches_finite_differences() {
    let eight_fixed = random_model(7, &[false; 8]);
    let mixed = random_model(11, &[true, false, false, true, false]);
    let cases = [
        (
            "three tilting, CG offset",
            vehicle_with_offset(),
            model(),
            2,
        ),
        ("three tilting", vehicle(), model(), 3),
        ("eight fixed", vehicle_with_offset(), eight_fixed, 2),
        ("two tilting, three fixed", vehicle_with_offset(), mixed, 3),
    ];
    for (name, veh, thrusters, substeps) in cases {
        let config = NmpcConfig {
            horizon_s: 0.6,
            stage_s: 0.1,
            substeps,
            nu_weight: [10.0, 20.0, 30.0, 5.0, 6.0, 7.0],
            thrust_rate_weight: 0.3,
            tilt_rate_weight: 0.05,
            terminal_factor: 3.0,
            ..NmpcConfig::default()
        };
        let m = thrusters.thrusters.len();
        let tilting: Vec<bool> = thrusters
            .thrusters
            .iter()
            .map(|t| matches!(t.kind, ThrusterKind::Tilting { .. }))
            .collect();
        let mut nmpc = Nmpc::new(veh, thrusters, config).expect("nmpc");
        let n_tilt = tilting.iter().filter(|t| **t).count();
        assert_eq!(nmpc.vars_per_stage(), m + n_tilt, "{name}");
        let eta = NedPose(Vector6::new(0.0, 0.1, 0.2, 0.5, -0.4, 0.8));
        let nu = BodyVelocity(Vector6::new(0.4, -0.2, 0.1, 0.6, -0.3, 0.2));
        let meas = Measurement::from_euler(eta, nu);
        let base_f = [12.0, -7.0, 3.0, 20.0, -15.0, 8.0, 1.0, -2.0];
        let base_a = [0.3, 2.5, -1.2, 0.7, -0.4, 1.9, 0.2, -2.2];
        let thrust: Vec<f64> = (0..m).map(|i| base_f[i]).collect();
        // A fixed thruster's tilt entry is given non-zero: it must be ignored.
        let tilt: Vec<f64> = (0..m).map(|i| base_a[i]).collect();
        let thr = common::state(&thrust, &tilt);
        nmpc.set_problem(0.0, &Ramp, &meas, &thr).expect("problem");
        let n = nmpc.stages() * nmpc.vars_per_stage();
        let z = interior_plan(n);
        let mut grad = vec![0.0; n];
        nmpc.cost_gradient(&z, &mut grad).expect("gradient");
        let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
        assert!(norm > 1.0, "{name}: a non-trivial gradient, |g| = {norm}");
        let eps = 1e-6;
        let mut worst: f64 = 0.0;
        for j in 0..n {
            let mut zp = z.clone();
            zp[j] += eps;
            let mut zm = z.clone();
            zm[j] -= eps;
            let fd = (nmpc.cost(&zp).unwrap() - nmpc.cost(&zm).unwrap()) / (2.0 * eps);
            worst = worst.max((fd - grad[j]).abs());
        }
        assert!(
            worst <= 1e-6 * norm,
            "{name}: largest |finite difference − adjoint| = {worst:e}, |g| = {norm:e}"
        );
        // A fixed thruster has no tilt state that moves (exactly 0: it is
        // never written); a tilting one moves by h Σ ω, far above 1e-3 rad
        // for the interior plan's rates of up to 0.6 ω_max.
        nmpc.cost(&z).unwrap();
        let states = nmpc.predicted_states();
        for (i, &tilts) in tilting.iter().enumerate() {
            let last = states.last().unwrap().tilt_rad[i];
            if tilts {
                assert!((last - tilt[i]).abs() > 1e-3, "{name}: thruster {i} tilts");
            } else {
                assert!(
                    states.iter().all(|x| x.tilt_rad[i].to_bits() == 0),
                    "{name}: thruster {i} is fixed"
                );
            }
        }
    }
}

/// A problem with a known optimum: the reference is the prediction's own
/// response (η and ν) to a feasible plan z* that keeps the servos still
/// (ω = 0), the only input term is the tilt-rate weight, so J(z*) = 0 is
/// the global minimum. (Without the tilt-rate term the late stages' tilt
/// rates are barely observable and the minimum is a flat valley.)
///
/// Measured: from a start 0.05 off z*, J falls from 3.4e-2 to about 1e-7
/// (3e-6 relative) within 100 iterations and then creeps (PANOC on a
/// poorly conditioned tail: the last stages' inputs barely move the
/// stage-end states); the applied first-stage thrusts are recovered to
/// better than 1e-3 (0.04 N). The bounds below are those figures with
/// margin, not a tolerance the controller relies on. From a cold guess PANOC must bring
/// the cost down to (near) zero and return a feasible plan.
#[test]
fn val_solver_reaches_known_optimum() {
    let config = NmpcConfig {
        horizon_s: 0.5,
        stage_s: 0.1,
        substeps: 2,
        eta_weight: [100.0; 6],
        nu_weight: [10.0; 6],
        thrust_rate_weight: 0.0,
        tilt_rate_weight: 1.0,
        terminal_factor: 1.0,
        max_iterations: 2000,
        tolerance: 1e-9,
        lbfgs_memory: 20,
    };
    let mut nmpc = Nmpc::new(vehicle(), model(), config).expect("nmpc");
    let meas = Measurement::from_euler(NedPose(Vector6::zeros()), BodyVelocity::zeros());
    let thr = common::state(&[5.0, 5.0, 0.0], &[0.0, 0.0, 1.0]);
    // z*: a feasible plan, and the poses it reaches at the stage ends.
    nmpc.set_problem(0.0, &Hold(Vector6::zeros()), &meas, &thr)
        .expect("problem");
    let nu_stage = nmpc.vars_per_stage();
    assert_eq!(nu_stage, 6, "[f1 f2 f3 ω1 ω2 ω3]");
    let n = nmpc.stages() * nu_stage;
    let z_star: Vec<f64> = (0..n)
        .map(|j| {
            if j % nu_stage < 3 {
                0.4 * ((j as f64) * 0.7).cos()
            } else {
                0.0
            }
        })
        .collect();
    nmpc.cost(&z_star).expect("rollout");
    let states = nmpc.predicted_states();
    // η_d and η̇_d = J(η)ν at the stage ends, so that ν_d = ν.
    let ends: Vec<Reference> = (0..=nmpc.stages())
        .map(|k| {
            let x = &states[k * 2];
            let eta = NedPose(x.eta);
            let rate = Jacobian::new(&eta.attitude())
                .expect("regular")
                .pose_rate(&BodyVelocity(x.nu));
            Reference {
                eta_d: eta,
                eta_d_dot: rate,
                eta_d_ddot: NedPoseAccel(Vector6::zeros()),
            }
        })
        .collect();
    struct Table(Vec<Reference>);
    impl ReferencePreview for Table {
        fn reference_at(&self, t: f64) -> Reference {
            self.0[(t / 0.1).round() as usize]
        }
    }
    let table = Table(ends);
    nmpc.set_problem(0.0, &table, &meas, &thr).expect("problem");
    assert!(
        nmpc.cost(&z_star).unwrap() < 1e-20,
        "J(z*) = 0 by construction"
    );
    // The start: z* disturbed by up to 0.05 (2.5 % of the box) in
    // every variable. (From a cold z = 0 the polar form's saddle at zero
    // thrust and the (f, α) ~ (−f, α + π) symmetry give other local minima;
    // this checks convergence, not globality.)
    let start: Vec<f64> = z_star
        .iter()
        .enumerate()
        .map(|(j, v)| v + 0.05 * ((j as f64) * 1.3 + 0.5).sin())
        .collect();
    let j0 = nmpc.cost(&start).unwrap();
    let (iterations, _) = nmpc.solve_from(&start).expect("solve");
    let solution = nmpc.plan_scaled().to_vec();
    let j = nmpc.cost(&solution).unwrap();
    assert!(
        j <= 1e-5 * j0,
        "J = {j:e} from J₀ = {j0:e} after {iterations} iterations"
    );
    // The thrust commands of the first stage (the ones applied) are
    // recovered; they are the best-determined variables.
    for (i, (zi, zs)) in solution.iter().zip(&z_star).take(3).enumerate() {
        assert!((zi - zs).abs() < 1e-3, "z[{i}] = {zi}, z* = {zs}");
    }
    let (lo, hi) = nmpc.bounds();
    for (i, v) in nmpc.plan_scaled().iter().enumerate() {
        assert!(*v >= lo[i] && *v <= hi[i], "z[{i}] = {v} within the box");
    }
}

/// The commands are within the limits at every call: thrust within
/// [f_min, f_max], tilt command within ω_max·T_c of the servo's angle,
/// even when the reference asks for far more than the thrusters can give.
#[test]
fn val_commands_within_limits() {
    let mut nmpc = Nmpc::new(vehicle(), model(), NmpcConfig::default()).expect("nmpc");
    let dt = 0.01;
    let far = Hold(Vector6::new(30.0, -20.0, 10.0, 2.5, 1.0, -3.0));
    let meas = Measurement::from_euler(NedPose(Vector6::zeros()), BodyVelocity::zeros());
    let (mut thrust, mut tilt) = (vec![0.0; 3], vec![0.0; 3]);
    for k in 0..50 {
        let thr = common::state(&thrust, &tilt);
        let cmd = nmpc
            .plan(k as f64 * dt, dt, &far, &meas, &thr)
            .expect("plan");
        for (i, a) in tilt.iter().enumerate() {
            let f = cmd.thrust_n[i];
            assert!(f.abs() <= 40.0, "thrust {f}");
            let d = hmauv_model::wrap_angle(cmd.tilt_rad[i] - a);
            assert!(
                d.abs() <= std::f64::consts::TAU * dt * (1.0 + 1e-12),
                "tilt step {d} at call {k}"
            );
        }
        // Servos that follow their commands exactly.
        thrust.copy_from_slice(&cmd.thrust_n);
        tilt.copy_from_slice(&cmd.tilt_rad);
    }
    assert_eq!(nmpc.solve_log().iterations.len(), 50);
}

/// Settings out of range are refused with the field's name.
#[test]
fn val_bad_settings_are_refused() {
    let bad = NmpcConfig {
        horizon_s: 1.05,
        ..NmpcConfig::default()
    };
    let e = Nmpc::new(vehicle(), model(), bad).unwrap_err().to_string();
    assert!(
        e.contains("horizon_s") && e.contains("whole multiple"),
        "{e}"
    );
    let mut m = model();
    m.thrusters[1].kind = ThrusterKind::Tilting {
        tilt_rate_max_rad_s: f64::INFINITY,
    };
    let e = Nmpc::new(vehicle(), m, NmpcConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("tilt-rate"), "{e}");
    // B must have one column per force component: a thruster made fixed
    // leaves B one column too wide.
    let mut m = model();
    m.thrusters[2].kind = ThrusterKind::Fixed;
    let e = Nmpc::new(vehicle(), m, NmpcConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("6×6") && e.contains("5 force components"), "{e}");
    let mut m = model();
    m.thrusters.clear();
    m.configuration = DMatrix::zeros(6, 0);
    let e = Nmpc::new(vehicle(), m, NmpcConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("0 thrusters"), "{e}");
}

/// A thruster state of the wrong length is refused, not read past.
#[test]
fn val_wrong_thruster_count_is_refused() {
    let mut nmpc = Nmpc::new(vehicle(), model(), NmpcConfig::default()).expect("nmpc");
    let meas = Measurement::from_euler(NedPose(Vector6::zeros()), BodyVelocity::zeros());
    let thr = common::state(&[0.0; 2], &[0.0; 2]);
    let e = nmpc
        .plan(0.0, 0.01, &Hold(Vector6::zeros()), &meas, &thr)
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 entries") && e.contains("3 thrusters"), "{e}");
}

/// A reported fault's limits (`Nmpc::reconfigure`): with the tail
/// thruster's thrust bounded to 0 and its servo stuck (rate share ≈ 0),
/// every command of the far reference above gives the tail zero thrust
/// and leaves its tilt where it stands, while the other two keep their
/// limits. Would catch bounds set on the wrong stage or slot, or commands
/// clamped to the old limits.
#[test]
fn val_reconfigured_bounds_hold_in_every_command() {
    let mut nmpc = Nmpc::new(vehicle(), model(), NmpcConfig::default()).expect("nmpc");
    let layout = hmauv_alloc::Layout::hm_auv()
        .with_thrust_limits(2, 0.0, 0.0)
        .unwrap()
        .with_dynamics(2, 0.1, f64::MIN_POSITIVE)
        .unwrap();
    nmpc.reconfigure(&layout).unwrap();
    // The plan's own bounds, every stage: the tail's thrust slot (2) at 0,
    // the side thrusters' at their limits.
    let (lo, hi) = nmpc.bounds();
    for k in 0..nmpc.stages() {
        let j = k * nmpc.vars_per_stage();
        assert!(
            lo[j + 2].abs() < f64::MIN_POSITIVE && hi[j + 2].abs() < f64::MIN_POSITIVE,
            "stage {k}: [{}, {}]",
            lo[j + 2],
            hi[j + 2]
        );
        assert!(hi[j] > 0.0 && lo[j] < 0.0, "stage {k}");
    }
    let dt = 0.01;
    let far = Hold(Vector6::new(30.0, -20.0, 10.0, 2.5, 1.0, -3.0));
    let meas = Measurement::from_euler(NedPose(Vector6::zeros()), BodyVelocity::zeros());
    let (mut thrust, mut tilt) = (vec![0.0; 3], vec![0.0, 0.0, 0.3]);
    let mut side = 0.0_f64;
    for k in 0..30 {
        let thr = common::state(&thrust, &tilt);
        let cmd = nmpc
            .plan(k as f64 * dt, dt, &far, &meas, &thr)
            .expect("plan");
        assert_eq!(cmd.thrust_n[2].to_bits(), 0.0_f64.to_bits(), "call {k}");
        assert!(
            (cmd.tilt_rad[2] - 0.3).abs() < 1e-12,
            "call {k}: {}",
            cmd.tilt_rad[2]
        );
        side = side.max(cmd.thrust_n[0].abs());
        thrust.copy_from_slice(&cmd.thrust_n);
        tilt.copy_from_slice(&cmd.tilt_rad);
    }
    assert!(side > 1.0, "the side thrusters still push ({side} N)");
    let three = hmauv_alloc::Layout::hm_auv();
    let two = hmauv_alloc::Layout::new(three.thrusters()[..2].to_vec(), "<two>").unwrap();
    assert!(nmpc.reconfigure(&two).is_err(), "another thruster count");
}
