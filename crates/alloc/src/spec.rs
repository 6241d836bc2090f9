//! One thruster's geometry, limits and dynamics (one `[thrusters.<name>]`
//! table of a vehicle file; the tilt convention is in [`crate::layout`]).

use hmauv_model::{Body, Vec3};
use serde::{Deserialize, Serialize};

/// Body axis a thruster's servo turns about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TiltAxis {
    /// Body x: force in the y–z plane (the paper's tail thruster).
    X,
    /// Body y: force in the x–z plane (the paper's side thrusters).
    Y,
    /// Body z: force in the x–y plane.
    Z,
}

impl TiltAxis {
    /// In-plane basis (ê_a, ê_b) of the module table, body frame.
    pub fn basis(self) -> (Vec3<Body>, Vec3<Body>) {
        match self {
            TiltAxis::X => (Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0)),
            TiltAxis::Y => (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0)),
            TiltAxis::Z => (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)),
        }
    }
}

/// One thruster: geometry, limits and dynamics (one `[thrusters.<name>]`
/// table).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterSpec {
    /// Thrust application point r_i, body frame, m, relative to CO.
    pub position_m: [f64; 3],
    /// Servo axis.
    pub tilt_axis: TiltAxis,
    /// Forward thrust limit, N (> 0).
    pub thrust_max_n: f64,
    /// Reverse thrust limit, N (≤ 0; need not equal −`thrust_max_n`).
    pub thrust_min_n: f64,
    /// Mechanical tilt range [lo, hi], rad, lo < hi, hi − lo < 2π.
    /// `None`: continuous rotation (the default HM-AUV: 360° servos).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilt_range_rad: Option<[f64; 2]>,
    /// Servo rate limit, rad/s (> 0; `inf` = ideal servo).
    pub tilt_rate_max_rad_s: f64,
    /// First-order thrust time constant T, s (≥ 0; 0 = ideal).
    pub thrust_time_constant_s: f64,
}

impl ThrusterSpec {
    /// r_i as a frame-tagged vector.
    pub fn position(&self) -> Vec3<Body> {
        Vec3::new(self.position_m[0], self.position_m[1], self.position_m[2])
    }

    /// Largest force magnitude with signed thrust of sign `s` (`true` =
    /// forward): `thrust_max_n` or `−thrust_min_n`.
    #[inline]
    pub fn reach_n(&self, forward: bool) -> f64 {
        if forward {
            self.thrust_max_n
        } else {
            -self.thrust_min_n
        }
    }

    /// Whether the servo turns continuously (no `tilt_range_rad`).
    #[inline]
    pub fn is_continuous(&self) -> bool {
        self.tilt_range_rad.is_none()
    }
}
