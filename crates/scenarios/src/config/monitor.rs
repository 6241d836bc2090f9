//! `[monitor]`: the loss-of-control monitor's bounds
//! ([`crate::sim::monitor`]). Every key has a default; the monitor watches
//! from the end of the scenario's transient (`scenario.transient_s`).
//!
//! ```toml
//! [monitor]
//! enabled = true
//! tilt_error_deg = 45.0       # the tilt error (roll and pitch) …
//! position_error_m = 2.0      # … or the position error beyond this …
//! persist_s = 2.0             # … for longer than this
//! tilt_error_limit_deg = 70.0 # the tilt error beyond this at any instant
//! saturated_share = 1.0       # actuators limited in this share …
//! saturation_window_s = 30.0  # … of the control periods of this window
//! servo_reversal_deg = 90.0   # a servo farther than this from its command …
//! servo_reversal_s = 1.0      # … for longer than this
//! ```

use hmauv_model::{Field, InputError};
use serde::{Deserialize, Serialize};

/// `[monitor]`: the loss-of-control monitor's bounds. The numbers quoted
/// for the bundled scenarios are their peaks after the transient
/// (`summary.json`'s `monitor`), checked by a test over every bundled
/// scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MonitorSpec {
    /// Whether the monitor watches the run (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// The tilt error (the angle between the directions of gravity in the
    /// body frames of the reference and the vehicle: the roll–pitch part of
    /// the attitude error, blind to heading;
    /// [`crate::sim::monitor::tilt_error_angle`]), degrees, beyond which
    /// the attitude is lost once it lasts `persist_s`. Default 45°: half of
    /// the way to a vehicle on its side. The heading is left to the
    /// claims: a heading that lags a fast-turning reference (the tuned
    /// BlueROV2 on the spiral lags 95° in its last seconds and passes
    /// claim 3) is a tracking error, not a vehicle out of control.
    #[serde(default = "default_tilt_error_deg")]
    pub tilt_error_deg: f64,
    /// The tilt error, degrees, beyond which the attitude is lost at once
    /// (a vehicle rolling or pitching through a turn the reference does not
    /// make passes it). Default 70°, between what the bundled scenarios
    /// reach after their transient (at most 29.2° for those that pass
    /// claim 3, the spiral from rest; 60.0° for those that fail it, the
    /// BlueROV2's untuned spiral) and what a vehicle that has lost its
    /// roll reaches (the 1.6 m spheroid whose exact allocation reverses a
    /// tail servo on a lawnmower survey: 82.5° at its worst).
    #[serde(default = "default_tilt_error_limit_deg")]
    pub tilt_error_limit_deg: f64,
    /// The position error norm, m, beyond which the position is lost once
    /// it lasts `persist_s`. Default 2 m: ten times the largest position
    /// error of the bundled scenarios that pass claim 3 (0.197 m, the
    /// tuned BlueROV2's spiral).
    #[serde(default = "default_position_error_m")]
    pub position_error_m: f64,
    /// How long an attitude or position error must stay beyond its bound,
    /// s. Default 2 s: a manoeuvre's overshoot passes within it.
    #[serde(default = "default_persist_s")]
    pub persist_s: f64,
    /// The share of a window's control periods with the actuators limited
    /// (a thrust clipped, a servo at its rate limit or range end, or a
    /// limit binding in the allocation) at which the vehicle is out of
    /// authority. Default 1: every period of the window. Limits bind often
    /// in a vehicle that tracks well (the bundled figure eight, which
    /// passes claim 3, is limited in 69 % of the periods of its busiest
    /// 30 s window), so saturation alone says little.
    #[serde(default = "default_saturated_share")]
    pub saturated_share: f64,
    /// The window of that share, s. Default 30 s. A window longer than the
    /// run never fills, and saturation is then not watched.
    #[serde(default = "default_saturation_window_s")]
    pub saturation_window_s: f64,
    /// A servo farther than this from its command, degrees, is turning
    /// against it (the exact allocator flips a tilt by 180° when the force
    /// it wants reverses, and its thruster pushes the wrong way until the
    /// servo gets there). Default 90°.
    #[serde(default = "default_servo_reversal_deg")]
    pub servo_reversal_deg: f64,
    /// … for longer than this, s. Default 1 s (a 2π rad/s servo turns
    /// 90° in 0.25 s; the longest of the bundled scenarios that pass
    /// claim 3 is 0.76 s, the figure eight's).
    #[serde(default = "default_servo_reversal_s")]
    pub servo_reversal_s: f64,
}

fn yes() -> bool {
    true
}
fn default_tilt_error_deg() -> f64 {
    45.0
}
fn default_tilt_error_limit_deg() -> f64 {
    70.0
}
fn default_position_error_m() -> f64 {
    2.0
}
fn default_persist_s() -> f64 {
    2.0
}
fn default_saturated_share() -> f64 {
    1.0
}
fn default_saturation_window_s() -> f64 {
    30.0
}
fn default_servo_reversal_deg() -> f64 {
    90.0
}
fn default_servo_reversal_s() -> f64 {
    1.0
}

impl Default for MonitorSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            tilt_error_deg: default_tilt_error_deg(),
            tilt_error_limit_deg: default_tilt_error_limit_deg(),
            position_error_m: default_position_error_m(),
            persist_s: default_persist_s(),
            saturated_share: default_saturated_share(),
            saturation_window_s: default_saturation_window_s(),
            servo_reversal_deg: default_servo_reversal_deg(),
            servo_reversal_s: default_servo_reversal_s(),
        }
    }
}

impl MonitorSpec {
    /// Refuses, naming `file` and the key: bounds and times that are not
    /// positive and finite, a share outside (0, 1], angles beyond 180°.
    pub fn validate(&self, file: &str) -> Result<(), InputError> {
        let field = |key: &str| Field::new(file, format!("monitor.{key}"));
        field("tilt_error_deg").in_range(self.tilt_error_deg, f64::MIN_POSITIVE, 180.0)?;
        field("tilt_error_limit_deg").in_range(
            self.tilt_error_limit_deg,
            self.tilt_error_deg,
            180.0,
        )?;
        field("position_error_m").positive(self.position_error_m)?;
        field("persist_s").positive(self.persist_s)?;
        field("saturated_share").in_range(self.saturated_share, f64::MIN_POSITIVE, 1.0)?;
        field("saturation_window_s").positive(self.saturation_window_s)?;
        field("servo_reversal_deg").in_range(self.servo_reversal_deg, f64::MIN_POSITIVE, 180.0)?;
        field("servo_reversal_s").positive(self.servo_reversal_s)?;
        Ok(())
    }
}
