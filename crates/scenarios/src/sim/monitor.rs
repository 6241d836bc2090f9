//! The loss-of-control monitor of the closed loop: from the end of the
//! scenario's transient it watches every control period, and flags the
//! first of
//!
//! * **attitude**: the tilt error ([`tilt_error_angle`]: the roll–pitch
//!   part of the attitude error, blind to heading) beyond `tilt_error_deg`
//!   for longer than `persist_s`, or beyond `tilt_error_limit_deg` at any
//!   instant (a vehicle rolling through a turn the reference does not make
//!   passes 180°);
//! * **position**: the position error norm beyond `position_error_m` for
//!   longer than `persist_s`;
//! * **saturation**: the actuators limited in at least `saturated_share`
//!   of the control periods of the last `saturation_window_s` (a full
//!   window after the transient);
//! * **servo reversal**: a servo farther than `servo_reversal_deg` from its
//!   command for longer than `servo_reversal_s` (turning against its rate
//!   limit while its thruster pushes the wrong way).
//!
//! The settings are [`MonitorSpec`]. A flag does not stop the run: the
//! result carries it ([`LossOfControl`]), `hmauv run` prints it as a
//! warning with the likely remedy, and a sweep counts the run as its own
//! outcome. The monitor reads the true state, as the metrics do, and
//! allocates only once, its window, when the run is built.

use hmauv_model::AttitudeQuat;
use serde::{Deserialize, Serialize};

use crate::config::MonitorSpec;
use crate::sim::faults::FaultRecord;

/// The tilt error: the angle between the directions of gravity in the
/// body frames of the desired and the actual attitude, acos(r₃,d · r₃) ∈
/// [0, π] with r₃ = Rᵀ e_z (the third row of R, what an accelerometer at
/// rest reads as down). It is the roll–pitch part of the attitude error:
/// a rotation about the vertical (a heading lag) leaves it at zero, and
/// unlike Euler-angle errors it has no singularity at θ = ±90°.
#[inline]
pub fn tilt_error_angle(desired: &AttitudeQuat, actual: &AttitudeQuat) -> f64 {
    tilt_error_cos(desired, actual).acos()
}

/// cos of [`tilt_error_angle`], r₃,d · r₃ ∈ [−1, 1]: what the monitor
/// compares with the cosines of its bounds (the angle is monotone in it),
/// so that a period costs no arc cosine.
#[inline]
pub fn tilt_error_cos(desired: &AttitudeQuat, actual: &AttitudeQuat) -> f64 {
    let (a, b) = (down_in_body(desired), down_in_body(actual));
    (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]).clamp(-1.0, 1.0)
}

/// Rᵀ e_z, the third row of the rotation of a unit quaternion
/// q = (w, x, y, z): [2(xz − wy), 2(yz + wx), 1 − 2(x² + y²)] (Solà 2017,
/// Eq. 115).
#[inline]
fn down_in_body(q: &AttitudeQuat) -> [f64; 3] {
    let c = &q.quaternion().coords;
    let (x, y, z, w) = (c[0], c[1], c[2], c[3]);
    [
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    ]
}

/// What the monitor saw go wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LossCause {
    /// The attitude error stayed beyond its bound.
    Attitude,
    /// The position error stayed beyond its bound.
    Position,
    /// The actuators stayed limited.
    Saturation,
    /// A servo stayed turned away from its command.
    ServoReversal,
}

impl LossCause {
    /// The name written in `summary.json` and the warnings.
    pub fn name(self) -> &'static str {
        match self {
            LossCause::Attitude => "attitude",
            LossCause::Position => "position",
            LossCause::Saturation => "saturation",
            LossCause::ServoReversal => "servo_reversal",
        }
    }
}

/// The first loss of control of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LossOfControl {
    /// When the bound was first crossed, s (the start of the span that
    /// lasted too long; for saturation, the window's end).
    pub t_s: f64,
    /// When the monitor flagged it, s.
    pub flagged_s: f64,
    /// What went wrong.
    pub cause: LossCause,
    /// What it saw, in numbers.
    pub detail: String,
    /// The likely remedy.
    pub remedy: String,
}

impl std::fmt::Display for LossOfControl {
    /// `loss of control at t = 62.40 s (attitude; flagged at 64.41 s): …; remedy: …`, one line.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "loss of control at t = {:.2} s ({}; flagged at {:.2} s): {}; likely remedy: {}",
            self.t_s,
            self.cause.name(),
            self.flagged_s,
            self.detail,
            self.remedy
        )
    }
}

impl LossOfControl {
    /// `loss of control at t = 62.55 s (attitude): …`: when and what,
    /// without the remedy (a sweep's CSV `error` column).
    pub fn line(&self) -> String {
        format!(
            "loss of control at t = {:.2} s ({}): {}",
            self.t_s,
            self.cause.name(),
            self.detail
        )
    }
}

/// What the monitor is shown of one control period.
#[derive(Debug, Clone, Copy)]
pub struct PeriodWatch {
    /// The period's start, s.
    pub t_s: f64,
    /// cos of the tilt error at its start ([`tilt_error_cos`]).
    pub tilt_error_cos: f64,
    /// The squared position error norm at its start, m².
    pub position_error_sq_m2: f64,
    /// Whether the actuators or the allocation were limited in it.
    pub limited: bool,
    /// The servo farthest from its command at its end, and how far, rad
    /// (`None` without servos or with ideal actuators).
    pub servo_lag: Option<(usize, f64)>,
}

/// The monitor of one run (module docs).
#[derive(Debug, Clone)]
pub struct Monitor {
    start_s: f64,
    tilt_rad: f64,
    tilt_limit_rad: f64,
    /// cos of the two tilt bounds (the period compares cosines).
    tilt_cos: f64,
    tilt_limit_cos: f64,
    position_m: f64,
    persist_s: f64,
    share: f64,
    reversal_rad: f64,
    reversal_s: f64,
    attitude_since: Option<f64>,
    position_since: Option<f64>,
    reversal_since: Option<(usize, f64)>,
    /// The last window's periods: limited or not (a ring).
    window: Vec<bool>,
    window_s: f64,
    /// The thrusters' names, for the messages.
    names: Vec<String>,
    head: usize,
    filled: usize,
    limited: usize,
    event: Option<LossOfControl>,
    peaks: MonitorPeaks,
    /// The smallest tilt cosine and the largest squared position error so
    /// far (the peaks' angle and norm are taken from them when read).
    tilt_cos_min: f64,
    position_sq_max: f64,
}

/// The largest values the monitor saw after the transient (to the end of
/// the run, a flag or not): how far a run was from each bound.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MonitorPeaks {
    /// The largest tilt error, degrees.
    pub tilt_error_max_deg: f64,
    /// The largest position error norm, m.
    pub position_error_max_m: f64,
    /// The largest share of a full window's control periods with the
    /// actuators limited (0 when the run is shorter than a window after
    /// its transient).
    pub limited_share_max: f64,
    /// The longest a servo stayed farther than the reversal bound from its
    /// command, s.
    pub servo_reversal_longest_s: f64,
}

impl Monitor {
    /// A monitor watching from `start_s` (the transient's end) with control
    /// period `period_s` over a run of `periods` control periods, the
    /// thrusters named `names` (layout order); `None` when `spec` disables
    /// it. A saturation window longer than the run is never full: it is
    /// not kept (no memory beyond the run's own length is allocated).
    pub fn new(
        spec: &MonitorSpec,
        start_s: f64,
        period_s: f64,
        periods: u64,
        names: Vec<String>,
    ) -> Option<Self> {
        if !spec.enabled {
            return None;
        }
        let want = (spec.saturation_window_s / period_s).round().max(1.0);
        let n = if want <= periods as f64 {
            want as usize
        } else {
            0
        };
        Some(Self {
            start_s,
            tilt_rad: spec.tilt_error_deg.to_radians(),
            tilt_limit_rad: spec.tilt_error_limit_deg.to_radians(),
            tilt_cos: spec.tilt_error_deg.to_radians().cos(),
            tilt_limit_cos: spec.tilt_error_limit_deg.to_radians().cos(),
            position_m: spec.position_error_m,
            persist_s: spec.persist_s,
            share: spec.saturated_share,
            reversal_rad: spec.servo_reversal_deg.to_radians(),
            reversal_s: spec.servo_reversal_s,
            attitude_since: None,
            position_since: None,
            reversal_since: None,
            window: vec![false; n],
            window_s: spec.saturation_window_s,
            names,
            head: 0,
            filled: 0,
            limited: 0,
            event: None,
            peaks: MonitorPeaks::default(),
            tilt_cos_min: 1.0,
            position_sq_max: 0.0,
        })
    }

    /// The largest values seen so far ([`MonitorPeaks`]).
    pub fn peaks(&self) -> MonitorPeaks {
        MonitorPeaks {
            tilt_error_max_deg: self.tilt_cos_min.acos().to_degrees(),
            position_error_max_m: self.position_sq_max.sqrt(),
            ..self.peaks
        }
    }

    /// Whether the monitor watches a period that starts at `t_s` (after
    /// the transient): the closed loop gathers a [`PeriodWatch`] only then.
    #[inline]
    pub fn watching(&self, t_s: f64) -> bool {
        t_s >= self.start_s
    }

    /// Takes the first loss of control out (its remedy still empty: the
    /// closed loop, which knows the allocator and the faults, writes it).
    pub fn take_event(&mut self) -> Option<LossOfControl> {
        self.event.take()
    }

    /// Watches one control period (module docs); a no-op before the
    /// transient's end and after the first flag.
    #[inline]
    pub fn watch(&mut self, w: &PeriodWatch) {
        if w.t_s < self.start_s {
            return;
        }
        let t = w.t_s;
        let c = w.tilt_error_cos;
        self.tilt_cos_min = self.tilt_cos_min.min(c);
        self.position_sq_max = self.position_sq_max.max(w.position_error_sq_m2);
        let share = self.push_window(w.limited);
        let reversal = self.follow_reversal(w.servo_lag, t);
        if self.event.is_some() {
            return;
        }
        // Angles in [0, π] are in the reverse order of their cosines.
        if c < self.tilt_limit_cos {
            let since = self.attitude_since.unwrap_or(t);
            return self.flag(since, t, LossCause::Attitude, format!(
                "the tilt error (roll and pitch against the reference) reached {:.1}°, beyond {:.0}°",
                c.acos().to_degrees(),
                self.tilt_limit_rad.to_degrees()
            ));
        }
        if let Some(since) = persist(&mut self.attitude_since, c < self.tilt_cos, t)
            && t - since > self.persist_s
        {
            return self.flag(since, t, LossCause::Attitude, format!(
                "the tilt error (roll and pitch against the reference) stayed above {:.0}° for {:.2} s (now {:.1}°)",
                self.tilt_rad.to_degrees(),
                t - since,
                c.acos().to_degrees()
            ));
        }
        if let Some(since) = persist(
            &mut self.position_since,
            w.position_error_sq_m2 > self.position_m * self.position_m,
            t,
        ) && t - since > self.persist_s
        {
            return self.flag(
                since,
                t,
                LossCause::Position,
                format!(
                    "the position error stayed above {} m for {:.2} s (now {:.2} m)",
                    self.position_m,
                    t - since,
                    w.position_error_sq_m2.sqrt()
                ),
            );
        }
        if let Some(share) = share
            && share >= self.share
        {
            return self.flag(t, t, LossCause::Saturation, format!(
                "the actuators were limited in {:.1} % of the control periods of the last {} s (bound {:.0} %)",
                100.0 * share,
                self.window_s,
                100.0 * self.share
            ));
        }
        if let Some((i, since, lag)) = reversal
            && t - since > self.reversal_s
        {
            let name = self.names.get(i).map_or("?", String::as_str);
            self.flag(since, t, LossCause::ServoReversal, format!(
                "the servo of thruster \"{name}\" stayed more than {:.0}° from its command for {:.2} s (now {:.0}°)",
                self.reversal_rad.to_degrees(),
                t - since,
                lag.to_degrees()
            ));
        }
    }

    /// Pushes one period's flag into the window; the window's limited
    /// share once it is full (`None` before).
    #[inline]
    fn push_window(&mut self, limited: bool) -> Option<f64> {
        let n = self.window.len();
        if n == 0 {
            return None;
        }
        if self.filled == n {
            self.limited -= usize::from(self.window[self.head]);
        } else {
            self.filled += 1;
        }
        self.window[self.head] = limited;
        self.limited += usize::from(limited);
        self.head += 1;
        if self.head == n {
            self.head = 0;
        }
        (self.filled == n).then(|| {
            let share = self.limited as f64 / n as f64;
            self.peaks.limited_share_max = self.peaks.limited_share_max.max(share);
            share
        })
    }

    /// Follows the servo farthest from its command: while one stays beyond
    /// the reversal bound, (its index, since when, how far).
    #[inline]
    fn follow_reversal(&mut self, lag: Option<(usize, f64)>, t: f64) -> Option<(usize, f64, f64)> {
        match (lag, self.reversal_since) {
            (Some((i, lag)), since) if lag > self.reversal_rad => {
                let since = match since {
                    Some((j, s)) if j == i => s,
                    _ => {
                        self.reversal_since = Some((i, t));
                        t
                    }
                };
                let p = &mut self.peaks;
                p.servo_reversal_longest_s = p.servo_reversal_longest_s.max(t - since);
                Some((i, since, lag))
            }
            _ => {
                self.reversal_since = None;
                None
            }
        }
    }

    #[cold]
    fn flag(&mut self, since: f64, t: f64, cause: LossCause, detail: String) {
        self.event = Some(LossOfControl {
            t_s: since,
            flagged_s: t,
            cause,
            detail,
            remedy: String::new(),
        });
    }
}

/// Tracks since when a condition holds: `Some(start)` while it does.
#[inline]
fn persist(since: &mut Option<f64>, holds: bool, t: f64) -> Option<f64> {
    if holds {
        Some(*since.get_or_insert(t))
    } else {
        *since = None;
        None
    }
}

/// The likely remedy of a loss of control, from what the run knows: an
/// unreported fault first, then the exact allocator's blindness to the
/// servos' rate limits, then the reference's demand.
pub(crate) fn remedy(e: &LossOfControl, allocator: Option<&str>, faults: &[FaultRecord]) -> String {
    if let Some(f) = faults
        .iter()
        .find(|f| f.struck_s.is_some_and(|s| s <= e.flagged_s) && f.reported_s.is_none())
    {
        return format!(
            "thruster \"{}\" is {} since t = {} s and the autopilot was not told: \
             report it (reported = true) so that the allocator stops using it",
            f.thruster,
            f.kind,
            f.struck_s.unwrap_or_default()
        );
    }
    if let Some(f) = faults.iter().find(|f| !f.lost_directions.is_empty()) {
        return format!(
            "thruster \"{}\" is {} and the others cannot produce {} wrench direction(s) \
             (summary.json's faults): no controller follows a reference that needs them; \
             fly one within the directions left, or give the vehicle a spare thruster",
            f.thruster,
            f.kind,
            f.lost_directions.len()
        );
    }
    if allocator == Some("exact") && e.cause != LossCause::Position {
        return "the exact allocator ignores the servos' rate limits and turns a tilt by 180° \
                when the force it wants reverses: try allocation.allocator = \"constrained\""
            .to_owned();
    }
    match e.cause {
        LossCause::Saturation => "the reference asks more than the thrusters have (see the \
             reference-authority warning): slow the trajectory, or raise the thrust limits"
            .to_owned(),
        _ => "check the controller's gains against the vehicle (a pole-placement design on \
              its own model), and the reference-authority warning"
            .to_owned(),
    }
}
