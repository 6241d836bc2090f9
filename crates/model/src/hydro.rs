//! Hydrodynamic coefficients from geometry: Lamb's added-mass k-factors for a
//! prolate spheroid, quadratic drag from paper Eq. 11, and the default
//! HM-AUV built from a spheroidal hull.

use core::f64::consts::PI;

use crate::params::{
    AddedMass, Damping, Hydrostatics, Inertia, RigidBody, VehicleInfo, VehicleParams,
};

/// Lamb's k-factors of a prolate spheroid with semi-axes a (along x) > b.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambFactors {
    /// Eccentricity e = √(1 − (b/a)²).
    pub eccentricity: f64,
    /// Axial k₁: X_u̇ = −k₁ m.
    pub k1: f64,
    /// Transverse k₂: Y_v̇ = Z_ẇ = −k₂ m.
    pub k2: f64,
    /// Rotational k′: M_q̇ = N_ṙ = −k′ I_y.
    pub k_prime: f64,
}

/// Lamb's k-factors (Lamb 1932; Fossen 2021 §8.4.2, Eq. 8.64–8.67 there):
///
/// ```text
/// α₀ = 2(1 − e²)/e³ · (½ ln((1+e)/(1−e)) − e)
/// β₀ = 1/e² − (1 − e²)/(2e³) · ln((1+e)/(1−e))
/// k₁ = α₀/(2 − α₀),  k₂ = β₀/(2 − β₀)
/// k′ = e⁴(β₀ − α₀) / ((2 − e²)(2e² − (2 − e²)(β₀ − α₀)))
/// ```
///
/// Returns `None` unless 0 < b < a (the sphere limit e → 0 loses precision
/// in these formulas).
pub fn lamb_factors(semi_axis_a_m: f64, semi_axis_b_m: f64) -> Option<LambFactors> {
    if !(semi_axis_b_m > 0.0 && semi_axis_a_m > semi_axis_b_m && semi_axis_a_m.is_finite()) {
        return None;
    }
    let r = semi_axis_b_m / semi_axis_a_m;
    let e2 = 1.0 - r * r;
    let e = e2.sqrt();
    let e3 = e2 * e;
    let ln = ((1.0 + e) / (1.0 - e)).ln();
    let alpha0 = 2.0 * (1.0 - e2) / e3 * (0.5 * ln - e);
    let beta0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e3) * ln;
    let k1 = alpha0 / (2.0 - alpha0);
    let k2 = beta0 / (2.0 - beta0);
    let d = beta0 - alpha0;
    let k_prime = e2 * e2 * d / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * d));
    Some(LambFactors {
        eccentricity: e,
        k1,
        k2,
        k_prime,
    })
}

/// The quadratic damping derivative of paper Eq. 11: a drag force
/// F = ½ ρ u² A C_D opposing the motion gives X_u|u| = −½ ρ A C_D
/// (N·s²/m² for A in m²).
pub fn quadratic_drag_coefficient(rho_kg_m3: f64, area_m2: f64, drag_coefficient: f64) -> f64 {
    -0.5 * rho_kg_m3 * area_m2 * drag_coefficient
}

/// Geometry and stated assumptions for [`from_spheroid`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpheroidSpec {
    /// Hull length L = 2a, m.
    pub length_m: f64,
    /// Hull diameter D = 2b, m.
    pub diameter_m: f64,
    /// Water density ρ, kg/m³ (sea water 1025).
    pub rho_kg_m3: f64,
    /// Gravitational acceleration, m/s².
    pub gravity_m_s2: f64,
    /// Axial drag coefficient on the frontal area πb².
    pub cd_axial: f64,
    /// Cross-flow drag coefficient on the lateral area πab (and, by strip
    /// theory, for pitch and yaw rotation).
    pub cd_crossflow: f64,
    /// Roll quadratic damping K_p|p| (skin friction; no formula), ≤ 0.
    pub roll_quadratic: f64,
    /// Linear damping [X_u, Y_v, Z_w, K_p, M_q, N_r], each ≤ 0.
    pub linear_damping: [f64; 6],
}

impl SpheroidSpec {
    /// The default HM-AUV hull: 1.0 m long, 0.2 m in diameter, in sea water;
    /// C_D 0.2 axial (streamlined body of revolution, Hoerner 1965 ch. 6) and
    /// 1.1 cross-flow (circular cylinder in cross-flow, Hoerner 1965 ch. 3),
    /// and small linear damping (assumed: the paper gives none).
    pub fn hm_auv() -> Self {
        Self {
            length_m: 1.0,
            diameter_m: 0.2,
            rho_kg_m3: 1025.0,
            gravity_m_s2: crate::params::STANDARD_GRAVITY_M_S2,
            cd_axial: 0.2,
            cd_crossflow: 1.1,
            roll_quadratic: -0.05,
            linear_damping: [-2.0, -10.0, -10.0, -0.2, -2.0, -2.0],
        }
    }
}

/// A neutrally buoyant prolate-spheroid vehicle, CG = CB = CO, from stated
/// geometry:
///
/// * m = ρ V, V = (4/3)π a b² (neutral buoyancy);
/// * uniform solid spheroid: I_x = (2/5) m b², I_y = I_z = (1/5) m (a² + b²);
/// * added mass from [`lamb_factors`]: X_u̇ = −k₁ m, Y_v̇ = Z_ẇ = −k₂ m,
///   K_ṗ = 0, M_q̇ = N_ṙ = −k′ I_y, all others 0 (symmetry);
/// * quadratic drag from [`quadratic_drag_coefficient`]: surge on πb² with
///   C_D,axial; sway and heave on πab with C_D,cross; pitch and yaw by strip
///   theory, M_q|q| = −½ ρ C_D,cross ∫ 2b(x)|x|³ dx = −½ ρ C_D,cross (8/15) b a⁴.
///
/// Returns `None` unless L > D > 0 and ρ > 0.
pub fn from_spheroid(spec: &SpheroidSpec) -> Option<VehicleParams> {
    let a = 0.5 * spec.length_m;
    let b = 0.5 * spec.diameter_m;
    let k = lamb_factors(a, b)?;
    if spec.rho_kg_m3.is_nan() || spec.rho_kg_m3 <= 0.0 {
        return None;
    }
    let rho = spec.rho_kg_m3;
    let volume = 4.0 / 3.0 * PI * a * b * b;
    let m = rho * volume;
    let ix = 0.4 * m * b * b;
    let iy = 0.2 * m * (a * a + b * b);
    let mut der = [[0.0; 6]; 6];
    der[0][0] = -k.k1 * m;
    der[1][1] = -k.k2 * m;
    der[2][2] = -k.k2 * m;
    der[4][4] = -k.k_prime * iy;
    der[5][5] = -k.k_prime * iy;
    let x_uu = quadratic_drag_coefficient(rho, PI * b * b, spec.cd_axial);
    let y_vv = quadratic_drag_coefficient(rho, PI * a * b, spec.cd_crossflow);
    let m_qq = -0.5 * rho * spec.cd_crossflow * (8.0 / 15.0) * b * a.powi(4);
    Some(VehicleParams {
        vehicle: VehicleInfo {
            name: "spheroid".to_owned(),
            description: format!(
                "prolate spheroid L = {} m, D = {} m, rho = {} kg/m^3",
                spec.length_m, spec.diameter_m, rho
            ),
        },
        rigid_body: RigidBody {
            mass_kg: m,
            cg_m: [0.0; 3],
            inertia_kg_m2: Inertia {
                ixx: ix,
                iyy: iy,
                izz: iy,
                ixy: 0.0,
                ixz: 0.0,
                iyz: 0.0,
            },
        },
        hydrostatics: Hydrostatics {
            gravity_m_s2: spec.gravity_m_s2,
            buoyancy_n: None,
            cb_m: None,
        },
        added_mass: AddedMass { derivatives: der },
        damping: Damping {
            linear: spec.linear_damping,
            quadratic: [x_uu, y_vv, y_vv, spec.roll_quadratic, m_qq, m_qq],
        },
        hull: None,
        thrusters: None,
        control_surfaces: None,
    })
}
