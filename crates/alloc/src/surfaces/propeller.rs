//! A propeller: its open-water thrust and torque law and its limits.

use hmauv_model::{Field, InputError};
use nalgebra::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::unit;

/// The speed a propeller's advance ratio is taken from.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum AdvanceSpeed {
    /// U = ‖ν_r,1‖, the speed through the water (the physical one).
    #[default]
    ThroughWater,
    /// U = ‖ν₁‖, the speed over ground: PythonVehicleSimulator's REMUS 100
    /// (`remus100.py` takes the vehicle speed U), kept to reproduce it. The
    /// two agree in still water.
    OverGround,
}

/// One propeller (`[[control_surfaces.propeller]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Propeller {
    /// Unique name, used in errors and outputs.
    pub name: String,
    /// Where the thrust acts, body frame, about CO, m.
    pub position_m: [f64; 3],
    /// The body direction of the thrust of positive revolutions
    /// (normalised when read); the torque acts about it too.
    pub direction: [f64; 3],
    /// D, m (> 0).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub diameter_m: f64,
    /// K_T at J = 0 (≥ 0).
    #[schemars(range(min = 0.0))]
    pub kt_at_zero_advance: f64,
    /// K_T at J = J_max (≥ 0).
    #[schemars(range(min = 0.0))]
    pub kt_at_max_advance: f64,
    /// K_Q at J = 0 (≥ 0).
    #[schemars(range(min = 0.0))]
    pub kq_at_zero_advance: f64,
    /// K_Q at J = J_max (≥ 0).
    #[schemars(range(min = 0.0))]
    pub kq_at_max_advance: f64,
    /// J_max, the advance ratio of the second points (> 0).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub max_advance_ratio: f64,
    /// t, the thrust deduction: the hull feels (1 − t) T (0 ≤ t < 1).
    #[serde(default)]
    pub thrust_deduction: f64,
    /// w, the wake fraction: V_a = (1 − w) U (0 ≤ w < 1).
    #[serde(default)]
    pub wake_fraction: f64,
    /// The fraction of the shaft torque Q that turns the hull (0 ≤ s ≤ 1;
    /// Fossen's REMUS 100 takes 0.1, "to match experimental results").
    #[serde(default = "one")]
    pub torque_scale: f64,
    /// |n| ≤ this, rpm (> 0).
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub rpm_max: f64,
    /// The first-order time constant of the revolutions, s (≥ 0).
    #[schemars(range(min = 0.0))]
    pub time_constant_s: f64,
    /// The speed the advance ratio is taken from.
    #[serde(default)]
    pub advance_speed: AdvanceSpeed,
}

fn one() -> f64 {
    1.0
}

impl Propeller {
    /// The propeller with every value checked and `direction` normalised;
    /// errors name `prefix.key`.
    pub(crate) fn checked(mut self, file: &str, prefix: &str) -> Result<Self, InputError> {
        let field = |key: &str| Field::new(file, format!("{prefix}.{key}"));
        field("name").require(!self.name.trim().is_empty(), || "must not be empty".into())?;
        field("position_m").all_finite(&self.position_m)?;
        self.direction = unit(self.direction, &field("direction"))?;
        field("diameter_m").positive(self.diameter_m)?;
        for (key, x) in [
            ("kt_at_zero_advance", self.kt_at_zero_advance),
            ("kt_at_max_advance", self.kt_at_max_advance),
            ("kq_at_zero_advance", self.kq_at_zero_advance),
            ("kq_at_max_advance", self.kq_at_max_advance),
        ] {
            field(key)
                .note("an open-water coefficient")
                .non_negative(x)?;
        }
        field("max_advance_ratio").positive(self.max_advance_ratio)?;
        for (key, x) in [
            ("thrust_deduction", self.thrust_deduction),
            ("wake_fraction", self.wake_fraction),
        ] {
            field(key).require(x.is_finite() && (0.0..1.0).contains(&x), || {
                format!("must be in [0, 1), got {x}")
            })?;
        }
        field("torque_scale").in_range(self.torque_scale, 0.0, 1.0)?;
        field("rpm_max").positive(self.rpm_max)?;
        field("time_constant_s").non_negative(self.time_constant_s)?;
        Ok(self)
    }

    /// The wrench on the hull at `rpm` and speed `speed_m_s` (the
    /// [`AdvanceSpeed`] the file names): (1 − t) T along the direction d̂ at
    /// the position r, and s·Q about d̂ ([`open_water`]).
    pub fn wrench(&self, rpm: f64, speed_m_s: f64, rho_kg_m3: f64) -> Vector6<f64> {
        let (t, q) = open_water(self, rpm, speed_m_s, rho_kg_m3);
        let d = Vector3::from(self.direction);
        let f = d * ((1.0 - self.thrust_deduction) * t);
        let m = Vector3::from(self.position_m).cross(&f) + d * (self.torque_scale * q);
        Vector6::new(f[0], f[1], f[2], m[0], m[1], m[2])
    }
}

/// Thrust T (N) and torque Q (N·m) of `p` at `rpm`, with K_T and K_Q linear
/// in the advance ratio J = V_a/(n D), V_a = (1 − w) U (Fossen 2021 §9.1,
/// Eq. 9.3–9.4, the form of PythonVehicleSimulator's REMUS 100, Allen,
/// Vorus & Prestero 2000): with n = rpm/60 (rev/s),
///
/// ```text
/// n > 0:  T = ρ D⁴ (K_T0 n|n| + (K_T,max − K_T0)/J_max · (V_a/D) |n|)
///         Q = ρ D⁵ (K_Q0 n|n| + (K_Q,max − K_Q0)/J_max · (V_a/D) |n|)
/// n ≤ 0:  T = ρ D⁴ K_T0 n|n|,  Q = ρ D⁵ K_Q0 n|n|
/// ```
pub fn open_water(p: &Propeller, rpm: f64, speed_m_s: f64, rho_kg_m3: f64) -> (f64, f64) {
    let n = rpm / 60.0;
    let d = p.diameter_m;
    let (d4, d5) = (d.powi(4), d.powi(5));
    let (kt0, kq0) = (p.kt_at_zero_advance, p.kq_at_zero_advance);
    if n > 0.0 {
        let va = (1.0 - p.wake_fraction) * speed_m_s;
        let j_term = va / d * n.abs() / p.max_advance_ratio;
        (
            rho_kg_m3 * d4 * (kt0 * n.abs() * n + (p.kt_at_max_advance - kt0) * j_term),
            rho_kg_m3 * d5 * (kq0 * n.abs() * n + (p.kq_at_max_advance - kq0) * j_term),
        )
    } else {
        (
            rho_kg_m3 * d4 * kt0 * n.abs() * n,
            rho_kg_m3 * d5 * kq0 * n.abs() * n,
        )
    }
}
