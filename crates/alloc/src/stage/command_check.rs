//! Commands checked against the limits of the layout the autopilot
//! believes, before the actuators see them.
//!
//! The actuators clip a thrust command to its limits and move a servo at
//! most ω_max per second, so a log of actuator states is within the limits
//! whatever was commanded: a check of the limits must read the commands.
//! [`count_beyond`] counts, for one control period of length T_c, the
//! commands that ask for more than the layout allows:
//!
//! * **thrust**: f_cmd outside [f_min, f_max];
//! * **tilt rate** (tilting thrusters): a tilt command the servo cannot
//!   reach within the period from where it is, |wrap(α_cmd − α)| > ω_max T_c
//!   for a continuous servo (the short way round, as the servo moves),
//!   |α_cmd − α| for a limited one;
//! * **tilt range** (tilting thrusters with a limited range): α_cmd
//!   outside [α_lo, α_hi].
//!
//! A fixed thruster's tilt command is ignored, as the actuators ignore it.
//! The comparisons allow [`LIMIT_SLACK`] for rounding only.

use hmauv_model::PerThruster;
use hmauv_model::wrap_angle;

use super::actuators::Command;
use crate::layout::Layout;

/// How far a command may lie beyond a limit (N for a thrust, rad for a
/// tilt) and still count as within: rounding only. A command formed as
/// α + ω T_c with |ω| ≤ ω_max, then wrapped, or a thrust clamped into its
/// limits, differs from the limit by a few ulps of the numbers involved
/// (at most 2π rad and a few hundred N: 1e-15 and 1e-13); 1e-9 is far
/// above that and far below any command a controller means (1 nN,
/// 1 nrad).
pub const LIMIT_SLACK: f64 = 1e-9;

/// Commands beyond a limit, counted one per thruster and period.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CommandLimitCounts {
    /// Thrust commands outside [f_min, f_max].
    pub thrust: u64,
    /// Tilt commands farther from the servo's angle than ω_max T_c.
    pub tilt_rate: u64,
    /// Tilt commands outside a limited tilt range.
    pub tilt_range: u64,
}

impl CommandLimitCounts {
    /// All commands beyond a limit.
    pub fn total(&self) -> u64 {
        self.thrust + self.tilt_rate + self.tilt_range
    }
}

impl std::ops::AddAssign for CommandLimitCounts {
    fn add_assign(&mut self, o: Self) {
        self.thrust += o.thrust;
        self.tilt_rate += o.tilt_rate;
        self.tilt_range += o.tilt_range;
    }
}

/// The commands of one control period of `period_s` beyond the limits of
/// `layout` (module docs), with the servos at `tilt_now_rad` at the
/// period's start. A non-finite command counts as beyond every limit it
/// is checked against.
pub fn count_beyond(
    layout: &Layout,
    period_s: f64,
    tilt_now_rad: &PerThruster<f64>,
    cmd: &Command,
) -> CommandLimitCounts {
    let mut c = CommandLimitCounts::default();
    for (i, t) in layout.thrusters().iter().enumerate() {
        let f = cmd.thrust_n[i];
        let thrust_ok = f >= t.thrust_min_n() - LIMIT_SLACK && f <= t.thrust_max_n() + LIMIT_SLACK;
        c.thrust += u64::from(!thrust_ok);
        let Some(servo) = t.servo() else {
            continue;
        };
        let (tilt_range_rad, tilt_rate_max_rad_s) =
            (servo.tilt_range_rad, servo.tilt_rate_max_rad_s);
        let (a, now) = (cmd.tilt_rad[i], tilt_now_rad[i]);
        let reach = tilt_rate_max_rad_s * period_s + LIMIT_SLACK;
        let step = match tilt_range_rad {
            None => wrap_angle(a - now).abs(),
            Some([lo, hi]) => {
                let range_ok = a >= lo - LIMIT_SLACK && a <= hi + LIMIT_SLACK;
                c.tilt_range += u64::from(!range_ok);
                (a - now.clamp(lo, hi)).abs()
            }
        };
        // Written so that a NaN counts as beyond.
        let rate_ok = step <= reach;
        c.tilt_rate += u64::from(!rate_ok);
    }
    c
}
