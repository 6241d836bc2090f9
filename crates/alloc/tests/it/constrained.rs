//! `constrained`: limits never violated, equal to `exact` inside them,
//! continuous tilt along smooth wrench paths.

#![allow(clippy::needless_range_loop)] // index loops over the 3 thrusters / 6 DOF read best

use crate::common;

use core::f64::consts::{PI, TAU};

use approx::assert_relative_eq;
use hmauv_alloc::{AllocStatus, Allocator, Constrained, Exact, Layout};
use hmauv_model::wrap_angle;
use proptest::prelude::*;

/// Angle tolerance for the limit checks: the allocator clamps its tilt into
/// the reachable interval with plain arithmetic, so only the final
/// `wrap_angle` rounding (≲ 4 ulp of π ≈ 1e-15) can exceed it.
const ANGLE_TOL: f64 = 1e-12;

fn weighted_residual(c: &Constrained, produced: &[f64; 6], tau: &[f64; 6]) -> f64 {
    (0..6)
        .map(|i| c.weights()[i] * (produced[i] - tau[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(96))]

    /// Invariant: whatever τ (up to 5× beyond what the thrusters can give)
    /// and current tilts, every command respects the thrust limits exactly
    /// and the tilt moves at most rate·dt (ANGLE_TOL, see there); the
    /// produced wrench is B applied to those very commands; and the QP
    /// answer is no worse (weighted norm) than the zero command, which is
    /// always attainable (tolerance 1e-6·‖τ‖: the solver's 1e-10 gap
    /// tolerance, relative, with margin).
    #[test]
    fn prop_constrained_never_violates_a_limit(
        v in proptest::array::uniform6(-1.0f64..1.0),
        scale in 0.01f64..5.0,
        tilt in proptest::array::uniform3(-PI..PI),
        dt_choice in 0usize..3,
        asym in proptest::bool::ANY,
    ) {
        let dt = [0.01, 0.05, 0.4][dt_choice];
        let layout = if asym {
            common::modified(|i, s| { s.limits.thrust_min_n = -10.0 - 5.0 * i as f64; })
        } else {
            Layout::hm_auv()
        };
        let mut c = Constrained::new(layout.clone(), dt).unwrap();
        let t = [120.0, 120.0, 120.0, 18.0, 18.0, 18.0];
        let tau = common::wrench(core::array::from_fn(|i| t[i] * scale * v[i]));
        let a = c.allocate(&tau, &tilt).unwrap();
        for (i, spec) in layout.thrusters().iter().enumerate() {
            prop_assert!(
                spec.admits(tilt[i], dt, a.thrust_n[i], a.tilt_rad[i], ANGLE_TOL),
                "thruster {i}: thrust {} tilt {} from {} ({:?})", a.thrust_n[i], a.tilt_rad[i], tilt[i], a.status
            );
        }
        let p = layout.commanded_wrench(&a.thrust_n, &a.tilt_rad);
        for i in 0..6 {
            prop_assert!((p.0[i] - a.produced.0[i]).abs() <= 1e-12 * (1.0 + tau.0.norm()));
        }
        let tau_a: [f64; 6] = tau.0.into();
        let prod: [f64; 6] = a.produced.0.into();
        let zero = weighted_residual(&c, &[0.0; 6], &tau_a);
        prop_assert!(weighted_residual(&c, &prod, &tau_a) <= zero + 1e-6 * tau.0.norm());
        prop_assert!(a.status != AllocStatus::SolverFallback);
    }

    /// Invariant: when u = B⁻¹τ is attainable from the current tilts, the
    /// constrained allocator returns exactly Exact's u (same code path:
    /// bit-identical components) and produced wrench, with no QP.
    /// The sample is drawn inside the limits with a 0.1 % margin so that the
    /// round trip τ = B u → B⁻¹τ (error ~1e-15 relative) cannot push it out.
    #[test]
    fn prop_constrained_equals_exact_inside_limits(
        f in proptest::array::uniform3(-0.999f64..0.999),
        d in proptest::array::uniform3(-0.999f64..0.999),
        tilt in proptest::array::uniform3(-PI..PI),
        dt_choice in 0usize..3,
    ) {
        let dt = [0.01, 0.05, 0.4][dt_choice];
        let layout = Layout::hm_auv();
        let specs = layout.thrusters();
        let mut thrust = [0.0; 3];
        let mut cmd_tilt = [0.0; 3];
        for i in 0..3 {
            let delta = (specs[i].servo().unwrap().tilt_rate_max_rad_s * dt).min(PI);
            thrust[i] = f[i] * specs[i].thrust_max_n();
            cmd_tilt[i] = tilt[i] + d[i] * delta;
        }
        let tau = layout.commanded_wrench(&thrust, &cmd_tilt);
        let mut c = Constrained::new(layout.clone(), dt).unwrap();
        let a = c.allocate(&tau, &tilt).unwrap();
        let e = Exact::new(layout.clone()).unwrap().solve(&tau);
        prop_assert_eq!(a.status, AllocStatus::ExactWithinLimits);
        prop_assert_eq!(c.qp_solves(), 0);
        for i in 0..6 {
            assert_relative_eq!(a.components[i], e.components[i], epsilon = 0.0, max_relative = 0.0);
            assert_relative_eq!(a.produced.0[i], e.produced.0[i], epsilon = 0.0, max_relative = 0.0);
        }
        // The (±f, α / α+π) choice reproduces the same force vector.
        let u = layout.components_of(&a.thrust_n, &a.tilt_rad);
        for i in 0..6 {
            prop_assert!((u[i] - e.components[i]).abs() <= 1e-12);
        }
    }
}

/// A wrench path along which every thruster force passes *through zero*
/// (τ(t) = sin(ωt)·τ₀): `exact` flips each tilt by π at the zero crossing;
/// `constrained` must keep the tilt and reverse the thrust instead — here
/// with an unlimited servo (Δ ≥ π each period), so only its choice of
/// (−f, α + π) can keep the tilt continuous. It must also stay exact.
#[test]
fn val_tilt_continuous_through_zero_crossing() {
    let layout = common::modified(|_, s| s.tilt_rate_max_rad_s = 1e4);
    let tau0 = common::wrench([10.0, -6.0, 8.0, 1.0, -1.5, 0.8]);
    let dt = 0.01;
    let mut c = Constrained::new(layout.clone(), dt).unwrap();
    let ex = Exact::new(layout.clone()).unwrap();
    let mut tilt = ex.solve(&tau0).tilt_rad;
    let mut exact_prev = tilt;
    let (mut max_step, mut exact_max_step) = (0.0f64, 0.0f64);
    for k in 1..=400 {
        let t = k as f64 * dt;
        let tau = hmauv_model::BodyWrench(tau0.0 * (TAU * 0.5 * t + 0.3).cos());
        let a = c.allocate(&tau, &tilt).unwrap();
        assert_eq!(a.status, AllocStatus::ExactWithinLimits, "step {k}");
        assert!((a.produced.0 - tau.0).norm() <= 1e-12 * tau0.0.norm());
        for i in 0..3 {
            max_step = max_step.max(wrap_angle(a.tilt_rad[i] - tilt[i]).abs());
        }
        tilt = a.tilt_rad;
        let e = ex.solve(&tau);
        for i in 0..3 {
            exact_max_step = exact_max_step.max(wrap_angle(e.tilt_rad[i] - exact_prev[i]).abs());
        }
        exact_prev = e.tilt_rad;
    }
    // The path does cross zero: exact flips by π (so this test can fail) ...
    assert!(exact_max_step > 3.0, "exact max step {exact_max_step}");
    // ... and constrained holds every tilt still (the direction is fixed).
    assert!(max_step < 1e-9, "constrained max tilt step {max_step}");
}

/// A generic smooth path (an ellipse in wrench space, about half of it beyond
/// the thrust limits) with the default 2π rad/s servo and the tilts fed
/// back: the tilt never moves more than rate·dt per period (no flips),
/// thrust stays within ±40 N, and where the exact thrusts are within limits
/// the exact answer is used (≥ 97 % of those periods: just after leaving a
/// saturated stretch the tilts may still be catching up).
#[test]
fn val_tilt_continuous_along_smooth_path() {
    let layout = Layout::hm_auv();
    let dt = 0.01;
    let delta = layout.thrusters()[0].servo().unwrap().tilt_rate_max_rad_s * dt;
    let mut c = Constrained::new(layout.clone(), dt).unwrap();
    let a0 = common::wrench([30.0, 10.0, -20.0, 2.0, 3.0, -1.0]);
    let a1 = common::wrench([-25.0, 20.0, 35.0, -3.0, 1.0, 4.0]);
    let mut tilt = Exact::new(layout.clone()).unwrap().solve(&a0).tilt_rad;
    let ex = Exact::new(layout.clone()).unwrap();
    let (mut inside, mut inside_exact) = (0, 0);
    let n = 2000;
    for k in 0..n {
        let ph = TAU * k as f64 / n as f64;
        let tau = hmauv_model::BodyWrench(a0.0 * ph.cos() + a1.0 * ph.sin());
        let a = c.allocate(&tau, &tilt).unwrap();
        for i in 0..3 {
            assert!(
                wrap_angle(a.tilt_rad[i] - tilt[i]).abs() <= delta + 1e-12,
                "step {k}"
            );
            assert!(a.thrust_n[i].abs() <= 40.0);
        }
        // Periods where the exact thrusts are within ±40 N (with 1 % margin):
        // the tilts, which track along the path, should reach them.
        if ex.solve(&tau).thrust_n.iter().all(|f| *f <= 39.6) {
            inside += 1;
            if a.status == AllocStatus::ExactWithinLimits {
                inside_exact += 1;
            }
        }
        tilt = a.tilt_rad;
    }
    println!(
        "smooth path: exact thrust within limits in {inside}/{n} periods, constrained exact in {inside_exact} of them; {} QPs",
        c.qp_solves()
    );
    assert!(inside > n / 4, "path too far out: {inside}");
    assert!(inside_exact * 100 >= inside * 97, "{inside_exact}/{inside}");
}

/// A wrench beyond the thrust limits in a direction the current tilts can
/// already produce: the QP must saturate, report the thrust limit, and do at
/// least as well as the best uniform scaling of the exact solution (which is
/// attainable).
#[test]
fn val_saturation_reported_and_no_worse_than_scaling() {
    let layout = Layout::hm_auv();
    let tau = common::wrench([100.0, 60.0, 10.0, 1.0, -1.0, 30.0]);
    let ex = Exact::new(layout.clone()).unwrap().solve(&tau);
    let mut c = Constrained::new(layout.clone(), 0.01).unwrap();
    let a = c.allocate(&tau, &ex.tilt_rad).unwrap();
    assert_eq!(a.status, AllocStatus::Optimized);
    assert!(a.binding.iter().any(|b| b.thrust), "{:?}", a.binding);
    let s = (0..3).map(|i| 40.0 / ex.thrust_n[i]).fold(1.0f64, f64::min);
    let scaled = tau.0 * s;
    let r_scaled = (scaled - tau.0).norm();
    let r = (a.produced.0 - tau.0).norm();
    assert!(
        r <= r_scaled + 1e-6,
        "QP residual {r} vs scaling {r_scaled}"
    );
}

/// With ideal servos (a full turn each period, so each thruster's force
/// may point anywhere in its disc of radius 40 N) the QP is
/// min ‖Bu − τ‖² over three discs: convex, and solved here independently
/// by projected gradient descent (step 1/λ_max(BᵀB), projection = radial
/// clipping; Beck 2017, Thm. 10.21: O(1/k), run far past convergence). The
/// allocator's residual must match it. Catches a full disc constrained as
/// a sector (its two edges coincide, holding the force to one line).
#[test]
fn val_ideal_servos_reach_the_disc_optimum() {
    use nalgebra::{DVector, SymmetricEigen};
    let layout = common::modified(|_, s| s.tilt_rate_max_rad_s = f64::INFINITY);
    let tau = common::wrench([100.0, 60.0, 10.0, 1.0, -1.0, 30.0]);
    let mut c = Constrained::new(layout.clone(), 0.01).unwrap();
    let a = c.allocate(&tau, &[2.0, -2.5, 1.0]).unwrap();
    assert_eq!(a.status, AllocStatus::Optimized);
    let b = layout.b();
    let btb = b.transpose() * b;
    let step = 1.0 / SymmetricEigen::new(btb.clone()).eigenvalues.max();
    let target = b.transpose() * tau.0;
    let mut u = DVector::zeros(6);
    for _ in 0..200_000 {
        u -= step * (&btb * &u - &target);
        for i in 0..3 {
            let o = layout.offset(i);
            let r = (u[o].powi(2) + u[o + 1].powi(2)).sqrt();
            if r > 40.0 {
                u[o] *= 40.0 / r;
                u[o + 1] *= 40.0 / r;
            }
        }
    }
    let r_pgd = (b * &u - tau.0).norm();
    let r = (a.produced.0 - tau.0).norm();
    // 1e-6 N: the solver's 1e-10 tolerances on a residual of tens of N,
    // and the descent converged far below that.
    assert!(
        (r - r_pgd).abs() <= 1e-6 * r_pgd.max(1.0),
        "QP residual {r} vs projected gradient {r_pgd}"
    );
}

/// Tilt-rate limit binds: ask for a pure side force (tail tilt 0) while the
/// tail sits at π/2 pushing down; with Δ = 0.0628 rad it cannot get there
/// in one period, and the allocator says so.
#[test]
fn val_tilt_rate_binding_reported() {
    let layout = Layout::hm_auv();
    let mut c = Constrained::new(layout.clone(), 0.01).unwrap();
    let tilt = [0.0, 0.0, PI / 4.0];
    let a = c
        .allocate(&common::wrench([0.0, 20.0, 0.0, 0.0, 0.0, -9.0]), &tilt)
        .unwrap();
    assert_eq!(a.status, AllocStatus::Optimized);
    assert!(a.binding[2].tilt_rate, "{:?}", a.binding);
    assert!(wrap_angle(a.tilt_rad[2] - tilt[2]).abs() <= 0.02 * PI + 1e-12);
}

#[test]
fn val_limited_tilt_range_respected() {
    let layout = common::modified(|_, s| s.tilt_range_rad = Some([-1.0, 1.0]));
    let mut c = Constrained::new(layout.clone(), 0.5).unwrap();
    // Straight down on every thruster needs tilt π/2 > 1 rad.
    let a = c
        .allocate(
            &common::wrench([0.0, 0.0, 30.0, 0.0, 0.0, 0.0]),
            &[0.9, 0.9, 0.9],
        )
        .unwrap();
    for i in 0..3 {
        assert!(
            a.tilt_rad[i] <= 1.0 && a.tilt_rad[i] >= -1.0,
            "{:?}",
            a.tilt_rad
        );
    }
    assert!(a.binding.iter().any(|b| b.tilt_range), "{:?}", a.binding);
}

#[test]
fn val_bad_period_refused() {
    assert!(Constrained::new(Layout::hm_auv(), 0.0).is_err());
    assert!(Constrained::new(Layout::hm_auv(), f64::NAN).is_err());
    assert!(
        Constrained::with_weights(Layout::hm_auv(), 0.01, [1.0, 1.0, 1.0, 1.0, 0.0, 1.0]).is_err()
    );
}

/// Regression: a wrench a random seed once drew, on which Clarabel's
/// default step stalled (the iteration limit hit with the duality gap
/// stuck), so the per-thruster fallback answered with a wrench worse than
/// commanding nothing. The retry with a shorter step must solve it: status
/// `Optimized` and no worse than the zero command (tolerance as in
/// `prop_constrained_never_violates_a_limit`).
#[test]
fn regress_rare_solver_stall_is_solved() {
    let v = [
        -0.07723848480880617,
        0.5118652263801047,
        0.29679349275861167,
        -0.15411060188774278,
        -0.6065968935127831,
        -0.19230385240438472,
    ];
    let scale = 4.015227324892937;
    let tilt = [1.0277147419876382, 0.05200318060123112, -1.6567625634308851];
    let mut c = Constrained::new(Layout::hm_auv(), 0.05).unwrap();
    let t = [120.0, 120.0, 120.0, 18.0, 18.0, 18.0];
    let tau = common::wrench(core::array::from_fn(|i| t[i] * scale * v[i]));
    let a = c.allocate(&tau, &tilt).unwrap();
    assert_eq!(a.status, AllocStatus::Optimized);
    let tau_a: [f64; 6] = tau.0.into();
    let prod: [f64; 6] = a.produced.0.into();
    let zero = weighted_residual(&c, &[0.0; 6], &tau_a);
    assert!(weighted_residual(&c, &prod, &tau_a) <= zero + 1e-6 * tau.0.norm());
}

/// On the BlueROV2's eight fixed thrusters (B is 6×8, so the general
/// normal equations with εI, since BᵀWB is singular), unequal weights and
/// a surge demand beyond what the horizontal thrusters give, the QP's
/// answer satisfies the KKT conditions of its problem,
/// min ½‖W^½(Bu − τ)‖² + ½ε‖u‖² over the thrust box, checked here from B,
/// W and the limits alone (Nocedal & Wright 2006, Thm. 12.1):
/// the gradient g = BᵀW(Bu − τ) + εu vanishes on the free components and
/// points out of the box on the bound ones; the allocation flags exactly
/// the thrusters at a limit as binding. Catches a weight applied the
/// wrong way in BᵀW (W = I elsewhere hides it); the getters are checked on
/// the way. (ε = 1e-9 of P's largest diagonal does not show: it moves the
/// objective by less than the solver's tolerance, and the answer here has
/// about 5 N along the null space of the free thrusters with it.) Tolerance: 1e-6 of the gradient's scale ‖BᵀW‖·‖τ‖, far above the
/// solver's 1e-8 relative accuracy and far below the weights' effect.
#[test]
fn val_general_qp_meets_its_kkt_conditions() {
    use nalgebra::{DMatrix, DVector};
    let layout = common::bluerov2();
    let weights = [1.0, 2.0, 0.5, 3.0, 1.0, 0.25];
    let mut c = Constrained::with_weights(layout.clone(), 0.02, weights).unwrap();
    // Stored as given: compare the bits.
    assert_eq!(c.dt_s().to_bits(), 0.02f64.to_bits());
    assert_eq!(c.weights().map(f64::to_bits), weights.map(f64::to_bits));
    let tau = common::wrench([100.0, 60.0, 10.0, 1.0, -1.0, 30.0]);
    let a = c.allocate(&tau, &[0.0; 8]).unwrap();
    assert_eq!(c.qp_solves(), 1, "{:?}", a.status);
    assert!(c.last_iterations() > 1);
    let b = layout.b();
    let m = layout.len();
    let u = DVector::from_iterator(m, (0..m).map(|j| a.thrust_n[j]));
    let w = DMatrix::from_diagonal(&DVector::from_column_slice(&weights));
    let eps = hmauv_alloc::REGULARISATION
        * (b.transpose() * &w * b)
            .diagonal()
            .iter()
            .fold(0.0, |m: f64, &x| m.max(x));
    let g = b.transpose() * &w * (b * &u - tau.0) + eps * &u;
    let scale = (b.transpose() * &w).norm() * tau.0.norm();
    let tol = 1e-6 * scale;
    let mut free = Vec::new();
    for (j, t) in layout.thrusters().iter().enumerate() {
        let (lo, hi) = (t.thrust_min_n(), t.thrust_max_n());
        let margin = 1e-6 * (hi - lo);
        let at_bound = u[j] >= hi - margin || u[j] <= lo + margin;
        // The allocation says which thrusters sit at a thrust limit.
        assert_eq!(a.binding[j].thrust, at_bound, "thruster {j}: u = {}", u[j]);
        if u[j] >= hi - margin {
            assert!(g[j] <= tol, "thruster {j} at its maximum: g = {}", g[j]);
        } else if u[j] <= lo + margin {
            assert!(g[j] >= -tol, "thruster {j} at its minimum: g = {}", g[j]);
        } else {
            assert!(g[j].abs() <= tol, "thruster {j} free: g = {} > {tol}", g[j]);
            free.push(j);
        }
    }
    assert!(free.len() >= 5, "the demand left {free:?} free");
}

/// A state the closed loop met (sliding mode on the spiral, 2.6 s in):
/// neither sector the servos reach in one 10 ms period holds a force that
/// brings B u closer to τ, so the optimum is zero thrust on all three. The
/// servos must then turn toward u* (at zero thrust the tilt changes no
/// force), and with τ held and the servos following, the allocator must
/// deliver most of τ within 1 s. Holding the tilts at zero thrust instead
/// poses the same problem every period: zero thrust for as long as τ
/// stays (6 s in that run). Catches that stall.
#[test]
fn val_constrained_turns_idle_servos_and_recovers() {
    let dt = 0.01;
    let mut c = Constrained::new(Layout::hm_auv(), dt).unwrap();
    let tau = common::wrench([-18.8, 16.8, -37.6, 4.6, 6.4, 3.8]);
    let mut tilt = [-1.14, 3.10, -1.97];
    let first = c.allocate(&tau, &tilt).unwrap();
    assert!(
        (0..3).all(|i| first.thrust_n[i] == 0.0),
        "the premise: zero thrust on all three ({:?})",
        first.thrust_n
    );
    let moved: Vec<f64> = (0..3)
        .map(|i| wrap_angle(first.tilt_rad[i] - tilt[i]).abs())
        .collect();
    assert!(
        moved.iter().all(|&m| m > 0.5 * 2.0 * PI * dt),
        "servos turn: {moved:?}"
    );
    let norm = |v: &[f64; 6]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut residual = f64::INFINITY;
    for _ in 0..100 {
        let a = c.allocate(&tau, &tilt).unwrap();
        tilt = core::array::from_fn(|i| a.tilt_rad[i]);
        let r: [f64; 6] = core::array::from_fn(|k| a.produced.0[k] - tau.0[k]);
        residual = norm(&r) / norm(&tau.0.into());
    }
    assert!(residual < 0.5, "relative residual after 1 s: {residual}");
}
