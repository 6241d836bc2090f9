//! Rigid-body and added mass matrices (paper Eq. 13; Fossen 2021 Eq. 3.44 and §6.3).

use nalgebra::{Matrix3, Matrix6};

use crate::frames::skew;
use crate::params::VehicleParams;

/// M_RB = [[m I₃, −m S(r_g)], [m S(r_g), I_b]] (Fossen 2021 Eq. 3.44), which
/// written out is paper Eq. 13's left matrix. I_b is the inertia about CO.
pub fn m_rb(p: &VehicleParams) -> Matrix6<f64> {
    let m = p.rigid_body.mass_kg;
    let [xg, yg, zg] = p.rigid_body.cg_m;
    let s = skew(&nalgebra::Vector3::new(xg, yg, zg)) * m;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-s));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
    out.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&p.rigid_body.inertia_kg_m2.matrix());
    out
}

/// M_A = −[X_u̇ X_v̇ … ; … ; N_u̇ … N_ṙ] (paper Eq. 13, right matrix; Fossen
/// 2021 §6.3): the negated table of hydrodynamic derivatives.
pub fn m_a(p: &VehicleParams) -> Matrix6<f64> {
    let d = &p.added_mass.derivatives;
    Matrix6::from_fn(|i, j| -d[i][j])
}
