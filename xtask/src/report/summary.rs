//! The report's first screen: for each claim its primary metric
//! ([`PRIMARY`]), its value at the paper's reading and in the baseline, a
//! verdict, and one generated sentence saying what decides it.

use std::fmt::Write as _;

use hmauv_model::Dof;
use hmauv_scenarios::RunError;

use super::ablations::claim2_dominant;
use super::claims::{claim5_printed_pair, list_or_none, passing, worst_step};
use super::data::ReportData;
use super::grid::{decides, paper_reading_text, reading_value};
use super::metrics::{rot_argmax, rot_nrmse, trans_rms};
use crate::format::{DEG_PER_RAD as DEG, cell, pct, sig};
use crate::grid::PAPER_READING;
use crate::runs::{Outcome, RunFailure};
use crate::thresholds::{Bound, CLAIM_THRESHOLD, PRIMARY, STEP_TOL, ZERO_DEVIATION_M};

/// One claim's line of the summary.
struct Row {
    claim: &'static str,
    paper: String,
    baseline: String,
    verdict: String,
    decides: String,
}

/// The verdict from the two readings (`None`: not measured there).
fn verdict(paper: Option<bool>, baseline: Option<bool>) -> String {
    let word = |h: bool| if h { "holds" } else { "fails" };
    match (paper, baseline) {
        (Some(p), Some(b)) if p == b => word(p).to_owned(),
        (Some(p), Some(b)) => format!(
            "{} at the paper's reading, {} in the baseline",
            word(p),
            word(b)
        ),
        (Some(p), None) => format!("{} at the paper's reading; baseline not measured", word(p)),
        (None, Some(b)) => format!(
            "{} in the baseline; the paper's reading not measured",
            word(b)
        ),
        (None, None) => "not measured".to_owned(),
    }
}

/// θ's RMS error after the transient of a run, degrees.
fn pitch_rms_deg(d: &ReportData, id: &str) -> Option<f64> {
    d.res(id)
        .map(|r| r.metrics.after_transient[Dof::Pitch].rms * DEG)
}

/// Why a run has no result, in a few words: where it stopped on the
/// Euler-angle singularity, the time; else its whole error.
fn stopped(d: &ReportData, id: &str) -> String {
    match d.run(id).map(|r| &r.outcome) {
        Some(Outcome::Failed(RunFailure::Run(RunError::Singularity { t_s, .. }))) => format!(
            "`{id}` stops on the Euler-angle singularity at t = {} s",
            sig(*t_s, 3)
        ),
        _ => d.failure(id),
    }
}

fn claim1(d: &ReportData) -> Row {
    let ((worst, dof), failed) = worst_step(d);
    let c = &d.ctrl;
    let holds = c.rank == 6 && failed.is_empty() && worst < STEP_TOL;
    let decides = if c.rank < 6 {
        format!("B has rank {} of 6", c.rank)
    } else if !failed.is_empty() {
        format!(
            "B has full rank, but the steps {} stop",
            list_or_none(&failed)
        )
    } else {
        format!(
            "B has full rank (cond₂ {}), and the worst step, {dof}, ends within {} of its size",
            sig(c.cond, 3),
            pct(worst)
        )
    };
    Row {
        claim: "three tilting thrusters control six DOF",
        paper: "— (the paper shows no step)".to_owned(),
        baseline: format!("rank {}; worst step {} ({dof})", c.rank, pct(worst)),
        verdict: if holds { "holds" } else { "fails" }.to_owned(),
        decides,
    }
}

fn claim2(d: &ReportData) -> Row {
    let (paper, p) = reading_value(d, 2, &PAPER_READING);
    let base = d.res("baseline").map(trans_rms);
    let ok = passing(d, |x| trans_rms(x) < ZERO_DEVIATION_M);
    Row {
        claim: "zero translational deviation",
        paper,
        baseline: base.map_or_else(|| d.failure("baseline"), |v| format!("{} m", sig(v, 3))),
        verdict: verdict(p, base.map(|v| v < ZERO_DEVIATION_M)),
        decides: format!(
            "{}; of the ablations, only {} come below {} m; its error budget (section 3) names as dominant {}",
            decides(d, 2),
            list_or_none(&ok),
            sig(ZERO_DEVIATION_M, 2),
            claim2_dominant(d).map_or("no cause (not measured)".to_owned(), |(what, _)| what)
        ),
    }
}

fn claim3(d: &ReportData) -> Row {
    let (paper, p) = reading_value(d, 3, &PAPER_READING);
    let base = d.res("baseline").map(rot_nrmse);
    Row {
        claim: "rotational error below 5 %",
        paper,
        baseline: base.map_or_else(|| d.failure("baseline"), pct),
        verdict: verdict(p, base.map(|v| v < CLAIM_THRESHOLD)),
        decides: decides(d, 3),
    }
}

fn claim4(d: &ReportData) -> Row {
    let (paper, p) = reading_value(d, 4, &PAPER_READING);
    let base = d.res("baseline").map(rot_argmax);
    Row {
        claim: "most of the deviation is in pitch",
        paper,
        baseline: base.map_or_else(
            || d.failure("baseline"),
            |k| format!("largest {}", k.name()),
        ),
        verdict: verdict(p, base.map(|k| k == Dof::Pitch)),
        decides: decides(d, 4),
    }
}

fn claim5(d: &ReportData) -> Row {
    let pair = |with: &str, without: &str| match (pitch_rms_deg(d, with), pitch_rms_deg(d, without))
    {
        (Some(a), Some(b)) => (
            format!("θ {}° with, {}° without", sig(a, 3), sig(b, 3)),
            Some(a < b),
        ),
        (None, _) => (stopped(d, with), None),
        (_, None) => (stopped(d, without), None),
    };
    let (with_id, without_id, state) = claim5_printed_pair(d);
    let (paper, p) = pair(with_id, without_id);
    let (baseline, b) = pair("alloc_paper_corrected", "eq18_corrected_without");
    let euler_stop = if with_id == "alloc_as_published" {
        String::new()
    } else {
        format!(" ({}; both rerun so)", stopped(d, "alloc_as_published"))
    };
    let word = |h: bool| if h { "lowers" } else { "does not lower" };
    let untracked = match (d.res(with_id), d.res(without_id)) {
        (Some(a), Some(b))
            if rot_nrmse(a) >= CLAIM_THRESHOLD && rot_nrmse(b) >= CLAIM_THRESHOLD =>
        {
            format!(
                "; but the printed allocation tracks nothing with or without it (rot NRMSE {} and {})",
                pct(rot_nrmse(a)),
                pct(rot_nrmse(b))
            )
        }
        _ => String::new(),
    };
    let decides = match (p, b) {
        (Some(p), Some(b)) => format!(
            "as printed the term {} θ's error, and corrected it {} it{untracked}",
            word(p),
            word(b)
        ),
        _ => "the printed allocation's runs stop in either attitude state, so the claim is undefined as printed".to_owned(),
    };
    Row {
        claim: "the Eq. 18 term reduces the pitch deviation",
        paper: format!("as printed, {state} state{euler_stop}: {paper}"),
        baseline: format!("corrected: {baseline}"),
        verdict: match p {
            None => format!(
                "undefined as printed; {} corrected",
                b.map_or("not measured", |b| if b { "holds" } else { "fails" })
            ),
            Some(_) => verdict(p, b),
        },
        decides,
    }
}

fn bound_text(b: Option<Bound>) -> String {
    match b {
        Some(Bound::Fraction(x)) => format!(" below {}", pct(x)),
        Some(Bound::Metres(x)) => format!(" below {} m", sig(x, 2)),
        None => String::new(),
    }
}

/// The summary table, each primary metric with why it is the one.
pub fn section(d: &ReportData) -> String {
    let rows = [claim1(d), claim2(d), claim3(d), claim4(d), claim5(d)];
    let mut md = format!(
        "Each claim is judged by one primary metric, declared in `xtask/src/thresholds.rs` before any run. \
         *Paper's reading*: the grid point closest to the paper ({}); *baseline*: `scenarios/spiral.toml` after its {} s transient. \
         Section 1 has every number behind this table; the reason for each metric follows it in brackets.\n\n\
         | claim | primary metric | paper's reading | baseline | verdict | what decides it |\n|---|---|---|---|---|---|\n",
        paper_reading_text(),
        sig(d.transient_s(), 3)
    );
    for (r, p) in rows.iter().zip(PRIMARY) {
        let _ = writeln!(
            md,
            "| {}: {} | {}{} ({}) | {} | {} | **{}** | {} |",
            p.claim,
            r.claim,
            p.metric,
            bound_text(p.bound),
            p.why,
            cell(&r.paper),
            cell(&r.baseline),
            r.verdict,
            cell(&r.decides)
        );
    }
    md
}
