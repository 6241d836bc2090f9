//! `[[faults]]`: thrusters and servos that fail during a run, and whether
//! the autopilot is told.
//!
//! ```toml
//! [[faults]]
//! thruster = "tail"         # the name in the vehicle file
//! kind = "lost"             # lost | stuck | degraded | servo_stuck | servo_slowed
//! t_s = 40.0                # when, s (0 ≤ t_s < duration)
//! reported = true           # the autopilot is told …
//! detection_delay_s = 0.5   # … this long after (default 0)
//! # stuck: thrust_n; degraded: efficiency in [0, 1];
//! # servo_stuck: tilt_rad (absent: where it stands); servo_slowed: rate_scale in (0, 1]
//! ```
//!
//! The plant's thrusters suffer the fault from `t_s`
//! ([`hmauv_alloc::FaultSet`]). An unreported fault is one the autopilot
//! must cope with unaware; a reported one reconfigures it at
//! `t_s + detection_delay_s`: the allocator drops or bounds the thruster,
//! the NMPC's model takes its new limits, and the PID stops integrating
//! error along the wrench directions lost ([`crate::sim::faults`]).

use hmauv_alloc::{Fault, FaultError, FaultKind, Layout};
use hmauv_model::{Field, InputError};
use serde::{Deserialize, Serialize};

/// What goes wrong, as a file names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Hash)]
#[serde(rename_all = "snake_case")]
pub enum FaultKindChoice {
    /// Zero thrust (the thruster spins down with its lag).
    Lost,
    /// Holds `thrust_n` whatever it is commanded.
    Stuck,
    /// Delivers `efficiency` × its command.
    Degraded,
    /// The servo holds `tilt_rad` (absent: the angle it stands at).
    ServoStuck,
    /// The servo's rate limit × `rate_scale`.
    ServoSlowed,
}

impl FaultKindChoice {
    /// The file's spelling.
    pub fn name(self) -> &'static str {
        match self {
            FaultKindChoice::Lost => "lost",
            FaultKindChoice::Stuck => "stuck",
            FaultKindChoice::Degraded => "degraded",
            FaultKindChoice::ServoStuck => "servo_stuck",
            FaultKindChoice::ServoSlowed => "servo_slowed",
        }
    }

    /// The one value key this kind needs (`None`: none; `servo_stuck`'s
    /// `tilt_rad` is optional).
    fn value_key(self) -> Option<&'static str> {
        match self {
            FaultKindChoice::Lost => None,
            FaultKindChoice::Stuck => Some("thrust_n"),
            FaultKindChoice::Degraded => Some("efficiency"),
            FaultKindChoice::ServoStuck => Some("tilt_rad"),
            FaultKindChoice::ServoSlowed => Some("rate_scale"),
        }
    }
}

/// One `[[faults]]` entry: a thruster or servo that fails during the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// The thruster's `name` in the vehicle file.
    pub thruster: String,
    /// What goes wrong.
    pub kind: FaultKindChoice,
    /// When it strikes, s (0 ≤ t_s < the run's duration).
    pub t_s: f64,
    /// `stuck`: the thrust it holds, N (within its limits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_n: Option<f64>,
    /// `degraded`: the share of its command it delivers, [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub efficiency: Option<f64>,
    /// `servo_stuck`: the angle it holds, rad, within the servo's range
    /// (absent: where it stands when the fault strikes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilt_rad: Option<f64>,
    /// `servo_slowed`: the rate limit's multiplier, (0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_scale: Option<f64>,
    /// Whether the autopilot is told (default: it is not, and must cope
    /// unaware).
    #[serde(default)]
    pub reported: bool,
    /// How long after `t_s` it is told, s (≥ 0; default 0).
    #[serde(default)]
    pub detection_delay_s: f64,
}

/// A fault ready for a run: on which thruster (its index), what, when, and
/// when the autopilot is told.
#[derive(Debug, Clone, PartialEq)]
pub struct ScheduledFault {
    /// The fault on the layout.
    pub fault: Fault,
    /// The thruster's name.
    pub thruster: String,
    /// The kind, as the file names it.
    pub kind: FaultKindChoice,
    /// When it strikes, s.
    pub t_s: f64,
    /// When the autopilot is told, s (`None`: never).
    pub reported_s: Option<f64>,
}

impl FaultSpec {
    /// The checks that need no vehicle, naming `file` and `PREFIX.KEY`
    /// (`faults[2].t_s`): `t_s` finite in [0, `duration_s`), the delay
    /// finite and ≥ 0, the kind's value key given (and no other kind's),
    /// an efficiency in [0, 1], a rate scale in (0, 1], the values finite.
    pub fn validate(&self, file: &str, prefix: &str, duration_s: f64) -> Result<(), InputError> {
        let field = |key: &str| Field::new(file, format!("{prefix}.{key}"));
        let t = field("t_s").finite(self.t_s)?;
        field("t_s").require(t >= 0.0 && t < duration_s, || {
            format!("= {t} is outside the run [0, {duration_s}) s")
        })?;
        field("detection_delay_s").non_negative(self.detection_delay_s)?;
        let values = [
            ("thrust_n", self.thrust_n),
            ("efficiency", self.efficiency),
            ("tilt_rad", self.tilt_rad),
            ("rate_scale", self.rate_scale),
        ];
        let wanted = self.kind.value_key();
        for (key, value) in values {
            match value {
                Some(v) if Some(key) != wanted => {
                    return Err(field(key).invalid(format!(
                        "= {v} does not apply to kind = \"{}\"",
                        self.kind.name()
                    )));
                }
                Some(v) => {
                    field(key).finite(v)?;
                }
                None if Some(key) == wanted && self.kind != FaultKindChoice::ServoStuck => {
                    return Err(field(key).invalid(format!(
                        "is missing: kind = \"{}\" needs it",
                        self.kind.name()
                    )));
                }
                None => {}
            }
        }
        if let Some(k) = self.efficiency {
            field("efficiency").in_range(k, 0.0, 1.0)?;
        }
        if let Some(k) = self.rate_scale {
            field("rate_scale")
                .require(k > 0.0 && k <= 1.0, || format!("= {k} must be in (0, 1]"))?;
        }
        Ok(())
    }

    /// The fault on `layout` (the plant's thrusters, from the vehicle
    /// file): refuses a thruster the layout does not have (naming those it
    /// has), a stuck thrust outside its limits, a servo fault on a fixed
    /// thruster and a stuck angle outside the servo's range, naming `file`
    /// and `PREFIX.KEY` (the thruster's key is `thruster_key`:
    /// `thruster`, or a sweep's `thrusters[1]`).
    pub fn schedule(
        &self,
        file: &str,
        prefix: &str,
        thruster_key: &str,
        layout: &Layout,
    ) -> Result<ScheduledFault, InputError> {
        let field = |key: &str| Field::new(file, format!("{prefix}.{key}"));
        let Some(i) = layout
            .thrusters()
            .iter()
            .position(|t| t.name() == self.thruster)
        else {
            let names: Vec<&str> = layout.thrusters().iter().map(|t| t.name()).collect();
            return Err(field(thruster_key).invalid(format!(
                "= \"{}\" is not a thruster of the vehicle (it has {})",
                self.thruster,
                names.join(", ")
            )));
        };
        let kind = match self.kind {
            FaultKindChoice::Lost => FaultKind::Lost,
            FaultKindChoice::Stuck => FaultKind::StuckThrust {
                thrust_n: self.thrust_n.unwrap_or(0.0),
            },
            FaultKindChoice::Degraded => FaultKind::Degraded {
                efficiency: self.efficiency.unwrap_or(1.0),
            },
            FaultKindChoice::ServoStuck => FaultKind::ServoStuck {
                tilt_rad: self.tilt_rad,
            },
            FaultKindChoice::ServoSlowed => FaultKind::ServoSlowed {
                rate_scale: self.rate_scale.unwrap_or(1.0),
            },
        };
        let fault = Fault { thruster: i, kind };
        fault.check(layout).map_err(|e| match e {
            FaultError::Invalid {
                quantity,
                requirement,
                value,
                ..
            } => field(quantity).invalid(format!("= {value} {requirement}")),
            FaultError::NoServo { .. } => field("kind").invalid(format!(
                "= \"{}\": thruster \"{}\" is fixed, it has no servo",
                self.kind.name(),
                self.thruster
            )),
            FaultError::NoThruster { .. } => field(thruster_key).invalid(e.to_string()),
        })?;
        Ok(ScheduledFault {
            fault,
            thruster: self.thruster.clone(),
            kind: self.kind,
            t_s: self.t_s,
            reported_s: self.reported.then_some(self.t_s + self.detection_delay_s),
        })
    }
}
