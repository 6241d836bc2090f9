//! A 6×6 matrix that remembers whether it is diagonal, so the products in
//! the derivative evaluation cost 6 multiplications instead of 36 when it is.
//!
//! A body with three planes of symmetry and its CG at the body origin has
//! diagonal M_RB and M_A (Fossen 2021 Eq. 3.44 and §6.3.1 with r_g = 0 and
//! the cross terms of M_A zero), and then M and M⁻¹ are diagonal too; the
//! default HM-AUV is such a body.
//!
//! **Exactness.** For finite x the diagonal product is *bit-identical* to the
//! dense product [`matvec6`]: the dense sum y_i = Σ_j a_ij x_j only adds
//! terms a_ij x_j = ±0 for j ≠ i, and adding a zero to a finite value leaves
//! it unchanged (a row that is all zeros may differ in the sign of its zero).
//! A non-finite x_j would spread to every row in the dense product and stays
//! in row j here; the runner stops on non-finite states either way.

use nalgebra::{Matrix6, Vector6};

use crate::frames::matvec6;

/// A 6×6 matrix with its product y = A x specialised to the diagonal case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matrix6Product {
    dense: Matrix6<f64>,
    /// The diagonal, when every off-diagonal entry is exactly zero.
    diagonal: Option<Vector6<f64>>,
}

impl Matrix6Product {
    /// Wraps `a`, detecting an exactly diagonal matrix.
    pub fn new(a: Matrix6<f64>) -> Self {
        let off_diagonal_zero = (0..6).all(|i| (0..6).all(|j| i == j || a[(i, j)] == 0.0));
        Self {
            dense: a,
            diagonal: off_diagonal_zero.then(|| a.diagonal()),
        }
    }

    /// The matrix.
    pub fn matrix(&self) -> &Matrix6<f64> {
        &self.dense
    }

    /// Whether the diagonal product is in use.
    pub fn is_diagonal(&self) -> bool {
        self.diagonal.is_some()
    }

    /// y = A x: element-wise for a diagonal A, else [`matvec6`] (bit-identical
    /// to nalgebra's `A * x`).
    #[inline(always)]
    pub fn mul(&self, x: &Vector6<f64>) -> Vector6<f64> {
        match &self.diagonal {
            Some(d) => Vector6::new(
                d[0] * x[0],
                d[1] * x[1],
                d[2] * x[2],
                d[3] * x[3],
                d[4] * x[4],
                d[5] * x[5],
            ),
            None => matvec6(&self.dense, x),
        }
    }
}
