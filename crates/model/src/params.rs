//! Vehicle parameter files (TOML) and their validation.
//!
//! A vehicle file has these tables (units in the key names):
//!
//! ```toml
//! [vehicle]        # name, description
//! [rigid_body]     # mass_kg, cg_m = r_g, inertia_kg_m2 = {ixx, iyy, izz, ixy, ixz, iyz} about CO
//! [hydrostatics]   # gravity_m_s2, buoyancy_n (default: neutral, B = m g), cb_m = r_b
//! [added_mass]     # derivatives: 6×6, rows X Y Z K M N, columns u̇ v̇ ẇ ṗ q̇ ṙ; M_A = −derivatives
//! [damping]        # linear = [X_u Y_v Z_w K_p M_q N_r], quadratic = [X_u|u| … N_r|r|], all ≤ 0
//! [hull]           # optional: lift, cross-flow drag of a streamlined hull (`hull.rs`)
//! [thrusters]      # opaque to this crate; parsed by `hmauv-alloc`
//! [control_surfaces] # fins and propellers; opaque, parsed by `hmauv-alloc`
//! ```
//!
//! Every loader error names the file and the field (`rigid_body.mass_kg`).

use std::path::Path;

use nalgebra::{Matrix3, Matrix6, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::input::{Field, InputError, parse_toml};

/// Standard gravity, m/s² (used when a file gives none).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.81;

/// Why a vehicle description was refused: every failure is an input error
/// naming the file and the field (the vehicle schema has no failure of its
/// own beyond a refused field).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The file could not be read or parsed, or a value is physically
    /// invalid ([`InputError::Invalid`] names the field, e.g.
    /// `rigid_body.mass_kg`).
    #[error(transparent)]
    Input(#[from] InputError),
}

/// `[vehicle]`: identification only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleInfo {
    /// Short identifier.
    pub name: String,
    /// Free text: what the numbers are and where they come from.
    #[serde(default)]
    pub description: String,
}

/// Inertia tensor about the body origin CO, kg·m² (Fossen 2021 Eq. 3.35;
/// the off-diagonal products enter M_RB with a minus sign, paper Eq. 13).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    /// I_x
    pub ixx: f64,
    /// I_y
    pub iyy: f64,
    /// I_z
    pub izz: f64,
    /// I_xy
    #[serde(default)]
    pub ixy: f64,
    /// I_xz
    #[serde(default)]
    pub ixz: f64,
    /// I_yz
    #[serde(default)]
    pub iyz: f64,
}

impl Inertia {
    /// I_b = [[I_x, −I_xy, −I_xz], [−I_xy, I_y, −I_yz], [−I_xz, −I_yz, I_z]].
    pub fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(
            self.ixx, -self.ixy, -self.ixz, -self.ixy, self.iyy, -self.iyz, -self.ixz, -self.iyz,
            self.izz,
        )
    }
}

/// `[rigid_body]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RigidBody {
    /// Dry mass m, kg.
    pub mass_kg: f64,
    /// Centre of gravity r_g in the body frame, m.
    #[serde(default)]
    pub cg_m: [f64; 3],
    /// Inertia about CO.
    pub inertia_kg_m2: Inertia,
}

/// `[hydrostatics]`. Defaults reproduce the paper's assumption: neutrally
/// buoyant with CB = CG, so g(η) ≡ 0 (text before Eq. 14).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Hydrostatics {
    /// Gravitational acceleration, m/s².
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: f64,
    /// Buoyancy B, N. Absent: B = W = m g (neutral).
    #[serde(default)]
    pub buoyancy_n: Option<f64>,
    /// Centre of buoyancy r_b in the body frame, m. Absent: r_b = r_g.
    #[serde(default)]
    pub cb_m: Option<[f64; 3]>,
}

fn default_gravity() -> f64 {
    STANDARD_GRAVITY_M_S2
}

impl Default for Hydrostatics {
    fn default() -> Self {
        Self {
            gravity_m_s2: STANDARD_GRAVITY_M_S2,
            buoyancy_n: None,
            cb_m: None,
        }
    }
}

/// `[added_mass]`: the 36 hydrodynamic derivatives of paper Eq. 13.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AddedMass {
    /// Row i is the force/moment X, Y, Z, K, M, N; column j the acceleration
    /// u̇, v̇, ẇ, ṗ, q̇, ṙ. Units kg, kg·m, kg·m². Usually ≤ 0 on the diagonal.
    pub derivatives: [[f64; 6]; 6],
}

/// `[damping]`: paper Eq. 12, D(ν) = −diag(X_u + X_u|u| |u|, …).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// [X_u, Y_v, Z_w, K_p, M_q, N_r], N·s/m and N·m·s/rad, each ≤ 0.
    pub linear: [f64; 6],
    /// [X_u|u|, Y_v|v|, Z_w|w|, K_p|p|, M_q|q|, N_r|r|], N·s²/m² and
    /// N·m·s²/rad², each ≤ 0 (see [`crate::hydro::quadratic_drag_coefficient`]).
    pub quadratic: [f64; 6],
}

/// A whole vehicle file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VehicleParams {
    /// `[vehicle]`
    pub vehicle: VehicleInfo,
    /// `[rigid_body]`
    pub rigid_body: RigidBody,
    /// `[hydrostatics]`
    #[serde(default)]
    pub hydrostatics: Hydrostatics,
    /// `[added_mass]`
    pub added_mass: AddedMass,
    /// `[damping]`
    pub damping: Damping,
    /// `[hull]`: the lift, cross-flow drag and speed-dependent damping of a
    /// streamlined hull (a torpedo AUV); absent for a hovering vehicle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hull: Option<crate::hull::HullSpec>,
    /// `[thrusters]`, kept as raw TOML: this crate knows nothing of
    /// actuators; `hmauv-alloc` parses and validates it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "opaque_table")]
    pub thrusters: Option<toml::Table>,
    /// `[control_surfaces]` (fins and propellers), kept as raw TOML for
    /// `hmauv-alloc`, as `[thrusters]` is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(schema_with = "opaque_table")]
    pub control_surfaces: Option<toml::Table>,
}

/// The schema of a table this crate does not read (the vehicle file's
/// `[thrusters]`, whose schema `hmauv-alloc` gives).
fn opaque_table(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    schemars::json_schema!({ "type": "object" })
}

/// Relative tolerance used for symmetry and the inertia triangle inequality:
/// far above rounding (1e-16) yet far below any physical asymmetry.
const REL_TOL: f64 = 1e-9;

/// The masses a vehicle file may state, kg: from a 1 g model to a
/// 10,000 t submarine. Outside, a number is far more likely a unit slip
/// (or 1e-300) than a vehicle, and the dynamics would divide by it.
pub const MASS_RANGE_KG: [f64; 2] = [1e-3, 1e7];

/// The principal radii of gyration √(λᵢ/m) a vehicle may have, m: from
/// 0.1 mm to 1 km. This ties the inertia to the mass: a tensor stated in
/// g·mm² or for another body falls outside.
pub const GYRATION_RANGE_M: [f64; 2] = [1e-4, 1e3];

impl VehicleParams {
    /// Parses and validates TOML text; `file` names the source in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, ParamError> {
        let params: Self = parse_toml(text, file)?;
        params.validate(file)?;
        Ok(params)
    }

    /// Reads, parses and validates a vehicle file.
    pub fn load(path: &Path) -> Result<Self, ParamError> {
        Self::load_from(&crate::Files::disk(), path)
    }

    /// [`VehicleParams::load`] through `files` (a vehicle held in memory is
    /// read from there).
    pub fn load_from(files: &crate::Files, path: &Path) -> Result<Self, ParamError> {
        let (params, file): (Self, _) = files.read_toml(path)?;
        params.validate(&file)?;
        Ok(params)
    }

    /// Serialises to TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("vehicle parameters are always representable in TOML")
    }

    /// Buoyancy B, N (neutral when not given).
    pub fn buoyancy_n(&self) -> f64 {
        self.hydrostatics.buoyancy_n.unwrap_or(self.weight_n())
    }

    /// Weight W = m g, N.
    pub fn weight_n(&self) -> f64 {
        self.rigid_body.mass_kg * self.hydrostatics.gravity_m_s2
    }

    /// r_b, m (r_g when not given).
    pub fn cb_m(&self) -> [f64; 3] {
        self.hydrostatics.cb_m.unwrap_or(self.rigid_body.cg_m)
    }

    /// Checks every physical constraint; the first failure names its field.
    /// M = M_RB + M_A symmetric positive-definite is checked here too.
    pub fn validate(&self, file: &str) -> Result<(), ParamError> {
        let field = |name: &str| Field::new(file, name);
        let rb = &self.rigid_body;
        field("rigid_body.mass_kg").positive(rb.mass_kg)?;
        field("rigid_body.mass_kg").require(
            (MASS_RANGE_KG[0]..=MASS_RANGE_KG[1]).contains(&rb.mass_kg),
            || {
                format!(
                    "{} kg is outside the plausible {:e}..{:e} kg of an underwater vehicle",
                    rb.mass_kg, MASS_RANGE_KG[0], MASS_RANGE_KG[1]
                )
            },
        )?;
        field("rigid_body.cg_m").all_finite(&rb.cg_m)?;
        let inr = &rb.inertia_kg_m2;
        for (name, x) in [
            ("ixx", inr.ixx),
            ("iyy", inr.iyy),
            ("izz", inr.izz),
            ("ixy", inr.ixy),
            ("ixz", inr.ixz),
            ("iyz", inr.iyz),
        ] {
            field(&format!("rigid_body.inertia_kg_m2.{name}")).finite(x)?;
        }
        for (name, x) in [("ixx", inr.ixx), ("iyy", inr.iyy), ("izz", inr.izz)] {
            field(&format!("rigid_body.inertia_kg_m2.{name}"))
                .note("a principal moment")
                .positive(x)?;
        }
        // A physical inertia tensor has positive principal moments obeying
        // λ₁ + λ₂ ≥ λ₃ (each is ∫(a² + b²) dm over the other two axes).
        let eig = SymmetricEigen::new(inr.matrix()).eigenvalues;
        let mut lam = [eig[0], eig[1], eig[2]];
        lam.sort_by(f64::total_cmp);
        let tensor = field("rigid_body.inertia_kg_m2");
        tensor.require(lam[0] > 0.0, || {
            format!(
                "tensor is not positive-definite (principal moments {:.6e}, {:.6e}, {:.6e})",
                lam[0], lam[1], lam[2]
            )
        })?;
        tensor.require(lam[0] + lam[1] >= lam[2] * (1.0 - REL_TOL), || {
            format!(
                "violates the triangle inequality: principal moments {:.6e} + {:.6e} < {:.6e}",
                lam[0], lam[1], lam[2]
            )
        })?;
        for l in lam {
            let k = (l / rb.mass_kg).sqrt();
            tensor.require((GYRATION_RANGE_M[0]..=GYRATION_RANGE_M[1]).contains(&k), || {
                format!(
                    "a principal radius of gyration √(λ/m) = {k:.3e} m is outside the plausible {:e}..{:e} m for mass {} kg",
                    GYRATION_RANGE_M[0], GYRATION_RANGE_M[1], rb.mass_kg
                )
            })?;
        }
        let hs = &self.hydrostatics;
        field("hydrostatics.gravity_m_s2").non_negative(hs.gravity_m_s2)?;
        if let Some(b) = hs.buoyancy_n {
            field("hydrostatics.buoyancy_n").non_negative(b)?;
        }
        if let Some(cb) = hs.cb_m {
            field("hydrostatics.cb_m").all_finite(&cb)?;
        }
        let d = &self.added_mass.derivatives;
        for (i, row) in d.iter().enumerate() {
            field(&format!("added_mass.derivatives[{i}]")).all_finite(row)?;
        }
        let scale = d
            .iter()
            .flatten()
            .fold(0.0_f64, |a, x| a.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        for (i, j) in (0..6).flat_map(|i| ((i + 1)..6).map(move |j| (i, j))) {
            field(&format!("added_mass.derivatives[{i}][{j}]")).require(
                (d[i][j] - d[j][i]).abs() <= REL_TOL * scale,
                || {
                    format!(
                        "added mass must be symmetric (ideal fluid, Fossen 2021 §6.3): {} ≠ [{j}][{i}] = {}",
                        d[i][j], d[j][i]
                    )
                },
            )?;
        }
        for (name, arr) in [
            ("damping.linear", &self.damping.linear),
            ("damping.quadratic", &self.damping.quadratic),
        ] {
            for (i, x) in arr.iter().enumerate() {
                field(name)
                    .element(i)
                    .note("a hydrodynamic damping derivative: D(ν) ≥ 0, Eq. 12")
                    .non_positive(*x)?;
            }
        }
        if let Some(h) = &self.hull {
            h.validate(file)?;
        }
        let m = self.m_rb() + self.m_a();
        if m.cholesky().is_none() {
            let eig = SymmetricEigen::new(m).eigenvalues;
            return Err(field("added_mass.derivatives")
                .invalid(format!(
                    "M = M_RB + M_A is not positive-definite (smallest eigenvalue {:.6e})",
                    eig.min()
                ))
                .into());
        }
        Ok(())
    }

    /// M = M_RB + M_A (paper Eq. 13–14).
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        self.m_rb() + self.m_a()
    }

    /// M_RB of these parameters ([`crate::mass::m_rb`]).
    pub fn m_rb(&self) -> Matrix6<f64> {
        let rb = &self.rigid_body;
        crate::mass::m_rb(rb.mass_kg, rb.cg_m, &rb.inertia_kg_m2.matrix())
    }

    /// M_A of these parameters ([`crate::mass::m_a`]).
    pub fn m_a(&self) -> Matrix6<f64> {
        crate::mass::m_a(&self.added_mass.derivatives)
    }
}
