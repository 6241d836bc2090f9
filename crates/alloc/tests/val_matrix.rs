//! B, det B and cond₂(B) against hand computation and independent formulas.

#![allow(clippy::needless_range_loop)] // index loops over the 3 thrusters / 6 DOF read best

mod common;

use approx::assert_relative_eq;
use hmauv_alloc::{ConfigMatrix, LayoutError, ThrusterLayout};
use nalgebra::Matrix6;
use proptest::prelude::*;

#[test]
fn val_b_default_by_hand() {
    // Columns f1x f1z f2x f2z f3y f3z; rows X Y Z K M N; r1 = (0.1, 0.15, 0),
    // r2 = (0.1, -0.15, 0), r3 = (-0.45, 0, 0): see the table in matrix.rs.
    #[rustfmt::skip]
    let expected = Matrix6::new(
        1.0,   0.0,  1.0,   0.0,  0.0,   0.0,
        0.0,   0.0,  0.0,   0.0,  1.0,   0.0,
        0.0,   1.0,  0.0,   1.0,  0.0,   1.0,
        0.0,   0.15, 0.0,  -0.15, 0.0,   0.0,
        0.0,  -0.1,  0.0,  -0.1,  0.0,   0.45,
        -0.15, 0.0,  0.15,  0.0, -0.45,  0.0,
    );
    let l = ThrusterLayout::hm_auv();
    assert_relative_eq!(*l.matrix().b(), expected, epsilon = 1e-15);
    // det B = (y1 - y2)·Δ = 0.3 · 0.165 = 0.0495 (hand).
    assert_relative_eq!(l.matrix().determinant(), 0.0495, max_relative = 1e-12);
    assert_relative_eq!(
        l.matrix().b() * l.matrix().b_inv(),
        Matrix6::identity(),
        epsilon = 1e-14
    );
}

#[test]
fn val_condition_number_against_eigenvalues_of_btb() {
    // cond₂(B) = sqrt(λmax/λmin) of BᵀB: an independent route (symmetric
    // eigen-decomposition instead of the SVD used in the crate).
    let l = ThrusterLayout::hm_auv();
    let b = l.matrix().b();
    let eig = (b.transpose() * b).symmetric_eigen().eigenvalues;
    let cond = (eig.max() / eig.min()).sqrt();
    assert_relative_eq!(l.matrix().condition_number(), cond, max_relative = 1e-9);
    println!("cond2(B) of the default HM-AUV = {cond:.6}");
}

#[test]
fn val_singular_when_side_offsets_coincide() {
    let mut t = *ThrusterLayout::hm_auv().thrusters();
    t[1].position_m[1] = t[0].position_m[1];
    assert!(matches!(
        ThrusterLayout::new(t, "f.toml"),
        Err(LayoutError::Singular { .. })
    ));
}

#[test]
fn val_singular_when_projections_collinear() {
    // All three thrusters at x = 0.1: their x–y projections lie on one line.
    let mut t = *ThrusterLayout::hm_auv().thrusters();
    t[2].position_m = [0.1, 0.0, -0.2]; // z offset does not help
    let e = ThrusterLayout::new(t, "f.toml").unwrap_err();
    assert!(matches!(e, LayoutError::Singular { .. }));
    assert!(e.to_string().contains("collinear"), "{e}");
    // Moving the tail off the line (x ≠ 0.1) restores full rank.
    t[2].position_m = [-0.2, 0.05, -0.2];
    ThrusterLayout::new(t, "f.toml").unwrap();
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// Invariant: det B (LU) = (y1 − y2)·Δ, the closed form derived in
    /// matrix.rs, for any positions (z included, which must not matter).
    /// Tolerance: LU's determinant has relative error ~ n·cond·ε ≈ 1e-13 for
    /// these well-scaled 6×6 matrices; the absolute floor 1e-12 covers
    /// nearly singular draws where both sides are ~0.
    #[test]
    fn prop_det_b_closed_form(
        p in proptest::array::uniform9(-1.0f64..1.0),
    ) {
        let mut t = *ThrusterLayout::hm_auv().thrusters();
        t[0].position_m = [p[0], p[1], p[2]];
        t[1].position_m = [p[3], p[4], p[5]];
        t[2].position_m = [p[6], p[7], p[8]];
        let m = ConfigMatrix::new(&t);
        let closed = ConfigMatrix::paper_determinant(&t).unwrap();
        prop_assert!((m.determinant() - closed).abs() <= 1e-12 + 1e-10 * closed.abs(),
            "LU {} vs closed form {}", m.determinant(), closed);
    }
}
