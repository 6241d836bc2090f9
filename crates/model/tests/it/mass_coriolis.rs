//! Invariants of the inertia and Coriolis matrices (paper Eq. 10, 13).

use crate::common;

use crate::common::{arb_nu, arb_params};
use approx::assert_relative_eq;
use hmauv_model::Matrix6Product;
use hmauv_model::{BodyVelocity, Vehicle};
use hmauv_model::{c_a_as_published_eq10, c_rb_as_published_eq10, coriolis_matrix, coriolis_times};
use nalgebra::Vector6;
use proptest::prelude::*;

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// M = Mᵀ exactly and M > 0. Symmetry is exact (the generator mirrors
    /// entries bit for bit and M_RB is built symmetric), so the tolerance is 0;
    /// positive-definiteness is checked by Cholesky succeeding and the
    /// factor reproducing M to 1e-12 relative (a few ulps per entry times
    /// the six-term dot products).
    #[test]
    fn prop_mass_matrix_symmetric_positive_definite(p in arb_params()) {
        let v = Vehicle::new(p, "<random>").expect("valid by construction");
        let m = v.mass_matrix();
        prop_assert!((m - m.transpose()).abs().max() == 0.0);
        let chol = m.cholesky().expect("M must be positive-definite");
        let l = chol.l();
        assert_relative_eq!(l * l.transpose(), *m, max_relative = 1e-12, epsilon = 1e-12 * m.abs().max());
        assert_relative_eq!(m * v.mass_matrix_inverse(), nalgebra::Matrix6::identity(), epsilon = 1e-9);
    }

    /// C(ν) = −C(ν)ᵀ and νᵀC(ν)ν = 0 for C_RB and C_A (Fossen 2021 Thm 3.2).
    /// Skew-symmetry holds entry by entry exactly (each entry of the lower
    /// block is the negated same float); νᵀCν is a sum of cancelling products,
    /// so it vanishes to rounding: ≤ 1e-12 · |ν|²‖M‖.
    #[test]
    fn prop_coriolis_skew_symmetric(p in arb_params(), nu in arb_nu()) {
        for m in [p.m_rb(), p.m_a()] {
            let c = coriolis_matrix(&m, &nu);
            prop_assert!((c + c.transpose()).abs().max() == 0.0);
            let work = nu.dot(&(c * nu));
            prop_assert!(work.abs() <= 1e-12 * nu.norm_squared() * m.abs().max().max(1.0),
                "nu^T C nu = {work}");
            // The matrix-free product used in the hot path is the same thing.
            assert_relative_eq!(coriolis_times(&m, &nu), c * nu, epsilon = 1e-12 * m.abs().max() * nu.norm_squared().max(1.0));
        }
    }

    /// The hot path's hand-written 6×6 product is bit-identical to
    /// nalgebra's (same summation order): tolerance 0, compared as bits.
    #[test]
    fn prop_matvec6_bit_identical_to_nalgebra(p in arb_params(), nu in arb_nu()) {
        let m = p.m_rb() + p.m_a();
        let ours = hmauv_model::matvec6(&m, &nu);
        let theirs = m * nu;
        for i in 0..6 {
            prop_assert_eq!(ours[i].to_bits(), theirs[i].to_bits());
        }
    }

    /// The diagonal fast path of [`Matrix6Product`] is bit-identical to the
    /// dense product for a diagonal matrix and finite x (the dense sum only
    /// adds exact zeros): tolerance 0, compared as bits. A dense matrix is
    /// not mistaken for a diagonal one.
    #[test]
    fn prop_diagonal_product_bit_identical_to_dense(
        d in prop::array::uniform6(-1e3..1e3_f64),
        p in arb_params(),
        nu in arb_nu(),
    ) {
        let diag = nalgebra::Matrix6::from_diagonal(&Vector6::from(d));
        let op = Matrix6Product::new(diag);
        prop_assert!(op.is_diagonal());
        let (ours, dense) = (op.mul(&nu), diag * nu);
        for i in 0..6 {
            prop_assert_eq!(ours[i].to_bits(), dense[i].to_bits());
        }
        // Random vehicles have full inertia tensors: the dense path is used.
        let m = p.m_rb() + p.m_a();
        let op = Matrix6Product::new(m);
        prop_assert!(!op.is_diagonal());
        let (ours, dense) = (op.mul(&nu), m * nu);
        for i in 0..6 {
            prop_assert_eq!(ours[i].to_bits(), dense[i].to_bits());
        }
    }

    /// The paper's C_ADD (Eq. 10, printed from the derivatives) equals the
    /// Theorem 3.2 form of M_A: the printed C_A is right. Same float
    /// operations up to reordering, so 1e-12 relative.
    #[test]
    fn val_printed_c_add_equals_theorem_form(p in arb_params(), nu in arb_nu()) {
        let printed = c_a_as_published_eq10(&p, &nu);
        let ours = coriolis_matrix(&p.m_a(), &nu);
        assert_relative_eq!(printed, ours, epsilon = 1e-12 * p.m_a().abs().max().max(1.0) * nu.norm().max(1.0));
    }
}

/// The printed C_RB of Eq. 10 is not skew-symmetric and does work: for the
/// HM-AUV (r_g = 0) at ν = (0, 1, 0, 1, 0, 1) the lower-left inertia block
/// gives νᵀCν = r p v I_z − p r v I_x = I_z − I_x ≠ 0 (hand computation).
#[test]
fn val_printed_c_rb_is_not_skew_symmetric() {
    let v = common::hm_auv();
    let p = v.params();
    let nu = Vector6::new(0.0, 1.0, 0.0, 1.0, 0.0, 1.0);
    let c = c_rb_as_published_eq10(p, &nu);
    assert!((c + c.transpose()).abs().max() > 0.1);
    let i = &p.rigid_body.inertia_kg_m2;
    assert_relative_eq!(nu.dot(&(c * nu)), i.izz - i.ixx, max_relative = 1e-14);
    let _ = BodyVelocity(nu);
}

/// M_RB against the printed Eq. 13 entries, by hand, for a CG offset.
#[test]
fn val_m_rb_matches_eq13() {
    let mut p = hmauv_model::from_spheroid(&hmauv_model::SpheroidSpec::hm_auv()).unwrap();
    p.rigid_body.cg_m = [0.01, -0.02, 0.03];
    p.rigid_body.inertia_kg_m2.ixy = 0.001;
    let m = p.rigid_body.mass_kg;
    let (xg, yg, zg) = (0.01, -0.02, 0.03);
    let mrb = p.m_rb();
    assert_relative_eq!(mrb[(0, 4)], m * zg);
    assert_relative_eq!(mrb[(0, 5)], -m * yg);
    assert_relative_eq!(mrb[(1, 3)], -m * zg);
    assert_relative_eq!(mrb[(1, 5)], m * xg);
    assert_relative_eq!(mrb[(2, 3)], m * yg);
    assert_relative_eq!(mrb[(2, 4)], -m * xg);
    assert_relative_eq!(mrb[(3, 4)], -0.001);
    assert_relative_eq!(mrb, mrb.transpose());
}

/// The default HM-AUV (spheroid, CG at the origin) has diagonal M and M⁻¹
/// (the Cholesky inverse of a diagonal matrix has exact zeros off the
/// diagonal), so its derivative takes the element-wise products.
#[test]
fn val_hm_auv_mass_matrices_are_diagonal() {
    let v = common::hm_auv();
    for (name, m) in [("M", v.mass_matrix()), ("M^-1", v.mass_matrix_inverse())] {
        assert!(Matrix6Product::new(*m).is_diagonal(), "{name} = {m}");
    }
}

/// C_RB as printed in Eq. 10, every entry against the paper's matrix
/// transcribed anew from its text (row 6 prints five entries; the sixth is
/// taken as 0), for a CG offset, off-diagonal inertia and a velocity with
/// every component distinct and non-zero, so that each product of each
/// entry matters. Catches any operator or sign of the printed form changed.
#[test]
fn val_c_rb_as_published_matches_eq10_entry_by_entry() {
    let mut p = hmauv_model::from_spheroid(&hmauv_model::SpheroidSpec::hm_auv()).unwrap();
    p.rigid_body.cg_m = [0.011, -0.023, 0.037];
    let i = &mut p.rigid_body.inertia_kg_m2;
    (i.ixy, i.ixz, i.iyz) = (0.013, -0.017, 0.019);
    let (m, [xg, yg, zg]) = (p.rigid_body.mass_kg, p.rigid_body.cg_m);
    let i = p.rigid_body.inertia_kg_m2;
    let (ix, iy, iz, ixy, ixz, iyz) = (i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz);
    let (u, v, w, pp, q, r) = (0.5, -0.2, 0.3, 0.7, -0.4, 0.6);
    let c = c_rb_as_published_eq10(&p, &Vector6::new(u, v, w, pp, q, r));
    #[rustfmt::skip]
    let printed = [
        [0.0, 0.0, 0.0, m * (yg * q + zg * r), -m * (xg * q - w), -m * (xg * r + v)],
        [0.0, 0.0, 0.0, -m * (yg * q + w), m * (zg * r + xg * pp), -m * (yg * r - u)],
        [0.0, 0.0, 0.0, -m * (zg * pp - v), -m * (zg * q + u), m * (xg * pp + yg * q)],
        [0.0, -iyz * q - ixz * pp + iz * r, iyz * r + ixy * pp - iy * q, 0.0, 0.0, 0.0],
        [iyz * q + ixz * pp - iz * r, 0.0, -ixz * r - ixy * q + ix * pp, 0.0, 0.0, 0.0],
        [-iyz * r - ixy * pp + iy * q, ixz * r + ixy * q - ix * pp, 0.0, 0.0, 0.0, 0.0],
    ];
    for (row, entries) in printed.iter().enumerate() {
        for (col, &e) in entries.iter().enumerate() {
            // The same products in the same order: equal to a few ulps.
            assert_relative_eq!(c[(row, col)], e, max_relative = 1e-12, epsilon = 1e-15);
        }
    }
}
