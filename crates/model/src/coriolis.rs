//! Coriolis–centripetal matrices C(ν) (paper Eq. 10; Fossen 2021 Theorem 3.2
//! and Eq. 6.43).

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::frames::{matvec6, skew, stack};
use crate::params::VehicleParams;

/// C(ν) of any symmetric 6×6 inertia matrix M in the skew-symmetric form of
/// Fossen 2021 Theorem 3.2 (Eq. 3.46 there; also Eq. 6.43 for M_A):
///
/// ```text
/// C(ν) = ⎡ 0₃ₓ₃              −S(M₁₁ν₁ + M₁₂ν₂) ⎤
///        ⎣ −S(M₁₁ν₁ + M₁₂ν₂)  −S(M₂₁ν₁ + M₂₂ν₂) ⎦
/// ```
///
/// C(ν) = −C(ν)ᵀ for every ν, so νᵀC(ν)ν = 0: C does no work. For M_RB it
/// gives C_RB, for M_A it gives C_A, and the paper's C_ADD of Eq. 10 is this
/// same matrix written with b = −(M_A ν)₁, a = −(M_A ν)₂.
pub fn coriolis_matrix(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Matrix6<f64> {
    let p = m * nu;
    let s1 = -skew(&Vector3::new(p[0], p[1], p[2]));
    let s2 = -skew(&Vector3::new(p[3], p[4], p[5]));
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&s1);
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&s1);
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&s2);
    c
}

/// C(ν)ν without forming C: with p = Mν,
/// C(ν)ν = [ν₂ × p₁ ; ν₁ × p₁ + ν₂ × p₂] (expanding [`coriolis_matrix`]).
/// C is linear in M, so (C_RB + C_A)(ν)ν = this with M = M_RB + M_A.
#[inline]
pub fn coriolis_times(m: &Matrix6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    coriolis_times_momentum(&matvec6(m, nu), nu)
}

/// C(ν)ν from the generalised momentum p = Mν (see [`coriolis_times`]):
/// [ν₂ × p₁ ; ν₁ × p₁ + ν₂ × p₂].
#[inline(always)]
pub fn coriolis_times_momentum(p: &Vector6<f64>, nu: &Vector6<f64>) -> Vector6<f64> {
    let p1 = Vector3::new(p[0], p[1], p[2]);
    let p2 = Vector3::new(p[3], p[4], p[5]);
    let v1 = Vector3::new(nu[0], nu[1], nu[2]);
    let v2 = Vector3::new(nu[3], nu[4], nu[5]);
    stack(&v2.cross(&p1), &(v1.cross(&p1) + v2.cross(&p2)))
}

/// C_RB(ν) **exactly as printed in paper Eq. 10**, defects included:
///
/// * the lower-left block holds the inertia terms that belong in the
///   lower-right block (Fossen 2021 Eq. 3.63), and the lower-right block is
///   zero, so the matrix is not skew-symmetric and does work on the vehicle;
/// * the m-terms of the upper-right block are not mirrored (with a minus sign)
///   into the lower-left block;
/// * entry (2, 4) reads −m(y_g q + w) where Fossen has −m(y_g p + w).
///
/// Kept only so the consequences can be measured (energy drift, tracking);
/// [`coriolis_matrix`] is the correct form.
pub fn c_rb_as_published_eq10(p: &VehicleParams, nu: &Vector6<f64>) -> Matrix6<f64> {
    let m = p.rigid_body.mass_kg;
    let [xg, yg, zg] = p.rigid_body.cg_m;
    let i = &p.rigid_body.inertia_kg_m2;
    let (ix, iy, iz, ixy, ixz, iyz) = (i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz);
    let (u, v, w, pp, q, r) = (nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]);
    #[rustfmt::skip]
    let c = Matrix6::new(
        0.0, 0.0, 0.0, m * (yg * q + zg * r), -m * (xg * q - w), -m * (xg * r + v),
        0.0, 0.0, 0.0, -m * (yg * q + w), m * (zg * r + xg * pp), -m * (yg * r - u),
        0.0, 0.0, 0.0, -m * (zg * pp - v), -m * (zg * q + u), m * (xg * pp + yg * q),
        0.0, -iyz * q - ixz * pp + iz * r, iyz * r + ixy * pp - iy * q, 0.0, 0.0, 0.0,
        iyz * q + ixz * pp - iz * r, 0.0, -ixz * r - ixy * q + ix * pp, 0.0, 0.0, 0.0,
        -iyz * r - ixy * pp + iy * q, ixz * r + ixy * q - ix * pp, 0.0, 0.0, 0.0, 0.0,
    );
    c
}

/// C_ADD(ν) as printed in paper Eq. 10, from the derivatives directly:
/// b = [X_u̇ … X_ṙ; Y; Z]·ν, a = [K; M; N]·ν and
/// C_A = [[0, S(b)], [S(b), S(a)]]. Equal to [`coriolis_matrix`] of M_A
/// (the paper prints this one correctly); kept as an independent check.
pub fn c_a_as_published_eq10(p: &VehicleParams, nu: &Vector6<f64>) -> Matrix6<f64> {
    let d = &p.added_mass.derivatives;
    let row = |k: usize| (0..6).map(|j| d[k][j] * nu[j]).sum::<f64>();
    let b = Vector3::new(row(0), row(1), row(2));
    let a = Vector3::new(row(3), row(4), row(5));
    let mut c = Matrix6::zeros();
    c.fixed_view_mut::<3, 3>(0, 3).copy_from(&skew(&b));
    c.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&b));
    c.fixed_view_mut::<3, 3>(3, 3).copy_from(&skew(&a));
    c
}
