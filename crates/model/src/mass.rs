//! Rigid-body and added mass matrices (paper Eq. 13; Fossen 2021 Eq. 3.44 and §6.3).

use nalgebra::{Matrix3, Matrix6};

use crate::frames::skew;

/// M_RB = [[m I₃, −m S(r_g)], [m S(r_g), I_b]] (Fossen 2021 Eq. 3.44), which
/// written out is paper Eq. 13's left matrix: mass m in kg, CG r_g in body
/// coordinates in m, I_b the inertia about CO in kg·m².
pub fn m_rb(mass_kg: f64, cg_m: [f64; 3], inertia_kg_m2: &Matrix3<f64>) -> Matrix6<f64> {
    let m = mass_kg;
    let [xg, yg, zg] = cg_m;
    let s = skew(&nalgebra::Vector3::new(xg, yg, zg)) * m;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(inertia_kg_m2);
    out
}

/// M_A = −[X_u̇ X_v̇ … ; … ; N_u̇ … N_ṙ] (paper Eq. 13, right matrix; Fossen
/// 2021 §6.3): the negated table of hydrodynamic derivatives
/// `derivatives[i][j]` = ∂(force i)/∂(acceleration j).
pub fn m_a(derivatives: &[[f64; 6]; 6]) -> Matrix6<f64> {
    Matrix6::from_fn(|i, j| -derivatives[i][j])
}
