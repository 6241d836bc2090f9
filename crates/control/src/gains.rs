//! PID gains, their TOML files and the pole-placement design rule.
//!
//! ## Design rule (per-DOF pole placement)
//!
//! The paper tuned its six PIDs with Simulink's tuner and publishes no gains.
//! Here each DOF i is designed on its linearised, decoupled plant about rest
//! at zero attitude (where J(η) = I):
//!
//! ```text
//! m_ii ẍ_i + d_ii ẋ_i = τ_i,    m_ii = (M_RB + M_A)_ii,  d_ii = linear damping
//! ```
//!
//! With τ_i = K_p e + K_i ∫e + K_d ė, e = x_d − x and ė = −ẋ (regulation), the
//! closed loop has the characteristic polynomial
//!
//! ```text
//! m s³ + (d + K_d) s² + K_p s + K_i
//! ```
//!
//! which is matched to m (s + ω_n/α)(s² + 2ζω_n s + ω_n²): a complex pair of
//! bandwidth ω_n and damping ratio ζ, plus a real integral pole α times
//! slower. Comparing coefficients:
//!
//! ```text
//! K_p = m ω_n² (1 + 2ζ/α)
//! K_i = m ω_n³ / α
//! K_d = m ω_n (2ζ + 1/α) − d
//! ```
//!
//! K_d < 0 (a plant whose own damping exceeds the design's) is refused with
//! [`DesignError::NegativeDerivativeGain`], which names the DOF and the
//! smallest ω_n that works.

use std::path::Path;

use hmauv_model::Vehicle;
use hmauv_model::{Field, InputError, parse_toml};
use serde::{Deserialize, Serialize};

/// Diagonal PID gains, one triple per DOF in η order (x, y, z, φ, θ, ψ).
///
/// Units: K_p in N/m (translation) and N·m/rad (rotation), K_i in N/(m·s) and
/// N·m/(rad·s), K_d in N·s/m and N·m·s/rad. All finite and ≥ 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gains K_p.
    pub kp: [f64; 6],
    /// Integral gains K_i.
    pub ki: [f64; 6],
    /// Derivative gains K_d.
    pub kd: [f64; 6],
}

/// A gains file: the gains plus how they were produced.
///
/// ```toml
/// produced_by = "hmauv tune scenarios/spiral.toml --out gains/spiral.toml"
/// note = "Nelder–Mead on the spiral ISE, 400 evaluations"
///
/// [pid]
/// kp = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
/// ki = [0.1, 0.1, 0.1, 0.1, 0.1, 0.1]
/// kd = [2.0, 2.0, 2.0, 2.0, 2.0, 2.0]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GainsFile {
    /// The command line that produced these gains (tuned gains must say how
    /// they were made, so they can be reproduced).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub produced_by: Option<String>,
    /// Free-form note (objective value, design parameters, ...).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
    /// `[pid]`: the gains.
    pub pid: PidGains,
}

/// Why a gains file or a gain set was refused, or a gains file could not
/// be written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GainsError {
    /// The file could not be read or parsed, or a gain is negative, NaN or
    /// infinite ([`InputError::Invalid`] names the field, e.g. `pid.kd[3]`,
    /// index in η order x y z φ θ ψ).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The file could not be written.
    #[error("{file}: cannot write: {message}")]
    Write {
        /// File path as given.
        file: String,
        /// The OS error's kind.
        kind: std::io::ErrorKind,
        /// The OS error's message.
        message: String,
    },
}

/// Why the pole-placement rule could not produce gains.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// ω_n, ζ or α is not finite and positive.
    #[error("pole placement: {parameter}[{dof}] = {value} must be finite and > 0")]
    BadParameter {
        /// `omega_n_rad_s`, `zeta` or `integral_ratio`.
        parameter: &'static str,
        /// DOF index (0..6, η order).
        dof: usize,
        /// The value given.
        value: f64,
    },
    /// The plant's own linear damping exceeds what the design asks for.
    #[error(
        "pole placement: DOF {dof} ({name}): K_d = {kd} < 0 (linear damping {d} exceeds \
         m (2ζ + 1/α) ω_n = {wanted}); use omega_n >= {omega_min} rad/s for this DOF"
    )]
    NegativeDerivativeGain {
        /// DOF index.
        dof: usize,
        /// DOF name.
        name: &'static str,
        /// The (negative) derivative gain the formula gives.
        kd: f64,
        /// Linear damping d_ii.
        d: f64,
        /// m (2ζ + 1/α) ω_n.
        wanted: f64,
        /// The smallest ω_n with K_d ≥ 0: d / (m (2ζ + 1/α)).
        omega_min: f64,
    },
}

/// Parameters of the pole-placement rule (see the module docs), per DOF in
/// η order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoleDesign {
    /// ω_n, rad/s: bandwidth of the dominant complex pair.
    pub omega_n_rad_s: [f64; 6],
    /// ζ: damping ratio of the pair.
    pub zeta: [f64; 6],
    /// α > 0: the integral pole sits at −ω_n/α.
    pub integral_ratio: [f64; 6],
}

impl PoleDesign {
    /// The same ω_n, ζ and α for every DOF.
    pub fn uniform(omega_n_rad_s: f64, zeta: f64, integral_ratio: f64) -> Self {
        Self {
            omega_n_rad_s: [omega_n_rad_s; 6],
            zeta: [zeta; 6],
            integral_ratio: [integral_ratio; 6],
        }
    }

    /// The designed closed-loop poles of DOF `dof`: (−ω_n/α, −ζω_n ± iω_n√(1−ζ²))
    /// as (re, im) pairs, the complex pair first (im ≥ 0 then im ≤ 0); for
    /// ζ ≥ 1 the pair is real, −ζω_n ± ω_n√(ζ²−1).
    pub fn poles(&self, dof: usize) -> [(f64, f64); 3] {
        let w = self.omega_n_rad_s[dof];
        let z = self.zeta[dof];
        let a = self.integral_ratio[dof];
        let pair = if z < 1.0 {
            let wd = w * (1.0 - z * z).sqrt();
            [(-z * w, wd), (-z * w, -wd)]
        } else {
            let r = w * (z * z - 1.0).sqrt();
            [(-z * w + r, 0.0), (-z * w - r, 0.0)]
        };
        [pair[0], pair[1], (-w / a, 0.0)]
    }
}

impl PidGains {
    /// All gains zero.
    pub fn zeros() -> Self {
        Self {
            kp: [0.0; 6],
            ki: [0.0; 6],
            kd: [0.0; 6],
        }
    }

    /// Checks every gain is finite and ≥ 0; `file` names the source in errors.
    pub fn validate(&self, file: &str) -> Result<(), GainsError> {
        for (name, arr) in [("kp", &self.kp), ("ki", &self.ki), ("kd", &self.kd)] {
            let field = Field::new(file, format!("pid.{name}")).note("a gain");
            for (i, &value) in arr.iter().enumerate() {
                field.element(i).non_negative(value)?;
            }
        }
        Ok(())
    }

    /// Per-DOF pole placement (module docs):
    /// K_p = m ω_n²(1 + 2ζ/α), K_i = m ω_n³/α, K_d = m ω_n(2ζ + 1/α) − d,
    /// with m = (M_RB + M_A)_ii and d the linear damping of DOF i.
    pub fn pole_placement(vehicle: &Vehicle, design: &PoleDesign) -> Result<Self, DesignError> {
        let m = vehicle.mass_matrix();
        let d = vehicle.damping().linear;
        let mut g = Self::zeros();
        for i in 0..6 {
            let w = design.omega_n_rad_s[i];
            let z = design.zeta[i];
            let a = design.integral_ratio[i];
            for (parameter, value) in [("omega_n_rad_s", w), ("zeta", z), ("integral_ratio", a)] {
                if !(value.is_finite() && value > 0.0) {
                    return Err(DesignError::BadParameter {
                        parameter,
                        dof: i,
                        value,
                    });
                }
            }
            let mi = m[(i, i)];
            let wanted = mi * w * (2.0 * z + 1.0 / a);
            let kd = wanted - d[i];
            if kd < 0.0 {
                return Err(DesignError::NegativeDerivativeGain {
                    dof: i,
                    name: hmauv_model::Dof::ALL[i].name(),
                    kd,
                    d: d[i],
                    wanted,
                    omega_min: d[i] / (mi * (2.0 * z + 1.0 / a)),
                });
            }
            g.kp[i] = mi * w * w * (1.0 + 2.0 * z / a);
            g.ki[i] = mi * w * w * w / a;
            g.kd[i] = kd;
        }
        Ok(g)
    }

    /// The 18 gains as one vector [kp; ki; kd] (what the tuner searches over).
    pub fn to_array(&self) -> [f64; 18] {
        let mut out = [0.0; 18];
        out[..6].copy_from_slice(&self.kp);
        out[6..12].copy_from_slice(&self.ki);
        out[12..].copy_from_slice(&self.kd);
        out
    }

    /// Inverse of [`Self::to_array`]; `x` must hold 18 values.
    pub fn from_slice(x: &[f64]) -> Option<Self> {
        if x.len() != 18 {
            return None;
        }
        let mut g = Self::zeros();
        g.kp.copy_from_slice(&x[..6]);
        g.ki.copy_from_slice(&x[6..12]);
        g.kd.copy_from_slice(&x[12..]);
        Some(g)
    }
}

impl GainsFile {
    /// Gains without provenance.
    pub fn new(pid: PidGains) -> Self {
        Self {
            produced_by: None,
            note: None,
            pid,
        }
    }

    /// Parses and validates TOML text; `file` names the source in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, GainsError> {
        let parsed: Self = parse_toml(text, file)?;
        parsed.pid.validate(file)?;
        Ok(parsed)
    }

    /// Reads, parses and validates a gains file.
    pub fn load(path: &Path) -> Result<Self, GainsError> {
        Self::load_from(&hmauv_model::Files::disk(), path)
    }

    /// [`GainsFile::load`] through `files` (a gains file held in memory is
    /// read from there).
    pub fn load_from(files: &hmauv_model::Files, path: &Path) -> Result<Self, GainsError> {
        let (parsed, file): (Self, _) = files.read_toml(path)?;
        parsed.pid.validate(&file)?;
        Ok(parsed)
    }

    /// Serialises to TOML (validating first, so a file written can be read).
    pub fn to_toml_string(&self) -> Result<String, GainsError> {
        self.to_toml_for("<gains>")
    }

    /// Validates, naming `file` in errors, and serialises.
    fn to_toml_for(&self, file: &str) -> Result<String, GainsError> {
        self.pid.validate(file)?;
        // Finite numbers and strings: always representable in TOML.
        Ok(toml::to_string(self).expect("validated gains are representable in TOML"))
    }

    /// Validates and writes to `path`.
    pub fn save(&self, path: &Path) -> Result<(), GainsError> {
        let file = path.display().to_string();
        let text = self.to_toml_for(&file)?;
        std::fs::write(path, text).map_err(|e| GainsError::Write {
            file,
            kind: e.kind(),
            message: e.to_string(),
        })
    }
}

#[cfg(test)]
// Tests index several parallel arrays per DOF.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use hmauv_model::{SpheroidSpec, from_spheroid};
    use nalgebra::Matrix3;

    fn vehicle() -> Vehicle {
        Vehicle::new(
            from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
            "<spheroid>",
        )
        .unwrap()
    }

    /// The closed-loop poles of the linearised DOF, as eigenvalues of the
    /// companion matrix of m s³ + (d + K_d) s² + K_p s + K_i (an independent
    /// route: nalgebra's Schur decomposition, not the design formulas).
    fn closed_loop_poles(m: f64, d: f64, g: &PidGains, i: usize) -> Vec<(f64, f64)> {
        let a2 = (d + g.kd[i]) / m;
        let a1 = g.kp[i] / m;
        let a0 = g.ki[i] / m;
        let comp = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -a0, -a1, -a2);
        comp.complex_eigenvalues()
            .iter()
            .map(|c| (c.re, c.im))
            .collect()
    }

    #[test]
    fn val_pole_placement_gives_designed_poles() {
        let v = vehicle();
        let design = PoleDesign {
            omega_n_rad_s: [1.0, 1.2, 1.5, 8.0, 2.0, 2.5],
            zeta: [0.7, 0.8, 1.0, 0.9, 0.6, 1.3],
            integral_ratio: [5.0, 8.0, 10.0, 4.0, 6.0, 3.0],
        };
        let g = PidGains::pole_placement(&v, &design).unwrap();
        for i in 0..6 {
            let m = v.mass_matrix()[(i, i)];
            let d = v.damping().linear[i];
            let mut got = closed_loop_poles(m, d, &g, i);
            for w in design.poles(i) {
                // Match each designed pole to the nearest computed one.
                let (k, dist) = got
                    .iter()
                    .enumerate()
                    .map(|(k, p)| (k, (p.0 - w.0).hypot(p.1 - w.1)))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                // Eigenvalues of a 3×3 companion matrix: ~1e-12 relative to
                // ω_n, except for the double root of ζ = 1 (DOF 2), which is
                // ill-conditioned: a perturbation ε of the coefficients moves
                // it by ~√ε ≈ 1e-8.
                let tol = if i == 2 { 1e-6 } else { 1e-9 } * design.omega_n_rad_s[i];
                assert!(
                    dist < tol,
                    "DOF {i}: designed pole {w:?}, nearest {:?}",
                    got[k]
                );
                got.remove(k);
            }
        }
    }

    #[test]
    fn val_pole_placement_formula_by_hand() {
        let v = vehicle();
        let g = PidGains::pole_placement(&v, &PoleDesign::uniform(2.0, 0.5, 4.0)).unwrap();
        // surge: m = 21.467549799530254 + 1.2691866804556766, d = 2
        let m = 21.467549799530254 + 1.2691866804556766;
        assert_relative_eq!(g.kp[0], m * 4.0 * 1.25, max_relative = 1e-14);
        assert_relative_eq!(g.ki[0], m * 8.0 / 4.0, max_relative = 1e-14);
        assert_relative_eq!(g.kd[0], m * 2.0 * 1.25 - 2.0, max_relative = 1e-14);
    }

    #[test]
    fn val_pole_placement_refuses_negative_kd() {
        let v = vehicle();
        // roll: m = I_x = 0.0859, d = 0.2; at ω_n = 1, m ω(2ζ + 1/α) = 0.18 < 0.2.
        let err = PidGains::pole_placement(&v, &PoleDesign::uniform(1.0, 1.0, 10.0)).unwrap_err();
        match err {
            DesignError::NegativeDerivativeGain { dof, omega_min, .. } => {
                assert_eq!(dof, 3);
                let ok = PidGains::pole_placement(
                    &v,
                    &PoleDesign::uniform(omega_min * 1.001, 1.0, 10.0),
                );
                assert!(ok.is_ok());
            }
            other => panic!("unexpected {other:?}"),
        }
        let err = PidGains::pole_placement(&v, &PoleDesign::uniform(f64::NAN, 1.0, 10.0));
        assert!(matches!(err, Err(DesignError::BadParameter { .. })));
    }

    #[test]
    fn regress_gains_toml_round_trip() {
        let g = PidGains {
            kp: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            ki: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            kd: [10.0, 20.0, 30.0, 40.0, 50.0, 60.0],
        };
        let f = GainsFile {
            produced_by: Some("hmauv tune x".into()),
            note: None,
            pid: g,
        };
        let dir = std::env::temp_dir().join(format!("hmauv-control-gains-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("g.toml");
        f.save(&path).unwrap();
        let back = GainsFile::load(&path).unwrap();
        assert_eq!(back, f);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn val_gains_errors_name_file_and_field() {
        let text = "[pid]\nkp = [1.0, 1.0, 1.0, -1.0, 1.0, 1.0]\nki = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nkd = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
        let e = GainsFile::from_toml_str(text, "g.toml").unwrap_err();
        assert_eq!(
            e.to_string(),
            "g.toml: pid.kp[3]: must be finite and ≥ 0 (a gain), got -1"
        );
        let text =
            "[pid]\nkp = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\nki = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
        let e = GainsFile::from_toml_str(text, "g.toml").unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("g.toml: ") && msg.contains("kd"), "{msg}");
        let text = "[pid]\nkp = [1.0, 1.0, 1.0, 1.0, 1.0]\nki = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\nkd = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
        let msg = GainsFile::from_toml_str(text, "g.toml")
            .unwrap_err()
            .to_string();
        assert!(msg.starts_with("g.toml: ") && msg.contains("kp"), "{msg}");
        let e = GainsFile::load(Path::new("/nonexistent/g.toml")).unwrap_err();
        assert!(matches!(e, GainsError::Input(InputError::Io { .. })));
        let mut bad = GainsFile::new(PidGains::zeros());
        bad.pid.ki[5] = f64::INFINITY;
        let msg = bad.to_toml_string().unwrap_err().to_string();
        assert!(msg.contains("pid.ki[5]"), "{msg}");
    }
}
