//! `as_published` against the printed formulas, by hand; `paper_corrected`
//! against B.

#![allow(clippy::needless_range_loop)] // index loops over the 3 thrusters / 6 DOF read best

use crate::common;
use approx::assert_relative_eq;
use core::f64::consts::FRAC_PI_2;
use hmauv_alloc::{AllocStatus, Allocator, AsPublished, Layout, PaperCorrected};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;
use proptest::prelude::*;

fn published() -> AsPublished {
    AsPublished::new(&Layout::hm_auv()).unwrap()
}

#[test]
fn val_symbol_mapping_default() {
    let p = published();
    let s = p.symbols();
    assert_relative_eq!(s.w_m, 0.15);
    assert_relative_eq!(s.x_m, 0.15);
    assert_relative_eq!(s.l_m, 0.45);
}

#[test]
fn val_as_published_surge_heave_by_hand() {
    // τ = (4, 0, 3, 0, 0, 0), w = x = 0.15, l = 0.45:
    // f1 = f2 = √((4/2)² + (3/3)²) = √5, f3 = √(0 + 1 − 0) = 1;
    // θ1 = θ2 = atan(1/2), θ3 = atan(1/0) = π/2.
    // u1 = u2 = (2, 1), u3 = (0, 1): X = 4, Z = 3, K = 0, N = 0, but
    // M = −0.1·1 − 0.1·1 + 0.45·1 = 0.25 ≠ 0 (defect #4, Z/3 split).
    let a = published()
        .allocate(&common::wrench([4.0, 0.0, 3.0, 0.0, 0.0, 0.0]), &[0.0; 3])
        .unwrap();
    assert_eq!(a.status, AllocStatus::Unconstrained);
    assert_relative_eq!(a.thrust_n[0], 5f64.sqrt(), max_relative = 1e-14);
    assert_relative_eq!(a.thrust_n[1], 5f64.sqrt(), max_relative = 1e-14);
    assert_relative_eq!(a.thrust_n[2], 1.0, max_relative = 1e-14);
    assert_relative_eq!(a.tilt_rad[0], 0.5f64.atan(), max_relative = 1e-14);
    assert_relative_eq!(a.tilt_rad[1], 0.5f64.atan(), max_relative = 1e-14);
    assert_relative_eq!(a.tilt_rad[2], FRAC_PI_2, max_relative = 1e-14);
    let p = a.produced.0;
    let expected = [4.0, 0.0, 3.0, 0.0, 0.25, 0.0];
    for i in 0..6 {
        assert_relative_eq!(p[i], expected[i], epsilon = 1e-12);
    }
}

#[test]
fn val_as_published_general_case_by_hand() {
    // τ = (2, 0.3, 3, 0.15, 0.18, 0.06), w = x = 0.15, l = 0.45. By hand:
    // f1² = 1 + (0.06/0.3)² − (0.3/0.3)² + 1 + (0.06/0.15)² + (0.18/0.3)²
    //     = 1 + 0.04 − 1 + 1 + 0.16 + 0.36 = 1.56
    // f2² = 1 − 0.04 + 1 + 1 − 0.16 + 0.36 = 3.16
    // f3² = 0.09 + 1 − (0.18/0.45)² = 1.09 − 0.16 = 0.93
    // θ1 = atan((1 + 1 + 0.2)/(1 + 0.2 − 1)) = atan(11)
    // θ2 = atan(((3 − 0.15)/3 + 0.2)/(1 − 0.2 + 1)) = atan(1.15/1.8)
    // θ3 = atan(((3 − 0.18)/3)/0.3) = atan(0.94/0.3)
    let tau = common::wrench([2.0, 0.3, 3.0, 0.15, 0.18, 0.06]);
    let a = published().allocate(&tau, &[0.0; 3]).unwrap();
    let f = [1.56f64.sqrt(), 3.16f64.sqrt(), 0.93f64.sqrt()];
    let th = [11f64.atan(), (1.15f64 / 1.8).atan(), (0.94f64 / 0.3).atan()];
    for i in 0..3 {
        assert_relative_eq!(a.thrust_n[i], f[i], max_relative = 1e-13);
        assert_relative_eq!(a.tilt_rad[i], th[i], max_relative = 1e-13);
    }
}

#[test]
fn val_as_published_negative_radicand_is_nan_and_counted() {
    // Pure sway Y = 1: f1² = −(1/0.3)² < 0 → NaN (defect #7).
    let a = published()
        .allocate(&common::wrench([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]), &[0.0; 3])
        .unwrap();
    assert!(a.thrust_n[0].is_nan());
    assert_relative_eq!(a.thrust_n[1], 1.0 / 0.3, max_relative = 1e-14);
    assert_eq!(a.status, AllocStatus::NotANumber);
    assert!(a.is_nan());
    assert!(a.produced.0.iter().any(|v| v.is_nan()));
}

#[test]
fn val_as_published_loses_quadrant() {
    // Pure reverse surge X = −4: θ = atan(0/−2) = −0, so cos θ = 1 and both
    // side thrusters push *forward* with 2 N: produced X = +4 (defect #9).
    // (θ3 = atan(0/0) is NaN here too: 0/0 in Eq. 20.)
    let a = published()
        .allocate(&common::wrench([-4.0, 0.0, 0.0, 0.0, 0.0, 0.0]), &[0.0; 3])
        .unwrap();
    assert_relative_eq!(a.components[0], 2.0, max_relative = 1e-14);
    assert_relative_eq!(a.components[2], 2.0, max_relative = 1e-14);
    assert!(a.tilt_rad[2].is_nan());
    assert_eq!(a.status, AllocStatus::NotANumber);
}

#[test]
fn val_paper_corrected_asymmetric_residual_by_hand() {
    // Side thrusters 5 cm below CO: X = 10 gives f1x = f2x = 5, which with
    // z1 = z2 = 0.05 makes M = 0.05·5 + 0.05·5 = 0.5 N·m that the
    // superposition ignores (and Exact compensates).
    let layout = common::modified(|i, s| {
        if i < 2 {
            s.position_m[2] = 0.05;
        }
    });
    let mut pc = PaperCorrected::new(&layout).unwrap();
    let a = pc
        .allocate(&common::wrench([10.0, 0.0, 0.0, 0.0, 0.0, 0.0]), &[0.0; 3])
        .unwrap();
    assert_relative_eq!(a.produced.0[0], 10.0, max_relative = 1e-14);
    assert_relative_eq!(a.produced.0[4], 0.5, max_relative = 1e-12);
}

#[test]
fn val_paper_formulas_need_paper_arrangement() {
    let layout = common::modified(|i, s| {
        if i == 2 {
            // The tail tilting about body z (force in the x-y plane).
            s.tilt_axis = [0.0, 0.0, 1.0];
            s.zero_direction = [1.0, 0.0, 0.0];
            s.position_m = [-0.45, 0.0, 0.1];
        }
    });
    assert!(AsPublished::new(&layout).is_err());
    assert!(PaperCorrected::new(&layout).is_err());
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// Invariant: on the default (symmetric, planar) layout the corrected
    /// superposition is exact: B·u = τ. Tolerance as for `exact`: a handful
    /// of roundings per component, amplified by cond₂(B) ≈ 9.0 → ~1e-14;
    /// 1e-12 still catches any wrong arm or sign (O(1) errors).
    #[test]
    fn prop_paper_corrected_exact_on_default(v in proptest::array::uniform6(-1.0f64..1.0)) {
        let tau = common::wrench([40.0 * v[0], 40.0 * v[1], 40.0 * v[2], 6.0 * v[3], 6.0 * v[4], 6.0 * v[5]]);
        let mut pc = PaperCorrected::new(&Layout::hm_auv()).unwrap();
        let a = pc.allocate(&tau, &[0.0; 3]).unwrap();
        let rel = (a.produced.0 - tau.0).norm() / tau.0.norm();
        prop_assert!(rel <= 1e-12, "relative residual {rel:e}");
    }
}

fn w(v: [f64; 6]) -> BodyWrench {
    BodyWrench(Vector6::from_column_slice(&v))
}

/// With the term (the default and `with_eq18(true)`) the formulas are
/// unchanged bit for bit; without it, at Y = 0 nothing changes either (every
/// Eq. 18 term is proportional to Y).
#[test]
fn val_switch_is_neutral_when_on_or_without_sway() {
    let l = Layout::hm_auv();
    let a = AsPublished::new(&l).unwrap();
    let on = AsPublished::new(&l).unwrap().with_eq18(true);
    let off = AsPublished::new(&l).unwrap().with_eq18(false);
    for tau in [
        w([10.0, 3.0, 6.0, 0.1, 0.2, 0.05]),
        w([-4.0, 0.0, 2.0, -0.3, 0.4, 0.1]),
    ] {
        let (fa, ta) = a.formulas(&tau);
        let (fb, tb) = on.formulas(&tau);
        for i in 0..3 {
            assert_eq!(fa[i].to_bits(), fb[i].to_bits());
            assert_eq!(ta[i].to_bits(), tb[i].to_bits());
        }
        if tau.0[1] == 0.0 {
            let (fc, tc) = off.formulas(&tau);
            for i in 0..3 {
                assert_eq!(fa[i].to_bits(), fc[i].to_bits());
                assert_eq!(ta[i].to_bits(), tc[i].to_bits());
            }
        }
    }
}

/// Without the corrected Eq. 18 couple, the sway force's yaw moment about
/// CO (the tail at x₃ produces N = x₃·Y) is no longer cancelled: the produced
/// wrench differs from τ only in N, by exactly x₃·Y (to rounding).
#[test]
fn val_corrected_without_eq18_leaves_tail_yaw() {
    let l = Layout::hm_auv();
    let x3 = l.thrusters()[2].position_m()[0];
    let mut on = PaperCorrected::new(&l).unwrap();
    let mut off = PaperCorrected::new(&l).unwrap().with_eq18(false);
    let tau = w([5.0, 8.0, -3.0, 0.2, 0.1, -0.3]);
    let a = on.allocate(&tau, &[0.0; 3]).unwrap();
    let b = off.allocate(&tau, &[0.0; 3]).unwrap();
    assert_relative_eq!(a.produced.0, tau.0, epsilon = 1e-12);
    let d = b.produced.0 - tau.0;
    for i in 0..5 {
        assert!(d[i].abs() < 1e-12, "component {i} changed by {}", d[i]);
    }
    assert_relative_eq!(d[5].abs(), (x3 * tau.0[1]).abs(), epsilon = 1e-12);
}

/// The paper's symbols must be positive: with the tail thruster at x = 0
/// (l = 0, no pitch arm) Eq. 17–20 as printed divide by zero, and the
/// allocator is refused naming `l_m`. The corrected allocator names
/// itself.
#[test]
fn val_paper_symbols_must_be_positive() {
    let layout = common::modified(|i, s| {
        if i == 2 {
            s.position_m[0] = 0.0;
        }
    });
    let Err(e) = AsPublished::new(&layout) else {
        panic!("l = 0 accepted")
    };
    assert!(e.to_string().contains("l_m"), "{e}");
    assert_eq!(
        PaperCorrected::new(&Layout::hm_auv()).unwrap().name(),
        "paper_corrected"
    );
}
