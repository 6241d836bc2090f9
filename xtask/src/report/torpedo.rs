//! Section "A torpedo AUV": the REMUS 100's lawnmower by ILOS and its depth
//! and heading steps under each pairing of the PID and sliding-mode laws,
//! the cross-track error settled after each turn, the fins' activity, and
//! the sweep of current and added mass under both heading laws on the same
//! draws (Wilson intervals, McNemar's exact test); an appendix with every
//! run. `crate::torpedo` runs them; formatting only.

use std::fmt::Write as _;

use hmauv_scenarios::{RunResult, Share, SweepSummary, mcnemar_exact};

use super::data::ReportData;
use super::types::{Appendix, Section};
use crate::format::{cell, csv_line, deg, pct, sig};
use crate::torpedo::{SWEEP, Torpedo, TorpedoRun, TorpedoSweep};

/// A law as text: "PID" for "pid", "sliding mode" for "sliding_mode".
fn law(name: &str) -> String {
    match name {
        "pid" => "PID".into(),
        other => other.replace('_', " "),
    }
}

/// The lawnmower runs' largest settled cross-track errors, m: (on the
/// survey lanes, the even legs; on the legs between them, the odd ones).
fn settled_by_kind(runs: &[&TorpedoRun]) -> Option<(f64, f64)> {
    let mut lanes: f64 = 0.0;
    let mut between: f64 = 0.0;
    let mut any = false;
    for r in runs {
        let p = r.result.as_ref().ok()?.torpedo.as_ref()?.path.as_ref()?;
        for l in &p.legs {
            let m = l.settled_cross_track_max_m;
            if m.is_nan() {
                // A leg never flown: no bound to report.
                return None;
            }
            if l.leg % 2 == 0 {
                lanes = lanes.max(m);
            } else {
                between = between.max(m);
            }
            any = true;
        }
    }
    any.then_some((lanes, between))
}

/// "151/200 = 75.5 % [69.1 %, 80.9 %]".
fn share(s: &Share, runs: usize) -> String {
    match s.ci95 {
        Some([lo, hi]) => format!(
            "{}/{runs} = {} [{}, {}]",
            s.count,
            pct(s.rate),
            pct(lo),
            pct(hi)
        ),
        None => format!("{}/{runs}", s.count),
    }
}

/// Discordant pairs of two sweeps on the same draws: (first passes and
/// second fails, the reverse).
fn discordant(a: &TorpedoSweep, b: &TorpedoSweep) -> (usize, usize) {
    a.passes
        .iter()
        .zip(&b.passes)
        .fold((0, 0), |(x, y), (p, q)| match (p, q) {
            (Some(true), Some(false)) => (x + 1, y),
            (Some(false), Some(true)) => (x, y + 1),
            _ => (x, y),
        })
}

/// The range "a–b" of values (or "a" when equal), `f` formatting each.
fn range(values: &[f64], f: impl Fn(f64) -> String) -> String {
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return "—".into();
    }
    let (a, b) = (f(lo), f(hi));
    if a == b { a } else { format!("{a}–{b}") }
}

/// The section and its appendix.
pub fn section(d: &ReportData) -> (Section, Appendix) {
    let t = &d.torpedo;
    let lawnmower: Vec<&TorpedoRun> = t
        .runs
        .iter()
        .filter(|r| r.file.contains("lawnmower"))
        .collect();
    let stopped = t.runs.iter().filter(|r| r.result.is_err()).count();
    let mut md = String::new();
    let settled = settled_by_kind(&lawnmower);
    let sweep_text = sweep_sentence(&t.sweeps);
    let current = lawnmower.first().map_or(f64::NAN, |r| r.current_m_s);
    match settled {
        Some((lanes, between)) => {
            let _ = write!(
                md,
                "**The REMUS 100 (one propeller, a rudder and stern planes; `vehicles/remus100.toml`, Fossen's model as PythonVehicleSimulator implements it) flies its lawnmower survey (`scenarios/remus100_lawnmower_ilos.toml`) by integral line-of-sight guidance in a {} m/s current under each of the {} pairings of the PID and sliding-mode depth and heading laws: after each turn the cross-track error settles to at most {} m on the survey lanes and {} m on the legs between them.** {sweep_text}",
                sig(current, 2),
                lawnmower.len(),
                sig(lanes, 3),
                sig(between, 3)
            );
        }
        None => {
            let _ = write!(
                md,
                "**The REMUS 100's lawnmower survey did not complete under every pairing of the laws ({stopped} of {} runs stopped): see the appendix.** {sweep_text}",
                t.runs.len()
            );
        }
    }
    md.push(' ');
    let fins = fin_sentence(&t.runs);
    let steps = steps_sentence(&t.runs);
    let _ = writeln!(
        md,
        "A torpedo controls only surge (its propeller), pitch (its stern planes, and through them depth) and yaw (its rudder); sway, heave and roll follow, and a fin's force grows with the square of the speed (`[control_surfaces]`, `controller.kind = \"torpedo\"`: `docs/reference.md`). {steps} {fins} The open-loop rpm, rudder and stern-plane responses agree with an independent numpy implementation of the same published model (`bench/python/remus100_reference.py`, held to the vendored PythonVehicleSimulator) to 1e-12 of each state's range (the test `val_remus100_open_loop_steps_agree_with_the_numpy_reference`). Every run and both sweeps: [appendix](appendix/torpedo.md).\n"
    );
    let appendix = Appendix {
        file: "torpedo",
        title: "A torpedo AUV: the REMUS 100",
        markdown: appendix(t),
    };
    (
        Section {
            markdown: md,
            csv: csv(t),
        },
        appendix,
    )
}

/// The sweep's pass rates under both heading laws and the paired test.
fn sweep_sentence(sweeps: &[TorpedoSweep]) -> String {
    let [a, b] = sweeps else {
        return String::new();
    };
    let (x, y) = discordant(a, b);
    let s: &SweepSummary = &a.summary;
    let u = &a.uncertainty;
    let full_circle = u.current_direction_rad[1] - u.current_direction_rad[0]
        >= std::f64::consts::TAU * (1.0 - 1e-12);
    let direction = if full_circle {
        "from any direction".to_owned()
    } else {
        format!(
            "from {} to {}",
            deg(u.current_direction_rad[0], 3),
            deg(u.current_direction_rad[1], 3)
        )
    };
    let criteria: Vec<String> = s
        .criteria
        .iter()
        .map(|c| {
            format!(
                "`{}` < {}",
                c.criterion.metric.name(),
                sig(c.criterion.below, 3)
            )
        })
        .collect();
    format!(
        "Under currents of {} to {} m/s {direction} and every added-mass coefficient off by up to {} (`{SWEEP}`: {} runs, {} depth), a run passes ({}) in {} with the {} heading law and {} with the {} one, on the same draws (Wilson 95 % intervals; McNemar p = {}).",
        sig(u.current_speed_m_s[0], 2),
        sig(u.current_speed_m_s[1], 2),
        pct(u.added_mass_rel),
        s.runs,
        law(&a.pitch),
        criteria.join(" and "),
        share(&a.summary.outcomes.pass, a.summary.runs),
        law(a.heading),
        share(&b.summary.outcomes.pass, b.summary.runs),
        law(b.heading),
        sig(mcnemar_exact(x, y), 2)
    )
}

/// The depth and heading steps' end states.
fn steps_sentence(runs: &[TorpedoRun]) -> String {
    let ends: Vec<([f64; 6], [f64; 6])> = runs
        .iter()
        .filter(|r| r.file.contains("depth_heading"))
        .filter_map(|r| {
            r.result
                .as_ref()
                .ok()
                .map(|res| (res.final_eta.0.into(), r.reference_end))
        })
        .collect();
    if ends.is_empty() {
        return String::new();
    }
    let depth: Vec<f64> = ends.iter().map(|(e, d)| (e[2] - d[2]).abs()).collect();
    let heading: Vec<f64> = ends
        .iter()
        .map(|(e, d)| hmauv_model::wrap_angle(e[5] - d[5]).abs())
        .collect();
    format!(
        "On the depth and heading steps (`scenarios/remus100_depth_heading.toml`), the {} pairings end {} m from the commanded depth and {} from the commanded heading.",
        ends.len(),
        range(&depth, |x| sig(x, 2)),
        range(&heading, |x| deg(x, 2))
    )
}

/// The fins' activity over the lawnmower runs.
fn fin_sentence(runs: &[TorpedoRun]) -> String {
    let mut rudder = Vec::new();
    let mut sat = Vec::new();
    let mut stern = Vec::new();
    for r in runs.iter().filter(|r| r.file.contains("lawnmower")) {
        let Some(t) = r.result.as_ref().ok().and_then(|x| x.torpedo.as_ref()) else {
            continue;
        };
        for f in &t.fins {
            if f.name == "rudder" {
                rudder.push(f.angle_rms_rad);
                sat.push(f.saturated_share);
            } else {
                stern.push(f.angle_rms_rad);
            }
        }
    }
    if rudder.is_empty() {
        return String::new();
    }
    format!(
        "On the survey the rudder works {} RMS and sits at its angle limit {} of the control periods, the stern planes {} RMS.",
        range(&rudder, |x| deg(x, 2)),
        range(&sat, pct),
        range(&stern, |x| deg(x, 2))
    )
}

/// One run's cells: the errors, the path, the fins.
fn run_cells(r: &Result<RunResult, String>) -> Vec<String> {
    let Ok(res) = r else {
        let why = r.as_ref().err().cloned().unwrap_or_default();
        return vec![format!("stopped: {}", cell(&why))];
    };
    let Some(t) = &res.torpedo else {
        return vec!["no torpedo metrics".into()];
    };
    let mut c = vec![
        sig(t.depth_error_rms_m, 3),
        sig(t.depth_error_max_m, 3),
        deg(t.heading_error_rms_rad, 3),
    ];
    match &t.path {
        Some(p) => {
            c.push(sig(p.cross_track_rms_m, 3));
            c.push(
                p.legs
                    .iter()
                    .map(|l| sig(l.settled_cross_track_max_m, 2))
                    .collect::<Vec<_>>()
                    .join(", "),
            );
            c.push(format!(
                "{}/{}",
                sig(p.progress_m, 4),
                sig(p.path_length_m, 4)
            ));
        }
        None => c.extend(["—".into(), "—".into(), "—".into()]),
    }
    for f in &t.fins {
        c.push(format!(
            "{} RMS, {} at the limit",
            deg(f.angle_rms_rad, 2),
            pct(f.saturated_share)
        ));
    }
    c
}

fn appendix(t: &Torpedo) -> String {
    let mut md = String::from(
        "Each bundled REMUS 100 scenario under each pairing of the pitch (depth) and heading laws. Errors after the transient on the true state: depth against the reference's (the steps) or the nearest leg's depth (the survey), heading against the reference's or the nearest leg's course (in a cross current the crab angle shows here). Settled cross-track: the largest |y_e| over each leg's third quarter, leg by leg (the even legs are the survey lanes, the odd ones the legs between them).\n\n\
         | scenario | pitch | heading | depth RMS m | depth max m | heading RMS | cross-track RMS m | settled per leg m | progress m | rudder | stern planes |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &t.runs {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {} |",
            r.file,
            law(r.pitch),
            law(r.heading),
            run_cells(&r.result).join(" | ")
        );
    }
    md.push_str("\n### The sweep of current and added mass\n\n");
    let _ = writeln!(
        md,
        "`{SWEEP}`, flown by each heading law on the same draws. Each criterion's pass share with its Wilson 95 % interval, and its metric's percentiles 5, 50, 95 and maximum over the runs.\n"
    );
    md.push_str("| heading law | criterion | pass | p5 | p50 | p95 | max |\n|---|---|---|---|---|---|---|\n");
    for s in &t.sweeps {
        let _ = writeln!(
            md,
            "| {} | all | {} | | | | |",
            law(s.heading),
            share(&s.summary.outcomes.pass, s.summary.runs)
        );
        for c in &s.summary.criteria {
            let p = c.percentiles.map(|x| sig(x, 3));
            let _ = writeln!(
                md,
                "| {} | `{}` < {} | {} | {} | {} | {} | {} |",
                law(s.heading),
                c.criterion.metric.name(),
                sig(c.criterion.below, 3),
                share(&c.pass, s.summary.runs),
                p[0],
                p[1],
                p[2],
                p[3]
            );
        }
    }
    md
}

fn csv(t: &Torpedo) -> String {
    let mut out = csv_line(
        &[
            "scenario",
            "pitch",
            "heading",
            "depth_error_rms_m",
            "depth_error_max_m",
            "heading_error_rms_rad",
            "cross_track_rms_m",
            "settled_cross_track_max_m",
            "rudder_rms_rad",
            "rudder_saturated_share",
            "stern_planes_rms_rad",
            "error",
        ]
        .map(String::from),
    );
    for r in &t.runs {
        let mut f = vec![r.file.to_owned(), r.pitch.to_owned(), r.heading.to_owned()];
        match &r.result {
            Ok(res) => {
                let tm = res.torpedo.as_ref();
                let num = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:?}"));
                let path = tm.and_then(|t| t.path.as_ref());
                let fin = |name: &str| tm.and_then(|t| t.fins.iter().find(|f| f.name == name));
                f.push(num(tm.map(|t| t.depth_error_rms_m)));
                f.push(num(tm.map(|t| t.depth_error_max_m)));
                f.push(num(tm.map(|t| t.heading_error_rms_rad)));
                f.push(num(path.map(|p| p.cross_track_rms_m)));
                f.push(num(path.map(|p| p.settled_cross_track_max_m)));
                f.push(num(fin("rudder").map(|f| f.angle_rms_rad)));
                f.push(num(fin("rudder").map(|f| f.saturated_share)));
                f.push(num(fin("stern_planes").map(|f| f.angle_rms_rad)));
                f.push(String::new());
            }
            Err(e) => {
                f.extend(std::iter::repeat_n(String::new(), 8));
                f.push(e.clone());
            }
        }
        out.push_str(&csv_line(&f));
    }
    out
}
