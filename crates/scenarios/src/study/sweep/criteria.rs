//! What a sweep's run must meet to pass: the paper's claim 3 (rotational
//! NRMSE(range) below `claim_threshold`) by default, or criteria of the
//! user's choosing on the run's metrics, combined with all or any.
//!
//! ```toml
//! [sweep]
//! combine = "all"                       # or "any"
//!
//! [[criteria]]
//! name = "rotational"
//! metric = "rotational_nrmse_range_max"
//! below = 0.05
//!
//! [[criteria]]
//! name = "translational_5mm"
//! metric = "translational_rms_max_m"
//! below = 0.005
//! ```
//!
//! A criterion holds when its metric is below its bound; a NaN metric (not
//! measured: a cross-track error without motion, a run that never settled)
//! does not hold, and a run that lost control holds none
//! ([`RunOutcome::judge_run`]).

use hmauv_model::{Field, InputError};
use serde::{Deserialize, Serialize};

use crate::sim::outcome::RunOutcome;
use crate::sim::record::RunResult;

/// A run's metric a criterion bounds, all after the transient but the
/// settling time (`Metrics` and `TorpedoMetrics` document each).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CriterionMetric {
    /// The largest NRMSE(range) of φ, θ, ψ (the paper's claim 3).
    RotationalNrmseRangeMax,
    /// The largest RMS of x, y, z, m.
    TranslationalRmsMaxM,
    /// The RMS of the position error ‖p_d − p‖, m.
    PositionErrorRmsM,
    /// The largest position error ‖p_d − p‖, m.
    PositionErrorMaxM,
    /// The RMS of the attitude error angle, rad.
    AttitudeAngleRmsRad,
    /// The largest attitude error angle, rad.
    AttitudeAngleMaxRad,
    /// The settling time, s (of the whole run).
    SettlingTimeS,
    /// The RMS of the cross-track error, m (NaN without motion).
    CrossTrackRmsM,
    /// The largest cross-track error, m (NaN without motion).
    CrossTrackMaxM,
    /// A finned vehicle's largest depth error after the transient, m
    /// (summary.json's `torpedo`; NaN for thrusters).
    DepthErrorMaxM,
    /// A finned vehicle's RMS heading error after the transient, rad.
    HeadingErrorRmsRad,
    /// Along legs (ILOS): the RMS cross-track error after the transient, m
    /// (NaN without legs).
    PathCrossTrackRmsM,
    /// Along legs: the largest of the legs' settled cross-track errors
    /// (each leg's third quarter), m; NaN when a leg was not flown.
    PathSettledCrossTrackMaxM,
}

impl CriterionMetric {
    /// The metrics of a finned vehicle's autopilot (summary.json's
    /// `torpedo`), NaN for a vehicle with thrusters.
    pub const TORPEDO: [CriterionMetric; 4] = [
        CriterionMetric::DepthErrorMaxM,
        CriterionMetric::HeadingErrorRmsRad,
        CriterionMetric::PathCrossTrackRmsM,
        CriterionMetric::PathSettledCrossTrackMaxM,
    ];

    /// Every metric of every run, in the order of the docs (the
    /// [`CriterionMetric::TORPEDO`] ones follow).
    pub const ALL: [CriterionMetric; 9] = [
        CriterionMetric::RotationalNrmseRangeMax,
        CriterionMetric::TranslationalRmsMaxM,
        CriterionMetric::PositionErrorRmsM,
        CriterionMetric::PositionErrorMaxM,
        CriterionMetric::AttitudeAngleRmsRad,
        CriterionMetric::AttitudeAngleMaxRad,
        CriterionMetric::SettlingTimeS,
        CriterionMetric::CrossTrackRmsM,
        CriterionMetric::CrossTrackMaxM,
    ];

    /// Where a run's `summary.json` holds the metric (a JSON pointer).
    pub fn summary_pointer(self) -> &'static str {
        match self {
            CriterionMetric::RotationalNrmseRangeMax => "/rotational_nrmse_range_max",
            CriterionMetric::TranslationalRmsMaxM => "/translational_rms_max_m",
            CriterionMetric::PositionErrorRmsM => "/metrics/position_error_after_transient/rms",
            CriterionMetric::PositionErrorMaxM => "/metrics/position_error_after_transient/max_abs",
            CriterionMetric::AttitudeAngleRmsRad => "/metrics/attitude_angle_after_transient/rms",
            CriterionMetric::AttitudeAngleMaxRad => {
                "/metrics/attitude_angle_after_transient/max_abs"
            }
            CriterionMetric::SettlingTimeS => "/metrics/settling_time_s",
            CriterionMetric::CrossTrackRmsM => "/metrics/cross_track_after_transient/rms",
            CriterionMetric::CrossTrackMaxM => "/metrics/cross_track_after_transient/max_abs",
            CriterionMetric::DepthErrorMaxM => "/torpedo/depth_error_max_m",
            CriterionMetric::HeadingErrorRmsRad => "/torpedo/heading_error_rms_rad",
            CriterionMetric::PathCrossTrackRmsM => "/torpedo/path/cross_track_rms_m",
            CriterionMetric::PathSettledCrossTrackMaxM => "/torpedo/path/settled_cross_track_max_m",
        }
    }

    /// The metric's value in a run's result.
    pub fn value(self, r: &RunResult) -> f64 {
        let m = &r.metrics;
        let torpedo = r.torpedo.as_ref();
        let path = torpedo.and_then(|t| t.path.as_ref());
        match self {
            CriterionMetric::RotationalNrmseRangeMax => m.rotational_nrmse_range_max(),
            CriterionMetric::TranslationalRmsMaxM => m.translational_rms_max_m(),
            CriterionMetric::PositionErrorRmsM => m.position_error_after_transient.rms,
            CriterionMetric::PositionErrorMaxM => m.position_error_after_transient.max_abs,
            CriterionMetric::AttitudeAngleRmsRad => m.attitude_angle_after_transient.rms,
            CriterionMetric::AttitudeAngleMaxRad => m.attitude_angle_after_transient.max_abs,
            CriterionMetric::SettlingTimeS => m.settling_time_s,
            CriterionMetric::CrossTrackRmsM => m.cross_track_after_transient.rms,
            CriterionMetric::CrossTrackMaxM => m.cross_track_after_transient.max_abs,
            CriterionMetric::DepthErrorMaxM => torpedo.map_or(f64::NAN, |t| t.depth_error_max_m),
            CriterionMetric::HeadingErrorRmsRad => {
                torpedo.map_or(f64::NAN, |t| t.heading_error_rms_rad)
            }
            CriterionMetric::PathCrossTrackRmsM => path.map_or(f64::NAN, |p| p.cross_track_rms_m),
            CriterionMetric::PathSettledCrossTrackMaxM => {
                path.map_or(f64::NAN, |p| p.settled_cross_track_max_m)
            }
        }
    }

    /// The file's spelling.
    pub fn name(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default()
    }
}

/// One `[[criteria]]` entry: a run meets it when `metric` < `below`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Criterion {
    /// Its name: lowercase letters, digits and `_`, unique in the file; the
    /// runs CSV has its value as `value_NAME` and its verdict as
    /// `pass_NAME`.
    pub name: String,
    /// The metric it bounds.
    pub metric: CriterionMetric,
    /// The bound, in the metric's unit: the criterion holds below it.
    pub below: f64,
}

/// How a run's criteria combine into its pass.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// Every criterion holds.
    #[default]
    All,
    /// At least one holds.
    Any,
}

/// How a sweep judges its runs: the claim's threshold, and the criteria
/// that replace the claim when there are any.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Judge {
    /// The claim's threshold (the pass without criteria).
    pub claim_threshold: f64,
    /// The criteria (none: the claim).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub criteria: Vec<Criterion>,
    /// How they combine.
    #[serde(default, skip_serializing_if = "is_all")]
    pub combine: Combine,
}

fn is_all(c: &Combine) -> bool {
    *c == Combine::All
}

/// The most criteria a sweep file may name (each is two CSV columns).
pub const MAX_CRITERIA: usize = 32;

impl Judge {
    /// The paper's claim 3 alone, at `threshold`.
    pub fn claim(threshold: f64) -> Self {
        Self {
            claim_threshold: threshold,
            criteria: Vec::new(),
            combine: Combine::All,
        }
    }

    /// The criteria's values in a run's result, in file order.
    pub fn values(&self, r: &RunResult) -> Vec<f64> {
        self.criteria.iter().map(|c| c.metric.value(r)).collect()
    }

    /// Whether criterion `k` holds at `value` (NaN does not; a lost run
    /// holds none).
    pub fn holds(&self, k: usize, value: f64, lost: Option<&str>) -> bool {
        let below = self.criteria[k].below;
        RunOutcome::judge_run(Ok(value), lost, |v| v < below).holds()
    }

    /// The run's outcome: by the claim (its rotational maximum `rot`)
    /// without criteria, else by the criteria's `values` combined. A run
    /// that lost control is that outcome; a NaN is not measured.
    pub fn outcome(&self, rot: f64, values: &[f64], lost: Option<&str>) -> RunOutcome {
        if self.criteria.is_empty() {
            let t = self.claim_threshold;
            return RunOutcome::judge_run(Ok(rot), lost, |v| v < t);
        }
        if let Some(why) = lost {
            return RunOutcome::LostControl(why.to_owned());
        }
        let mut each = values
            .iter()
            .enumerate()
            .map(|(k, &v)| self.holds(k, v, None));
        let passes = match self.combine {
            Combine::All => each.all(|h| h),
            Combine::Any => each.any(|h| h),
        };
        if passes {
            RunOutcome::Holds
        } else {
            RunOutcome::Fails
        }
    }

    /// What a pass means, for the terminal: `rotational NRMSE < 0.05`, or
    /// `all of: rotational (rotational_nrmse_range_max < 0.05), …`.
    pub fn describe(&self) -> String {
        if self.criteria.is_empty() {
            return format!("rotational NRMSE < {}", self.claim_threshold);
        }
        let each: Vec<String> = self
            .criteria
            .iter()
            .map(|c| format!("{} ({} < {})", c.name, c.metric.name(), c.below))
            .collect();
        let how = match self.combine {
            Combine::All => "all of",
            Combine::Any => "any of",
        };
        format!("{how}: {}", each.join(", "))
    }

    /// The checks of a sweep file's `[[criteria]]`: names that make CSV
    /// columns, unique; finite bounds.
    pub(crate) fn validate(&self, file: &str) -> Result<(), InputError> {
        Field::new(file, "sweep.combine").require(
            self.combine == Combine::All || !self.criteria.is_empty(),
            || "combines [[criteria]], and the file has none (a run passes by the claim)".into(),
        )?;
        Field::new(file, "criteria").require(self.criteria.len() <= MAX_CRITERIA, || {
            format!(
                "at most {MAX_CRITERIA} criteria, got {}",
                self.criteria.len()
            )
        })?;
        for (i, c) in self.criteria.iter().enumerate() {
            let field = |key: &str| Field::new(file, format!("criteria[{i}].{key}"));
            field("name").require(
                !c.name.is_empty()
                    && c.name.len() <= 64
                    && c.name
                        .chars()
                        .all(|ch| ch.is_ascii_lowercase() || ch.is_ascii_digit() || ch == '_'),
                || {
                    let shown: String = c.name.chars().take(64).collect();
                    let cut = if c.name.chars().count() > 64 { "…" } else { "" };
                    format!(
                        "`{shown}{cut}`: 1 to 64 lowercase letters, digits and `_` (it names CSV columns)"
                    )
                },
            )?;
            field("name").require(!self.criteria[..i].iter().any(|o| o.name == c.name), || {
                format!("`{}` is named twice", c.name)
            })?;
            field("below").require(c.below.is_finite(), || {
                format!("must be finite, got {}", c.below)
            })?;
        }
        Ok(())
    }

    /// The CSV columns of the criteria, after the metric columns:
    /// `value_NAME`, `pass_NAME` for each.
    pub fn columns(&self) -> Vec<String> {
        self.criteria
            .iter()
            .flat_map(|c| [format!("value_{}", c.name), format!("pass_{}", c.name)])
            .collect()
    }
}
