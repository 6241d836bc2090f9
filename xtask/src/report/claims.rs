//! Section 1 of the report: the paper's five claims, each with what was
//! measured, the metric, the conditions and a verdict.

use std::fmt::Write as _;

use hmauv_model::{Dof, PerDof};
use hmauv_scenarios::{RunResult, max_over};

use super::data::ReportData;
use super::grid::verdict_text;
use super::metrics::{
    NO_METRICS, late_window, rot_argmax, rot_argmax_nrmse, rot_nrmse, rot_nrmse_rms, trans_rms,
    window_rot_nrmse, window_trans_rms,
};
use super::types::Section;
use crate::format::{DEG_PER_RAD as DEG, cell, csv_line, pct, sig};
use crate::grid;
use crate::runs::STEP_AMPLITUDE;
use crate::thresholds::{CLAIM_THRESHOLD, STEP_TOL, ZERO_DEVIATION_M};

/// A claims-table row.
struct Claim {
    no: usize,
    claim: &'static str,
    measured: String,
    metric: String,
    conditions: String,
    verdict: String,
}

pub fn list_or_none(ids: &[&str]) -> String {
    if ids.is_empty() {
        "none".into()
    } else {
        ids.iter()
            .map(|s| format!("`{s}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// Claim 1's steps: the largest error of a stepped DOF after the
/// transient relative to its step, with the DOF's name, and the steps
/// whose run stopped.
pub fn worst_step(d: &ReportData) -> ((f64, &'static str), Vec<&'static str>) {
    let mut worst = (0.0_f64, "none");
    let mut failed = Vec::new();
    for (i, r) in d.steps.iter().enumerate() {
        match r.result() {
            Some(res) => {
                let dof = Dof::ALL[i];
                let rel = res.metrics.after_transient[dof].max_abs / STEP_AMPLITUDE[dof];
                if rel > worst.0 {
                    worst = (rel, dof.name());
                }
            }
            None => failed.push(r.spec.id),
        }
    }
    (worst, failed)
}

/// The finished ablations whose result passes `ok`.
pub fn passing(d: &ReportData, ok: impl Fn(&RunResult) -> bool) -> Vec<&str> {
    d.ablations
        .iter()
        .filter(|r| r.result().is_some_and(&ok))
        .map(|r| r.spec.id)
        .collect()
}

/// Claim 5's pair of runs as printed (with, without the Eq. 18 term, and
/// their attitude state): the Euler-angle state of the baseline where
/// both finish, else both again in the quaternion state, which the
/// singularity's message advises; one state for both runs either way.
pub fn claim5_printed_pair(d: &ReportData) -> (&'static str, &'static str, &'static str) {
    if d.res("alloc_as_published").is_some() && d.res("eq18_as_published_without").is_some() {
        (
            "alloc_as_published",
            "eq18_as_published_without",
            "Euler-angle",
        )
    } else {
        (
            "eq18_as_published_quaternion",
            "eq18_as_published_without_quaternion",
            "quaternion",
        )
    }
}

/// The finished ablations flown by a PID (with or without feedforward),
/// each configuration once: a run whose per-DOF errors equal an earlier
/// one's bit for bit (the baseline, `alloc_paper_corrected` and
/// `attitude_quaternion` fly the same loop) counts once.
fn distinct_pid_runs(d: &ReportData) -> Vec<&RunResult> {
    use hmauv_scenarios::ControllerSpec;
    let mut seen: Vec<[u64; 6]> = Vec::new();
    let mut out = Vec::new();
    for r in &d.ablations {
        let pid = r.scenario.as_ref().is_some_and(|s| {
            matches!(
                s.controller,
                ControllerSpec::Pid { .. } | ControllerSpec::PidFeedforward { .. }
            )
        });
        let Some(x) = r.result().filter(|_| pid) else {
            continue;
        };
        let key = Dof::ALL.map(|k| x.metrics.after_transient[k].rms.to_bits());
        if !seen.contains(&key) {
            seen.push(key);
            out.push(x);
        }
    }
    out
}

/// Section 1: the five claims, measured.
pub fn section(d: &ReportData) -> Section {
    let mut rows = Vec::new();
    let base_cond = d.baseline_conditions();
    let tr = sig(d.transient_s(), 3);
    let step_tr = sig(crate::runs::STEP_TRANSIENT_S, 3);

    // (1) six DOF from three tilting thrusters.
    let (worst, failed_steps) = worst_step(d);
    let c = &d.ctrl;
    let steps_ok = failed_steps.is_empty() && worst.0 < STEP_TOL;
    rows.push(Claim {
        no: 1,
        claim: "three tilting thrusters control all six DOF",
        measured: format!(
            "rank B = {}, cond₂(B) = {}, σ_min = {}; worst step: max |e| after {step_tr} s = {} of the step ({})",
            c.rank,
            sig(c.cond, 3),
            sig(c.sigma_min, 3),
            pct(worst.0),
            worst.1
        ),
        metric: format!(
            "rank and 2-norm condition number of the 6×6 configuration matrix B (τ = B u, u = thrust components); per-DOF smoothed step ({} m / {}, {} s rise), max |e| of the stepped DOF for t ≥ {step_tr} s relative to the step",
            sig(STEP_AMPLITUDE[Dof::X], 3),
            crate::format::deg(STEP_AMPLITUDE[Dof::Roll], 3),
            sig(crate::runs::STEP_RISE_S, 3)
        ),
        conditions: format!("vehicles/hm_auv.toml thruster layout; steps with {base_cond}"),
        verdict: if c.rank == 6 && steps_ok {
            format!("holds: B has full rank, every DOF's step is tracked to < {}", pct(STEP_TOL))
        } else if c.rank == 6 {
            format!("holds for B (full rank) but not every step settles: {}", if failed_steps.is_empty() { format!("worst {} ({})", pct(worst.0), worst.1) } else { list_or_none(&failed_steps) })
        } else {
            "fails: B is rank-deficient".into()
        },
    });

    let w20 = d
        .run("baseline")
        .map_or(PerDof([NO_METRICS; 6]), late_window);
    // (2) zero translational deviation.
    let zero_ok = passing(d, |x| trans_rms(x) < ZERO_DEVIATION_M);
    let best = d
        .ablations
        .iter()
        .filter_map(|r| r.result().map(|x| (trans_rms(x), r.spec.id)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    rows.push(match d.res("baseline") {
        Some(b) => {
            let tr = trans_rms(b);
            let a = &b.metrics.after_transient;
            Claim {
                no: 2,
                claim: "zero translational deviation on the spiral (Fig. 4–5)",
                measured: format!(
                    "RMS x, y, z = {}, {}, {} m (max |e| {} m); whole run incl. transient {} m; for t ≥ 20 s: {} m",
                    sig(a[Dof::X].rms, 3),
                    sig(a[Dof::Y].rms, 3),
                    sig(a[Dof::Z].rms, 3),
                    sig(max_over(Dof::TRANSLATIONAL.iter().map(|&d| a[d].max_abs)), 3),
                    sig(max_over(Dof::TRANSLATIONAL.iter().map(|&d| b.metrics.whole[d].rms)), 3),
                    sig(window_trans_rms(&w20), 3)
                ),
                metric: format!("largest per-axis RMS position error for t ≥ {} s; \"zero\" read as < {} m", sig(d.transient_s(), 3), sig(ZERO_DEVIATION_M, 1)),
                conditions: base_cond.clone(),
                verdict: if tr < ZERO_DEVIATION_M {
                    "holds".into()
                } else if zero_ok.is_empty() {
                    format!("fails ({} m); in no configuration tried (best `{}`: {} m)", sig(tr, 3), best.map_or("-", |b| b.1), sig(best.map_or(f64::NAN, |b| b.0), 3))
                } else {
                    format!("fails in the baseline ({} m); holds only with {}", sig(tr, 3), list_or_none(&zero_ok))
                },
            }
        }
        None => Claim { no: 2, claim: "zero translational deviation", measured: d.failure("baseline"), metric: String::new(), conditions: base_cond.clone(), verdict: "not measured".into() },
    });

    // (3) rotational error below 5 %.
    let rot_ok = passing(d, |x| rot_nrmse(x) < CLAIM_THRESHOLD);
    rows.push(match d.res("baseline") {
        Some(b) => {
            let a = &b.metrics.after_transient;
            let v = rot_nrmse(b);
            let pi16 = d.res("omega_pi16").map_or("failed".to_owned(), |x| pct(rot_nrmse(x)));
            Claim {
                no: 3,
                claim: "rotational error below 5 % (Fig. 6)",
                measured: format!(
                    "NRMSE_range φ, θ, ψ = {}, {}, {} (max {}); whole run incl. transient: max {}; other normalisations: NRMSE by RMS of η_d max {}, RMS attitude angle {}°; for t ≥ 20 s: NRMSE_range max {}; ω = π/16: {}",
                    pct(a[Dof::Roll].nrmse_range),
                    pct(a[Dof::Pitch].nrmse_range),
                    pct(a[Dof::Yaw].nrmse_range),
                    pct(v),
                    pct(window_rot_nrmse(&b.metrics.whole)),
                    pct(rot_nrmse_rms(b)),
                    sig(b.metrics.attitude_angle_after_transient.rms * DEG, 3),
                    pct(window_rot_nrmse(&w20)),
                    pi16
                ),
                metric: format!("largest over φ, θ, ψ of RMS(e)/(max η_d − min η_d), t ≥ {tr} s (the paper states no metric)"),
                conditions: base_cond.clone(),
                verdict: {
                    let late = window_rot_nrmse(&w20);
                    let late_txt = if late < CLAIM_THRESHOLD { format!("; holds for t ≥ 20 s ({}), so the start-up transient decides", pct(late)) } else { String::new() };
                    if v < CLAIM_THRESHOLD {
                        "holds".into()
                    } else if rot_ok.is_empty() {
                        format!("fails ({}) in every configuration tried{late_txt}", pct(v))
                    } else {
                        format!("fails in the baseline ({}){late_txt}; holds after {tr} s only with {}", pct(v), list_or_none(&rot_ok))
                    }
                },
            }
        }
        None => Claim { no: 3, claim: "rotational error below 5 %", measured: d.failure("baseline"), metric: String::new(), conditions: base_cond.clone(), verdict: "not measured".into() },
    });

    // (4) most deviation in pitch.
    let pid = distinct_pid_runs(d);
    let pitch_max = pid.iter().filter(|x| rot_argmax(x) == Dof::Pitch).count();
    let pitch_max_n = pid
        .iter()
        .filter(|x| rot_argmax_nrmse(x) == Dof::Pitch)
        .count();
    let n_done = pid.len();
    rows.push(match d.res("baseline") {
        Some(b) => {
            let a = &b.metrics.after_transient;
            let k = rot_argmax(b);
            let kn = rot_argmax_nrmse(b);
            let pub_txt = d.res("all_as_published").map_or_else(|| "failed".to_owned(), |p| format!("{} by RMS, {} by NRMSE", rot_argmax(p).name(), rot_argmax_nrmse(p).name()));
            Claim {
                no: 4,
                claim: "most of the deviation is in pitch",
                measured: format!(
                    "RMS φ, θ, ψ = {}°, {}°, {}° → largest {}; NRMSE_range {}, {}, {} → largest {}; all as printed: largest {}; pitch largest in {} (RMS) and {} (NRMSE) of {} distinct finished PID configurations",
                    sig(a[Dof::Roll].rms * DEG, 3),
                    sig(a[Dof::Pitch].rms * DEG, 3),
                    sig(a[Dof::Yaw].rms * DEG, 3),
                    k.name(),
                    pct(a[Dof::Roll].nrmse_range),
                    pct(a[Dof::Pitch].nrmse_range),
                    pct(a[Dof::Yaw].nrmse_range),
                    kn.name(),
                    pub_txt,
                    pitch_max,
                    pitch_max_n,
                    n_done
                ),
                metric: format!("argmax over φ, θ, ψ of the RMS angle error, and of the NRMSE by range of η_d (φ_d spans {}, θ_d {} over the window), t ≥ {tr} s", crate::format::deg(a[Dof::Roll].nrmse_range.recip() * a[Dof::Roll].rms, 3), crate::format::deg(a[Dof::Pitch].nrmse_range.recip() * a[Dof::Pitch].rms, 3)),
                conditions: base_cond.clone(),
                verdict: match (k == Dof::Pitch, kn == Dof::Pitch) {
                    (true, true) => "holds by both metrics".into(),
                    (false, true) => format!("holds only when normalised by the desired range (θ largest in {} of {} distinct PID configurations); in absolute RMS the largest is {}", pitch_max_n, n_done, k.name()),
                    (true, false) => format!("holds only in absolute RMS; normalised by range the largest is {}", kn.name()),
                    (false, false) => format!("fails: the largest deviation is in {} (RMS) / {} (NRMSE)", k.name(), kn.name()),
                },
            }
        }
        None => Claim { no: 4, claim: "most deviation in pitch", measured: d.failure("baseline"), metric: String::new(), conditions: base_cond.clone(), verdict: "not measured".into() },
    });

    // (5) Eq. 18 reduces the pitch deviation.
    let th = |id: &str| {
        d.res(id)
            .map(|r| r.metrics.after_transient[Dof::Pitch].rms * DEG)
    };
    let pair = |with: &str, without: &str| -> String {
        match (th(with), th(without)) {
            (Some(a), Some(b)) => format!("θ RMS {}° with, {}° without", sig(a, 3), sig(b, 3)),
            _ => format!(
                "{} / {}",
                th(with).map_or(d.failure(with), |v| sig(v, 3)),
                th(without).map_or(d.failure(without), |v| sig(v, 3))
            ),
        }
    };
    let (with_id, without_id, state) = claim5_printed_pair(d);
    let printed = (th(with_id), th(without_id));
    let corrected = (th("alloc_paper_corrected"), th("eq18_corrected_without"));
    let reduces = |p: (Option<f64>, Option<f64>)| matches!(p, (Some(a), Some(b)) if a < b);
    rows.push(Claim {
        no: 5,
        claim: "the sway–yaw term of Eq. 18 reduces the pitch deviation",
        measured: format!(
            "as printed (Eq. 17–20), Euler-angle state: {}; as printed, quaternion state: {}; corrected superposition: {}",
            pair("alloc_as_published", "eq18_as_published_without"),
            pair("eq18_as_published_quaternion", "eq18_as_published_without_quaternion"),
            pair("alloc_paper_corrected", "eq18_corrected_without")
        ),
        metric: format!("RMS pitch error, t ≥ {tr} s, allocation with and without the Eq. 18 term (everything else the baseline)"),
        conditions: "baseline loop; allocator as printed (NaN periods hold the last command) or corrected, with/without Eq. 18".into(),
        verdict: match (reduces(printed), reduces(corrected)) {
            _ if printed.0.is_none() || printed.1.is_none() => format!(
                "undefined as printed: the printed allocation's runs stop in either attitude state; {}",
                if reduces(corrected) { "holds with the corrected form of the term" } else { "fails with the corrected form too" }
            ),
            (true, true) => match d.res(with_id) {
                Some(p) if rot_nrmse(p) > CLAIM_THRESHOLD => format!(
                    "holds, as printed and corrected; but the printed allocation tracks nothing either way (rot NRMSE {} with the term)",
                    pct(rot_nrmse(p))
                ),
                _ => "holds, as printed and corrected".into(),
            },
            (true, false) => "holds only for the printed allocation; with the corrected allocation the term does not reduce pitch".into(),
            (false, true) => format!("fails as printed ({state} state); holds only with the corrected form of the term"),
            (false, false) => "fails: the term does not reduce the pitch deviation, printed or corrected".into(),
        },
    });

    // Claims 2–4 also carry their verdict over the grid of the report's
    // own choices (next subsection).
    for r in &mut rows {
        let t = match r.no {
            2 => grid::claim2(&d.grid),
            3 => grid::claim3(&d.grid),
            4 => grid::claim4(&d.grid),
            _ => continue,
        };
        r.verdict = format!("baseline: {}; {}", r.verdict, verdict_text(&t));
    }
    let mut md = String::from(
        "| # | claim (paper) | measured | metric | conditions | verdict |\n|---|---|---|---|---|---|\n",
    );
    let mut csv =
        csv_line(&["no", "claim", "measured", "metric", "conditions", "verdict"].map(String::from));
    for r in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | **{}** |",
            r.no,
            cell(r.claim),
            cell(&r.measured),
            cell(&r.metric),
            cell(&r.conditions),
            cell(&r.verdict)
        );
        csv.push_str(&csv_line(&[
            r.no.to_string(),
            r.claim.into(),
            r.measured.clone(),
            r.metric.clone(),
            r.conditions.clone(),
            r.verdict.clone(),
        ]));
    }
    Section { markdown: md, csv }
}
