//! Allocation on layouts of any size: the weighted minimum-norm `exact`
//! reproduces τ and is the minimum-norm solution, equals the
//! three-thruster `Exact` bit for bit; `constrained` never violates a
//! limit; a failed thruster degrades to what the remaining rank allows.

#![allow(clippy::needless_range_loop)] // index loops over the thrusters read best

use crate::common;
use hmauv_alloc::{
    Allocator, Constrained, Exact, FixedSpec, Layout, ThrustLimits, Thruster, TiltingSpec,
};
use hmauv_model::BodyWrench;
use nalgebra::{DMatrix, DVector, Vector6};
use proptest::prelude::*;

/// One generated thruster: position, direction (or tilt axis and a vector
/// to make the zero direction from), limits, tilt range and rate.
#[derive(Debug, Clone)]
struct Gen {
    tilting: bool,
    position: [f64; 3],
    a: [f64; 3],
    b: [f64; 3],
    max: f64,
    min_frac: f64,
    range: Option<f64>,
    rate: f64,
}

fn gen_thruster() -> impl Strategy<Value = Gen> {
    (
        proptest::bool::weighted(0.3),
        proptest::array::uniform3(-0.5f64..0.5),
        proptest::array::uniform3(-1.0f64..1.0),
        proptest::array::uniform3(-1.0f64..1.0),
        5.0f64..60.0,
        0.0f64..1.0,
        proptest::option::of(0.5f64..3.0),
        0.5f64..10.0,
    )
        .prop_map(
            |(tilting, position, a, b, max, min_frac, range, rate)| Gen {
                tilting,
                position,
                a,
                b,
                max,
                min_frac,
                range,
                rate,
            },
        )
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The layout, or `None` for a degenerate draw (a near-zero direction).
fn build(gens: &[Gen]) -> Option<Layout> {
    let mut ts = Vec::new();
    for (i, g) in gens.iter().enumerate() {
        let limits = ThrustLimits {
            thrust_max_n: g.max,
            thrust_min_n: -g.max * g.min_frac,
            thrust_time_constant_s: 0.0,
        };
        if norm(g.a) < 0.1 {
            return None;
        }
        let name = format!("t{i}");
        let t = if g.tilting {
            // zero direction: b minus its component along a.
            let k = g.a.map(|x| x / norm(g.a));
            let d = g.b[0] * k[0] + g.b[1] * k[1] + g.b[2] * k[2];
            let z = [g.b[0] - d * k[0], g.b[1] - d * k[1], g.b[2] - d * k[2]];
            if norm(z) < 0.1 {
                return None;
            }
            let z = z.map(|x| x / norm(z));
            // Re-orthogonalise against the normalised axis (rounding).
            let d = z[0] * k[0] + z[1] * k[1] + z[2] * k[2];
            let z = [z[0] - d * k[0], z[1] - d * k[1], z[2] - d * k[2]];
            let range = g.range.map(|h| [-h, h]);
            let spec = TiltingSpec {
                position_m: g.position,
                tilt_axis: k,
                zero_direction: z,
                tilt_range_rad: range,
                tilt_rate_max_rad_s: g.rate,
                limits,
            };
            Thruster::tilting(&name, &spec, "<gen>", "t")
        } else {
            let spec = FixedSpec {
                position_m: g.position,
                direction: g.a,
                limits,
            };
            Thruster::fixed(&name, &spec, "<gen>", "t")
        };
        ts.push(t.ok()?);
    }
    Layout::new(ts, "<gen>").ok()
}

fn cond(layout: &Layout) -> f64 {
    let sv = layout.actuation().singular_values();
    sv[0] / sv[5]
}

fn wrench(v: [f64; 6], scale: f64) -> BodyWrench {
    BodyWrench(Vector6::from_column_slice(&v) * scale)
}

fn b_times(layout: &Layout, u: &[f64]) -> Vector6<f64> {
    let p = layout.b() * DVector::from_column_slice(u);
    Vector6::from_column_slice(p.as_slice())
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(128))]

    /// Invariant: on a random redundant layout (7..=12 thrusters, some
    /// tilting, rank 6), B u = τ for the weighted minimum-norm u, and u is
    /// the minimum-norm solution: u = Bᵀ(BBᵀ)⁻¹τ computed independently
    /// (Cholesky of BBᵀ). Tolerance: the pseudo-inverse's backward error is
    /// ≲ c·cond₂(B)·ε; draws with cond₂(B) > 1e4 are discarded (cap), so
    /// 1e-10 relative is ≥ 45× that bound and still fails for any wrong
    /// column of B (O(1) errors).
    #[test]
    fn prop_weighted_pinv_reproduces_tau_on_redundant_layouts(
        gens in proptest::collection::vec(gen_thruster(), 7..=12),
        v in proptest::array::uniform6(-1.0f64..1.0),
        log_scale in -2.0f64..2.0,
    ) {
        let layout = build(&gens);
        prop_assume!(layout.is_some(), "degenerate draw (a direction near zero)");
        let layout = layout.unwrap();
        prop_assume!(layout.actuation().is_full() && cond(&layout) <= 1e4);
        let tau = wrench(v, 10f64.powf(log_scale));
        let mut ex = Exact::new(layout.clone()).unwrap();
        let a = ex.allocate(&tau, &vec![0.0; layout.len()]).unwrap();
        let rel = (a.produced.0 - tau.0).norm() / tau.0.norm();
        prop_assert!(rel <= 1e-10, "relative residual {rel:e}");
        let rel_u = (b_times(&layout, &a.components) - tau.0).norm() / tau.0.norm();
        prop_assert!(rel_u <= 1e-10, "B u vs τ: {rel_u:e}");
        let b = layout.b();
        let bbt = b * b.transpose();
        let y = bbt.cholesky().unwrap().solve(&DVector::from_column_slice(tau.0.as_slice()));
        let u_ref: DVector<f64> = b.transpose() * y;
        let u = DVector::from_column_slice(&a.components);
        let du = (&u - &u_ref).norm() / u_ref.norm();
        prop_assert!(du <= 1e-9, "minimum-norm u differs by {du:e}");
    }

    /// Invariant: `constrained` never exceeds a thrust, tilt-rate or
    /// tilt-range limit of any thruster, on random layouts (6..=10
    /// thrusters, reverse limits from 0 to the forward one, tilt ranges
    /// and rates random) and wrenches from 1 % to 30× a thruster's reach, from
    /// random tilts. Thrust is checked exactly; angles to 1e-9 rad (the
    /// clamps are exact, the tolerance only absorbs wrapping by ±2π).
    /// Where the minimum-norm solution is within every limit, the result
    /// is that solution (components bit for bit).
    #[test]
    fn prop_constrained_never_violates_a_limit_on_any_layout(
        gens in proptest::collection::vec(gen_thruster(), 6..=10),
        v in proptest::array::uniform6(-1.0f64..1.0),
        log_scale in -2.0f64..2.5,
        tilt0 in proptest::collection::vec(-3.0f64..3.0, 10),
        dt in 0.005f64..0.2,
    ) {
        let layout = build(&gens);
        prop_assume!(layout.is_some(), "degenerate draw (a direction near zero)");
        let layout = layout.unwrap();
        let n = layout.len();
        let tilts: Vec<f64> = layout
            .thrusters()
            .iter()
            .zip(&tilt0)
            .map(|(t, &a)| match t.mount() {
                hmauv_alloc::Mount::Tilting { tilt_range_rad: Some([lo, hi]), .. } => a.clamp(*lo, *hi),
                _ => a,
            })
            .collect();
        let tau = wrench(v, 10f64.powf(log_scale));
        let mut c = Constrained::new(layout.clone(), dt).unwrap();
        let a = c.allocate(&tau, &tilts).unwrap();
        for i in 0..n {
            prop_assert!(
                layout.thrusters()[i].admits(tilts[i], dt, a.thrust_n[i], a.tilt_rad[i], 1e-9),
                "thruster {i} ({:?}): thrust {} tilt {} from {} ({:?})",
                layout.thrusters()[i].mount(), a.thrust_n[i], a.tilt_rad[i], tilts[i], a.status
            );
        }
        if a.status == hmauv_alloc::AllocStatus::ExactWithinLimits {
            let pinv = Exact::least_squares(layout.clone(), &vec![1.0; n], [1.0; 6]).unwrap();
            let e = pinv.solve(&tau);
            prop_assert_eq!(e.components, a.components);
        }
    }
}

/// `exact` on the HM-AUV read from the named tables and from the list
/// (`Layout::hm_auv`) allocates bit for bit alike, over wrenches spanning
/// six decades: the two forms are one layout (what `hmauv vehicle migrate`
/// relies on).
#[test]
fn val_named_tables_and_list_allocate_bit_for_bit_alike() {
    let named = Layout::from_toml_str(common::NAMED_TABLES, "named.toml").unwrap();
    assert!(named.uses_named_tables());
    let mut ex = Exact::new(Layout::hm_auv()).unwrap();
    let mut g = Exact::new(named).unwrap();
    let mut k = 0u64;
    for scale in [1e-3, 1.0, 1e3] {
        for i in 0..200 {
            // A deterministic spread of wrenches (no generator needed).
            let v: [f64; 6] = std::array::from_fn(|j| ((i * 7 + j * 13) as f64 * 0.618).sin());
            let tau = wrench(v, scale);
            let a = ex.allocate(&tau, &[0.0; 3]).unwrap();
            let b = g.allocate(&tau, &[0.0; 3]).unwrap();
            for t in 0..3 {
                assert_eq!(a.thrust_n[t].to_bits(), b.thrust_n[t].to_bits());
                assert_eq!(a.tilt_rad[t].to_bits(), b.tilt_rad[t].to_bits());
            }
            for j in 0..6 {
                assert_eq!(a.components[j].to_bits(), b.components[j].to_bits());
                assert_eq!(a.produced.0[j].to_bits(), b.produced.0[j].to_bits());
            }
            k += 1;
        }
    }
    assert_eq!(k, 600);
}

/// A wrench well within the BlueROV2's limits (|X|, |Y|, |Z| ≤ 20 N,
/// |K|, |M|, |N| ≤ 2 N·m in a fixed spread).
fn small_wrenches() -> Vec<BodyWrench> {
    (0..40)
        .map(|i| {
            let v: [f64; 6] = std::array::from_fn(|j| ((i * 11 + j * 5) as f64 * 0.377).sin());
            BodyWrench(Vector6::new(
                20.0 * v[0],
                20.0 * v[1],
                20.0 * v[2],
                2.0 * v[3],
                2.0 * v[4],
                2.0 * v[5],
            ))
        })
        .collect()
}

/// One vertical thruster failed (limits 0): the other seven still span
/// all six directions, so every small wrench is still produced (to the
/// QP's tolerance, 1e-6 relative: gap 1e-10 and ε = 1e-9 regularisation),
/// with the failed thruster at zero thrust.
#[test]
fn val_failed_thruster_is_covered_by_the_others() {
    let full = common::bluerov2();
    let failed = full.with_thrust_limits(4, 0.0, 0.0).unwrap();
    assert!(failed.actuation().is_full());
    let mut c = Constrained::new(failed.clone(), 0.01).unwrap();
    for tau in small_wrenches() {
        let a = c.allocate(&tau, &[0.0; 8]).unwrap();
        assert_eq!(
            a.thrust_n[4].abs().to_bits(),
            0,
            "the failed thruster pushes"
        );
        let rel = (a.produced.0 - tau.0).norm() / tau.0.norm();
        assert!(rel <= 1e-6, "relative residual {rel:e} ({:?})", a.status);
        for i in 0..8 {
            assert!(failed.thrusters()[i].admits(0.0, 0.01, a.thrust_n[i], a.tilt_rad[i], 1e-9));
        }
    }
}

/// All four vertical thrusters failed: what remains is the horizontal
/// thrusters' rank 3. For wrenches they can follow within limits, the
/// produced wrench is the least-squares projection of τ onto the span of
/// their columns, computed independently here (B_h B_h⁺ τ by SVD); the
/// error lies in the directions the file's horizontal layout cannot
/// produce. Tolerance 1e-6 relative (the QP's, as above).
#[test]
fn val_failed_thrusters_degrade_to_the_remaining_rank() {
    let mut layout = common::bluerov2();
    for i in 4..8 {
        layout = layout.with_thrust_limits(i, 0.0, 0.0).unwrap();
    }
    let bh: DMatrix<f64> = layout.b().columns(0, 4).into_owned();
    let proj = &bh * bh.clone().pseudo_inverse(1e-12).unwrap();
    let mut c = Constrained::new(layout.clone(), 0.01).unwrap();
    for tau in small_wrenches() {
        let a = c.allocate(&tau, &[0.0; 8]).unwrap();
        for i in 4..8 {
            assert_eq!(
                a.thrust_n[i].abs().to_bits(),
                0,
                "failed thruster {i} pushes"
            );
        }
        let t = DVector::from_column_slice(tau.0.as_slice());
        let want = &proj * &t;
        let got = DVector::from_column_slice(a.produced.0.as_slice());
        let rel = (&got - &want).norm() / t.norm();
        assert!(
            rel <= 1e-6,
            "{rel:e} from the least-squares wrench ({:?})",
            a.status
        );
    }
}

/// Inputs of the wrong shape or non-finite are refused.
#[test]
fn val_allocators_refuse_bad_input() {
    let layout = common::bluerov2();
    let mut ex = Exact::new(layout.clone()).unwrap();
    let tau = common::wrench([1.0; 6]);
    let e = ex.allocate(&tau, &[0.0; 3]).unwrap_err().to_string();
    assert_eq!(e, "expected one current tilt per thruster (8), got 3");
    let nan = common::wrench([0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]);
    assert!(ex.allocate(&nan, &[0.0; 8]).is_err());
    assert!(Constrained::new(layout.clone(), 0.0).is_err());
    assert!(Exact::with_weights(layout, &[1.0; 7], [1.0; 6]).is_err());
}

/// Stated weights: with thrust weights W_u = diag(w) the BlueROV2's `exact`
/// is u = W_u⁻¹Bᵀ(B W_u⁻¹ Bᵀ)⁻¹τ (Fossen 2021 §11.2.2, full row rank),
/// computed independently here by Cholesky; the wrench weights do not
/// matter at full rank. On the square three-thruster B every weighting is
/// B⁻¹τ, i.e. `Exact` bit for bit. 1e-9 relative: both solves are
/// backward stable and cond₂(B W_u^{-1/2}) = 10.3 here (cond₂ B = 8.4).
#[test]
fn val_weighted_pinv_uses_the_stated_weights() {
    let layout = common::bluerov2();
    let w = [1.0, 2.0, 0.5, 4.0, 1.0, 3.0, 0.25, 1.5];
    let mut ex = Exact::with_weights(layout.clone(), &w, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    let b = layout.b();
    let winv = DMatrix::from_diagonal(&DVector::from_iterator(8, w.iter().map(|x| 1.0 / x)));
    let bwb = b * &winv * b.transpose();
    let chol = bwb.cholesky().unwrap();
    for tau in small_wrenches() {
        let a = ex.allocate(&tau, &[0.0; 8]).unwrap();
        let t = DVector::from_column_slice(tau.0.as_slice());
        let want: DVector<f64> = &winv * b.transpose() * chol.solve(&t);
        let got = DVector::from_column_slice(&a.components);
        let rel = (&got - &want).norm() / want.norm();
        assert!(rel <= 1e-9, "weighted u differs by {rel:e}");
    }
    // Square B: every weighting gives B⁻¹τ, the same bits.
    let mut e3 = Exact::new(Layout::hm_auv()).unwrap();
    let mut g3 = Exact::with_weights(
        Layout::hm_auv(),
        &[2.0, 3.0, 5.0],
        [1.0, 1.0, 1.0, 9.0, 9.0, 9.0],
    )
    .unwrap();
    for tau in small_wrenches() {
        let a = e3.allocate(&tau, &[0.0; 3]).unwrap();
        let b = g3.allocate(&tau, &[0.0; 3]).unwrap();
        for j in 0..6 {
            assert_eq!(a.components[j].to_bits(), b.components[j].to_bits());
        }
    }
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// Invariant: B·u(τ) = τ, u rebuilt from the *polar* commands
    /// (f cos α, f sin α). Tolerance: the backward error of u = B⁻¹τ is
    /// ≲ c·cond₂(B)·ε·‖τ‖ with cond₂(B) ≈ 9.0 for the default layout and
    /// ε = 2.2e-16; the polar round trip adds a few ulp; so the relative
    /// residual is ~1e-14 at worst. 1e-12 leaves two decades of margin yet
    /// fails for any wrong entry of B⁻¹ (which gives O(1) errors).
    #[test]
    fn prop_exact_reproduces_tau(
        v in proptest::array::uniform6(-1.0f64..1.0),
        log_scale in -3.0f64..3.0,
        tilt in proptest::array::uniform3(-3.0f64..3.0),
    ) {
        let s = 10f64.powf(log_scale);
        let tau = common::wrench([40.0 * s * v[0], 40.0 * s * v[1], 40.0 * s * v[2],
                                  6.0 * s * v[3], 6.0 * s * v[4], 6.0 * s * v[5]]);
        let layout = Layout::hm_auv();
        let mut ex = Exact::new(layout.clone()).unwrap();
        let a = ex.allocate(&tau, &tilt).unwrap();
        let produced = layout.commanded_wrench(&a.thrust_n, &a.tilt_rad);
        let rel = (produced.0 - tau.0).norm() / tau.0.norm();
        prop_assert!(rel <= 1e-12, "relative residual {rel:e}");
        prop_assert!(a.thrust_n.iter().all(|f| *f >= 0.0));
    }
}

#[test]
fn val_exact_refuses_non_finite_input() {
    let mut ex = Exact::new(Layout::hm_auv()).unwrap();
    let tau = common::wrench([0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]);
    assert!(ex.allocate(&tau, &[0.0; 3]).is_err());
    let tau = common::wrench([1.0; 6]);
    assert!(ex.allocate(&tau, &[0.0, f64::INFINITY, 0.0]).is_err());
}

#[test]
fn val_exact_pure_heave_by_hand() {
    // Z = 11: moment-free split a_s = x_t/(2(x_t − x_s)) = 0.45/1.1 on each
    // side thruster, a_t = x_s/(x_s − x_t) = 0.1/0.55 on the tail (hand), all
    // pushing down (tilt +π/2).
    let mut ex = Exact::new(Layout::hm_auv()).unwrap();
    let a = ex
        .allocate(&common::wrench([0.0, 0.0, 11.0, 0.0, 0.0, 0.0]), &[0.0; 3])
        .unwrap();
    approx::assert_relative_eq!(a.thrust_n[0], 4.5, max_relative = 1e-12);
    approx::assert_relative_eq!(a.thrust_n[1], 4.5, max_relative = 1e-12);
    approx::assert_relative_eq!(a.thrust_n[2], 2.0, max_relative = 1e-12);
    for &t in a.tilt_rad.iter() {
        approx::assert_relative_eq!(t, core::f64::consts::FRAC_PI_2, max_relative = 1e-12);
    }
}

/// The weights are checked and kept: a zero or an infinite weight (thrust
/// or wrench) is refused naming `weights`; the getters give back what was
/// given; and on the BlueROV2's redundant layout, unequal wrench and
/// thrust weights still produce τ exactly (B has full rank, so every
/// weighting reproduces τ; a weight applied the wrong way in the weighted
/// pseudo-inverse does not). Tolerance 1e-9 relative: one SVD's rounding.
#[test]
fn val_exact_weights_checked_kept_and_applied() {
    let layout = common::bluerov2();
    let n = layout.len();
    for bad in [0.0, f64::INFINITY, -1.0, f64::NAN] {
        let mut tw = vec![1.0; n];
        tw[3] = bad;
        let e = Exact::least_squares(layout.clone(), &tw, [1.0; 6]).unwrap_err();
        assert!(e.to_string().contains("weights"), "{e}");
        let mut ww = [1.0; 6];
        ww[4] = bad;
        let e = Exact::least_squares(layout.clone(), &vec![1.0; n], ww).unwrap_err();
        assert!(e.to_string().contains("weights"), "{e}");
    }
    let tw: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * i as f64).collect();
    let ww = [1.0, 2.0, 3.0, 0.5, 1.0, 4.0];
    let e = Exact::least_squares(layout.clone(), &tw, ww).unwrap();
    assert_eq!(
        e.thrust_weights()
            .iter()
            .map(|w| w.to_bits())
            .collect::<Vec<_>>(),
        tw.iter().map(|w| w.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(e.wrench_weights().map(f64::to_bits), ww.map(f64::to_bits));
    let tau = common::wrench([20.0, -10.0, 15.0, 1.0, -2.0, 3.0]);
    let a = e.solve(&tau);
    let produced = layout.commanded_wrench(&a.thrust_n, &a.tilt_rad);
    assert!(
        (produced.0 - tau.0).norm() <= 1e-9 * tau.0.norm(),
        "{:?} vs {:?}",
        produced.0,
        tau.0
    );
}

/// Invariant: `allocate_into` writes what `allocate` returns, bit for bit
/// (every field's Debug form, unused slots included), whatever
/// the buffer held before: here an allocation of another layout (eight
/// thrusters into three and back), so a length or an unused slot left over
/// from it would show. Every allocator: `exact` writes in place,
/// `constrained` (within and beyond its limits) and the paper's two
/// through the trait's default.
#[test]
fn val_allocate_into_equals_allocate() {
    use hmauv_alloc::{Allocation, AsPublished, PaperCorrected};
    let three = Layout::hm_auv();
    let rov = common::bluerov2();
    let mut allocators: Vec<(Layout, Box<dyn Allocator>)> = vec![
        (three.clone(), Box::new(Exact::new(three.clone()).unwrap())),
        (
            three.clone(),
            Box::new(Constrained::new(three.clone(), 0.01).unwrap()),
        ),
        (three.clone(), Box::new(AsPublished::new(&three).unwrap())),
        (
            three.clone(),
            Box::new(PaperCorrected::new(&three).unwrap()),
        ),
        (rov.clone(), Box::new(Exact::new(rov.clone()).unwrap())),
        (
            rov.clone(),
            Box::new(Constrained::new(rov.clone(), 0.01).unwrap()),
        ),
    ];
    let mut other_rov = Exact::new(rov.clone()).unwrap();
    let mut other_three = Exact::new(three.clone()).unwrap();
    let mut checked = 0;
    for (layout, a) in &mut allocators {
        for scale in [0.3, 3.0, 30.0] {
            let tau = BodyWrench(Vector6::new(3.0, -2.0, 5.0, 0.4, -0.3, 0.2) * scale);
            let tilts = vec![0.1; layout.len()];
            let expected = a.allocate(&tau, &tilts).unwrap();
            // A buffer last written for the other vehicle.
            let mut out: Allocation = if layout.len() == 3 {
                other_rov.allocate(&tau, &[0.0; 8]).unwrap()
            } else {
                other_three.allocate(&tau, &[0.0; 3]).unwrap()
            };
            a.allocate_into(&tau, &tilts, &mut out).unwrap();
            // Debug round-trips every f64 and prints a NaN (the
            // as-published formulas' at large wrenches) as NaN on both sides.
            assert_eq!(
                format!("{out:?}"),
                format!("{expected:?}"),
                "{} at ×{scale}",
                a.name()
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 18);
}
