//! Hydrodynamic damping D(ν) (paper Eq. 11–12).

use nalgebra::{Matrix6, Vector6};

/// Damping coefficients as positive magnitudes: D(ν) = diag(d_lin + d_quad ∘ |ν|).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingCoefficients {
    /// −[X_u, Y_v, Z_w, K_p, M_q, N_r] ≥ 0.
    pub linear: Vector6<f64>,
    /// −[X_u|u|, Y_v|v|, Z_w|w|, K_p|p|, M_q|q|, N_r|r|] ≥ 0.
    pub quadratic: Vector6<f64>,
}

impl DampingCoefficients {
    /// From the (non-positive) derivatives of a parameter file.
    pub fn from_derivatives(linear: &[f64; 6], quadratic: &[f64; 6]) -> Self {
        Self {
            linear: -Vector6::from_column_slice(linear),
            quadratic: -Vector6::from_column_slice(quadratic),
        }
    }

    /// D(ν) = −diag(X_u + X_u|u| |u|, …, N_r + N_r|r| |r|) (paper Eq. 12).
    pub fn matrix(&self, nu: &Vector6<f64>) -> Matrix6<f64> {
        Matrix6::from_diagonal(&(self.linear + self.quadratic.component_mul(&nu.abs())))
    }

    /// D(ν)ν without forming D (diagonal, so element-wise).
    #[inline]
    pub fn times(&self, nu: &Vector6<f64>) -> Vector6<f64> {
        Vector6::from_fn(|i, _| (self.linear[i] + self.quadratic[i] * nu[i].abs()) * nu[i])
    }
}
