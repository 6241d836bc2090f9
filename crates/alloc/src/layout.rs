//! Thruster geometry and limits, loaded from the `[thrusters]` table of a
//! vehicle file and validated.
//!
//! ## File format
//!
//! ```toml
//! [thrusters.right]                 # thruster 1 of the paper
//! position_m = [0.10, 0.15, 0.0]    # body frame, about CO, m
//! tilt_axis = "y"                   # "x" | "y" | "z" (body axis the servo turns about)
//! thrust_max_n = 40.0               # forward (positive) thrust limit, > 0
//! thrust_min_n = -40.0              # reverse limit, <= 0 (0: cannot reverse)
//! tilt_rate_max_rad_s = 6.283185307179586   # > 0; `inf` = ideal servo
//! thrust_time_constant_s = 0.1      # >= 0; 0 = ideal thruster
//! # tilt_range_rad = [-2.0, 2.0]    # optional; absent = continuous 360°
//! [thrusters.left]                  # thruster 2
//! # ...
//! [thrusters.tail]                  # thruster 3
//! # ...
//! ```
//!
//! Unknown keys are refused (`#[serde(deny_unknown_fields)]` plus an explicit
//! key check that names the full path, e.g. `thrusters.tail.thrust_mx_n`).
//!
//! ## Tilt convention
//!
//! A thruster tilting about body axis `k` pushes in the plane spanned by the
//! two other axes, with in-plane basis (ê_a, ê_b):
//!
//! | tilt axis | ê_a | ê_b | force components (f_a, f_b) |
//! |---|---|---|---|
//! | x | ŷ | ẑ | (f_y, f_z) |
//! | y | x̂ | ẑ | (f_x, f_z) |
//! | z | x̂ | ŷ | (f_x, f_y) |
//!
//! With signed thrust f and tilt α the force is F = f (cos α ê_a + sin α ê_b),
//! so α = atan2(f_b, f_a) for f > 0. For the side thrusters (axis y) α = 0
//! pushes forward and α = +π/2 pushes down (body z); for the tail (axis x)
//! α = 0 pushes to starboard and α = +π/2 down. (For axis y this is a
//! right-handed rotation about −y; `tilt = atan2(f_b, f_a)` fixes
//! it.) Thrust f and tilt α give the same force as −f and α + π.

use hmauv_model::VehicleParams;
use hmauv_model::input::{Field, InputError, parse_toml, parse_value};
use serde::{Deserialize, Serialize};

use crate::matrix::ConfigMatrix;
pub use crate::spec::{ThrusterSpec, TiltAxis};

/// Names of the three thrusters in the `[thrusters]` table, in the paper's
/// index order i = 1, 2, 3 (right, left, tail).
pub const THRUSTER_NAMES: [&str; 3] = ["right", "left", "tail"];

/// Keys a thruster table may contain.
const THRUSTER_KEYS: [&str; 7] = [
    "position_m",
    "tilt_axis",
    "thrust_max_n",
    "thrust_min_n",
    "tilt_range_rad",
    "tilt_rate_max_rad_s",
    "thrust_time_constant_s",
];

/// Largest condition number of B accepted by [`ThrusterLayout::new`]: beyond
/// it B⁻¹τ loses more than 6 of the 16 significant digits of f64.
pub const MAX_CONDITION_NUMBER: f64 = 1.0e10;

/// Why a `[thrusters]` table was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LayoutError {
    /// The vehicle file has no `[thrusters]` table.
    #[error("{file}: thrusters: missing [thrusters] table")]
    Missing {
        /// File path as given.
        file: String,
    },
    /// The file could not be parsed, or a field of the table is missing,
    /// unknown, of the wrong type or physically invalid
    /// ([`InputError::Invalid`] names it, e.g. `thrusters.right.foo` or
    /// `thrusters.tail.thrust_max_n`).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The geometry makes B (nearly) singular: some wrench cannot be produced.
    #[error(
        "{file}: thrusters: configuration matrix B is singular (condition number {condition:.3e}, \
         det {det:.3e}): {reason}"
    )]
    Singular {
        /// File path as given.
        file: String,
        /// cond₂(B).
        condition: f64,
        /// det B.
        det: f64,
        /// The geometric reason, with the numbers.
        reason: String,
    },
}

/// Checks every field of `spec`; `prefix` is e.g. `thrusters.right`.
fn validate(spec: &ThrusterSpec, file: &str, prefix: &str) -> Result<(), InputError> {
    let field = |key: &str| Field::new(file, format!("{prefix}.{key}"));
    field("position_m").all_finite(&spec.position_m)?;
    field("thrust_max_n")
        .note("the forward thrust limit")
        .positive(spec.thrust_max_n)?;
    field("thrust_min_n")
        .note("the reverse thrust limit; 0: not reversible")
        .non_positive(spec.thrust_min_n)?;
    field("tilt_rate_max_rad_s")
        .note("inf: ideal servo")
        .or_infinite()
        .positive(spec.tilt_rate_max_rad_s)?;
    field("thrust_time_constant_s")
        .note("0: ideal thruster")
        .non_negative(spec.thrust_time_constant_s)?;
    if let Some([lo, hi]) = spec.tilt_range_rad {
        let range = field("tilt_range_rad");
        range.require(lo.is_finite() && hi.is_finite(), || {
            format!("bounds must be finite, got [{lo}, {hi}]")
        })?;
        range.require(lo < hi, || format!("needs lo < hi, got [{lo}, {hi}]"))?;
        range.require(hi - lo < core::f64::consts::TAU, || {
            format!(
                "spans {} rad >= 2π: omit the key for a continuous servo",
                hi - lo
            )
        })?;
    }
    Ok(())
}

/// The three thrusters (paper order: right, left, tail) with B precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterLayout {
    thrusters: [ThrusterSpec; 3],
    matrix: ConfigMatrix,
}

/// The raw `[thrusters]` table.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThrustersTable {
    right: ThrusterSpec,
    left: ThrusterSpec,
    tail: ThrusterSpec,
}

impl ThrusterLayout {
    /// Validates the specs and builds B; refuses a singular B
    /// (cond₂(B) > [`MAX_CONDITION_NUMBER`]). `file` names the source in
    /// errors.
    pub fn new(thrusters: [ThrusterSpec; 3], file: &str) -> Result<Self, LayoutError> {
        for (spec, name) in thrusters.iter().zip(THRUSTER_NAMES) {
            validate(spec, file, &format!("thrusters.{name}"))?;
        }
        let matrix = ConfigMatrix::new(&thrusters);
        let condition = matrix.condition_number();
        if condition.is_nan() || condition > MAX_CONDITION_NUMBER {
            return Err(LayoutError::Singular {
                file: file.to_owned(),
                condition,
                det: matrix.determinant(),
                reason: ConfigMatrix::singularity_reason(&thrusters),
            });
        }
        Ok(Self { thrusters, matrix })
    }

    /// Parses and validates the `[thrusters]` table of a vehicle file.
    pub fn from_vehicle(params: &VehicleParams, file: &str) -> Result<Self, LayoutError> {
        let table = params
            .thrusters
            .as_ref()
            .ok_or_else(|| LayoutError::Missing {
                file: file.to_owned(),
            })?;
        Self::from_table(table, file)
    }

    /// Parses and validates a `[thrusters]` table.
    pub fn from_table(table: &toml::Table, file: &str) -> Result<Self, LayoutError> {
        for key in table.keys() {
            Field::new(file, format!("thrusters.{key}"))
                .require(THRUSTER_NAMES.contains(&key.as_str()), || {
                    format!("unknown thruster `{key}`, expected one of `right`, `left`, `tail`")
                })?;
        }
        let mut specs = [None; 3];
        for (slot, name) in specs.iter_mut().zip(THRUSTER_NAMES) {
            let field = format!("thrusters.{name}");
            let thruster = Field::new(file, field.as_str());
            let value = table
                .get(name)
                .ok_or_else(|| thruster.invalid("missing thruster table"))?;
            let sub = value.as_table().ok_or_else(|| {
                thruster.invalid(format!("must be a table, got {}", value.type_str()))
            })?;
            for key in sub.keys() {
                Field::new(file, format!("{field}.{key}")).require(
                    THRUSTER_KEYS.contains(&key.as_str()),
                    || {
                        format!(
                            "unknown field `{key}`, expected one of {}",
                            THRUSTER_KEYS.join(", ")
                        )
                    },
                )?;
            }
            let spec: ThrusterSpec = parse_value(value.clone(), file, &field)?;
            *slot = Some(spec);
        }
        let [Some(r), Some(l), Some(t)] = specs else {
            unreachable!("every slot was filled or an error returned")
        };
        Self::new([r, l, t], file)
    }

    /// Parses a TOML document whose only table is `[thrusters]` (or a whole
    /// vehicle file: other tables are ignored here).
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self, LayoutError> {
        let doc: toml::Table = parse_toml(text, file)?;
        match doc.get("thrusters") {
            None => Err(LayoutError::Missing {
                file: file.to_owned(),
            }),
            Some(toml::Value::Table(t)) => Self::from_table(t, file),
            Some(v) => Err(Field::new(file, "thrusters")
                .invalid(format!("must be a table, got {}", v.type_str()))
                .into()),
        }
    }

    /// The default HM-AUV (stated assumptions; the paper gives none): side
    /// thrusters at (0.10, ±0.15, 0) m tilting about y, tail at
    /// (−0.45, 0, 0) m tilting about x, ±40 N, 2π rad/s, T = 0.1 s,
    /// continuous tilt. Equals the `[thrusters]` table of
    /// `vehicles/hm_auv.toml` (a test checks this).
    pub fn hm_auv() -> Self {
        let side = |y: f64| ThrusterSpec {
            position_m: [0.10, y, 0.0],
            tilt_axis: TiltAxis::Y,
            thrust_max_n: 40.0,
            thrust_min_n: -40.0,
            tilt_range_rad: None,
            tilt_rate_max_rad_s: core::f64::consts::TAU,
            thrust_time_constant_s: 0.1,
        };
        let tail = ThrusterSpec {
            position_m: [-0.45, 0.0, 0.0],
            tilt_axis: TiltAxis::X,
            ..side(0.0)
        };
        Self::new([side(0.15), side(-0.15), tail], "<hm_auv default>")
            .expect("the default layout is valid and non-singular")
    }

    /// The three specs, paper order (right, left, tail).
    #[inline]
    pub fn thrusters(&self) -> &[ThrusterSpec; 3] {
        &self.thrusters
    }

    /// The configuration matrix B and its inverse.
    #[inline]
    pub fn matrix(&self) -> &ConfigMatrix {
        &self.matrix
    }

    /// Whether this is the paper's arrangement (right and left about body y,
    /// tail about body x), which [`crate::AsPublished`] and
    /// [`crate::PaperCorrected`] assume.
    pub fn is_paper_arrangement(&self) -> bool {
        self.thrusters[0].tilt_axis == TiltAxis::Y
            && self.thrusters[1].tilt_axis == TiltAxis::Y
            && self.thrusters[2].tilt_axis == TiltAxis::X
    }

    /// Serialises back to a `[thrusters]` table.
    pub fn to_table(&self) -> toml::Table {
        let t = ThrustersTable {
            right: self.thrusters[0],
            left: self.thrusters[1],
            tail: self.thrusters[2],
        };
        toml::Table::try_from(t).expect("thruster specs are representable in TOML")
    }
}
