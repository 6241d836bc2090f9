//! Trajectories from data: waypoints (`kind = "waypoints"`) and a table of
//! poses in a CSV file (`kind = "csv"`), both joined by one smooth
//! interpolant, [`Knots`], so that η_d, η̇_d and η̈_d are analytic.
//!
//! **The interpolant.** Between knots (t_i, η_i) each DOF is the quintic
//! Hermite polynomial that matches position, velocity and acceleration at
//! both ends (C² overall, η⃛ bounded; e.g. Biagiotti & Melchiorri,
//! *Trajectory Planning for Automatic Machines and Robots*, 2008, §2.1.4).
//! The knot velocity and acceleration at an interior knot are those of the
//! parabola through it and its two neighbours (exact for a straight line
//! at constant speed, second-order accurate for a smoothly sampled curve):
//!
//! ```text
//! v_i = (h₋ s₊ + h₊ s₋) / (h₋ + h₊),   a_i = 2 (s₊ − s₋) / (h₋ + h₊)
//! ```
//!
//! with h₋, h₊ the intervals before and after knot i and s₋, s₊ the chord
//! slopes over them. The first and last knots are at rest (v = a = 0): a
//! run that starts at rest at η_d(0) starts without a step in the
//! reference. Before the first knot the reference holds the first pose,
//! after the last it holds the last (a CSV table must cover the run unless
//! it says `hold_outside = true`: [`crate::TrajectorySpec::check_tables_cover`]).
//!
//! On s = (t − t₀)/h ∈ [0, 1] a segment is η(s) = Σ c_k s^k, so with
//! S = Σ_k |c_k| every sum [`Knots::reference`] forms is at most 20S
//! (Σ k(k − 1)|c_k| for η̈, the largest), its rates at most 20S/h and its
//! accelerations 20S/h²; [`Knots::new`] refuses knots where one of these
//! is not finite (poses too far apart for their interval, or an interval
//! so short that h² underflows), so the interpolant never returns ∞ or NaN.
//!
//! Angles are interpolated as given (never wrapped): 350° followed by 10°
//! turns back by 340°; write 370° to turn on by 20°.

use std::path::Path;
use std::sync::Arc;

use hmauv_control::Reference;
use hmauv_model::{Field, InputError, num};
use hmauv_model::{NedPose, NedPoseAccel, NedPoseRate};
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// One segment's polynomials: η_j(t_0 + s h) = Σ_k c[j][k] s^k, s ∈ [0, 1].
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    t0_s: f64,
    h_s: f64,
    c: [[f64; 6]; 6],
}

/// A validated knot sequence and its piecewise-quintic interpolant
/// (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Knots {
    segments: Vec<Segment>,
    first: [f64; 6],
    last: [f64; 6],
    /// The largest |φ|, |θ|, |ψ| of the knots, rad (the units guard).
    angle_max_abs_rad: f64,
}

/// The largest waypoint coordinate, m: 1e7 m, about the Earth's radius.
pub const MAX_WAYPOINT_M: f64 = 1e7;

/// The most rows a trajectory table may have unless [`MAX_TABLE_ROWS_VAR`]
/// says otherwise: 2 million (33 minutes at 1 kHz). A row's knot and its
/// quintic segment take about 450 bytes parsed, so a table at this cap and
/// at the input cap ([`hmauv_model::MAX_INPUT_BYTES`]) stays near 1.2 GB
/// resident; the input cap alone would admit 15-byte rows, 18 million of
/// them, about 8 GB.
pub const MAX_TABLE_ROWS: usize = 2_000_000;

/// The environment variable that raises (or lowers) [`MAX_TABLE_ROWS`].
pub const MAX_TABLE_ROWS_VAR: &str = "HMAUV_MAX_TABLE_ROWS";

/// The row cap in force: [`MAX_TABLE_ROWS_VAR`] when it holds a whole
/// number, else [`MAX_TABLE_ROWS`].
pub fn max_table_rows() -> usize {
    std::env::var(MAX_TABLE_ROWS_VAR)
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(MAX_TABLE_ROWS)
}

/// Why knots were refused (the caller names the file and field).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KnotError {
    /// Fewer than two knots.
    #[error("needs at least two poses, got {0}")]
    TooFew(usize),
    /// A time or value is not finite.
    #[error("knot {index}: {what} = {value} is not finite")]
    NonFinite {
        /// The knot.
        index: usize,
        /// Which value: `t` or a pose component (`x` … `psi`).
        what: &'static str,
        /// The value.
        value: f64,
    },
    /// Time does not strictly increase.
    #[error("time must increase strictly: t[{index}] = {t_s} s after t[{}] = {prev_s} s", index - 1)]
    NotIncreasing {
        /// The knot.
        index: usize,
        /// Its time, s.
        t_s: f64,
        /// The previous knot's time, s.
        prev_s: f64,
    },
    /// The segment ending at a knot would overflow (module docs: 20S,
    /// 20S/h or 20S/h² is not finite).
    #[error(
        "knots {} and {index} (t = {} s and {} s) are too close for how far apart their poses \
         are: the interpolant's acceleration would overflow to ∞ or NaN",
        index - 1, num(*prev_s), num(*t_s)
    )]
    Overflow {
        /// The knot that ends the segment.
        index: usize,
        /// Its time, s.
        t_s: f64,
        /// The previous knot's time, s.
        prev_s: f64,
    },
}

/// The parabola rates of the module docs at every knot (ends at rest).
fn knot_rates(t: &[f64], p: &[[f64; 6]]) -> (Vec<[f64; 6]>, Vec<[f64; 6]>) {
    let n = t.len();
    let mut v = vec![[0.0; 6]; n];
    let mut a = vec![[0.0; 6]; n];
    for i in 1..n.saturating_sub(1) {
        let (hm, hp) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        for j in 0..6 {
            let sm = (p[i][j] - p[i - 1][j]) / hm;
            let sp = (p[i + 1][j] - p[i][j]) / hp;
            v[i][j] = (hm * sp + hp * sm) / (hm + hp);
            a[i][j] = 2.0 * (sp - sm) / (hm + hp);
        }
    }
    (v, a)
}

/// The quintic Hermite coefficients (in s = (t − t₀)/h) of one DOF from
/// position, velocity and acceleration at both ends.
fn quintic_coefficients(h: f64, p: [f64; 2], v: [f64; 2], a: [f64; 2]) -> [f64; 6] {
    let dp = p[1] - p[0];
    let (hv0, hv1) = (h * v[0], h * v[1]);
    let (ha0, ha1) = (h * h * a[0], h * h * a[1]);
    [
        p[0],
        hv0,
        0.5 * ha0,
        10.0 * dp - 6.0 * hv0 - 4.0 * hv1 - 1.5 * ha0 + 0.5 * ha1,
        -15.0 * dp + 8.0 * hv0 + 7.0 * hv1 + 1.5 * ha0 - ha1,
        6.0 * dp - 3.0 * hv0 - 3.0 * hv1 - 0.5 * ha0 + 0.5 * ha1,
    ]
}

/// The roots in (0, 1) of a + b s + c s² (none where it vanishes
/// identically); the form q = −(b + sign(b)√(b² − 4ac))/2, roots q/c and
/// a/q, that does not cancel (Press et al., *Numerical Recipes*, 3rd ed.,
/// §5.6).
fn unit_roots(a: f64, b: f64, c: f64) -> [Option<f64>; 2] {
    let inside = |s: f64| (s > 0.0 && s < 1.0).then_some(s);
    if c == 0.0 {
        return [(b != 0.0).then(|| -a / b).and_then(inside), None];
    }
    let disc = b * b - 4.0 * a * c;
    if disc.is_nan() || disc < 0.0 {
        return [None, None];
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    [inside(q / c), (q != 0.0).then(|| a / q).and_then(inside)]
}

impl Knots {
    /// The largest |φ|, |θ| or |ψ| of the knots' poses, rad.
    pub fn angle_max_abs_rad(&self) -> f64 {
        self.angle_max_abs_rad
    }

    /// The interpolant through poses `p` at times `t` (module docs).
    pub fn new(t: &[f64], p: &[[f64; 6]]) -> Result<Self, KnotError> {
        let n = t.len().min(p.len());
        if n < 2 {
            return Err(KnotError::TooFew(n));
        }
        const NAMES: [&str; 7] = ["t", "x", "y", "z", "phi", "theta", "psi"];
        for i in 0..n {
            let values = std::iter::once(t[i]).chain(p[i]);
            if let Some((k, value)) = values.enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(KnotError::NonFinite {
                    index: i,
                    what: NAMES[k],
                    value,
                });
            }
            if i > 0 && t[i] <= t[i - 1] {
                return Err(KnotError::NotIncreasing {
                    index: i,
                    t_s: t[i],
                    prev_s: t[i - 1],
                });
            }
        }
        let (v, a) = knot_rates(&t[..n], &p[..n]);
        let segments = (0..n - 1)
            .map(|i| {
                let h = t[i + 1] - t[i];
                Segment {
                    t0_s: t[i],
                    h_s: h,
                    c: core::array::from_fn(|j| {
                        quintic_coefficients(
                            h,
                            [p[i][j], p[i + 1][j]],
                            [v[i][j], v[i + 1][j]],
                            [a[i][j], a[i + 1][j]],
                        )
                    }),
                }
            })
            .collect::<Vec<Segment>>();
        // The bounds of the module docs, 20S, 20S/h and 20S/h², must be
        // finite: then so is every η, η̇ and η̈ the segment returns (a NaN
        // coefficient, from rates that overflowed, fails too).
        for (i, seg) in segments.iter().enumerate() {
            let bound = 20.0 * seg.c.iter().flatten().map(|c| c.abs()).sum::<f64>();
            let (h, h2) = (seg.h_s, seg.h_s * seg.h_s);
            if ![bound, bound / h, bound / h2].iter().all(|b| b.is_finite()) {
                return Err(KnotError::Overflow {
                    index: i + 1,
                    t_s: t[i + 1],
                    prev_s: t[i],
                });
            }
        }
        let angle_max_abs_rad = p[..n]
            .iter()
            .flat_map(|q| q[3..].iter().map(|a| a.abs()))
            .fold(0.0, f64::max);
        Ok(Self {
            segments,
            first: p[0],
            last: p[n - 1],
            angle_max_abs_rad,
        })
    }

    /// The first knot's time, s.
    pub fn start_s(&self) -> f64 {
        self.segments[0].t0_s
    }

    /// The last knot's time, s.
    pub fn end_s(&self) -> f64 {
        let s = &self.segments[self.segments.len() - 1];
        s.t0_s + s.h_s
    }

    /// Gives `each` the instants (on this interpolant's clock, from
    /// `lo_s` to `hi_s`) of every segment shorter than `max_h_s` that
    /// overlaps that span at which some DOF's |η̈_d| is largest over the
    /// segment: a segment's η̈_d is a cubic in s, so its extremes lie at the
    /// segment's two knots or at the at most two roots in (0, 1) of the
    /// quadratic η⃛_d = (6c₃ + 24c₄s + 60c₅s²)/h³ — the knots and those roots
    /// of each DOF sample every DOF's peak |η̈_d| exactly. The midpoint is
    /// added too (where a leg between knots at rest is fastest, for the
    /// velocity terms of the wrench). At most 2 + 1 + 6·2 = 15 instants a
    /// segment, so never more than 15 times the knots (in segment order,
    /// unsorted within one; the knots shared by two segments twice). None
    /// is stored: a table at the row cap is scanned in constant memory.
    pub(crate) fn short_segment_samples(
        &self,
        lo_s: f64,
        hi_s: f64,
        max_h_s: f64,
        each: &mut dyn FnMut(f64),
    ) {
        let first = self.segments.partition_point(|s| s.t0_s + s.h_s < lo_s);
        for seg in self.segments[first..]
            .iter()
            .take_while(|s| s.t0_s <= hi_s)
            .filter(|s| s.h_s < max_h_s)
        {
            let roots = seg
                .c
                .iter()
                .flat_map(|c| unit_roots(6.0 * c[3], 24.0 * c[4], 60.0 * c[5]))
                .flatten();
            let at = [0.0, 0.5, 1.0].into_iter().chain(roots);
            at.map(|s| seg.t0_s + s * seg.h_s)
                .filter(|t| (lo_s..=hi_s).contains(t))
                .for_each(&mut *each);
        }
    }

    /// η_d, η̇_d, η̈_d at time t: the segment's polynomials and their
    /// derivatives (d/dt = (1/h) d/ds); the end poses at rest outside.
    pub fn reference(&self, t_s: f64) -> Reference {
        let hold = |p: [f64; 6]| Reference {
            eta_d: NedPose(Vector6::from_column_slice(&p)),
            eta_d_dot: NedPoseRate(Vector6::zeros()),
            eta_d_ddot: NedPoseAccel(Vector6::zeros()),
        };
        if t_s <= self.start_s() || t_s.is_nan() {
            return hold(self.first);
        }
        if t_s >= self.end_s() {
            return hold(self.last);
        }
        // The last segment that starts at or before t.
        let k = self.segments.partition_point(|s| s.t0_s <= t_s) - 1;
        let seg = &self.segments[k];
        let s = (t_s - seg.t0_s) / seg.h_s;
        let mut p = Vector6::zeros();
        let mut v = Vector6::zeros();
        let mut a = Vector6::zeros();
        for (j, c) in seg.c.iter().enumerate() {
            p[j] = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
            v[j] = (c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5]))))
                / seg.h_s;
            a[j] = (2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5])))
                / (seg.h_s * seg.h_s);
        }
        Reference {
            eta_d: NedPose(p),
            eta_d_dot: NedPoseRate(v),
            eta_d_ddot: NedPoseAccel(a),
        }
    }
}

/// One waypoint: a position, optionally an attitude and a time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// [x, y, z] NED, m.
    pub position_m: [f64; 3],
    /// [φ, θ, ψ], rad (default 0; with `heading = "along_path"` ψ is the
    /// path's and a given ψ is refused).
    #[serde(default)]
    pub attitude_rad: Option<[f64; 3]>,
    /// The time of the waypoint, s: all waypoints have one, or none does
    /// and `speed_m_s` times them.
    #[serde(default)]
    pub t_s: Option<f64>,
}

/// Where the waypoints' heading comes from.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Heading {
    /// ψ as given at each waypoint (0 where not given).
    #[default]
    Given,
    /// ψ at each waypoint is the direction of horizontal travel there (the
    /// knot velocity's, or at the ends and where the vehicle moves
    /// vertically, the adjacent leg's; unwrapped along the path), then
    /// interpolated as the other DOFs: along the path at the waypoints and
    /// turning smoothly between them.
    AlongPath,
}

/// `kind = "waypoints"`: poses joined by the interpolant of the module
/// docs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Waypoints {
    /// The waypoints, in order.
    pub waypoints: Vec<Waypoint>,
    /// Cruise speed, m/s: waypoint i + 1 comes |p_{i+1} − p_i| / speed
    /// after waypoint i (the first at `start_s`). Exclusive with times.
    #[serde(default)]
    pub speed_m_s: Option<f64>,
    /// The time of the first waypoint when timed by speed, s.
    #[serde(default)]
    pub start_s: f64,
    /// Where ψ comes from.
    #[serde(default)]
    pub heading: Heading,
    #[serde(skip)]
    knots: Option<Arc<Knots>>,
}

impl Waypoints {
    /// Builds the interpolant; `file` names the scenario in errors.
    pub fn build(&mut self, file: &str) -> Result<(), InputError> {
        let field = |name: String| Field::new(file, format!("trajectory.{name}"));
        let wp = &self.waypoints;
        field("waypoints".into()).require(wp.len() >= 2, || {
            format!("needs at least two waypoints, got {}", wp.len())
        })?;
        // Positions first, each by its own index: a NaN once read as a leg
        // of length 0, and 1e300 overflowed the leg length to ∞.
        for (i, w) in wp.iter().enumerate() {
            for (j, &x) in w.position_m.iter().enumerate() {
                field(format!("waypoints[{i}].position_m[{j}]")).require(
                    x.is_finite() && x.abs() <= MAX_WAYPOINT_M,
                    || {
                        format!(
                            "must be finite and within ±{} m (beyond any mission, and far from \
                             overflowing a leg's length), got {}",
                            num(MAX_WAYPOINT_M),
                            num(x)
                        )
                    },
                )?;
            }
        }
        let timed = wp.iter().filter(|w| w.t_s.is_some()).count();
        let times: Vec<f64> = match (self.speed_m_s, timed) {
            (Some(speed), 0) => {
                field("speed_m_s".into()).positive(speed)?;
                field("start_s".into()).finite(self.start_s)?;
                let mut t = vec![self.start_s];
                for i in 1..wp.len() {
                    let d = (0..3)
                        .map(|j| (wp[i].position_m[j] - wp[i - 1].position_m[j]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    field(format!("waypoints[{i}].position_m")).require(d > 0.0, || {
                        format!(
                            "equals waypoint {}'s: a speed cannot time a leg of length 0",
                            i - 1
                        )
                    })?;
                    // A leg of nanoseconds is allowed (the authority
                    // check warns of what it asks), but its time must be a
                    // later finite time: d / speed overflows for a speed
                    // near the smallest double, and a leg shorter than the
                    // spacing of doubles at t does not advance t.
                    let t_i = t[i - 1] + d / speed;
                    field("speed_m_s".into()).require(t_i.is_finite() && t_i > t[i - 1], || {
                        format!(
                            "times the leg to waypoint {i} ({} m at {} m/s) to end at t = {} s, \
                             not a finite time after t = {} s",
                            num(d),
                            num(speed),
                            num(t_i),
                            num(t[i - 1])
                        )
                    })?;
                    t.push(t_i);
                }
                t
            }
            (None, n) if n == wp.len() => wp.iter().map(|w| w.t_s.unwrap_or(f64::NAN)).collect(),
            (Some(_), _) => {
                return Err(field("speed_m_s".into())
                    .invalid("give either speed_m_s or every waypoint's t_s, not both"));
            }
            (None, _) => {
                return Err(field("waypoints".into())
                    .invalid("give every waypoint a t_s, or give speed_m_s"));
            }
        };
        let mut poses: Vec<[f64; 6]> = Vec::with_capacity(wp.len());
        for (i, w) in wp.iter().enumerate() {
            let att = w.attitude_rad.unwrap_or([0.0; 3]);
            if self.heading == Heading::AlongPath && w.attitude_rad.is_some_and(|a| a[2] != 0.0) {
                return Err(field(format!("waypoints[{i}].attitude_rad")).invalid(
                    "ψ must be 0 (or attitude_rad absent) with heading = \"along_path\"",
                ));
            }
            let p = w.position_m;
            poses.push([p[0], p[1], p[2], att[0], att[1], att[2]]);
        }
        if self.heading == Heading::AlongPath {
            along_path_heading(&times, &mut poses);
        }
        let knots = Knots::new(&times, &poses)
            .map_err(|e| field("waypoints".into()).invalid(e.to_string()))?;
        self.knots = Some(Arc::new(knots));
        Ok(())
    }

    /// The interpolant, once built.
    pub fn knots(&self) -> Option<&Knots> {
        self.knots.as_deref()
    }
}

/// Sets ψ of every pose to the direction of horizontal travel there
/// ([`Heading::AlongPath`]), unwrapped along the path.
fn along_path_heading(t: &[f64], poses: &mut [[f64; 6]]) {
    let (v, _) = knot_rates(t, poses);
    let n = poses.len();
    let chord = |i: usize| {
        let (dx, dy) = (poses[i + 1][0] - poses[i][0], poses[i + 1][1] - poses[i][1]);
        (dx != 0.0 || dy != 0.0).then(|| dy.atan2(dx))
    };
    let mut psi: Vec<Option<f64>> = (0..n)
        .map(|i| {
            if i > 0 && i + 1 < n && (v[i][0] != 0.0 || v[i][1] != 0.0) {
                Some(v[i][1].atan2(v[i][0]))
            } else {
                chord(i.min(n - 2)).or_else(|| i.checked_sub(1).and_then(chord))
            }
        })
        .collect();
    // Vertical legs keep the heading before them (0 before any).
    let mut last = 0.0_f64;
    for (i, p) in psi.iter_mut().enumerate() {
        let raw = p.unwrap_or(last);
        let unwrapped = if i == 0 {
            raw
        } else {
            raw + core::f64::consts::TAU * ((last - raw) / core::f64::consts::TAU).round()
        };
        *p = Some(unwrapped);
        last = unwrapped;
        poses[i][5] = unwrapped;
    }
}

/// The columns of a trajectory CSV file, in any order.
pub const CSV_COLUMNS: [&str; 7] = ["t", "x", "y", "z", "phi", "theta", "psi"];

/// `kind = "csv"`: a table of poses (`t, x, y, z, phi, theta, psi`: s, m,
/// rad, NED; time strictly increasing) joined by the interpolant of the
/// module docs. `file` is relative to the scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CsvPath {
    /// The CSV file, relative to the scenario file.
    pub file: String,
    /// Hold the table's end poses where the run goes beyond its rows: its
    /// first pose before its first row, its last after its last (both at
    /// rest), and list the spans held in `summary.json`
    /// (`trajectory_held_outside`). Default false: a table must cover the
    /// run's time range, [0, duration_s] (in a chain, its segment's slot
    /// on the segment's clock, the blend after it included), or the
    /// scenario is refused.
    #[serde(default)]
    pub hold_outside: bool,
    #[serde(skip)]
    knots: Option<Arc<Knots>>,
}

impl CsvPath {
    /// Reads the file (relative to `base_dir`) and builds the interpolant.
    /// Errors name the CSV file and the row or column.
    pub fn load(&mut self, base_dir: &Path, files: &hmauv_model::Files) -> Result<(), InputError> {
        let path = base_dir.join(&self.file);
        let (text, name) = files.read_text(&path)?;
        self.knots = Some(Arc::new(parse_path_csv(&text, &name)?));
        Ok(())
    }

    /// The interpolant, once loaded.
    pub fn knots(&self) -> Option<&Knots> {
        self.knots.as_deref()
    }
}

/// A CSV reader's error at one line, named once: the `csv` crate's own
/// message repeats its position (and counts records, not lines).
fn csv_record_error(file: &str, e: &csv::Error) -> InputError {
    let line = e.position().map_or(0, csv::Position::line);
    let field = Field::new(file, format!("line {line}"));
    match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => field.invalid(format!(
            "has {len} field{}, the header {expected_len}{}",
            if *len == 1 { "" } else { "s" },
            if *len == 1 {
                " (a blank or whitespace-only line?)"
            } else {
                ""
            }
        )),
        _ => field.invalid(e.to_string()),
    }
}

/// The interpolant of a trajectory CSV text; `file` names it in errors.
pub fn parse_path_csv(text: &str, file: &str) -> Result<Knots, InputError> {
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rd
        .headers()
        .map_err(|e| Field::new(file, "header").invalid(e.to_string()))?
        .clone();
    for h in &header {
        Field::new(file, "header").require(CSV_COLUMNS.contains(&h), || {
            format!(
                "unknown column {h:?} (the columns are {})",
                CSV_COLUMNS.join(", ")
            )
        })?;
    }
    let mut index = [0usize; 7];
    for (k, c) in CSV_COLUMNS.iter().enumerate() {
        let found: Vec<usize> = header
            .iter()
            .enumerate()
            .filter(|(_, h)| h == c)
            .map(|(i, _)| i)
            .collect();
        Field::new(file, "header").require(found.len() == 1, || {
            if found.is_empty() {
                format!(
                    "missing column {c:?} (the columns are {})",
                    CSV_COLUMNS.join(", ")
                )
            } else {
                format!("column {c:?} appears {} times", found.len())
            }
        })?;
        index[k] = found[0];
    }
    let mut t = Vec::new();
    let mut poses = Vec::new();
    let cap = max_table_rows();
    for rec in rd.records() {
        // Line numbers as an editor shows them (the header is line 1),
        // from the reader's own count: blank lines count too.
        let rec = rec.map_err(|e| csv_record_error(file, &e))?;
        let line = rec.position().map_or(0, csv::Position::line);
        // Before the row is kept: memory grows with the rows, not the bytes.
        Field::new(file, format!("line {line}")).require(t.len() < cap, || {
            format!("more than {cap} rows, the table cap (set {MAX_TABLE_ROWS_VAR} to raise it)")
        })?;
        let mut v = [0.0; 7];
        for (k, c) in CSV_COLUMNS.iter().enumerate() {
            let cell = rec.get(index[k]).unwrap_or("");
            let f = Field::new(file, format!("line {line}, column {c}"));
            v[k] = cell
                .parse::<f64>()
                .map_err(|_| f.invalid(format!("{cell:?} is not a number")))?;
            f.finite(v[k])?;
        }
        if let Some(&prev) = t.last() {
            Field::new(file, format!("line {line}, column t")).require(v[0] > prev, || {
                format!("time must increase strictly: {} s after {prev} s", v[0])
            })?;
        }
        t.push(v[0]);
        poses.push([v[1], v[2], v[3], v[4], v[5], v[6]]);
    }
    Knots::new(&t, &poses).map_err(|e| Field::new(file, "rows").invalid(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hermite coefficients reproduce the six end conditions (a hand
    /// check of the formula: p, p′/h, p″/h² at s = 0 and 1).
    #[test]
    fn val_quintic_matches_end_conditions() {
        let (h, p, v, a) = (2.0, [1.0, -3.0], [0.5, 2.0], [-1.0, 4.0]);
        let c = quintic_coefficients(h, p, v, a);
        let at1 = |k: usize| -> f64 {
            (k..6)
                .map(|i| c[i] * (0..k).map(|m| (i - m) as f64).product::<f64>())
                .sum()
        };
        approx::assert_relative_eq!(c[0], p[0]);
        approx::assert_relative_eq!(c[1] / h, v[0]);
        approx::assert_relative_eq!(2.0 * c[2] / (h * h), a[0]);
        approx::assert_relative_eq!(at1(0), p[1], epsilon = 1e-12);
        approx::assert_relative_eq!(at1(1) / h, v[1], epsilon = 1e-12);
        approx::assert_relative_eq!(at1(2) / (h * h), a[1], epsilon = 1e-12);
    }

    /// The samples of the short segments hit every DOF's peak |η̈_d| on
    /// each segment: against a dense scan (10 001 points a segment, which
    /// cannot exceed the true peak) of an irregular table (uneven spacing,
    /// every DOF moving, knot rates of both signs), the largest |η̈_j|
    /// sampled is at least the scan's, to 1e-9 relative (the root's
    /// rounding); and there are at most 15 samples a segment. It catches
    /// samples at the knots and midpoint only (the interior extremes of a
    /// general segment are off the midpoint) and a wrong jerk polynomial.
    #[test]
    fn val_short_segment_samples_hit_each_dofs_peak_acceleration() {
        let n = 40;
        let t: Vec<f64> = (0..n)
            .map(|i| 1e-3 * (i as f64 + 0.4 * (i as f64 * 1.7).sin()))
            .collect();
        let p: Vec<[f64; 6]> = (0..n)
            .map(|i| core::array::from_fn(|j| ((i * (j + 2)) as f64 * 0.9).sin() * (j + 1) as f64))
            .collect();
        let knots = Knots::new(&t, &p).unwrap();
        let mut samples = Vec::new();
        knots.short_segment_samples(t[0], t[n - 1], 1.0, &mut |x| samples.push(x));
        assert!(samples.len() <= 15 * (n - 1), "{} samples", samples.len());
        for w in t.windows(2) {
            let inside = |x: &f64| (w[0]..=w[1]).contains(x);
            let peak = |ts: &mut dyn Iterator<Item = f64>, j: usize| {
                ts.map(|x| knots.reference(x).eta_d_ddot.0[j].abs())
                    .fold(0.0, f64::max)
            };
            for j in 0..6 {
                // Inside the segment, its ends excluded: at a knot the
                // reference is the next segment's.
                let mut dense = (1..10_000).map(|k| w[0] + (w[1] - w[0]) * f64::from(k) / 1e4);
                let scan = peak(&mut dense, j);
                let mut ours = samples.iter().copied().filter(inside);
                let sampled = peak(&mut ours, j);
                assert!(
                    sampled >= scan * (1.0 - 1e-9),
                    "DOF {j} on [{}, {}]: sampled {sampled}, scan {scan}",
                    w[0],
                    w[1]
                );
            }
        }
    }

    /// Poses too far apart for their interval are refused, not returned as
    /// ∞ or NaN: ±1e308 a second apart (the chord slope overflows) and a
    /// metre in 1e-200 s (h² underflows to 0, so η̈ = x/0).
    #[test]
    fn val_overflowing_segments_are_refused() {
        let at = |x: f64| [x, 0.0, 0.0, 0.0, 0.0, 0.0];
        for (t, p) in [
            ([0.0, 1.0], [at(-1e308), at(1e308)]),
            ([0.0, 1e-200], [at(0.0), at(1.0)]),
        ] {
            let e = Knots::new(&t, &p).unwrap_err();
            assert!(matches!(e, KnotError::Overflow { index: 1, .. }), "{e}");
            assert!(e.to_string().contains("would overflow"), "{e}");
        }
        // A leg of 12 m in 12 ns is finite, if absurd.
        let k = Knots::new(&[0.0, 1.2e-8], &[at(0.0), at(12.0)]).unwrap();
        let r = k.reference(0.6e-8);
        assert!(
            r.eta_d_ddot
                .0
                .iter()
                .chain(&r.eta_d_dot.0)
                .all(|x| x.is_finite())
        );
    }
}
