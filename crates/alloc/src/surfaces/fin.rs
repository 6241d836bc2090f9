//! A control fin (a rudder or a pair of stern planes): its geometry,
//! coefficients and limits, and the force of the flow on it.

use hmauv_model::{Field, InputError};
use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::unit;

/// One fin, or a pair moved together as one surface (`[[control_surfaces.fin]]`).
/// Its chord lies along body x; it deflects by δ about the axis
/// x̂ × `lift_direction`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fin {
    /// Unique name, used in errors and outputs.
    pub name: String,
    /// The centre of pressure in the body frame, about CO, m.
    pub position_m: [f64; 3],
    /// The body direction of the lift of a positive angle (normalised when
    /// read; perpendicular to body x, the chord).
    pub lift_direction: [f64; 3],
    /// The planform area A, m² (> 0; a pair: both fins).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub area_m2: f64,
    /// C_Lδ, lift coefficient per radian (> 0).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub lift_slope_per_rad: f64,
    /// C_Dδ, drag coefficient per radian squared (≥ 0): drag C_Dδ δ².
    #[schemars(range(min = 0.0))]
    pub drag_coefficient_per_rad2: f64,
    /// δ_max, rad: the angle stays in [−δ_max, δ_max] (0 < δ_max ≤ π/2).
    pub angle_max_rad: f64,
    /// The slew-rate limit, rad/s (> 0; absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub rate_max_rad_s: Option<f64>,
    /// The first-order time constant of the angle, s (≥ 0; 0: ideal).
    #[schemars(range(min = 0.0))]
    pub time_constant_s: f64,
}

impl Fin {
    /// The fin with every value checked and `lift_direction` normalised;
    /// errors name `prefix.key`.
    pub(crate) fn checked(mut self, file: &str, prefix: &str) -> Result<Self, InputError> {
        let field = |key: &str| Field::new(file, format!("{prefix}.{key}"));
        field("name").require(!self.name.trim().is_empty(), || "must not be empty".into())?;
        field("position_m").all_finite(&self.position_m)?;
        let l = unit(self.lift_direction, &field("lift_direction"))?;
        field("lift_direction").require(l[0].abs() <= 1e-9, || {
            format!(
                "{:?} must be perpendicular to body x (the fin's chord)",
                self.lift_direction
            )
        })?;
        self.lift_direction = [0.0, l[1], l[2]];
        field("area_m2").positive(self.area_m2)?;
        field("lift_slope_per_rad").positive(self.lift_slope_per_rad)?;
        field("drag_coefficient_per_rad2").non_negative(self.drag_coefficient_per_rad2)?;
        field("angle_max_rad").require(
            self.angle_max_rad > 0.0 && self.angle_max_rad <= std::f64::consts::FRAC_PI_2,
            || format!("must be in (0, π/2], got {}", self.angle_max_rad),
        )?;
        if let Some(r) = self.rate_max_rad_s {
            field("rate_max_rad_s").or_infinite().positive(r)?;
        }
        field("time_constant_s").non_negative(self.time_constant_s)?;
        Ok(self)
    }
}

/// The force and moment of the flow on `fin` at angle `angle_rad`, with the
/// hull's relative velocity ν_r (Fossen 2021 §8.4.2, the REMUS 100's fins):
/// the angle of attack is the deflection, the flow speed the relative speed
/// in the fin's plane (body x and the lift direction l̂),
///
/// ```text
/// U² = u_r² + (ν_r,1 · l̂)²,   q = ½ ρ U² A
/// F = q C_Lδ δ · l̂ − q C_Dδ δ² · x̂,   M = r × F
/// ```
///
/// so the force is zero at rest, odd in δ across the flow and even along it,
/// and linear in δ at small angles.
pub fn fin_force(fin: &Fin, angle_rad: f64, rho_kg_m3: f64, nu_r: &Vector6<f64>) -> Vector6<f64> {
    let l = Vector3::from(fin.lift_direction);
    let v = Vector3::new(nu_r[0], nu_r[1], nu_r[2]);
    let cross = v.dot(&l);
    let q = 0.5 * rho_kg_m3 * (v[0] * v[0] + cross * cross) * fin.area_m2;
    let lift = q * fin.lift_slope_per_rad * angle_rad;
    let drag = q * fin.drag_coefficient_per_rad2 * angle_rad * angle_rad;
    let f = l * lift - Vector3::x() * drag;
    let m = Vector3::from(fin.position_m).cross(&f);
    Vector6::new(f[0], f[1], f[2], m[0], m[1], m[2])
}
