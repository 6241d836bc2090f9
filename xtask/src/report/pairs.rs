//! Section 4's paired comparisons of the robustness study: controllers
//! flown on the same drawn plants, judged by McNemar's exact test
//! (Holm-corrected over the conditions) and the median paired difference
//! of the rotational NRMSE, each pair in one attitude state or isolating
//! it. Every sentence is computed from the study's results.

use std::fmt::Write as _;

use super::data::ReportData;
use crate::format::{pct, sig};
use crate::study::{CONDITIONS, CONTROLLERS, CaseResult};
use crate::thresholds::CLAIM_THRESHOLD;

/// The level of the paired comparisons, after Holm's correction over the
/// conditions of one pair of controllers.
const PAIRED_LEVEL: f64 = 0.05;

/// Runs where only `x` passes the claim and where only `y` does, when the
/// two sweeps flew the same plants: the same runs with drawn parameters
/// equal bit for bit (else `None`). A run that stopped does not pass.
pub(super) fn discordant(x: &CaseResult, y: &CaseResult) -> Option<(usize, usize)> {
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
    };
    if x.runs.len() != y.runs.len() {
        return None;
    }
    let passes = |r: &crate::study::SweepRun| {
        matches!(
            r.tally
                .outcome(&hmauv_scenarios::Judge::claim(CLAIM_THRESHOLD)),
            hmauv_scenarios::RunOutcome::Holds
        )
    };
    let (mut only_x, mut only_y) = (0, 0);
    for (rx, ry) in x.runs.iter().zip(&y.runs) {
        if rx.run != ry.run || !same(&rx.params, &ry.params) {
            return None;
        }
        match (passes(rx), passes(ry)) {
            (true, false) => only_x += 1,
            (false, true) => only_y += 1,
            _ => {}
        }
    }
    Some((only_x, only_y))
}

/// `a` against `b` on the same plants, condition by condition (McNemar's
/// exact test, Holm-corrected over the conditions both are swept under):
/// the conditions where `a` passes more runs, where it passes fewer, where
/// no difference is detected, and where the sweeps are not paired; each
/// label with its discordant counts ("only a / only b").
fn paired_comparison(d: &ReportData, a: usize, b: usize) -> [Vec<String>; 4] {
    let mut tested = Vec::new();
    let mut out: [Vec<String>; 4] = Default::default();
    for k in &CONDITIONS {
        let (Some(x), Some(y)) = (d.sweep_of(a, k), d.sweep_of(b, k)) else {
            continue;
        };
        match discordant(x, y) {
            Some((bx, cy)) => tested.push((k.label, bx, cy)),
            None => out[3].push(k.label.to_owned()),
        }
    }
    let p: Vec<f64> = tested
        .iter()
        .map(|&(_, bx, cy)| hmauv_scenarios::mcnemar_exact(bx, cy))
        .collect();
    for (&(label, bx, cy), adj) in tested.iter().zip(hmauv_scenarios::holm(&p)) {
        let which = match (adj < PAIRED_LEVEL, bx > cy) {
            (true, true) => 0,
            (true, false) => 1,
            (false, _) => 2,
        };
        out[which].push(format!("{label} {bx}/{cy}"));
    }
    out
}

/// The median paired difference of the rotational NRMSE, `a` − `b`, over
/// the runs of every condition where the two flew the same plants (a
/// failed run counts as +∞; a run both failed is left out), in points of
/// NRMSE with its 95 % interval: "-0.412 [-0.5, -0.3] points over 2600
/// runs".
fn median_difference(d: &ReportData, a: usize, b: usize) -> String {
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for k in &CONDITIONS {
        let (Some(x), Some(y)) = (d.sweep_of(a, k), d.sweep_of(b, k)) else {
            continue;
        };
        if discordant(x, y).is_none() {
            continue;
        }
        for (rx, ry) in x.runs.iter().zip(&y.runs) {
            if rx.rot.is_some() || ry.rot.is_some() {
                xs.push(rx.rot.unwrap_or(f64::INFINITY));
                ys.push(ry.rot.unwrap_or(f64::INFINITY));
            }
        }
    }
    let points = |v: f64| {
        if v.is_finite() {
            sig(100.0 * v, 3)
        } else {
            format!("{v} (a run failed)")
        }
    };
    match hmauv_scenarios::paired_median_difference(&xs, &ys, hmauv_scenarios::Z95) {
        Some((m, [lo, hi])) => format!(
            "median paired difference of the rotational NRMSE (first − second) {} [{}, {}] points over {} runs",
            points(m),
            points(lo),
            points(hi),
            xs.len()
        ),
        None => "too few paired runs for a median difference".into(),
    }
}

/// The attitude state a controller's sweeps fly (from their scenario, in
/// the first sweep that has one), for naming it beside each comparison.
fn attitude_state(d: &ReportData, ci: usize) -> &'static str {
    d.study
        .iter()
        .find(|c| c.case.controller == CONTROLLERS[ci])
        .and_then(|c| c.attitude)
        .map_or("state unknown", |a| match a {
            hmauv_scenarios::AttitudeMode::Euler => "Euler-angle state",
            hmauv_scenarios::AttitudeMode::Quaternion => "quaternion state",
        })
}

/// Pairs compared beyond each controller with and without its observer:
/// (first, second, what the pair isolates), by file prefix.
const FURTHER_PAIRS: [(&str, &str, &str); 2] = [
    ("pid_quat", "pid", "the attitude state alone"),
    (
        "smc",
        "pid_quat",
        "the two controllers in one attitude state",
    ),
];

/// "both in the quaternion state", or "quaternion state against
/// Euler-angle state".
fn states(d: &ReportData, a: usize, b: usize) -> String {
    let (sa, sb) = (attitude_state(d, a), attitude_state(d, b));
    if sa == sb {
        format!("both in the {sa}")
    } else {
        format!("{sa} against {sb}")
    }
}

/// The controllers compared: each with and without the observer and the
/// pairs of [`FURTHER_PAIRS`], each in one attitude state or isolating
/// it, and the measured ranking of those swept under every condition.
pub(super) fn comparison(d: &ReportData, md: &mut String) {
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_owned()
        } else {
            v.join("; ")
        }
    };
    let index = |prefix: &str| CONTROLLERS.iter().position(|c| c.prefix == prefix);
    let _ = writeln!(
        md,
        "Compared on the same plants: under each condition the controllers' sweeps draw the \
         same plants, run by run (the report checks that the drawn parameters are equal bit \
         for bit, and marks a pair whose draws differ \"not paired\"), so each pair is judged \
         by the runs only one of them passes (counts \"only the first / only the second\"), \
         with McNemar's exact test, Holm-corrected over the pair's conditions, at the {} \
         level:\n",
        pct(PAIRED_LEVEL)
    );
    let mut pairs: Vec<(usize, usize, Option<&str>)> = CONTROLLERS
        .iter()
        .enumerate()
        .filter_map(|(ci, ctl)| index(&format!("{}_dob", ctl.prefix)).map(|with| (with, ci, None)))
        .collect();
    pairs.extend(
        FURTHER_PAIRS
            .iter()
            .filter_map(|&(a, b, why)| Some((index(a)?, index(b)?, Some(why)))),
    );
    for (with, ci, why) in pairs {
        let ctl = &CONTROLLERS[ci];
        let [better, worse, neither, unpaired] = paired_comparison(d, with, ci);
        let _ = writeln!(
            md,
            "- {} against {} ({}{}): passes more runs in {} ({}), fewer in {} ({}), no difference \
             detected in {} ({}){}; {}.",
            CONTROLLERS[with].label,
            ctl.label,
            states(d, with, ci),
            why.map(|w| format!("; {w}")).unwrap_or_default(),
            better.len(),
            list(&better),
            worse.len(),
            list(&worse),
            neither.len(),
            list(&neither),
            if unpaired.is_empty() {
                String::new()
            } else {
                format!("; not paired in {} ({})", unpaired.len(), list(&unpaired))
            },
            median_difference(d, with, ci)
        );
    }
    // The ranking: controllers swept under every condition, by the mean of
    // their pass rates over the conditions.
    let mut ranked: Vec<(usize, f64)> = (0..CONTROLLERS.len())
        .filter(|&ci| CONTROLLERS[ci].only.is_none())
        .filter_map(|ci| {
            let rates: Vec<f64> = CONDITIONS
                .iter()
                .filter_map(|k| d.sweep_of(ci, k).map(|c| c.summary.pass_rate))
                .collect();
            (rates.len() == CONDITIONS.len())
                .then(|| (ci, rates.iter().sum::<f64>() / rates.len() as f64))
        })
        .collect();
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
    if !ranked.is_empty() {
        let names: Vec<String> = ranked
            .iter()
            .map(|&(ci, m)| format!("{} ({})", CONTROLLERS[ci].label, pct(m)))
            .collect();
        let _ = writeln!(
            md,
            "- Ranked by the mean pass rate over the {} conditions: {}. A mean over conditions is no paired test; the pairs above are.",
            CONDITIONS.len(),
            names.join(", ")
        );
    }
    md.push('\n');
}
