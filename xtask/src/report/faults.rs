//! Section "When a thruster fails": the answer (what each vehicle keeps of
//! its wrench directions and of claim 3 after any one thruster is lost and
//! reported), the fault sweeps' four outcomes with their Wilson intervals,
//! and an appendix with the single-failure tables, every closed-loop run
//! (`crate::faults` runs them) and the bundled fault scenarios; formatting
//! only.

use std::fmt::Write as _;

use hmauv_scenarios::{RunResult, SweepSummary, single_failure_table};

use super::data::ReportData;
use super::types::{Appendix, Section};
use crate::faults::{DETECTION_DELAY_S, VehicleFaults};
use crate::format::{cell, csv_line, pct, sig};
use crate::thresholds::{CLAIM_THRESHOLD, ZERO_DEVIATION_M};

/// Claim 3 holds on a run that did not lose control.
fn claim3(r: &Result<RunResult, String>) -> bool {
    r.as_ref().is_ok_and(|r| {
        r.loss_of_control.is_none() && r.metrics.rotational_nrmse_range_max() < CLAIM_THRESHOLD
    })
}

/// The runs with a thruster lost: (claim 3 held, of).
fn claim3_count(v: &VehicleFaults) -> (usize, usize) {
    let lost: Vec<_> = v.runs.iter().filter(|r| r.thruster.is_some()).collect();
    (
        lost.iter().filter(|r| claim3(&r.result)).count(),
        lost.len(),
    )
}

/// "rank B stays 6" / "rank B drops to 4" / "rank B drops to 4–5", over
/// the single failures of `part`.
fn rank_text(v: &VehicleFaults, part: hmauv_scenarios::FailedPart) -> Option<String> {
    let ranks: Vec<usize> = v
        .failures
        .iter()
        .filter(|f| f.part == part)
        .map(|f| f.rank)
        .collect();
    let (lo, hi) = (*ranks.iter().min()?, *ranks.iter().max()?);
    Some(match (lo, hi) {
        (6, 6) => "rank B stays 6".to_owned(),
        (lo, hi) if lo == hi => format!("rank B drops to {lo}"),
        (lo, hi) => format!("rank B drops to {lo}–{hi}"),
    })
}

/// One outcome's count, share and interval: "pass 31/200 = 15.5 % [11.1 %, 21.2 %]".
fn share_text(name: &str, s: &hmauv_scenarios::Share, runs: usize) -> String {
    match s.ci95 {
        Some([lo, hi]) => format!(
            "{name} {}/{runs} = {} [{}, {}]",
            s.count,
            pct(s.rate),
            pct(lo),
            pct(hi)
        ),
        None => format!("{name} {}/{runs}", s.count),
    }
}

/// A sweep's four outcomes in one phrase.
fn outcomes_text(s: &SweepSummary) -> String {
    let o = &s.outcomes;
    [
        share_text("pass", &o.pass, s.runs),
        share_text("fail", &o.fail, s.runs),
        share_text("loss of control", &o.loss_of_control, s.runs),
        share_text("aborted", &o.aborted, s.runs),
    ]
    .join(", ")
}

/// A run's cells: rot NRMSE, trans RMS, claim 3, claim 2, the monitor.
fn run_cells(r: &Result<RunResult, String>) -> [String; 5] {
    match r {
        Ok(r) => {
            let rot = r.metrics.rotational_nrmse_range_max();
            let tr = r.metrics.translational_rms_max_m();
            let holds = |b: bool| if b { "holds" } else { "fails" }.to_owned();
            [
                pct(rot),
                format!("{} cm", sig(100.0 * tr, 3)),
                holds(claim3(&Ok(r.clone()))),
                holds(tr < ZERO_DEVIATION_M),
                r.loss_of_control.as_ref().map_or("quiet".to_owned(), |l| {
                    format!("{} at {} s", l.cause.name(), sig(l.t_s, 4))
                }),
            ]
        }
        Err(e) => [
            "—".into(),
            "—".into(),
            "stopped".into(),
            "stopped".into(),
            cell(e),
        ],
    }
}

/// The section and its appendix.
pub fn section(d: &ReportData) -> (Section, Appendix) {
    let mut md = String::new();
    let mut answer = Vec::new();
    for v in &d.faults {
        let (held, of) = claim3_count(v);
        let thr = rank_text(v, hmauv_scenarios::FailedPart::Thruster).unwrap_or_default();
        let servo = rank_text(v, hmauv_scenarios::FailedPart::Servo)
            .map(|s| format!(" ({s} with a servo stuck)"))
            .unwrap_or_default();
        answer.push(format!(
            "the {} ({} thrusters): {thr} after any one is lost{servo}, and claim 3 holds in {held} of {of} runs",
            v.vehicle,
            v.layout.len()
        ));
    }
    let _ = writeln!(
        md,
        "**When one thruster fails halfway and the autopilot is told {} s later, {}.** Each thruster is lost in turn on the spiral (PID and sliding mode) and in a station keeping; losing one changes the allocator's layout, the PID's integral and the NMPC's bounds, and the loss-of-control monitor watches every run (`[[faults]]`, `[monitor]`: `docs/reference.md`).",
        sig(DETECTION_DELAY_S, 2),
        answer.join("; ")
    );
    md.push('\n');
    let sweeps: Vec<String> = d
        .faults
        .iter()
        .map(|v| {
            let s = &v.sweep.1;
            format!("{} (`{}`): {}", v.vehicle, v.sweep.0, outcomes_text(s))
        })
        .collect();
    let appendix = appendix(d);
    let _ = writeln!(
        md,
        "A thruster lost at random, which and when drawn, under ±10 % coefficients (Wilson 95 % intervals): {}. The single-failure tables (rank B, the directions lost, the authority left per axis: `hmauv vehicle faults FILE`), every run and the bundled fault scenarios: [appendix]({}).",
        sweeps.join("; "),
        appendix.path()
    );
    let mut csv = String::from(
        "vehicle,controller,trajectory,file,thruster_lost,t_s,rot_nrmse_range_max,trans_rms_max_m,claim3,claim2,loss_of_control\n",
    );
    for v in &d.faults {
        for r in &v.runs {
            let c = run_cells(&r.result);
            csv.push_str(&csv_line(&[
                v.vehicle.to_owned(),
                r.controller.to_owned(),
                r.trajectory.to_owned(),
                r.file.to_owned(),
                r.thruster.clone().unwrap_or_default(),
                if r.thruster.is_some() {
                    format!("{}", r.t_s)
                } else {
                    String::new()
                },
                r.result.as_ref().map_or(String::new(), |x| {
                    format!("{:e}", x.metrics.rotational_nrmse_range_max())
                }),
                r.result.as_ref().map_or(String::new(), |x| {
                    format!("{:e}", x.metrics.translational_rms_max_m())
                }),
                c[2].clone(),
                c[3].clone(),
                c[4].clone(),
            ]));
        }
    }
    (Section { markdown: md, csv }, appendix)
}

/// The appendix: per vehicle, its single-failure table, its runs, its
/// bundled fault scenario and its sweep.
fn appendix(d: &ReportData) -> Appendix {
    let mut md = String::new();
    for v in &d.faults {
        let _ = writeln!(md, "## {} (`{}`)\n", v.vehicle, v.vehicle_file);
        let _ = writeln!(
            md,
            "What the thrusters keep when one fails: authority along each body axis alone by the minimum-norm allocation, — where a lost direction has a part along the axis.\n"
        );
        md.push_str(&single_failure_table(&v.layout));
        let _ = writeln!(
            md,
            "\nEach thruster lost halfway, reported {} s later (claim 3: rotational NRMSE(range) below {}, and control not lost; claim 2: translational RMS below {} cm; the monitor: the first loss of control it flagged).\n",
            sig(DETECTION_DELAY_S, 2),
            pct(CLAIM_THRESHOLD),
            sig(100.0 * ZERO_DEVIATION_M, 2)
        );
        md.push_str("| controller | trajectory | file | thruster lost | rot NRMSE | trans RMS | claim 3 | claim 2 | monitor |\n|---|---|---|---|---|---|---|---|---|\n");
        for r in &v.runs {
            let c = run_cells(&r.result);
            let lost = r
                .thruster
                .as_ref()
                .map_or("none".to_owned(), |t| format!("{t} at {} s", sig(r.t_s, 3)));
            let _ = writeln!(
                md,
                "| {} | {} | `{}` | {lost} | {} | {} | {} | {} | {} |",
                r.controller, r.trajectory, r.file, c[0], c[1], c[2], c[3], c[4]
            );
        }
        let (file, result) = &v.bundled;
        let c = run_cells(result);
        let _ = writeln!(
            md,
            "\nThe bundled `scenarios/{file}`: rot NRMSE {}, trans RMS {}, claim 3 {}, monitor {}.\n",
            c[0], c[1], c[2], c[4]
        );
        let (file, s) = &v.sweep;
        let _ = writeln!(md, "`{file}`, {} runs: {}.\n", s.runs, outcomes_text(s));
    }
    Appendix {
        file: "faults",
        title: "When a thruster fails: the single-failure tables, every run, the fault sweeps",
        markdown: md,
    }
}
