//! `constrained`'s QP: the active-set method against Clarabel (the
//! reference, [`QpSolver::Clarabel`]) on random layouts, limits, weights
//! and wrenches; its continuity in τ; its determinism.

use core::f64::consts::PI;
use std::cell::RefCell;

use hmauv_alloc::{
    AllocStatus, Allocation, Allocator, Constrained, FixedSpec, Layout, QpSolver, REGULARISATION,
    ThrustLimits, Thruster, TiltingSpec,
};
use hmauv_model::BodyWrench;
use proptest::prelude::*;
use proptest::test_runner::TestRunner;

use crate::common;

/// A random layout: `fixed` fixed and `tilting` tilting thrusters, their
/// geometry and limits read off `r` (numbers in [−1, 1], 16 per thruster).
/// Tilting thrusters get servo rates from 0.3 to 30 rad/s and, half of
/// them, a tilt range; reverse thrust from none to as much as forward.
fn random_layout(fixed: usize, tilting: usize, r: &[f64]) -> Option<Layout> {
    let mut it = r.iter().copied();
    let mut next = || it.next().expect("enough numbers");
    let mut thrusters = Vec::new();
    for i in 0..fixed + tilting {
        let position_m = [0.5 * next(), 0.5 * next(), 0.5 * next()];
        let thrust_max_n = 25.0 + 20.0 * next();
        let rev = 0.5 + 0.5 * next();
        let limits = ThrustLimits {
            thrust_max_n,
            // A quarter of them not reversible.
            thrust_min_n: if rev < 0.25 { 0.0 } else { -rev * thrust_max_n },
            thrust_time_constant_s: 0.1,
        };
        let a = [next(), next(), next()];
        let name = format!("t{i}");
        let t = if i < fixed {
            Thruster::fixed(
                &name,
                &FixedSpec {
                    position_m,
                    direction: a,
                    limits,
                },
                "<random>",
                &name,
            )
        } else {
            let b = [next(), next(), next()];
            // ê_a ⟂ k̂: b minus its part along a.
            let na = a.iter().map(|x| x * x).sum::<f64>();
            let ab = a.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>();
            let zero = core::array::from_fn(|k| b[k] - ab / na * a[k]);
            let lo = PI * next();
            let range = (next() > 0.0).then(|| [lo, lo + 0.5 + 2.0 * (1.0 + next())]);
            Thruster::tilting(
                &name,
                &TiltingSpec {
                    position_m,
                    tilt_axis: a,
                    zero_direction: zero,
                    tilt_range_rad: range,
                    tilt_rate_max_rad_s: 10f64.powf(1.5 * next()) * 1.0,
                    limits,
                },
                "<random>",
                &name,
            )
        };
        thrusters.push(t.ok()?);
    }
    let layout = Layout::new(thrusters, "<random>").ok()?;
    layout.actuation().is_full().then_some(layout)
}

/// The QP's objective ‖W^½(Bu − τ)‖² + ε‖u‖² at an allocation's
/// components, and at u = 0.
fn objective(layout: &Layout, w: &[f64; 6], tau: &BodyWrench, a: &Allocation) -> (f64, f64) {
    let b = layout.b();
    let m = layout.components();
    let eps = if m > layout.actuation().rank() {
        let btwb_max = (0..m)
            .map(|j| (0..6).map(|k| w[k] * b[(k, j)] * b[(k, j)]).sum::<f64>())
            .fold(0.0, f64::max);
        REGULARISATION * btwb_max
    } else {
        0.0
    };
    let r: f64 = (0..6)
        .map(|k| w[k] * (a.produced.0[k] - tau.0[k]).powi(2))
        .sum();
    let u2: f64 = a.components.iter().map(|x| x * x).sum();
    let zero: f64 = (0..6).map(|k| w[k] * tau.0[k].powi(2)).sum();
    (r + eps * u2, zero)
}

/// One random case: layout, weights, period, tilts and wrench.
#[derive(Debug, Clone)]
struct Case {
    layout: Layout,
    weights: [f64; 6],
    dt: f64,
    tilts: Vec<f64>,
    tau: BodyWrench,
}

fn cases() -> impl Strategy<Value = Option<Case>> {
    (
        0usize..=8,
        0usize..=4,
        proptest::collection::vec(-1.0f64..1.0, 16 * 12),
        proptest::array::uniform6(-1.0f64..1.0),
        proptest::array::uniform6(-1.0f64..1.0),
        proptest::collection::vec(-PI..PI, 12),
        0usize..3,
        0.05f64..3.0,
    )
        .prop_map(|(fixed, tilting, r, w, v, tilts, dt, scale)| {
            if fixed + 2 * tilting < 6 {
                return None;
            }
            let layout = random_layout(fixed, tilting, &r)?;
            // τ of the order of what the thrusters give, times `scale`.
            let b = layout.b();
            let reach: Vec<f64> = (0..6)
                .map(|k| {
                    (0..layout.len())
                        .map(|i| {
                            let o = layout.offset(i);
                            let n = layout.thrusters()[i].mount().components();
                            let f = layout.thrusters()[i].thrust_max_n();
                            (o..o + n).map(|j| b[(k, j)].abs()).sum::<f64>() * f
                        })
                        .sum()
                })
                .collect();
            let tau = common::wrench(core::array::from_fn(|k| scale * v[k] * reach[k]));
            Some(Case {
                weights: w.map(|x| 2f64.powf(2.0 * x)),
                dt: [0.01, 0.05, 0.4][dt],
                tilts: tilts[..layout.len()].to_vec(),
                tau,
                layout,
            })
        })
}

#[derive(Debug, Default)]
struct Worst {
    /// Layouts drawn that were full rank.
    cases: u32,
    /// Of those, cases that left the fast path (both solvers ran a QP).
    qps: u32,
    /// Saturated allocations the active-set method handed to Clarabel.
    fallbacks: u64,
    /// max ‖B u_clarabel − B u_active‖ / ‖τ‖.
    wrench: f64,
    /// max (f_clarabel − f_active) / f(0), and its opposite.
    clarabel_worse: f64,
    active_worse: f64,
    /// max ‖W^½B(u_c − u_a)‖² / (f_c − f_a): ≤ 1 when the difference is
    /// Clarabel's suboptimality alone.
    explained: f64,
}

/// The active-set method against Clarabel ([`QpSolver::Clarabel`], the
/// former solver, kept as the reference and fallback) on random layouts
/// (0–8 fixed and 0–4 tilting thrusters, random geometry, limits, servo
/// rates and ranges), weights (¼ to 4), periods, tilts and wrenches (0.05×
/// to 3× what the thrusters give), 2,000 draws.
///
/// * Objective f = ‖W^½(Bu − τ)‖² + ε‖u‖², relative to f(0) = ‖W^½τ‖²
///   (Clarabel's tolerances are relative to the data's scale, not to the
///   optimum, which is 0 when τ is attainable): the active-set answer is
///   never worse than Clarabel's by more than 1e-13 (rounding of f, with
///   margin: it is exact), and Clarabel's is within 1e-8 of it (its 1e-10
///   gap tolerance with margin).
/// * Wrench: Clarabel's answer is only 1e-10-optimal *in the objective*,
///   which leaves its wrench up to √(1e-10) ≈ 1e-5·‖τ‖ off, so 1e-9
///   agreement cannot be asked of it (measured: up to 3e-6·‖τ‖, with
///   Clarabel's objective the higher one every time). What is checked is
///   sharper: at the optimum u* of this convex QP, every feasible u has
///   f(u) − f(u*) ≥ ‖W^½B(u − u*)‖² (first-order optimality plus the
///   quadratic term), so ‖W^½B(u_c − u_a)‖² ≤ f(u_c) − f(u_a) + 1e-12·f(0)
///   must hold if u_a is optimal (slack: ours is optimal to rounding).
///
/// Also: no case falls back to Clarabel, and none ends in
/// `SolverFallback`. Catches a wrong multiplier sign, a wrong Newton
/// direction or a missing disc (the objective then exceeds Clarabel's), and
/// a solution that is feasible and nearly as good but not optimal (the
/// wrench bound).
#[test]
fn val_active_set_agrees_with_clarabel_on_random_layouts() {
    let worst = RefCell::new(Worst::default());
    let mut runner = TestRunner::new(hmauv_testkit::proptest_config(2000));
    let result = runner.run(&cases(), |case| {
        let Some(case) = case else { return Ok(()) };
        let mut fast =
            Constrained::with_weights(case.layout.clone(), case.dt, case.weights).unwrap();
        let mut reference = fast.clone().with_solver(QpSolver::Clarabel);
        let a = fast.allocate(&case.tau, &case.tilts).unwrap();
        let b = reference.allocate(&case.tau, &case.tilts).unwrap();
        let mut w = worst.borrow_mut();
        w.cases += 1;
        w.fallbacks += fast.clarabel_solves();
        prop_assert_ne!(a.status, AllocStatus::SolverFallback);
        prop_assert_eq!(fast.clarabel_solves(), 0);
        if b.status != AllocStatus::Optimized {
            prop_assert_eq!(a.status, b.status);
            return Ok(());
        }
        w.qps += 1;
        let dw = (a.produced.0 - b.produced.0).norm() / case.tau.0.norm();
        let (fa, zero) = objective(&case.layout, &case.weights, &case.tau, &a);
        let (fb, _) = objective(&case.layout, &case.weights, &case.tau, &b);
        let gap: f64 = (0..6)
            .map(|k| case.weights[k] * (a.produced.0[k] - b.produced.0[k]).powi(2))
            .sum();
        w.wrench = w.wrench.max(dw);
        w.clarabel_worse = w.clarabel_worse.max((fb - fa) / zero);
        w.active_worse = w.active_worse.max((fa - fb) / zero);
        if fb > fa {
            w.explained = w.explained.max(gap / (fb - fa));
        }
        prop_assert!(fa - fb <= 1e-13 * zero, "active set worse: {fa} vs {fb}");
        prop_assert!(fb - fa <= 1e-8 * zero, "objectives: {fa} vs {fb}");
        prop_assert!(
            gap <= fb - fa + 1e-12 * zero,
            "wrench gap {gap} beyond the objective gap {}",
            fb - fa
        );
        Ok(())
    });
    let w = worst.into_inner();
    println!("active set vs Clarabel: {w:?}");
    result.unwrap();
    // Enough of the draws exercise the QP for the comparison to mean much.
    assert!(w.qps >= 1000, "{w:?}");
}

/// ‖x − y‖ / max(‖x‖, ‖y‖, tiny) over a layout's components.
fn rel(x: &[f64], y: &[f64]) -> f64 {
    let d = x
        .iter()
        .zip(y)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let n = x
        .iter()
        .map(|a| a * a)
        .sum::<f64>()
        .sqrt()
        .max(y.iter().map(|a| a * a).sum::<f64>().sqrt());
    if n > 0.0 { d / n } else { d }
}

#[derive(Debug, Default)]
struct Jumps {
    cases: u32,
    wrench: f64,
    components: f64,
    clarabel_wrench: f64,
    clarabel_components: f64,
}

/// Continuity: perturbing τ by 1e-12 relative (each component by its own
/// factor 1 ± 1e-12) moves the produced wrench by at most 1e-8·‖τ‖ and
/// the components by at most 1e-5 relative, on the random cases of
/// `val_active_set_agrees_with_clarabel_on_random_layouts` that need a QP.
/// The optimal wrench is the W-projection of τ onto a convex set
/// (nonexpansive in the W-norm, so a gain ≤ √(w_max/w_min) = 4 here),
/// i.e. ≤ 4e-12 plus the solver's rounding; but with ε-regularised H
/// (condition up to ~1e10) a disc is held only to its rounding floor,
/// ~1e-8 relative (the stall rule of `active_set`), hence 1e-8. The
/// components: with ε > 0 the optimum is flat along B's null space
/// (curvature ε ≈ 1e-9 of H's largest), where rounding alone moves u by
/// ~1e-16/1e-9 relative, and random layouts sharpen that (measured 2e-7),
/// hence 1e-5. Clarabel (printed, not asserted) moves by 1e-6 and 3e-2.
/// The two vehicles are held to far tighter bounds in
/// `prop_active_set_is_deterministic`. Catches an answer from a solver
/// stopped by a tolerance rather than converged (Clarabel as the default
/// solver fails it); a looser disc tolerance alone (1e-7) does not show,
/// Newton's last step lands far below it anyway. Catches an answer that stops short of convergence (a
/// Newton or active-set tolerance far above rounding, or a cap reached
/// without the fallback): it then jumps with the iteration count.
#[test]
fn prop_active_set_is_continuous_in_tau() {
    let jumps = RefCell::new(Jumps::default());
    let mut runner = TestRunner::new(hmauv_testkit::proptest_config(600));
    let strategy = (cases(), proptest::array::uniform6(-1.0f64..1.0));
    let result = runner.run(&strategy, |(case, e)| {
        let Some(case) = case else { return Ok(()) };
        let perturbed = BodyWrench(nalgebra::Vector6::from_fn(|k, _| {
            case.tau.0[k] * (1.0 + 1e-12 * e[k])
        }));
        let mut c = Constrained::with_weights(case.layout.clone(), case.dt, case.weights).unwrap();
        let a = c.allocate(&case.tau, &case.tilts).unwrap();
        let b = c.allocate(&perturbed, &case.tilts).unwrap();
        if a.status != AllocStatus::Optimized || b.status != AllocStatus::Optimized {
            return Ok(());
        }
        let mut j = jumps.borrow_mut();
        j.cases += 1;
        let dw = (a.produced.0 - b.produced.0).norm() / case.tau.0.norm();
        let du = rel(&a.components, &b.components);
        j.wrench = j.wrench.max(dw);
        j.components = j.components.max(du);
        let mut cl = c.clone().with_solver(QpSolver::Clarabel);
        let (ca, cb) = (
            cl.allocate(&case.tau, &case.tilts).unwrap(),
            cl.allocate(&perturbed, &case.tilts).unwrap(),
        );
        j.clarabel_wrench = j
            .clarabel_wrench
            .max((ca.produced.0 - cb.produced.0).norm() / case.tau.0.norm());
        j.clarabel_components = j
            .clarabel_components
            .max(rel(&ca.components, &cb.components));
        prop_assert!(dw <= 1e-8, "wrench moved {dw:e}");
        prop_assert!(du <= 1e-5, "components moved {du:e}");
        Ok(())
    });
    let j = jumps.into_inner();
    println!("continuity, relative jumps for a 1e-12 change of τ: {j:?}");
    result.unwrap();
    assert!(j.cases >= 200, "{j:?}");
}

/// Largest relative jump of the produced wrench on the two vehicles for a
/// 1e-12 change of τ: W = I makes the optimal wrench a nonexpansive
/// projection of τ (≤ 1e-12), and a factor 10 covers rounding.
const VEHICLE_WRENCH_JUMP: f64 = 1e-11;

/// The HM-AUV and the BlueROV2 at up to 3× what their thrusters give:
/// determinism — the same inputs give bit-identical allocations from the
/// same allocator later on and from a fresh one (no warm start carries
/// state between calls) — and continuity as in
/// `prop_active_set_is_continuous_in_tau` with the vehicles' bounds
/// (measured: wrench 8e-13 on both; components 2e-11 on the HM-AUV, 4e-8
/// on the BlueROV2). Catches a warm start from the previous period (the
/// second allocation of a τ then differs in its last bits) and an answer
/// that stops short of convergence.
#[test]
fn prop_active_set_is_deterministic() {
    let rov = common::bluerov2();
    let hm = Layout::hm_auv();
    let mut runner = TestRunner::new(hmauv_testkit::proptest_config(200));
    let strategy = (
        proptest::bool::ANY,
        proptest::array::uniform6(-1.0f64..1.0),
        proptest::array::uniform6(-1.0f64..1.0),
        proptest::array::uniform8(-PI..PI),
    );
    let jumps = RefCell::new([(0.0f64, 0.0f64, 0u32); 2]);
    let result = runner.run(&strategy, |(on_rov, v, other, tilt)| {
        let (layout, tilts) = if on_rov {
            (&rov, &tilt[..])
        } else {
            (&hm, &tilt[..3])
        };
        let t = [360.0, 360.0, 360.0, 54.0, 54.0, 54.0];
        let tau = common::wrench(core::array::from_fn(|k| t[k] * v[k]));
        let tau2 = common::wrench(core::array::from_fn(|k| t[k] * other[k]));
        let mut c = Constrained::new(layout.clone(), 0.01).unwrap();
        let a = c.allocate(&tau, tilts).unwrap();
        c.allocate(&tau2, tilts).unwrap();
        let b = c.allocate(&tau, tilts).unwrap();
        let fresh = Constrained::new(layout.clone(), 0.01)
            .unwrap()
            .allocate(&tau, tilts)
            .unwrap();
        let bits = |x: &Allocation| {
            let mut out: Vec<u64> = x.components.iter().map(|v| v.to_bits()).collect();
            out.extend(
                x.thrust_n
                    .iter()
                    .chain(x.tilt_rad.iter())
                    .map(|v| v.to_bits()),
            );
            out.extend(x.produced.0.iter().map(|v| v.to_bits()));
            out
        };
        prop_assert_eq!(bits(&a), bits(&b));
        prop_assert_eq!(bits(&a), bits(&fresh));
        prop_assert_eq!(c.clarabel_solves(), 0);
        // Continuity on the two vehicles (see prop_active_set_is_continuous_in_tau).
        let perturbed = BodyWrench(nalgebra::Vector6::from_fn(|k, _| {
            tau.0[k] * (1.0 + 1e-12 * other[k])
        }));
        let p = c.allocate(&perturbed, tilts).unwrap();
        if a.status == AllocStatus::Optimized && p.status == AllocStatus::Optimized {
            let dw = (a.produced.0 - p.produced.0).norm() / tau.0.norm();
            let du = rel(&a.components, &p.components);
            let mut j = jumps.borrow_mut();
            let slot = &mut j[usize::from(on_rov)];
            slot.0 = slot.0.max(dw);
            slot.1 = slot.1.max(du);
            slot.2 += 1;
            // Components: the HM-AUV's optimum is sharp (ε = 0, B square),
            // so rounding times a modest condition number (1e-9); the
            // BlueROV2's is flat along B's null space (curvature ε ≈ 1e-9
            // of H's largest), where rounding alone moves u by ~1e-7 (1e-6).
            let component_jump = if on_rov { 1e-6 } else { 1e-9 };
            prop_assert!(dw <= VEHICLE_WRENCH_JUMP, "wrench moved {dw:e}");
            prop_assert!(du <= component_jump, "components moved {du:e}");
        }
        Ok(())
    });
    println!(
        "vehicles' jumps (wrench, components, cases), HM-AUV then BlueROV2: {:?}",
        jumps.borrow()
    );
    result.unwrap();
}
