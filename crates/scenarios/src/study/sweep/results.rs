//! What a sweep's runs become: the runs CSV ([`csv_header`], [`rows_csv`];
//! floats in their shortest round-trip form) and the summary
//! ([`SweepSummary`]: the claim's pass rate with its 95 % Wilson interval,
//! percentiles of the claim metrics), and the check that a CSV row is one
//! the sweep could have written ([`check_record`]), by which a merge and a
//! resumed sweep take rows back.

use hmauv_model::Dof;
use serde::{Deserialize, Serialize};

use super::{Judge, Parameter, SweepRow};
use crate::sim::metrics::max_over;
use crate::sim::outcome::RunOutcome;
use crate::study::stats::{Z95, wilson_interval};

/// The format of a sweep's `runs.csv` (its last column, `format_version`)
/// and `summary.json` (its `format_version`), shards' included. Format 2
/// added the version itself and, in a shard's summary, the build and the
/// content hash of its CSV; format 3 the status `lost` (a run the
/// loss-of-control monitor flagged) and the summary's four outcomes. Files
/// of another format are refused by a merge and a resume, never read as
/// this one.
pub const SWEEP_FORMAT_VERSION: u32 = 3;

/// Metric columns of a row, after the parameters: six RMS, six
/// NRMSE(range), the two maxima, the attitude RMS and `pass`; with
/// criteria, two more per criterion before `pass` ([`Judge::columns`]).
const METRIC_COLUMNS: usize = 16;

/// The metric columns of a sweep judged by `judge`.
fn metric_columns(judge: &Judge) -> usize {
    METRIC_COLUMNS + 2 * judge.criteria.len()
}

fn fmt(x: f64) -> String {
    // Shortest round-trip form: deterministic and lossless.
    format!("{x:?}")
}

/// The CSV header of a sweep whose columns are `params`
/// ([`Parameter::columns`]), judged by `judge` (its criteria's columns).
pub fn csv_header(params: &[Parameter], judge: &Judge) -> Vec<String> {
    let mut h: Vec<String> = vec!["run".into(), "status".into(), "error".into()];
    h.extend(params.iter().map(|p| p.name()));
    for d in Dof::ALL {
        h.push(format!("rms_{d}"));
    }
    for d in Dof::ALL {
        h.push(format!("nrmse_range_{d}"));
    }
    h.push("rotational_nrmse_range_max".into());
    h.push("translational_rms_max_m".into());
    h.push("attitude_angle_rms_rad".into());
    h.extend(judge.columns());
    h.push("pass".into());
    h.push("format_version".into());
    h
}

/// What a completed run's metric columns are computed from.
struct Measured<'a> {
    rms: [f64; 6],
    nrmse: [f64; 6],
    attitude_rms: f64,
    /// The criteria's values, in the judge's order.
    criteria: &'a [f64],
    /// The loss-of-control monitor's line.
    lost: Option<&'a str>,
}

/// A completed run's metric columns: the RMS and NRMSE(range) of each DOF
/// after the transient (η order), the largest rotational NRMSE(range) and
/// translational RMS ([`max_over`]: NaN when a DOF is), the attitude-angle
/// RMS, each criterion's value and verdict, and whether the run passes
/// ([`Judge::outcome`]: by the claim, or by the criteria combined; never
/// when control was lost). The sweep writes its rows with it and
/// [`check_record`] re-derives rows with it, so both agree by construction.
fn metric_fields(m: &Measured<'_>, judge: &Judge) -> Vec<String> {
    let rot = max_over(Dof::ROTATIONAL.map(|d| m.nrmse[d.index()]));
    let trans = max_over(Dof::TRANSLATIONAL.map(|d| m.rms[d.index()]));
    let mut rec: Vec<String> = m.rms.iter().chain(&m.nrmse).map(|&x| fmt(x)).collect();
    rec.push(fmt(rot));
    rec.push(fmt(trans));
    rec.push(fmt(m.attitude_rms));
    for (k, &v) in m.criteria.iter().enumerate() {
        rec.push(fmt(v));
        rec.push(judge.holds(k, v, m.lost).to_string());
    }
    let passes = judge.outcome(rot, m.criteria, m.lost).holds();
    rec.push(passes.to_string());
    rec
}

/// The fields a failed run leaves in the metric columns: none measured,
/// no criterion met, not passing (`RunOutcome`).
fn failed_fields(judge: &Judge) -> Vec<String> {
    let mut rec = vec![String::new(); METRIC_COLUMNS - 1];
    for _ in &judge.criteria {
        rec.push(String::new());
        rec.push("false".into());
    }
    rec.push("false".into());
    rec
}

/// CSV text for rows with a column per parameter of `params`
/// ([`super::Sweep::columns`]); with `header` the header line first.
/// Concatenating the shard outputs (header only in shard 0) gives the
/// whole sweep's CSV.
pub fn rows_csv(rows: &[SweepRow], params: &[Parameter], judge: &Judge, header: bool) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    if header {
        w.write_record(csv_header(params, judge))
            .expect("in-memory");
    }
    for r in rows {
        let d = &r.draw;
        let mut rec: Vec<String> = vec![d.run.to_string()];
        let lost = r
            .outcome
            .as_ref()
            .ok()
            .and_then(|res| res.loss_of_control.as_ref())
            .map(crate::LossOfControl::line);
        match (&r.outcome, &lost) {
            (Ok(_), None) => {
                rec.push("ok".into());
                rec.push(String::new());
            }
            (Ok(_), Some(line)) => {
                rec.push("lost".into());
                rec.push(line.clone());
            }
            (Err(e), _) => {
                rec.push("failed".into());
                rec.push(e.to_string());
            }
        }
        rec.extend(params.iter().map(|q| fmt(q.value(d))));
        match &r.outcome {
            Ok(res) => {
                let w = &res.metrics.after_transient;
                let values = judge.values(res);
                let m = Measured {
                    rms: Dof::ALL.map(|d| w[d].rms),
                    nrmse: Dof::ALL.map(|d| w[d].nrmse_range),
                    attitude_rms: res.metrics.attitude_angle_after_transient.rms,
                    criteria: &values,
                    lost: lost.as_deref(),
                };
                rec.extend(metric_fields(&m, judge));
            }
            Err(_) => rec.extend(failed_fields(judge)),
        }
        rec.push(SWEEP_FORMAT_VERSION.to_string());
        w.write_record(&rec).expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}

/// Why a runs-CSV record is not one the sweep could have written: the
/// column (`None` for the record as a whole) and what is wrong there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowFault {
    /// The column's name in the header.
    pub column: Option<String>,
    /// What is wrong with it.
    pub why: String,
}

impl std::fmt::Display for RowFault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.column {
            Some(c) => write!(f, "column `{c}`: {}", self.why),
            None => f.write_str(&self.why),
        }
    }
}

/// Checks that `record` is a row [`rows_csv`] could have written under
/// `header` (the sweep's runs-CSV header) judged by `judge`, and gives its
/// tally. The derived columns (the two maxima and `pass`) must
/// be what the row's own metrics give (by the writer's own
/// formula), every number must be in the writer's shortest round-trip
/// form, the parameters finite, and the measured metrics (RMS,
/// NRMSE(range), attitude) either all finite and non-negative or all NaN
/// (a window without samples: the sweep's "not measured"), each criterion's
/// value finite and non-negative or NaN (a criterion's metric may be
/// unmeasured alone: a cross-track error without motion); a failed run has
/// its reason and no metrics. The run index is the caller's to check.
pub fn check_record(
    record: &csv::StringRecord,
    header: &[String],
    judge: &Judge,
) -> Result<RunTally, RowFault> {
    let whole = |why: String| RowFault { column: None, why };
    if record.len() != header.len() {
        return Err(whole(format!(
            "{} fields, the header has {}",
            record.len(),
            header.len()
        )));
    }
    let Some(params) = header.len().checked_sub(4 + metric_columns(judge)) else {
        return Err(whole(format!("a header of {} columns", header.len())));
    };
    let fault = |i: usize, why: String| RowFault {
        column: Some(header[i].clone()),
        why,
    };
    let number = |i: usize| {
        record[i]
            .parse::<f64>()
            .map_err(|_| fault(i, format!("`{}` is not a number", &record[i])))
    };
    let version = header.len() - 1;
    if record[version] != *SWEEP_FORMAT_VERSION.to_string() {
        return Err(fault(
            version,
            format!(
                "`{}`, not this format ({SWEEP_FORMAT_VERSION})",
                &record[version]
            ),
        ));
    }
    for i in 3..3 + params {
        let v = number(i)?;
        if !v.is_finite() || fmt(v) != record[i] {
            return Err(fault(
                i,
                format!(
                    "`{}` is not a finite value as the sweep writes it",
                    &record[i]
                ),
            ));
        }
    }
    let m0 = 3 + params;
    let expected = match &record[1] {
        status @ ("ok" | "lost") => {
            let lost = status == "lost";
            if !lost && !record[2].is_empty() {
                return Err(fault(2, "a completed run with an error message".into()));
            }
            if lost && record[2].is_empty() {
                return Err(fault(
                    2,
                    "a run that lost control without the monitor's line".into(),
                ));
            }
            let mut measured = [0.0; 13];
            let columns = (m0..m0 + 12).chain([m0 + 14]);
            for (slot, i) in measured.iter_mut().zip(columns.clone()) {
                *slot = number(i)?;
                if slot.is_infinite() || *slot < 0.0 {
                    return Err(fault(
                        i,
                        format!("`{}`: a metric is finite and not negative", &record[i]),
                    ));
                }
            }
            let nan = measured.iter().filter(|v| v.is_nan()).count();
            if nan != 0 && nan != measured.len() {
                let i = columns
                    .zip(measured)
                    .find_map(|(i, v)| v.is_nan().then_some(i))
                    .expect("a NaN");
                return Err(fault(
                    i,
                    "NaN (not measured) while the run's other metrics are measured".into(),
                ));
            }
            let mut values = Vec::with_capacity(judge.criteria.len());
            for k in 0..judge.criteria.len() {
                let i = m0 + 15 + 2 * k;
                let v = number(i)?;
                if v.is_infinite() || v < 0.0 {
                    return Err(fault(
                        i,
                        format!("`{}`: a metric is finite and not negative", &record[i]),
                    ));
                }
                values.push(v);
            }
            metric_fields(
                &Measured {
                    rms: std::array::from_fn(|k| measured[k]),
                    nrmse: std::array::from_fn(|k| measured[6 + k]),
                    attitude_rms: measured[12],
                    criteria: &values,
                    lost: lost.then_some(&record[2]),
                },
                judge,
            )
        }
        "failed" => {
            if record[2].is_empty() {
                return Err(fault(2, "a failed run without its reason".into()));
            }
            failed_fields(judge)
        }
        other => {
            return Err(fault(
                1,
                format!("status `{other}`, expected `ok`, `lost` or `failed`"),
            ));
        }
    };
    for (k, want) in expected.iter().enumerate() {
        let i = m0 + k;
        if record[i] != **want {
            return Err(fault(
                i,
                format!("`{}` where the row's own values give `{want}`", &record[i]),
            ));
        }
    }
    let criteria: Vec<&str> = (0..judge.criteria.len())
        .map(|k| &record[m0 + 15 + 2 * k])
        .collect();
    RunTally::from_fields(
        &record[1],
        &record[2],
        &record[m0 + 12],
        &record[m0 + 13],
        &criteria,
    )
    .map_err(whole)
}

/// Sweep summary: pass rate of the claim and percentiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// [`SWEEP_FORMAT_VERSION`].
    pub format_version: u32,
    /// Sweep name.
    pub name: String,
    /// Runs in this summary.
    pub runs: usize,
    /// Runs that completed.
    pub completed: usize,
    /// Runs that failed (stopped before the end: aborted), with their
    /// reasons (run index, message).
    pub failures: Vec<(usize, String)>,
    /// Runs that ran to the end but lost control (the loss-of-control
    /// monitor), with its line (run index, line).
    pub loss_of_control: Vec<(usize, String)>,
    /// The threshold of the claim.
    pub claim_threshold: f64,
    /// Runs (of all, failures count as fails) with rotational NRMSE(range)
    /// below the threshold.
    pub passes: usize,
    /// passes / runs (NaN without runs).
    pub pass_rate: f64,
    /// The 95 % Wilson score interval of the pass rate
    /// ([`crate::study::stats::wilson_interval`]); `null` without runs.
    pub pass_rate_ci95: Option<[f64; 2]>,
    /// Every run's outcome, one of four: pass (the claim holds), fail (it
    /// does not), loss of control, aborted; each with its share and 95 %
    /// Wilson interval.
    pub outcomes: Outcomes,
    /// Percentiles 5, 50, 95 and the max of the rotational NRMSE(range)
    /// of the runs that completed (lost control or not).
    pub rotational_nrmse_percentiles: [f64; 4],
    /// Percentiles 5, 50, 95 and the max of the translational RMS, m.
    pub translational_rms_percentiles_m: [f64; 4],
    /// The sweep's `[[criteria]]`, each with the runs that met it (its
    /// share and Wilson interval); absent without criteria, when a run
    /// passes by the claim. With them, `passes`, `pass_rate` and
    /// `outcomes.pass` are the runs that met them combined by `combine`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub criteria: Vec<CriterionShare>,
    /// How the criteria combine; absent without criteria.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub combine: Option<super::Combine>,
    /// What the command line changed in the base scenario (`--vehicle`,
    /// `--set`, as typed); absent when nothing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub overrides: Option<String>,
}

/// One criterion of a sweep and the runs that met it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriterionShare {
    /// The criterion.
    #[serde(flatten)]
    pub criterion: super::Criterion,
    /// The runs that met it (of all: a failed or lost run meets none).
    pub pass: Share,
    /// Percentiles 5, 50, 95 and the max of its metric over the runs that
    /// completed and measured it (NaN values left out).
    pub percentiles: [f64; 4],
}

/// The four outcomes of a sweep's runs ([`SweepSummary::outcomes`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Outcomes {
    /// The claim holds.
    pub pass: Share,
    /// The claim does not hold (or the run's metric is NaN: a window
    /// without samples, neither passing nor stopped).
    pub fail: Share,
    /// The run lost control.
    pub loss_of_control: Share,
    /// The run stopped before its end.
    pub aborted: Share,
}

/// A count of runs out of a sweep's, with its share and 95 % Wilson
/// interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Share {
    /// Runs.
    pub count: usize,
    /// count / runs (NaN without runs).
    pub rate: f64,
    /// The 95 % Wilson interval of the rate; `null` without runs.
    pub ci95: Option<[f64; 2]>,
}

impl Share {
    fn of(count: usize, runs: usize) -> Self {
        Self {
            count,
            rate: if runs == 0 {
                f64::NAN
            } else {
                count as f64 / runs as f64
            },
            ci95: wilson_interval(count, runs, Z95),
        }
    }
}

/// Nearest-rank percentile of sorted data.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[k.min(sorted.len()) - 1]
}

/// One run as a summary counts it: completed with its two errors (and,
/// when the monitor flagged it, its line), or failed with the reason. The
/// sweep's rows and a merge's parsed CSV rows both reduce to this, so both
/// summarise through [`summarize_tallies`].
#[derive(Debug, Clone, PartialEq)]
pub enum RunTally {
    /// The run completed.
    Completed {
        /// The largest rotational NRMSE(range) after the transient.
        rotational_nrmse_range_max: f64,
        /// The largest translational RMS after the transient, m.
        translational_rms_max_m: f64,
        /// The loss-of-control monitor's line (`None`: it stayed quiet).
        lost: Option<String>,
        /// The criteria's values, in the judge's order (empty without
        /// criteria).
        criteria: Vec<f64>,
    },
    /// The run failed; the message is the one the CSV's `error` column holds.
    Failed(String),
}

impl RunTally {
    /// The tally of one sweep row judged by `judge`.
    pub fn of_row(row: &SweepRow, judge: &Judge) -> Self {
        match &row.outcome {
            Ok(res) => RunTally::Completed {
                rotational_nrmse_range_max: res.metrics.rotational_nrmse_range_max(),
                translational_rms_max_m: res.metrics.translational_rms_max_m(),
                lost: res.loss_of_control.as_ref().map(crate::LossOfControl::line),
                criteria: judge.values(res),
            },
            Err(e) => RunTally::Failed(e.to_string()),
        }
    }

    /// The tally of a runs CSV row from its `status`, `error`,
    /// `rotational_nrmse_range_max`, `translational_rms_max_m` and
    /// `value_NAME` fields (one per criterion), as [`rows_csv`] writes them;
    /// `Err` says which field is wrong.
    pub fn from_fields(
        status: &str,
        error: &str,
        rot: &str,
        trans: &str,
        criteria: &[&str],
    ) -> Result<Self, String> {
        let number = |name: &str, v: &str| {
            v.parse::<f64>()
                .map_err(|_| format!("{name} = `{v}` is not a number"))
        };
        match status {
            "ok" | "lost" => Ok(RunTally::Completed {
                rotational_nrmse_range_max: number("rotational_nrmse_range_max", rot)?,
                translational_rms_max_m: number("translational_rms_max_m", trans)?,
                lost: (status == "lost").then(|| error.to_owned()),
                criteria: criteria
                    .iter()
                    .map(|v| number("a criterion's value", v))
                    .collect::<Result<_, _>>()?,
            }),
            "failed" => Ok(RunTally::Failed(error.to_owned())),
            other => Err(format!(
                "status `{other}`, expected `ok`, `lost` or `failed`"
            )),
        }
    }

    /// The run's outcome by `judge` ([`Judge::outcome`]): the claim's
    /// rotational NRMSE(range) below its threshold, or the criteria
    /// combined; a run that lost control is that outcome; a failed run has
    /// not measured it.
    pub fn outcome(&self, judge: &Judge) -> RunOutcome {
        match self {
            RunTally::Completed {
                rotational_nrmse_range_max,
                lost,
                criteria,
                ..
            } => judge.outcome(*rotational_nrmse_range_max, criteria, lost.as_deref()),
            RunTally::Failed(message) => RunOutcome::NotMeasured(message.clone()),
        }
    }
}

/// Summarises rows.
pub fn summarize(name: &str, rows: &[SweepRow], judge: &Judge) -> SweepSummary {
    summarize_tallies(
        name,
        rows.iter()
            .map(|r| (r.draw.run, RunTally::of_row(r, judge))),
        judge,
    )
}

/// Summarises runs given as (run index, tally), in run order.
pub fn summarize_tallies(
    name: &str,
    tallies: impl IntoIterator<Item = (usize, RunTally)>,
    judge: &Judge,
) -> SweepSummary {
    let threshold = judge.claim_threshold;
    let mut criterion_passes = vec![0_usize; judge.criteria.len()];
    let mut criterion_values: Vec<Vec<f64>> = vec![Vec::new(); judge.criteria.len()];
    let mut rot = Vec::new();
    let mut tr = Vec::new();
    let mut failures = Vec::new();
    let mut lost_runs = Vec::new();
    let mut pass = 0;
    let mut fail = 0;
    let mut runs = 0;
    for (run, tally) in tallies {
        runs += 1;
        // A run that did not measure the claim (stopped, NaN, or lost
        // control) does not pass it (`RunOutcome`'s module docs).
        match tally.outcome(judge) {
            RunOutcome::Holds => pass += 1,
            RunOutcome::Fails => fail += 1,
            RunOutcome::LostControl(_) | RunOutcome::NotMeasured(_) => {}
        }
        match tally {
            RunTally::Completed {
                rotational_nrmse_range_max: v,
                translational_rms_max_m,
                lost,
                criteria,
            } => {
                for (k, &value) in criteria.iter().enumerate() {
                    if judge.holds(k, value, lost.as_deref()) {
                        criterion_passes[k] += 1;
                    }
                    if !value.is_nan() {
                        criterion_values[k].push(value);
                    }
                }
                rot.push(v);
                tr.push(translational_rms_max_m);
                if let Some(line) = lost {
                    lost_runs.push((run, line));
                }
            }
            RunTally::Failed(message) => failures.push((run, message)),
        }
    }
    // A completed run whose metric is NaN is neither pass nor fail: it
    // counts as a fail here (it did not pass, and it did not stop).
    let nan = runs - failures.len() - lost_runs.len() - pass - fail;
    fail += nan;
    rot.sort_by(f64::total_cmp);
    tr.sort_by(f64::total_cmp);
    let pct = |v: &[f64]| {
        [
            percentile(v, 5.0),
            percentile(v, 50.0),
            percentile(v, 95.0),
            percentile(v, 100.0),
        ]
    };
    let criteria = judge
        .criteria
        .iter()
        .zip(criterion_passes)
        .zip(criterion_values.iter_mut())
        .map(|((c, passes), values)| {
            values.sort_by(f64::total_cmp);
            CriterionShare {
                criterion: c.clone(),
                pass: Share::of(passes, runs),
                percentiles: pct(values),
            }
        })
        .collect();
    SweepSummary {
        criteria,
        combine: (!judge.criteria.is_empty()).then_some(judge.combine),
        overrides: None,
        format_version: SWEEP_FORMAT_VERSION,
        name: name.to_owned(),
        runs,
        completed: runs - failures.len(),
        outcomes: Outcomes {
            pass: Share::of(pass, runs),
            fail: Share::of(fail, runs),
            loss_of_control: Share::of(lost_runs.len(), runs),
            aborted: Share::of(failures.len(), runs),
        },
        failures,
        loss_of_control: lost_runs,
        claim_threshold: threshold,
        passes: pass,
        pass_rate: if runs == 0 {
            f64::NAN
        } else {
            pass as f64 / runs as f64
        },
        pass_rate_ci95: wilson_interval(pass, runs, Z95),
        rotational_nrmse_percentiles: pct(&rot),
        translational_rms_percentiles_m: pct(&tr),
    }
}

/// The text of an unsharded sweep's `summary.json` (a merge of all its
/// shards writes the same bytes).
pub fn summary_json(summary: &SweepSummary) -> String {
    serde_json::to_string_pretty(summary).expect("serialisable")
}

/// "k/n = p [lo, hi] (95 % Wilson)" for the terminal, then each
/// criterion's, then the other outcomes' counts.
pub fn pass_rate_text(s: &SweepSummary) -> String {
    let o = &s.outcomes;
    let rest = format!(
        "; fail {}, loss of control {}, aborted {}",
        o.fail.count, o.loss_of_control.count, o.aborted.count
    );
    let share = |sh: &Share| match sh.ci95 {
        Some([lo, hi]) => format!(
            "{}/{} = {:.3} [{lo:.3}, {hi:.3}]",
            sh.count, s.runs, sh.rate
        ),
        None => format!("{}/{}", sh.count, s.runs),
    };
    let each: String = s
        .criteria
        .iter()
        .map(|c| format!("; {} {}", c.criterion.name, share(&c.pass)))
        .collect();
    match s.pass_rate_ci95 {
        Some(_) => format!("{} (95 % Wilson interval){each}{rest}", share(&o.pass)),
        None => format!("{}/{} (no runs, no rate)", s.passes, s.runs),
    }
}
