//! The disturbance observer against the first-order filter it is designed to
//! be (d̂ = λ/(s + λ) · d per degree of freedom) and against the hydrostatic
//! moment of a CG offset computed by hand, each on a simulated plant: the
//! `vehicles/hm_auv.toml` vehicle (or a copy with its CG moved), quaternion
//! state, classical RK4 at 1 ms, with the disturbance added to the applied
//! wrench. The observer updates every 10 ms with the wrench held over the
//! period, as a controller's would be.
//!
//! Tolerances: the observer's only approximation is the trapezoidal
//! integral of n(ν, η) over a period, whose error in the period's mean is
//! h²/12 · n̈ (h = 10 ms). The tests measure max |n̈_i| along their own run
//! (second differences of n at the update instants) and allow twice that
//! bound (the second difference is itself an estimate of n̈). The plant's
//! RK4 error at 1 ms is below 1e-10 of these quantities and is not counted.

use std::f64::consts::PI;

use hmauv_control::{
    Controller, DisturbanceObserver, Measurement, ObserverError, Pid, PidConfig, PidGains,
    PoleDesign, Reference,
};
use hmauv_model::QuatStateVector;
use hmauv_model::{
    AttitudeQuat, BodyVelocity, BodyWrench, Dof, FixedStep, Ned, NedPose, PerDof, QuatDynamics,
    QuatState, Vec3, Vehicle, VehicleParams,
};
use nalgebra::Vector6;

/// Observer (and controller) period, s.
const H_S: f64 = 0.01;
/// Plant integration steps per observer period (1 ms RK4 steps).
const SUBSTEPS: u32 = 10;

fn nominal_vehicle() -> Vehicle {
    Vehicle::load(&hmauv_testkit::paths::vehicle("hm_auv.toml")).expect("bundled vehicle")
}

/// The plant: a vehicle's true dynamics, integrated with the model's RK4.
struct Plant {
    vehicle: Vehicle,
    x: QuatStateVector,
}

impl Plant {
    fn at_rest(vehicle: Vehicle) -> Self {
        let state = QuatState {
            position_ned_m: Vec3::<Ned>::new(0.0, 0.0, 0.0),
            attitude: AttitudeQuat::identity(),
            nu: BodyVelocity(Vector6::zeros()),
        };
        Self {
            vehicle,
            x: state.to_vector(),
        }
    }

    fn measurement(&self) -> Measurement {
        let s = QuatState::from_vector(&self.x);
        Measurement::from_quaternion(s.position_ned_m, s.attitude, s.nu)
    }

    /// One observer period from t_k = k·h: τ held, d(t) sampled at the
    /// middle of each 1 ms step (so the held value is the step's mean to
    /// O(ω²·(1 ms)²)).
    fn advance(&mut self, k: u64, tau: &BodyWrench, d: &impl Fn(f64) -> Vector6<f64>) {
        let h_plant = H_S / f64::from(SUBSTEPS);
        for j in 0..SUBSTEPS {
            let t = (k as f64) * H_S + f64::from(j) * h_plant;
            let sys = QuatDynamics {
                vehicle: &self.vehicle,
                tau: BodyWrench(tau.0 + d(t + 0.5 * h_plant)),
                current: None,
            };
            self.x = FixedStep::Rk4
                .step(&sys, t, h_plant, &self.x)
                .expect("quaternion dynamics have no singularity");
        }
    }
}

/// A bounded wrench in every DOF, so that ν and n(ν, η) are far from zero
/// while the observer runs (N, N·m).
fn applied_wrench(t_s: f64) -> BodyWrench {
    BodyWrench(Vector6::new(
        4.0 * (0.7 * t_s).sin(),
        3.0 * (0.5 * t_s).cos(),
        -2.0 * (0.9 * t_s).sin(),
        0.05 * (1.1 * t_s).sin(),
        0.4 * (0.6 * t_s).cos(),
        0.3 * (0.8 * t_s).sin(),
    ))
}

/// n(ν, η) of the nominal model at a measurement.
fn forcing(vehicle: &Vehicle, m: &Measurement) -> Vector6<f64> {
    vehicle.forcing(m.nu(), &m.attitude().rotation_ned_from_body())
}

/// Tracks max |n̈_i| from second differences of n at the update instants.
#[derive(Default)]
struct ForcingCurvature {
    last: [Option<Vector6<f64>>; 2],
    max_abs: Vector6<f64>,
}

impl ForcingCurvature {
    fn push(&mut self, n: Vector6<f64>) {
        if let [Some(a), Some(b)] = self.last {
            let second = (n - 2.0 * b + a) / (H_S * H_S);
            self.max_abs = self.max_abs.zip_map(&second, |m, s| m.max(s.abs()));
        }
        self.last = [self.last[1], Some(n)];
    }

    /// Twice the trapezoid's error bound h²/12 · max |n̈_i|.
    fn bound(&self) -> Vector6<f64> {
        self.max_abs * (2.0 * H_S * H_S / 12.0)
    }
}

#[test]
fn val_constant_wrench_converges_as_first_order_filter() {
    let nominal = nominal_vehicle();
    // Different bandwidths per DOF, each with 5/λ a whole number of periods.
    let lambda = [2.0, 2.5, 2.0, 5.0, 4.0, 4.0];
    let mut obs = DisturbanceObserver::new(PerDof(lambda)).unwrap();
    let d_true = Vector6::new(3.0, -2.0, 1.5, 0.2, -0.5, 0.4);
    let d = |_t: f64| d_true;
    let mut plant = Plant::at_rest(nominal.clone());
    let mut curvature = ForcingCurvature::default();

    // The first update only records the state; the filter runs from k = 1.
    let m0 = plant.measurement();
    curvature.push(forcing(&nominal, &m0));
    let first = obs
        .update(H_S, &nominal, &m0, &BodyWrench::zeros())
        .unwrap();
    assert_eq!(first.0, Vector6::zeros());

    let steps_at_5_tau = lambda.map(|l| (5.0 / l / H_S).round() as u64);
    let mut error_at_5_tau = Vector6::zeros();
    let end = 20 * steps_at_5_tau.iter().max().unwrap();
    for k in 0..end {
        let tau = applied_wrench((k as f64) * H_S);
        plant.advance(k, &tau, &d);
        let m = plant.measurement();
        curvature.push(forcing(&nominal, &m));
        let est = obs.update(H_S, &nominal, &m, &tau).unwrap();
        for i in 0..6 {
            if k + 1 == steps_at_5_tau[i] {
                error_at_5_tau[i] = d_true[i] - est.0[i];
            }
        }
    }
    let bound = curvature.bound();
    let final_error = d_true - obs.estimate().0;
    for i in 0..6 {
        // After 5/λ from d̂ = 0 the error is e^{−5}·d exactly for the
        // exactly discretised filter, plus the trapezoid's error.
        let predicted = (-5.0_f64).exp() * d_true[i];
        println!(
            "dof {i}: lambda {} rad/s, error at 5/lambda {:.6e} ({:.4} % of |d|), \
             predicted {predicted:.6e}, final error {:.3e}, bound {:.3e}",
            lambda[i],
            error_at_5_tau[i],
            100.0 * error_at_5_tau[i] / d_true[i],
            final_error[i],
            bound[i]
        );
        assert!(
            (error_at_5_tau[i] - predicted).abs() <= bound[i],
            "dof {i}: error at 5/λ {} differs from e^-5·d = {predicted} by more than {}",
            error_at_5_tau[i],
            bound[i]
        );
        // At 20/λ_min or later the transient is below e^{−20}·|d| ≈ 6e-9 N.
        assert!(
            final_error[i].abs() <= bound[i] + 1e-8,
            "dof {i}: final error {} above {}",
            final_error[i],
            bound[i]
        );
    }
}

/// Least-squares fit of y ≈ a sin ωt + b cos ωt + c.
fn fit_sinusoid(omega: f64, samples: &[(f64, f64)]) -> (f64, f64) {
    let mut ata = nalgebra::Matrix3::<f64>::zeros();
    let mut aty = nalgebra::Vector3::<f64>::zeros();
    for &(t, y) in samples {
        let row = nalgebra::Vector3::new((omega * t).sin(), (omega * t).cos(), 1.0);
        ata += row * row.transpose();
        aty += row * y;
    }
    let x = ata.lu().solve(&aty).expect("well-conditioned fit");
    (x[0], x[1])
}

/// d = A sin ωt through the observer for a whole number of periods after
/// the transient; returns (amplitude ratio, phase lag in rad) per DOF and
/// the trapezoid bound.
fn sinusoid_response(lambda: [f64; 6], amplitude: [f64; 6], omega: f64) -> [(f64, f64, f64); 6] {
    let nominal = nominal_vehicle();
    let mut obs = DisturbanceObserver::new(PerDof(lambda)).unwrap();
    let amp = Vector6::from_column_slice(&amplitude);
    let d = |t: f64| amp * (omega * t).sin();
    let mut plant = Plant::at_rest(nominal.clone());
    let mut curvature = ForcingCurvature::default();
    let m0 = plant.measurement();
    obs.update(H_S, &nominal, &m0, &BodyWrench::zeros())
        .unwrap();
    // Transient: e^{−λ t} below e^{−20} after 20/λ_min.
    let lambda_min = lambda.iter().copied().fold(f64::INFINITY, f64::min);
    let start = (20.0 / lambda_min / H_S).ceil() as u64;
    let end = start + (2.0 * 2.0 * PI / omega / H_S).ceil() as u64;
    let mut samples: Vec<[(f64, f64); 6]> = Vec::new();
    for k in 0..end {
        let tau = applied_wrench((k as f64) * H_S);
        plant.advance(k, &tau, &d);
        let m = plant.measurement();
        curvature.push(forcing(&nominal, &m));
        let est = obs.update(H_S, &nominal, &m, &tau).unwrap();
        if k + 1 >= start {
            let t = ((k + 1) as f64) * H_S;
            samples.push(std::array::from_fn(|i| (t, est.0[i])));
        }
    }
    let bound = curvature.bound();
    std::array::from_fn(|i| {
        let series: Vec<(f64, f64)> = samples.iter().map(|s| s[i]).collect();
        let (a, b) = fit_sinusoid(omega, &series);
        // d̂ = A G sin(ωt − φ) = A G (cos φ sin ωt − sin φ cos ωt).
        let ratio = a.hypot(b) / amplitude[i].abs();
        let lag = (-b / amplitude[i]).atan2(a / amplitude[i]);
        (ratio, lag, bound[i])
    })
}

/// Checks a response against λ/√(λ² + ω²) and atan(ω/λ).
///
/// The exact discretisation's own deviation from the continuous filter at
/// h = 10 ms is below 1e-9 in amplitude and λωh²/12 ≤ 7e-5 rad in phase
/// (the ZOH-equivalent's frequency response, computed for these λ and ω),
/// 1e-4 covers it. The rest is the trapezoid error ε_i: a fitted sine
/// coefficient moves by at most 2 max|ε_i|, so the amplitude ratio by
/// 2ε_i/|A_i| and the phase by 2ε_i/(G|A_i|).
fn check_against_filter(lambda: [f64; 6], amplitude: [f64; 6], omega: f64) {
    let response = sinusoid_response(lambda, amplitude, omega);
    for (i, &(ratio, lag, eps)) in response.iter().enumerate() {
        let l = lambda[i];
        let ratio_theory = l / l.hypot(omega);
        let lag_theory = (omega / l).atan();
        let tol_ratio = 1e-4 + 2.0 * eps / amplitude[i].abs();
        let tol_lag = 1e-4 + 2.0 * eps / (ratio_theory * amplitude[i].abs());
        println!(
            "omega {omega} rad/s, dof {i}, lambda {l}: ratio {ratio:.7} (theory {ratio_theory:.7}, \
             diff {:.2e}, tol {tol_ratio:.2e}), lag {lag:.7} rad (theory {lag_theory:.7}, \
             diff {:.2e}, tol {tol_lag:.2e})",
            ratio - ratio_theory,
            lag - lag_theory
        );
        assert!(
            (ratio - ratio_theory).abs() <= tol_ratio,
            "dof {i}: amplitude ratio {ratio} vs {ratio_theory}"
        );
        assert!(
            (lag - lag_theory).abs() <= tol_lag,
            "dof {i}: phase lag {lag} vs {lag_theory}"
        );
    }
}

#[test]
fn val_slow_sinusoid_tracked_with_first_order_gain_and_lag() {
    let lambda = [2.0, 2.0, 2.0, 4.0, 4.0, 4.0];
    let amplitude = [3.0, -2.0, 1.5, 0.2, -0.5, 0.4];
    // ω ≪ λ: ω/λ = 0.1 and 0.05.
    check_against_filter(lambda, amplitude, 0.2);
    // ω/λ = 0.5 and 0.25, where the gain (0.894, 0.970) and the lag
    // (0.464, 0.245 rad) are far from those of a pass-through: the same
    // check with the formula's terms well above the tolerance.
    check_against_filter(lambda, amplitude, 1.0);
}

#[test]
fn val_cg_offset_moment_matches_w_delta() {
    let nominal = nominal_vehicle();
    // The plant's CG is δ off the CB; the observer's model has CG = CB = CO.
    let delta_m = [0.002, 0.004, -0.003];
    let mut params: VehicleParams = nominal.params().clone();
    params.hydrostatics.cb_m = Some([0.0, 0.0, 0.0]);
    params.rigid_body.cg_m = delta_m;
    let truth = Vehicle::new(params, "<hm_auv with CG offset>").unwrap();
    let weight_n = truth.params().weight_n();
    assert_eq!(
        weight_n.to_bits(),
        truth.params().buoyancy_n().to_bits(),
        "W = B"
    );

    // The paper's PID holds the vehicle at the origin, level; it knows
    // nothing of δ (designed on the nominal model), its integral supplies
    // the moment at steady state. δ_z < 0 puts the CG above the CB, a
    // negative roll and pitch stiffness of −W|δ_z| ≈ −0.63 N·m/rad, which a
    // design at ω_n = 2 rad/s does not overcome (the roll falls away); at
    // ω_n = 5 rad/s the hold converges.
    let gains = PidGains::pole_placement(&nominal, &PoleDesign::uniform(5.0, 1.0, 5.0)).unwrap();
    let mut pid = Pid::new(PidConfig {
        gains,
        ..PidConfig::default()
    })
    .unwrap();
    let hold = Reference::hold(NedPose(Vector6::zeros()));
    let mut obs = DisturbanceObserver::new(PerDof([2.0; 6])).unwrap();
    let mut plant = Plant::at_rest(truth);
    let no_disturbance = |_t: f64| Vector6::zeros();

    let mut m = plant.measurement();
    obs.update(H_S, &nominal, &m, &BodyWrench::zeros()).unwrap();
    let end = (120.0 / H_S) as u64;
    for k in 0..end {
        let tau = pid.update((k as f64) * H_S, H_S, &hold, &m).unwrap();
        plant.advance(k, &tau, &no_disturbance);
        m = plant.measurement();
        obs.update(H_S, &nominal, &m, &tau).unwrap();
    }
    let eta = m.eta().0;
    let nu = m.nu().0;
    // At rest and level: the hold has converged.
    let (roll, pitch) = (eta[3], eta[4]);
    println!(
        "final roll {roll:.3e} rad, pitch {pitch:.3e} rad, |nu| {:.3e}",
        nu.norm()
    );
    assert!(roll.abs() < 1e-9 && pitch.abs() < 1e-9, "not level");
    assert!(nu.norm() < 1e-9, "not at rest");

    // By hand (Fossen 2021 Eq. 4.6, W = B, r_b = 0, φ = θ = 0): g(η) has
    // K = −y_g W, M = x_g W, N = 0; the lumped disturbance of a model with
    // r_g = 0 is −g: K = W δ_y, M = −W δ_x, N = 0, and no force.
    let expected = Vector6::new(
        0.0,
        0.0,
        0.0,
        weight_n * delta_m[1],
        -weight_n * delta_m[0],
        0.0,
    );
    let est = obs.estimate().0;
    println!(
        "W = {weight_n} N, expected K {:.6} M {:.6} N*m, estimate {:?}",
        expected[3], expected[4], est
    );
    // Residual: a tilt of at most 1e-9 rad moves the moment by
    // W|δ|·1e-9 ≈ 1e-9 N·m; |ν| below 1e-9 puts the C and D terms the
    // model does not share with the plant below 1e-8 N (damping 10 N·s/m
    // times 1e-9 m/s); the observer's transient is long gone (e^{−240}).
    // 1e-7 (N, N·m) is above their sum, and 1e-7 of K = 0.84 N·m.
    for dof in Dof::ALL {
        let i = dof.index();
        println!(
            "{dof}: estimate {:.12}, expected {:.12}, error {:.2e}",
            est[i],
            expected[i],
            est[i] - expected[i]
        );
        assert!(
            (est[i] - expected[i]).abs() <= 1e-7,
            "{dof}: estimate {} vs W·δ term {}",
            est[i],
            expected[i]
        );
    }
}

#[test]
fn val_bad_bandwidth_is_refused_naming_it() {
    for (dof, value) in [
        (Dof::X, 0.0),
        (Dof::Roll, -1.0),
        (Dof::Pitch, f64::NAN),
        (Dof::Yaw, f64::INFINITY),
    ] {
        let mut bandwidth = PerDof([2.0; 6]);
        bandwidth[dof] = value;
        let err = DisturbanceObserver::new(bandwidth).unwrap_err();
        match err {
            ObserverError::Bandwidth { dof: d, value: v } => {
                assert_eq!(d, dof);
                assert!(v.to_bits() == value.to_bits());
            }
            other => panic!("{dof}: wrong error {other:?}"),
        }
        let text = err.to_string();
        assert!(
            text.contains(&format!("bandwidth_rad_s[{dof}]")) && text.contains(&value.to_string()),
            "{text}"
        );
    }
}

#[test]
fn val_bad_update_inputs_are_refused_and_leave_state() {
    let v = nominal_vehicle();
    let mut obs = DisturbanceObserver::new(PerDof([2.0; 6])).unwrap();
    let m = Measurement::from_euler(
        NedPose(Vector6::zeros()),
        BodyVelocity(Vector6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0)),
    );
    obs.update(H_S, &v, &m, &BodyWrench::zeros()).unwrap();
    let before = obs.clone();
    for dt_s in [0.0, -0.01, f64::NAN] {
        assert!(matches!(
            obs.update(dt_s, &v, &m, &BodyWrench::zeros()),
            Err(ObserverError::Period { .. })
        ));
    }
    let mut tau = BodyWrench::zeros();
    tau.0[4] = f64::NAN;
    match obs.update(H_S, &v, &m, &tau) {
        Err(ObserverError::NonFinite {
            quantity: "tau_applied",
            index: 4,
            value,
        }) if value.is_nan() => {}
        other => panic!("expected tau_applied[4] not finite, got {other:?}"),
    }
    assert_eq!(obs, before);
}

#[test]
fn val_update_does_not_allocate_and_reset_restores() {
    let v = nominal_vehicle();
    let mut obs = DisturbanceObserver::new(PerDof([2.0, 2.0, 2.0, 4.0, 4.0, 4.0])).unwrap();
    let fresh = obs.clone();
    let measurement = |k: u32| {
        let t = f64::from(k) * H_S;
        Measurement::from_euler(
            NedPose(Vector6::new(0.0, 0.0, 0.0, 0.1 * t.sin(), 0.2, 0.3)),
            BodyVelocity(Vector6::new(0.5 * t.cos(), 0.1, 0.0, 0.2, 0.0, 0.1)),
        )
    };
    let run = |obs: &mut DisturbanceObserver| {
        let mut last = BodyWrench::zeros();
        for k in 0..100 {
            last = obs
                .update(
                    H_S,
                    &v,
                    &measurement(k),
                    &applied_wrench(f64::from(k) * H_S),
                )
                .unwrap();
        }
        last
    };
    assert!(hmauv_testkit::alloc_count::counting_is_installed());
    let (first, allocations) = hmauv_testkit::alloc_count::allocations_in(|| run(&mut obs));
    assert_eq!(allocations, 0, "update allocated {allocations} times");
    assert_ne!(first.0, Vector6::zeros());
    obs.reset();
    assert_eq!(obs, fresh);
    let second = run(&mut obs);
    assert_eq!(first.0.map(f64::to_bits), second.0.map(f64::to_bits));
}
