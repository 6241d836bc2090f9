//! The paper's arrangement: B, det B and cond₂(B) against hand computation
//! and independent formulas, and what makes B singular.

use crate::common;

use approx::assert_relative_eq;
use hmauv_alloc::{Allocator, Exact, Layout};
use nalgebra::Matrix6;
use proptest::prelude::*;

/// The default layout with the three positions replaced.
fn at(p: [[f64; 3]; 3]) -> Layout {
    common::modified(|i, s| s.position_m = p[i])
}

#[test]
fn val_b_default_by_hand() {
    // Columns f1x f1z f2x f2z f3y f3z; rows X Y Z K M N; r1 = (0.1, 0.15, 0),
    // r2 = (0.1, -0.15, 0), r3 = (-0.45, 0, 0): the table of PaperGeometry.
    #[rustfmt::skip]
    let expected = Matrix6::new(
        1.0,   0.0,  1.0,   0.0,  0.0,   0.0,
        0.0,   0.0,  0.0,   0.0,  1.0,   0.0,
        0.0,   1.0,  0.0,   1.0,  0.0,   1.0,
        0.0,   0.15, 0.0,  -0.15, 0.0,   0.0,
        0.0,  -0.1,  0.0,  -0.1,  0.0,   0.45,
        -0.15, 0.0,  0.15,  0.0, -0.45,  0.0,
    );
    let l = Layout::hm_auv();
    let b = l.b6().unwrap();
    assert_relative_eq!(b, expected, epsilon = 1e-15);
    // det B = (y1 - y2)·Δ = 0.3 · 0.165 = 0.0495 (hand), LU and closed form.
    assert_relative_eq!(b.lu().determinant(), 0.0495, max_relative = 1e-12);
    let g = l.paper_geometry().expect("the paper's arrangement");
    assert_relative_eq!(g.determinant(), 0.0495, max_relative = 1e-12);
    // B u of exact's allocation of each unit wrench is that wrench.
    let mut ex = Exact::new(l.clone()).unwrap();
    for i in 0..6 {
        let mut e = [0.0; 6];
        e[i] = 1.0;
        let a = ex
            .allocate(&common::wrench(e), &common::ZERO_TILTS)
            .unwrap();
        assert_relative_eq!(a.produced.0, common::wrench(e).0, epsilon = 1e-14);
    }
}

#[test]
fn val_condition_number_against_eigenvalues_of_btb() {
    // cond₂(B) = sqrt(λmax/λmin) of BᵀB: an independent route (symmetric
    // eigen-decomposition instead of the SVD of Actuation).
    let l = Layout::hm_auv();
    let b = l.b6().unwrap();
    let eig = (b.transpose() * b).symmetric_eigen().eigenvalues;
    let cond = (eig.max() / eig.min()).sqrt();
    let s = l.actuation().singular_values();
    assert_relative_eq!(s[0] / s[5], cond, max_relative = 1e-9);
    println!("cond2(B) of the default HM-AUV = {cond:.6}");
}

#[test]
fn val_singular_when_side_offsets_coincide() {
    let l = at([[0.1, 0.15, 0.0], [0.1, 0.15, 0.0], [-0.45, 0.0, 0.0]]);
    assert!(!l.actuation().is_full());
    let e = Exact::new(l).unwrap_err().to_string();
    assert!(e.contains("lateral offset (y1 = y2)"), "{e}");
}

#[test]
fn val_singular_when_projections_collinear() {
    // All three thrusters at x = 0.1: their x–y projections lie on one line
    // (the z offset does not help).
    let l = at([[0.1, 0.15, 0.0], [0.1, -0.15, 0.0], [0.1, 0.0, -0.2]]);
    let e = l.require_full_rank("f.toml").unwrap_err().to_string();
    assert!(
        e.starts_with("f.toml: thrusters: under-actuated layout: rank B = 5 of 6"),
        "{e}"
    );
    assert!(e.contains("collinear"), "{e}");
    // Moving the tail off the line (x ≠ 0.1) restores full rank.
    let l = at([[0.1, 0.15, 0.0], [0.1, -0.15, 0.0], [-0.2, 0.05, -0.2]]);
    l.require_full_rank("f.toml").unwrap();
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// Invariant: det B (LU) = (y1 − y2)·Δ, the closed form derived in
    /// PaperGeometry, for any positions (z included, which must not
    /// matter). Tolerance: LU's determinant has relative error ~ n·cond·ε
    /// ≈ 1e-13 for these well-scaled 6×6 matrices; the absolute floor 1e-12
    /// covers nearly singular draws where both sides are ~0.
    #[test]
    fn prop_det_b_closed_form(
        p in proptest::array::uniform9(-1.0f64..1.0),
    ) {
        let l = at([[p[0], p[1], p[2]], [p[3], p[4], p[5]], [p[6], p[7], p[8]]]);
        let lu = l.b6().unwrap().lu().determinant();
        let closed = l.paper_geometry().unwrap().determinant();
        prop_assert!((lu - closed).abs() <= 1e-12 + 1e-10 * closed.abs(),
            "LU {} vs closed form {}", lu, closed);
    }
}
