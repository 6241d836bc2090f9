//! One angle convention for both attitude states: the logged φ, θ, ψ are
//! continuous in time (the quaternion state's are unwrapped, not left in
//! (−π, π]), so η_d − η is the tracking error, and the CSV's `e_phi`,
//! `e_theta`, `e_psi` are the wrapped errors the metrics use.

// Exact comparisons are the point here: values bit for bit (or exactly
// zero by construction), not to a tolerance.
#![allow(clippy::float_cmp)]

use crate::kit::load::{scenario, setup};
use hmauv_model::Dof;
use hmauv_model::wrap_angle;
use hmauv_scenarios::{AllocatorChoice, AttitudeMode, ControllerSpec};
use hmauv_scenarios::{CSV_HEADER, timeseries_csv};
use hmauv_scenarios::{LogRow, RunResult, Scenario, TrajectorySpec, run};

fn flown(attitude: AttitudeMode) -> (Vec<LogRow>, RunResult) {
    let mut sc = scenario("spiral_sliding_mode.toml");
    sc.spec.scenario.set_duration(40.0);
    sc.spec.simulation.attitude = attitude;
    let mut log = Vec::new();
    let r = run(&setup(&sc), Some(&mut log)).unwrap();
    (log, r)
}

/// Every bundled scenario that flies the Eq. 22 spiral (alone or in a
/// chain), by file name, loaded.
fn bundled_spirals() -> Vec<(String, Scenario)> {
    fn has_spiral(t: &TrajectorySpec) -> bool {
        match t {
            TrajectorySpec::LogSpiral(_) => true,
            TrajectorySpec::Chain(c) => c.segments.iter().any(has_spiral),
            _ => false,
        }
    }
    hmauv_testkit::paths::bundled_scenarios()
        .into_iter()
        .filter_map(|p| {
            let sc = Scenario::load(&p).unwrap();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            sc.spec
                .trajectory
                .as_ref()
                .is_some_and(has_spiral)
                .then_some((name, sc))
        })
        .collect()
}

/// The largest difference of the logged φ, θ, ψ between the Euler and the
/// quaternion attitude state of one scenario, rad, and the two logs.
fn euler_against_quaternion(sc: &Scenario) -> (f64, Vec<LogRow>, Vec<LogRow>) {
    let fly = |attitude| {
        let mut sc = sc.clone();
        sc.spec.simulation.attitude = attitude;
        let mut log = Vec::new();
        run(&setup(&sc), Some(&mut log)).unwrap();
        log
    };
    let (euler, quat) = (fly(AttitudeMode::Euler), fly(AttitudeMode::Quaternion));
    assert_eq!(euler.len(), quat.len());
    let worst = euler
        .iter()
        .zip(&quat)
        .flat_map(|(e, q)| Dof::ROTATIONAL.map(|d| (e.eta[d] - q.eta[d]).abs()))
        .fold(0.0, f64::max);
    (worst, euler, quat)
}

/// Invariant: the Euler and the quaternion state integrate the same motion.
/// With the exact allocator (B⁻¹τ, a smooth map of the state) the two
/// logs of a whole 80 s spiral differ only by the two states' RK4
/// truncation errors carried through a stable closed loop: measured
/// 7.8e-14 rad (the BlueROV2's feedforward spiral) to 5.9e-9 rad (its PID
/// spiral); every bundled spiral flown with `exact` by a wrench controller
/// is held to 1e-6 rad. The NMPC's files (`exact` named, but the NMPC
/// plans the thrusters itself) stop PANOC at a tolerance or an iteration
/// limit, so a last-bit difference of the state moves a solve by up to its
/// tolerance, and the start from rest, where the thrusters are at their
/// limits, carries that on: measured 3.0e-4 rad (BlueROV2), 2.8e-2 rad
/// (spiral_nmpc) and 3.4e-2 rad (with the observer), held to 5e-2 rad. A
/// 2π offset (a wrapped angle) would be 6.28 rad. Catches an attitude
/// state that integrates another motion (a sign, a frame, a missing term).
#[test]
fn val_euler_and_quaternion_states_agree_with_exact_allocation() {
    let mut checked = 0;
    for (name, sc) in bundled_spirals() {
        if sc.spec.allocation.allocator != AllocatorChoice::Exact {
            continue;
        }
        let nmpc = matches!(sc.spec.controller, ControllerSpec::Nmpc { .. });
        let bound = if nmpc { 5e-2 } else { 1e-6 };
        let (worst, _, _) = euler_against_quaternion(&sc);
        eprintln!("{name}: Euler against quaternion {worst:.3e} rad");
        assert!(worst <= bound, "{name}: {worst} rad > {bound}");
        checked += 1;
    }
    assert!(checked >= 8, "only {checked} spirals with `exact`");
}

/// With the constrained allocator the two states agree as closely: the
/// active-set QP returns the optimum to rounding, a continuous function of
/// the demanded wrench, so a last-bit difference of the state moves the
/// commands by a last-bit amount (Clarabel's 1e-10 tolerances moved them
/// by up to 1.7e-6 relative and parted the two logs by up to 9.1e-5 rad). Measured on
/// 80 s: 8.5e-14 and 1.3e-12 rad on the BlueROV2 (whose limits do not
/// bind), 1.5e-10 to 4.7e-10 rad for the sliding mode (with and without
/// the observer) and 6.1e-12 to 6.5e-12 rad for the tuned PID on the
/// HM-AUV, whose limits bind in half the periods; held to 1e-6 rad. The angle convention is
/// checked too: in both states every logged angle stays within 3 rad of
/// its continuous reference, where a wrapped angle would be off by
/// 2π − (true error) > 3 rad; it moves by less than 0.1 rad between rows
/// (10 ms at the reference's largest rate π·π/10 ≈ 1 rad/s: no 2π jumps);
/// and ψ_d = 0.25 t reaches 20 rad, so the logged ψ is unwrapped. The
/// as-published allocator's spiral (Eq. 17–20 as printed) is not compared:
/// it tumbles, and its two states part by tens of radians (chaos, not a
/// convention).
#[test]
fn val_constrained_spirals_log_continuous_angles_in_both_states() {
    let mut checked = 0;
    for (name, sc) in bundled_spirals() {
        // A fault scenario is left out: losing a thruster makes the HM-AUV
        // tumble, and a tumble parts the two states (chaos, not a
        // convention, as the as-published spiral below).
        if sc.spec.allocation.allocator != AllocatorChoice::Constrained
            || !sc.spec.faults.is_empty()
        {
            continue;
        }
        let (worst, euler, quat) = euler_against_quaternion(&sc);
        eprintln!("{name}: Euler against quaternion {worst:.3e} rad");
        assert!(worst <= 1e-6, "{name}: the states differ by {worst} rad");
        for log in [&quat, &euler] {
            for w in log.windows(2) {
                for d in Dof::ROTATIONAL {
                    let e = (w[0].eta_d[d] - w[0].eta[d]).abs();
                    assert!(e < 3.0, "{name} {d:?}: |error| {e} at t = {}", w[0].t_s);
                    assert!(
                        (w[1].eta[d] - w[0].eta[d]).abs() < 0.1,
                        "{name} {d:?} jumps at t = {}",
                        w[1].t_s
                    );
                }
            }
            assert!(
                log.last().unwrap().eta[Dof::Yaw] > 19.0,
                "{name}: ψ is unwrapped"
            );
        }
        checked += 1;
    }
    assert!(checked >= 4, "only {checked} spirals with `constrained`");
}

/// The final η is continuous too, in both states (ψ_d(40 s) = 10 rad).
#[test]
fn val_final_eta_is_continuous() {
    for attitude in [AttitudeMode::Quaternion, AttitudeMode::Euler] {
        let (_, r) = flown(attitude);
        assert!(
            (r.final_eta[Dof::Yaw] - 10.0).abs() < 0.1,
            "final ψ = {}",
            r.final_eta[Dof::Yaw]
        );
    }
}

/// `e_phi`, `e_theta`, `e_psi` are wrap(η_d − η), written as the last
/// three CSV columns, and equal η_d − η itself where the angles are
/// continuous and the error below π.
#[test]
fn val_error_columns_are_wrapped_differences() {
    let (log, _) = flown(AttitudeMode::Quaternion);
    let n = CSV_HEADER.len();
    assert_eq!(&CSV_HEADER[n - 3..], &["e_phi", "e_theta", "e_psi"]);
    let text = String::from_utf8(timeseries_csv(&log)).unwrap();
    for (line, row) in text.lines().skip(1).zip(&log).step_by(97) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), n);
        for (j, d) in Dof::ROTATIONAL.into_iter().enumerate() {
            let e = v[n - 3 + j];
            assert_eq!(e, wrap_angle(row.eta_d[d] - row.eta[d]));
            assert!((e - (row.eta_d[d] - row.eta[d])).abs() < 1e-12);
        }
    }
}
