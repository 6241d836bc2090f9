//! What a sweep's runs become: the runs CSV ([`csv_header`], [`rows_csv`];
//! floats in their shortest round-trip form) and the summary
//! ([`SweepSummary`]: the claim's pass rate with its 95 % Wilson interval,
//! percentiles of the claim metrics).

use hmauv_model::Dof;
use serde::{Deserialize, Serialize};

use super::{Parameter, SweepRow};
use crate::sim::outcome::RunOutcome;
use crate::study::stats::{Z95, wilson_interval};

fn fmt(x: f64) -> String {
    // Shortest round-trip form: deterministic and lossless.
    format!("{x:?}")
}

/// The CSV header of a sweep whose columns are `params`
/// ([`Parameter::columns`]).
pub fn csv_header(params: &[Parameter]) -> Vec<String> {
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
    h.push("pass".into());
    h
}

/// CSV text for rows with a column per parameter of `params`
/// ([`super::Sweep::columns`]); with `header` the header line first.
/// Concatenating the shard outputs (header only in shard 0) gives the
/// whole sweep's CSV.
pub fn rows_csv(rows: &[SweepRow], params: &[Parameter], threshold: f64, header: bool) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    if header {
        w.write_record(csv_header(params)).expect("in-memory");
    }
    for r in rows {
        let d = &r.draw;
        let mut rec: Vec<String> = vec![d.run.to_string()];
        match &r.outcome {
            Ok(_) => {
                rec.push("ok".into());
                rec.push(String::new());
            }
            Err(e) => {
                rec.push("failed".into());
                rec.push(e.to_string());
            }
        }
        rec.extend(params.iter().map(|q| fmt(q.value(d))));
        match &r.outcome {
            Ok(res) => {
                let m = &res.metrics;
                for x in &m.after_transient {
                    rec.push(fmt(x.rms));
                }
                for x in &m.after_transient {
                    rec.push(fmt(x.nrmse_range));
                }
                let rot = m.rotational_nrmse_range_max();
                rec.push(fmt(rot));
                rec.push(fmt(m.translational_rms_max_m()));
                rec.push(fmt(m.attitude_angle_after_transient.rms));
                let passes = RunOutcome::judge(Ok(rot), |v| v < threshold).holds();
                rec.push(passes.to_string());
            }
            Err(_) => {
                for _ in 0..15 {
                    rec.push(String::new());
                }
                // Not measured: not passing (`RunOutcome`).
                rec.push("false".into());
            }
        }
        w.write_record(&rec).expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}

/// Sweep summary: pass rate of the claim and percentiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSummary {
    /// Sweep name.
    pub name: String,
    /// Runs in this summary.
    pub runs: usize,
    /// Runs that completed.
    pub completed: usize,
    /// Runs that failed, with their reasons (run index, message).
    pub failures: Vec<(usize, String)>,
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
    /// Percentiles 5, 50, 95 and the max of the rotational NRMSE(range).
    pub rotational_nrmse_percentiles: [f64; 4],
    /// Percentiles 5, 50, 95 and the max of the translational RMS, m.
    pub translational_rms_percentiles_m: [f64; 4],
}

/// Nearest-rank percentile of sorted data.
fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((p / 100.0) * sorted.len() as f64).ceil().max(1.0) as usize;
    sorted[k.min(sorted.len()) - 1]
}

/// One run as a summary counts it: completed with its two errors, or
/// failed with the reason. The sweep's rows and a merge's parsed CSV rows
/// both reduce to this, so both summarise through [`summarize_tallies`].
#[derive(Debug, Clone, PartialEq)]
pub enum RunTally {
    /// The run completed.
    Completed {
        /// The largest rotational NRMSE(range) after the transient.
        rotational_nrmse_range_max: f64,
        /// The largest translational RMS after the transient, m.
        translational_rms_max_m: f64,
    },
    /// The run failed; the message is the one the CSV's `error` column holds.
    Failed(String),
}

impl RunTally {
    /// The tally of one sweep row.
    pub fn of_row(row: &SweepRow) -> Self {
        match &row.outcome {
            Ok(res) => RunTally::Completed {
                rotational_nrmse_range_max: res.metrics.rotational_nrmse_range_max(),
                translational_rms_max_m: res.metrics.translational_rms_max_m(),
            },
            Err(e) => RunTally::Failed(e.to_string()),
        }
    }

    /// The tally of a runs CSV row from its `status`, `error`,
    /// `rotational_nrmse_range_max` and `translational_rms_max_m` fields,
    /// as [`rows_csv`] writes them; `Err` says which field is wrong.
    pub fn from_fields(status: &str, error: &str, rot: &str, trans: &str) -> Result<Self, String> {
        let number = |name: &str, v: &str| {
            v.parse::<f64>()
                .map_err(|_| format!("{name} = `{v}` is not a number"))
        };
        match status {
            "ok" => Ok(RunTally::Completed {
                rotational_nrmse_range_max: number("rotational_nrmse_range_max", rot)?,
                translational_rms_max_m: number("translational_rms_max_m", trans)?,
            }),
            "failed" => Ok(RunTally::Failed(error.to_owned())),
            other => Err(format!("status `{other}`, expected `ok` or `failed`")),
        }
    }

    /// The claim's outcome: its rotational NRMSE(range) below `threshold`
    /// holds; a failed run has not measured it.
    pub fn outcome(&self, threshold: f64) -> RunOutcome {
        let metric = match self {
            RunTally::Completed {
                rotational_nrmse_range_max,
                ..
            } => Ok(*rotational_nrmse_range_max),
            RunTally::Failed(message) => Err(message.clone()),
        };
        RunOutcome::judge(metric, |v| v < threshold)
    }
}

/// Summarises rows.
pub fn summarize(name: &str, rows: &[SweepRow], threshold: f64) -> SweepSummary {
    summarize_tallies(
        name,
        rows.iter().map(|r| (r.draw.run, RunTally::of_row(r))),
        threshold,
    )
}

/// Summarises runs given as (run index, tally), in run order.
pub fn summarize_tallies(
    name: &str,
    tallies: impl IntoIterator<Item = (usize, RunTally)>,
    threshold: f64,
) -> SweepSummary {
    let mut rot = Vec::new();
    let mut tr = Vec::new();
    let mut failures = Vec::new();
    let mut pass = 0;
    let mut runs = 0;
    for (run, tally) in tallies {
        runs += 1;
        // A run that did not measure the claim (stopped, or NaN) does not
        // pass it (`RunOutcome`'s module docs).
        if tally.outcome(threshold).holds() {
            pass += 1;
        }
        match tally {
            RunTally::Completed {
                rotational_nrmse_range_max: v,
                translational_rms_max_m,
            } => {
                rot.push(v);
                tr.push(translational_rms_max_m);
            }
            RunTally::Failed(message) => failures.push((run, message)),
        }
    }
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
    SweepSummary {
        name: name.to_owned(),
        runs,
        completed: runs - failures.len(),
        failures,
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

/// "k/n = p [lo, hi] (95 % Wilson)" for the terminal.
pub fn pass_rate_text(s: &SweepSummary) -> String {
    match s.pass_rate_ci95 {
        Some([lo, hi]) => format!(
            "{}/{} = {:.3} [{lo:.3}, {hi:.3}] (95 % Wilson interval)",
            s.passes, s.runs, s.pass_rate
        ),
        None => format!("{}/{} (no runs, no rate)", s.passes, s.runs),
    }
}
