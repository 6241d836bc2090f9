//! One thruster of a [`crate::Layout`]: fixed (one force component along a
//! body direction) or tilting (two components in the plane its servo turns
//! in), with its thrust limits and time constant, each field checked.
//!
//! ## Tilt convention
//!
//! A tilting thruster at tilt α with signed thrust f pushes
//! F = f (cos α ê_a + sin α ê_b), with ê_a = `zero_direction` and
//! ê_b = k̂ × ê_a (k̂ = `tilt_axis`): α turns the force right-handedly about
//! k̂. Thrust f and tilt α give the same force as −f and α + π. The
//! paper's side thrusters have k̂ = −ŷ, ê_a = x̂ (α = 0 pushes forward,
//! α = +π/2 down); its tail thruster k̂ = x̂, ê_a = ŷ (α = 0 pushes to
//! starboard, α = +π/2 down).

use core::f64::consts::{PI, TAU};

use hmauv_model::wrap_angle;
use hmauv_model::{Body, Vec3};
use hmauv_model::{Field, InputError};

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

/// Thrust limits and lag of one thruster (the fields every kind shares).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustLimits {
    /// Forward thrust limit, N (> 0, finite).
    pub thrust_max_n: f64,
    /// Reverse thrust limit, N (≤ 0, finite; need not equal −max; 0: not
    /// reversible).
    pub thrust_min_n: f64,
    /// First-order thrust time constant, s (≥ 0, finite; 0 = ideal).
    pub thrust_time_constant_s: f64,
}

/// A fixed thruster's values (a vehicle file's `kind = "fixed"` entry).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedSpec {
    /// Thrust application point, body frame, m, relative to CO.
    pub position_m: [f64; 3],
    /// The force of positive thrust (normalised when built; non-zero).
    pub direction: [f64; 3],
    /// Limits and lag.
    pub limits: ThrustLimits,
}

/// A tilting thruster's values (a vehicle file's `kind = "tilting"` entry).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltingSpec {
    /// Thrust application point, body frame, m, relative to CO.
    pub position_m: [f64; 3],
    /// k̂: the servo's axis (normalised when built; non-zero).
    pub tilt_axis: [f64; 3],
    /// ê_a: the force direction at tilt 0, perpendicular to `tilt_axis`
    /// (normalised when built).
    pub zero_direction: [f64; 3],
    /// Mechanical tilt range [lo, hi], rad, lo < hi, hi − lo < 2π;
    /// absent: a continuous (360°) servo.
    pub tilt_range_rad: Option<[f64; 2]>,
    /// Servo rate limit, rad/s (> 0; `inf` = ideal servo).
    pub tilt_rate_max_rad_s: f64,
    /// Limits and lag.
    pub limits: ThrustLimits,
}

/// One thruster: name, position, mount, limits and dynamics. Built by
/// [`Thruster::fixed`] or [`Thruster::tilting`], which check every field.
#[derive(Debug, Clone, PartialEq)]
pub struct Thruster {
    name: String,
    position_m: [f64; 3],
    mount: Mount,
    limits: ThrustLimits,
}

/// A tilting thruster's servo ([`Thruster::servo`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servo {
    /// Mechanical tilt range [lo, hi], rad; `None`: continuous.
    pub tilt_range_rad: Option<[f64; 2]>,
    /// Rate limit, rad/s (> 0; `inf` = ideal servo).
    pub tilt_rate_max_rad_s: f64,
}

/// What the constrained allocator needs of a tilting thruster: its thrust
/// limits and its servo.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TiltLimits {
    pub(crate) thrust_max_n: f64,
    pub(crate) thrust_min_n: f64,
    pub(crate) tilt_range_rad: Option<[f64; 2]>,
    pub(crate) tilt_rate_max_rad_s: f64,
}

impl TiltLimits {
    /// Largest force magnitude with signed thrust of sign `forward`.
    #[inline]
    pub(crate) fn reach_n(&self, forward: bool) -> f64 {
        if forward {
            self.thrust_max_n
        } else {
            -self.thrust_min_n
        }
    }

    /// Whether the servo turns continuously.
    #[inline]
    pub(crate) fn is_continuous(&self) -> bool {
        self.tilt_range_rad.is_none()
    }
}

/// `v / ‖v‖`, refusing a zero or non-finite vector. A negative zero
/// becomes +0, so that a direction's bits do not depend on how it was
/// written or derived.
fn unit(field: &Field<'_>, v: [f64; 3]) -> Result<Vec3<Body>, InputError> {
    field.all_finite(&v)?;
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    field.require(n > 0.0 && n.is_finite(), || {
        format!("must be a non-zero vector, got {v:?}")
    })?;
    Ok(positive_zeros(Vec3::new(v[0] / n, v[1] / n, v[2] / n)))
}

fn positive_zeros(v: Vec3<Body>) -> Vec3<Body> {
    Vec3::new(v.xyz[0] + 0.0, v.xyz[1] + 0.0, v.xyz[2] + 0.0)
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

fn check_servo(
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
        f.require(hi - lo < TAU, || {
            format!(
                "spans {} rad >= 2π: omit the key for a continuous servo",
                hi - lo
            )
        })?;
    }
    Ok(())
}

impl Thruster {
    /// A fixed thruster. `file` and `prefix` (e.g. `thrusters.thruster[3]`)
    /// name the source in errors.
    pub fn fixed(
        name: &str,
        spec: &FixedSpec,
        file: &str,
        prefix: &str,
    ) -> Result<Self, InputError> {
        Field::new(file, format!("{prefix}.position_m")).all_finite(&spec.position_m)?;
        let direction = unit(
            &Field::new(file, format!("{prefix}.direction")),
            spec.direction,
        )?;
        check_limits(&spec.limits, file, prefix)?;
        Ok(Self::assemble(
            name,
            spec.position_m,
            Mount::Fixed { direction },
            spec.limits,
        ))
    }

    /// A tilting thruster (module docs for the convention).
    pub fn tilting(
        name: &str,
        spec: &TiltingSpec,
        file: &str,
        prefix: &str,
    ) -> Result<Self, InputError> {
        Field::new(file, format!("{prefix}.position_m")).all_finite(&spec.position_m)?;
        let k = unit(
            &Field::new(file, format!("{prefix}.tilt_axis")),
            spec.tilt_axis,
        )?;
        let zero = Field::new(file, format!("{prefix}.zero_direction"));
        let e_a = unit(&zero, spec.zero_direction)?;
        let dot = k.xyz.dot(&e_a.xyz);
        zero.require(dot.abs() <= UNIT_TOL, || {
            format!(
                "must be perpendicular to tilt_axis, but their unit vectors have dot product {dot:e}"
            )
        })?;
        check_servo(spec.tilt_range_rad, spec.tilt_rate_max_rad_s, file, prefix)?;
        check_limits(&spec.limits, file, prefix)?;
        let b = k.xyz.cross(&e_a.xyz);
        Ok(Self::assemble(
            name,
            spec.position_m,
            Mount::Tilting {
                e_a,
                e_b: positive_zeros(Vec3::new(b[0], b[1], b[2])),
                tilt_range_rad: spec.tilt_range_rad,
                tilt_rate_max_rad_s: spec.tilt_rate_max_rad_s,
            },
            spec.limits,
        ))
    }

    fn assemble(name: &str, position_m: [f64; 3], mount: Mount, limits: ThrustLimits) -> Self {
        Self {
            name: name.to_owned(),
            position_m,
            mount,
            limits,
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
            limits: ThrustLimits {
                thrust_max_n,
                thrust_min_n,
                ..self.limits
            },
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
        let mut mount = self.mount;
        if let Mount::Tilting {
            tilt_rate_max_rad_s: rate,
            ..
        } = &mut mount
        {
            if tilt_rate_max_rad_s.is_nan() || tilt_rate_max_rad_s <= 0.0 {
                return None;
            }
            *rate = tilt_rate_max_rad_s;
        }
        Some(Self {
            mount,
            limits: ThrustLimits {
                thrust_time_constant_s,
                ..self.limits
            },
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

    /// The servo of a tilting thruster (`None` for a fixed one).
    pub fn servo(&self) -> Option<Servo> {
        match self.mount {
            Mount::Tilting {
                tilt_range_rad,
                tilt_rate_max_rad_s,
                ..
            } => Some(Servo {
                tilt_range_rad,
                tilt_rate_max_rad_s,
            }),
            Mount::Fixed { .. } => None,
        }
    }

    /// The thrust limits and lag.
    pub fn limits(&self) -> &ThrustLimits {
        &self.limits
    }

    /// Forward thrust limit, N.
    pub fn thrust_max_n(&self) -> f64 {
        self.limits.thrust_max_n
    }

    /// Reverse thrust limit, N (≤ 0).
    pub fn thrust_min_n(&self) -> f64 {
        self.limits.thrust_min_n
    }

    /// First-order thrust time constant, s.
    pub fn thrust_time_constant_s(&self) -> f64 {
        self.limits.thrust_time_constant_s
    }

    /// Largest force magnitude with signed thrust of sign `forward`.
    #[inline]
    pub fn reach_n(&self, forward: bool) -> f64 {
        if forward {
            self.limits.thrust_max_n
        } else {
            -self.limits.thrust_min_n
        }
    }

    /// The limits the constrained allocator works with (a tilting
    /// thruster; `None` for a fixed one).
    pub(crate) fn tilt_limits(&self) -> Option<TiltLimits> {
        self.servo().map(|s| TiltLimits {
            thrust_max_n: self.limits.thrust_max_n,
            thrust_min_n: self.limits.thrust_min_n,
            tilt_range_rad: s.tilt_range_rad,
            tilt_rate_max_rad_s: s.tilt_rate_max_rad_s,
        })
    }

    /// Whether the command (thrust, tilt) respects this thruster's limits
    /// when reached from tilt `from_rad` within `dt_s`: thrust within its
    /// limits (exactly), and for a tilting thruster the tilt within the
    /// servo's reach ω_max·dt (the short way round when continuous) and its
    /// range, to within `tol_rad`. For auditing any allocator.
    pub fn admits(
        &self,
        from_rad: f64,
        dt_s: f64,
        thrust_n: f64,
        tilt_rad: f64,
        tol_rad: f64,
    ) -> bool {
        if !(thrust_n >= self.thrust_min_n() && thrust_n <= self.thrust_max_n()) {
            return false;
        }
        let Some(servo) = self.servo() else {
            return true;
        };
        let delta = servo.tilt_rate_max_rad_s * dt_s;
        match servo.tilt_range_rad {
            None => delta >= PI || wrap_angle(tilt_rad - from_rad).abs() <= delta + tol_rad,
            Some([lo, hi]) => {
                let from = from_rad.clamp(lo, hi);
                tilt_rad >= lo - tol_rad
                    && tilt_rad <= hi + tol_rad
                    && (tilt_rad - from).abs() <= delta + tol_rad
            }
        }
    }
}
