//! One thruster of a layout of any size ([`crate::GeneralLayout`]): fixed
//! (one force component along a body direction) or tilting (two components
//! in the plane its servo turns in), with its thrust limits and time
//! constant.
//!
//! ## File format (`[[thrusters.thruster]]`, one entry per thruster)
//!
//! ```toml
//! [[thrusters.thruster]]
//! name = "t1"                        # unique; used in errors and outputs
//! kind = "fixed"
//! position_m = [0.156, 0.111, 0.085] # body frame, about CO, m
//! direction = [1.0, -1.0, 0.0]       # the force of positive thrust (normalised here)
//! thrust_max_n = 50.0                # forward limit, > 0
//! thrust_min_n = -40.0               # reverse limit, <= 0 (0: not reversible)
//! thrust_time_constant_s = 0.03      # >= 0; 0 = ideal
//!
//! [[thrusters.thruster]]
//! name = "tail"
//! kind = "tilting"
//! position_m = [-0.45, 0.0, 0.0]
//! tilt_axis = [1.0, 0.0, 0.0]        # the servo's axis (normalised here)
//! zero_direction = [0.0, 1.0, 0.0]   # the force direction at tilt 0, ⟂ tilt_axis
//! tilt_rate_max_rad_s = 6.283185307179586   # > 0; inf = ideal servo
//! # tilt_range_rad = [-2.0, 2.0]     # optional; absent = continuous 360°
//! thrust_max_n = 40.0
//! thrust_min_n = -40.0
//! thrust_time_constant_s = 0.1
//! ```
//!
//! ## Tilt convention
//!
//! A tilting thruster at tilt α with signed thrust f pushes
//! F = f (cos α ê_a + sin α ê_b), with ê_a = `zero_direction` and
//! ê_b = k̂ × ê_a (k̂ = `tilt_axis`): α turns the force right-handedly about
//! k̂. The three-thruster files' `tilt_axis = "x" | "y" | "z"` are the
//! special cases of [`crate::layout`]'s table; there axis "y" (ê_a = x̂,
//! ê_b = ẑ) is k̂ = −ŷ here.

use hmauv_model::input::{Field, InputError, parse_value};
use hmauv_model::{Body, Vec3};
use serde::Deserialize;

use crate::spec::ThrusterSpec;

/// Largest |‖v‖ − 1| after normalisation, and largest |k̂·ê_a| accepted as
/// perpendicular: far above rounding, far below a typing slip.
const UNIT_TOL: f64 = 1e-9;

/// How a thruster's force direction is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// A fixed thruster: F = f d̂ (one force component).
    Fixed {
        /// d̂, unit, body frame.
        direction: Vec3<Body>,
    },
    /// A tilting thruster: F = f (cos α ê_a + sin α ê_b) (two components,
    /// f_a = f cos α and f_b = f sin α).
    Tilting {
        /// ê_a: the force direction at α = 0, unit, body frame.
        e_a: Vec3<Body>,
        /// ê_b = k̂ × ê_a: the force direction at α = +π/2.
        e_b: Vec3<Body>,
        /// Mechanical tilt range [lo, hi], rad; `None`: continuous.
        tilt_range_rad: Option<[f64; 2]>,
        /// Servo rate limit, rad/s (> 0; `inf` = ideal servo).
        tilt_rate_max_rad_s: f64,
    },
}

impl Mount {
    /// Force components of this mount: 1 (fixed) or 2 (tilting).
    #[inline]
    pub fn components(&self) -> usize {
        match self {
            Mount::Fixed { .. } => 1,
            Mount::Tilting { .. } => 2,
        }
    }

    /// The unit force direction of each component (ê_a, ê_b for a tilting
    /// thruster).
    pub fn directions(&self) -> ([Vec3<Body>; 2], usize) {
        match *self {
            Mount::Fixed { direction } => ([direction, direction], 1),
            Mount::Tilting { e_a, e_b, .. } => ([e_a, e_b], 2),
        }
    }
}

/// One thruster: name, position, mount, limits and dynamics. Built by
/// [`ThrusterDef::fixed`], [`ThrusterDef::tilting`] or
/// [`ThrusterDef::from_spec`], which check every field.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterDef {
    name: String,
    position_m: [f64; 3],
    mount: Mount,
    thrust_max_n: f64,
    thrust_min_n: f64,
    thrust_time_constant_s: f64,
}

/// Thrust limits and lag of one thruster (the fields every kind shares).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustLimits {
    /// Forward thrust limit, N (> 0, finite).
    pub thrust_max_n: f64,
    /// Reverse thrust limit, N (≤ 0, finite; need not equal −max).
    pub thrust_min_n: f64,
    /// First-order thrust time constant, s (≥ 0, finite).
    pub thrust_time_constant_s: f64,
}

/// `v / ‖v‖`, refusing a zero or non-finite vector.
fn unit(field: &Field<'_>, v: [f64; 3]) -> Result<Vec3<Body>, InputError> {
    field.all_finite(&v)?;
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    field.require(n > 0.0 && n.is_finite(), || {
        format!("must be a non-zero vector, got {v:?}")
    })?;
    Ok(Vec3::new(v[0] / n, v[1] / n, v[2] / n))
}

fn check_limits(limits: &ThrustLimits, file: &str, prefix: &str) -> Result<(), InputError> {
    let field = |key: &str| Field::new(file, format!("{prefix}.{key}"));
    field("thrust_max_n")
        .note("the forward thrust limit")
        .positive(limits.thrust_max_n)?;
    field("thrust_min_n")
        .note("the reverse thrust limit; 0: not reversible")
        .non_positive(limits.thrust_min_n)?;
    field("thrust_time_constant_s")
        .note("0: ideal thruster")
        .non_negative(limits.thrust_time_constant_s)?;
    Ok(())
}

fn check_tilt(
    range: Option<[f64; 2]>,
    rate: f64,
    file: &str,
    prefix: &str,
) -> Result<(), InputError> {
    Field::new(file, format!("{prefix}.tilt_rate_max_rad_s"))
        .note("inf: ideal servo")
        .or_infinite()
        .positive(rate)?;
    if let Some([lo, hi]) = range {
        let f = Field::new(file, format!("{prefix}.tilt_range_rad"));
        f.require(lo.is_finite() && hi.is_finite(), || {
            format!("bounds must be finite, got [{lo}, {hi}]")
        })?;
        f.require(lo < hi, || format!("needs lo < hi, got [{lo}, {hi}]"))?;
        f.require(hi - lo < core::f64::consts::TAU, || {
            format!(
                "spans {} rad >= 2π: omit the key for a continuous servo",
                hi - lo
            )
        })?;
    }
    Ok(())
}

impl ThrusterDef {
    /// A fixed thruster pushing along `direction` (normalised; non-zero).
    /// `file` and `prefix` (e.g. `thrusters.thruster[3]`) name the source
    /// in errors.
    pub fn fixed(
        name: &str,
        position_m: [f64; 3],
        direction: [f64; 3],
        limits: ThrustLimits,
        file: &str,
        prefix: &str,
    ) -> Result<Self, InputError> {
        Field::new(file, format!("{prefix}.position_m")).all_finite(&position_m)?;
        let direction = unit(&Field::new(file, format!("{prefix}.direction")), direction)?;
        check_limits(&limits, file, prefix)?;
        Ok(Self::assemble(
            name,
            position_m,
            Mount::Fixed { direction },
            limits,
        ))
    }

    /// A tilting thruster turning about `tilt_axis`, pushing along
    /// `zero_direction` at tilt 0 (both normalised; they must be
    /// perpendicular).
    #[allow(clippy::too_many_arguments)]
    pub fn tilting(
        name: &str,
        position_m: [f64; 3],
        tilt_axis: [f64; 3],
        zero_direction: [f64; 3],
        tilt_range_rad: Option<[f64; 2]>,
        tilt_rate_max_rad_s: f64,
        limits: ThrustLimits,
        file: &str,
        prefix: &str,
    ) -> Result<Self, InputError> {
        Field::new(file, format!("{prefix}.position_m")).all_finite(&position_m)?;
        let k = unit(&Field::new(file, format!("{prefix}.tilt_axis")), tilt_axis)?;
        let zero = Field::new(file, format!("{prefix}.zero_direction"));
        let e_a = unit(&zero, zero_direction)?;
        let dot = k.xyz.dot(&e_a.xyz);
        zero.require(dot.abs() <= UNIT_TOL, || {
            format!("must be perpendicular to tilt_axis, but their unit vectors have dot product {dot:e}")
        })?;
        check_tilt(tilt_range_rad, tilt_rate_max_rad_s, file, prefix)?;
        check_limits(&limits, file, prefix)?;
        let b = k.xyz.cross(&e_a.xyz);
        Ok(Self::assemble(
            name,
            position_m,
            Mount::Tilting {
                e_a,
                e_b: Vec3::new(b[0], b[1], b[2]),
                tilt_range_rad,
                tilt_rate_max_rad_s,
            },
            limits,
        ))
    }

    /// A thruster of the three-thruster files ([`ThrusterSpec`], already
    /// validated by [`crate::ThrusterLayout`]), with its in-plane basis
    /// taken from [`crate::TiltAxis::basis`] unchanged, so that B is the
    /// same bits as [`crate::ConfigMatrix`]'s.
    pub fn from_spec(name: &str, spec: &ThrusterSpec) -> Self {
        let (e_a, e_b) = spec.tilt_axis.basis();
        Self::assemble(
            name,
            spec.position_m,
            Mount::Tilting {
                e_a,
                e_b,
                tilt_range_rad: spec.tilt_range_rad,
                tilt_rate_max_rad_s: spec.tilt_rate_max_rad_s,
            },
            ThrustLimits {
                thrust_max_n: spec.thrust_max_n,
                thrust_min_n: spec.thrust_min_n,
                thrust_time_constant_s: spec.thrust_time_constant_s,
            },
        )
    }

    fn assemble(name: &str, position_m: [f64; 3], mount: Mount, limits: ThrustLimits) -> Self {
        Self {
            name: name.to_owned(),
            position_m,
            mount,
            thrust_max_n: limits.thrust_max_n,
            thrust_min_n: limits.thrust_min_n,
            thrust_time_constant_s: limits.thrust_time_constant_s,
        }
    }

    /// The same thruster with both thrust limits replaced (a failed
    /// thruster: `0.0, 0.0`). `max ≥ 0 ≥ min`, finite; otherwise `None`.
    pub fn with_thrust_limits(&self, thrust_max_n: f64, thrust_min_n: f64) -> Option<Self> {
        let ok = thrust_max_n.is_finite()
            && thrust_min_n.is_finite()
            && thrust_max_n >= 0.0
            && thrust_min_n <= 0.0;
        ok.then(|| Self {
            thrust_max_n,
            thrust_min_n,
            ..self.clone()
        })
    }

    /// The same thruster with its thrust time constant and, for a tilting
    /// thruster, its servo rate limit replaced (`tilt_rate_max_rad_s` is
    /// ignored for a fixed thruster, which has no servo); the geometry keeps
    /// its bits. `None` unless the time constant is finite and ≥ 0 and the
    /// rate > 0 (`inf`: an ideal servo), as a vehicle file requires.
    pub fn with_dynamics(
        &self,
        thrust_time_constant_s: f64,
        tilt_rate_max_rad_s: f64,
    ) -> Option<Self> {
        if !(thrust_time_constant_s.is_finite() && thrust_time_constant_s >= 0.0) {
            return None;
        }
        let mount = match self.mount {
            Mount::Fixed { direction } => Mount::Fixed { direction },
            Mount::Tilting {
                e_a,
                e_b,
                tilt_range_rad,
                ..
            } => {
                if tilt_rate_max_rad_s.is_nan() || tilt_rate_max_rad_s <= 0.0 {
                    return None;
                }
                Mount::Tilting {
                    e_a,
                    e_b,
                    tilt_range_rad,
                    tilt_rate_max_rad_s,
                }
            }
        };
        Some(Self {
            mount,
            thrust_time_constant_s,
            ..self.clone()
        })
    }

    /// The thruster's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// r_i, body frame, m.
    pub fn position(&self) -> Vec3<Body> {
        Vec3::new(self.position_m[0], self.position_m[1], self.position_m[2])
    }

    /// r_i as given, m.
    pub fn position_m(&self) -> [f64; 3] {
        self.position_m
    }

    /// Fixed or tilting, with its directions.
    pub fn mount(&self) -> &Mount {
        &self.mount
    }

    /// Whether the thruster tilts.
    pub fn is_tilting(&self) -> bool {
        matches!(self.mount, Mount::Tilting { .. })
    }

    /// Forward thrust limit, N.
    pub fn thrust_max_n(&self) -> f64 {
        self.thrust_max_n
    }

    /// Reverse thrust limit, N (≤ 0).
    pub fn thrust_min_n(&self) -> f64 {
        self.thrust_min_n
    }

    /// First-order thrust time constant, s.
    pub fn thrust_time_constant_s(&self) -> f64 {
        self.thrust_time_constant_s
    }

    /// Largest force magnitude with signed thrust of sign `forward`.
    #[inline]
    pub fn reach_n(&self, forward: bool) -> f64 {
        if forward {
            self.thrust_max_n
        } else {
            -self.thrust_min_n
        }
    }

    /// The equivalent [`ThrusterSpec`] of the constrained allocator's tilt
    /// geometry (limits, range, rate; the tilt axis is not used there).
    pub(crate) fn tilt_spec(&self) -> Option<ThrusterSpec> {
        match self.mount {
            Mount::Fixed { .. } => None,
            Mount::Tilting {
                tilt_range_rad,
                tilt_rate_max_rad_s,
                ..
            } => Some(ThrusterSpec {
                position_m: self.position_m,
                tilt_axis: crate::spec::TiltAxis::X,
                thrust_max_n: self.thrust_max_n,
                thrust_min_n: self.thrust_min_n,
                tilt_range_rad,
                tilt_rate_max_rad_s,
                thrust_time_constant_s: self.thrust_time_constant_s,
            }),
        }
    }
}

/// Keys of a `kind = "fixed"` entry.
const FIXED_KEYS: [&str; 7] = [
    "name",
    "kind",
    "position_m",
    "direction",
    "thrust_max_n",
    "thrust_min_n",
    "thrust_time_constant_s",
];

/// Keys of a `kind = "tilting"` entry.
const TILTING_KEYS: [&str; 10] = [
    "name",
    "kind",
    "position_m",
    "tilt_axis",
    "zero_direction",
    "tilt_range_rad",
    "tilt_rate_max_rad_s",
    "thrust_max_n",
    "thrust_min_n",
    "thrust_time_constant_s",
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFixed {
    name: String,
    #[allow(dead_code)]
    kind: String,
    position_m: [f64; 3],
    direction: [f64; 3],
    thrust_max_n: f64,
    thrust_min_n: f64,
    thrust_time_constant_s: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTilting {
    name: String,
    #[allow(dead_code)]
    kind: String,
    position_m: [f64; 3],
    tilt_axis: [f64; 3],
    zero_direction: [f64; 3],
    #[serde(default)]
    tilt_range_rad: Option<[f64; 2]>,
    tilt_rate_max_rad_s: f64,
    thrust_max_n: f64,
    thrust_min_n: f64,
    thrust_time_constant_s: f64,
}

/// Parses one `[[thrusters.thruster]]` entry; `prefix` is e.g.
/// `thrusters.thruster[3]`. Unknown keys and a missing or unknown `kind`
/// are refused naming the full path.
pub(crate) fn parse_entry(
    value: &toml::Value,
    file: &str,
    prefix: &str,
) -> Result<ThrusterDef, InputError> {
    let here = Field::new(file, prefix);
    let table = value
        .as_table()
        .ok_or_else(|| here.invalid(format!("must be a table, got {}", value.type_str())))?;
    let kind_field = Field::new(file, format!("{prefix}.kind"));
    let kind = match table.get("kind") {
        None => return Err(kind_field.invalid("missing; expected \"fixed\" or \"tilting\"")),
        Some(toml::Value::String(s)) => s.as_str(),
        Some(v) => {
            return Err(kind_field.invalid(format!("must be a string, got {}", v.type_str())));
        }
    };
    let keys: &[&str] = match kind {
        "fixed" => &FIXED_KEYS,
        "tilting" => &TILTING_KEYS,
        other => {
            return Err(kind_field.invalid(format!(
                "unknown kind `{other}`, expected \"fixed\" or \"tilting\""
            )));
        }
    };
    for key in table.keys() {
        Field::new(file, format!("{prefix}.{key}")).require(
            keys.contains(&key.as_str()),
            || {
                format!(
                    "unknown field `{key}` for a {kind} thruster, expected one of {}",
                    keys.join(", ")
                )
            },
        )?;
    }
    if kind == "fixed" {
        let r: RawFixed = parse_value(value.clone(), file, prefix)?;
        let limits = ThrustLimits {
            thrust_max_n: r.thrust_max_n,
            thrust_min_n: r.thrust_min_n,
            thrust_time_constant_s: r.thrust_time_constant_s,
        };
        ThrusterDef::fixed(&r.name, r.position_m, r.direction, limits, file, prefix)
    } else {
        let r: RawTilting = parse_value(value.clone(), file, prefix)?;
        let limits = ThrustLimits {
            thrust_max_n: r.thrust_max_n,
            thrust_min_n: r.thrust_min_n,
            thrust_time_constant_s: r.thrust_time_constant_s,
        };
        ThrusterDef::tilting(
            &r.name,
            r.position_m,
            r.tilt_axis,
            r.zero_direction,
            r.tilt_range_rad,
            r.tilt_rate_max_rad_s,
            limits,
            file,
            prefix,
        )
    }
}
