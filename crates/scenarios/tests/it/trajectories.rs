//! The trajectories' analytic derivatives against finite differences.

use approx::assert_relative_eq;
use hmauv_scenarios::{
    AcrobaticLoop, Entry, Helix, LogSpiral, StationKeeping, Step, Trajectory, TrajectorySpec,
};

fn all() -> Vec<TrajectorySpec> {
    vec![
        TrajectorySpec::LogSpiral(LogSpiral::paper(std::f64::consts::PI / 10.0)),
        TrajectorySpec::LogSpiral(LogSpiral::paper(std::f64::consts::PI / 16.0)),
        TrajectorySpec::StationKeeping(StationKeeping {
            pose: [1.0, 2.0, 3.0, 0.1, 0.2, 0.3],
        }),
        TrajectorySpec::Helix(Helix {
            radius_m: 2.0,
            omega_rad_s: 0.3,
            dive_rate_m_s: 0.1,
        }),
        TrajectorySpec::Step(Step {
            dof: 4,
            amplitude: 0.5,
            start_s: 1.0,
            rise_s: 2.0,
        }),
        TrajectorySpec::AcrobaticLoop(AcrobaticLoop {
            radius_m: 2.0,
            start_s: 1.0,
            loop_s: 10.0,
        }),
    ]
}

/// Centred differences with h = 1e-4 s: truncation (h²/6)·|η‴| ≲ 1e-8 for
/// these signals (|η‴| ≤ ~10), rounding ε|η|/h ≈ 1e-11: tolerance 1e-6.
#[test]
fn val_analytic_derivatives_match_finite_differences() {
    let h = 1e-4;
    for traj in all() {
        for k in 0..200 {
            let t = 0.37 + 0.4 * k as f64;
            let r = traj.reference(t);
            let (rp, rm) = (traj.reference(t + h), traj.reference(t - h));
            let fd_v = (rp.eta_d.0 - rm.eta_d.0) / (2.0 * h);
            let fd_a = (rp.eta_d_dot.0 - rm.eta_d_dot.0) / (2.0 * h);
            assert_relative_eq!(r.eta_d_dot.0, fd_v, epsilon = 1e-6);
            assert_relative_eq!(r.eta_d_ddot.0, fd_a, epsilon = 1e-6);
        }
    }
}

/// Paper Eq. 22 at hand-computed points: t = 0 gives (1, 0, 0, 0, π/3, 0);
/// at t = 5 s with ω = π/10, ωt = π/2: x = 0, y = e^(−0.05), z = 1.25,
/// φ = π, θ = 0, ψ = 1.25.
#[test]
fn val_spiral_matches_eq22() {
    let s = LogSpiral::paper(std::f64::consts::PI / 10.0);
    let r0 = s.reference(0.0).eta_d.0;
    assert_relative_eq!(
        r0,
        nalgebra::Vector6::new(1.0, 0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_3, 0.0),
        epsilon = 1e-15
    );
    let r5 = s.reference(5.0).eta_d.0;
    let expect = nalgebra::Vector6::new(
        0.0,
        (-0.05_f64).exp(),
        1.25,
        std::f64::consts::PI,
        0.0,
        1.25,
    );
    assert_relative_eq!(r5, expect, epsilon = 1e-14);
}

/// The smooth entry (T = 8 s) onto every trajectory: its derivatives
/// against centred differences (the tolerance of the test above; σ‴ adds
/// at most 60/T³ · |Δ| ≈ 1 to |η‴|), at rest at η_d(0) at t = 0, and the
/// trajectory itself from T on; continuous at T to the difference step's
/// order.
#[test]
fn val_smooth_entry() {
    let big_t = 8.0;
    let h = 1e-4;
    for traj in all() {
        let e = Entry::new(&traj, Some(big_t));
        for k in 0..100 {
            let t = 0.013 + 0.1 * k as f64;
            let r = e.reference(t);
            let (rp, rm) = (e.reference(t + h), e.reference(t - h));
            let fd_v = (rp.eta_d.0 - rm.eta_d.0) / (2.0 * h);
            let fd_a = (rp.eta_d_dot.0 - rm.eta_d_dot.0) / (2.0 * h);
            assert_relative_eq!(r.eta_d_dot.0, fd_v, epsilon = 1e-6);
            assert_relative_eq!(r.eta_d_ddot.0, fd_a, epsilon = 1e-6);
        }
        let r0 = e.reference(0.0);
        assert_eq!(r0.eta_d, traj.reference(0.0).eta_d);
        assert_eq!(r0.eta_d_dot.0, nalgebra::Vector6::zeros());
        assert_eq!(r0.eta_d_ddot.0, nalgebra::Vector6::zeros());
        for t in [big_t, big_t + 0.5, 30.0] {
            assert_eq!(e.reference(t), traj.reference(t));
        }
        let (before, after) = (e.reference(big_t - 1e-9), traj.reference(big_t));
        assert_relative_eq!(before.eta_d.0, after.eta_d.0, epsilon = 1e-6);
        assert_relative_eq!(before.eta_d_dot.0, after.eta_d_dot.0, epsilon = 1e-6);
        assert_relative_eq!(before.eta_d_ddot.0, after.eta_d_ddot.0, epsilon = 1e-6);
        // No entry: the trajectory bit for bit.
        assert_eq!(Entry::new(&traj, None).reference(1.3), traj.reference(1.3));
    }
}
