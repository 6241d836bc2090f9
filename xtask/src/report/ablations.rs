//! Section 3 of the report: the spiral ablations, one factor changed at a
//! time from the baseline, with the errors after the transient and over
//! the late window.

use std::fmt::Write as _;

use hmauv_model::Dof;
use hmauv_scenarios::RunResult;
use hmauv_scenarios::max_over;

use super::conditions::conditions;
use super::data::ReportData;
use super::metrics::{
    late_window, rms_disp, rot_nrmse, trans_rms, window_rot_nrmse, window_trans_rms,
};
use super::types::Section;
use crate::format::{DEG_PER_RAD as DEG, cell, csv_line, pct, sig};
use crate::runs;

/// Claim 2's error budget: the baseline's largest translational RMS after
/// the transient against the same with one cause removed, and the cause
/// that removes most. Causes from the ablations (ideal actuators, the
/// control period, feedforward) and from the sensitivity study (the best
/// bandwidth, and the largest thrust and tilt-rate limits tried).
/// Claim 2's causes: (what, the largest translational RMS with it
/// removed, m).
pub fn claim2_causes(d: &ReportData) -> Vec<(String, f64)> {
    let best = |kind: crate::sensitivity::SensKind| {
        d.sens
            .iter()
            .filter(|p| p.kind == kind)
            .filter_map(|p| p.outcome.as_ref().ok().map(|o| (p.x, o.1)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    };
    let largest = |kind: crate::sensitivity::SensKind| {
        d.sens
            .iter()
            .filter(|p| p.kind == kind)
            .max_by(|a, b| a.x.total_cmp(&b.x))
            .and_then(|p| p.outcome.as_ref().ok().map(|o| (p.x, o.1)))
    };
    let largest_limit = largest(crate::sensitivity::SensKind::ThrustLimit);
    let largest_rate = largest(crate::sensitivity::SensKind::TiltRateLimit);
    let mut causes: Vec<(String, f64)> = Vec::new();
    for (id, what) in [
        (
            "actuators_ideal",
            "the actuators' lag and limits (ideal actuators)",
        ),
        ("control_period_1ms", "the 10 ms control period (1 ms)"),
        (
            "controller_pid_ff",
            "the feedback-only PID's tracking lag (computed-torque feedforward added)",
        ),
    ] {
        if let Some(r) = d.res(id) {
            causes.push((format!("{what}, `{id}`"), trans_rms(r)));
        }
    }
    if let Some((x, v)) = best(crate::sensitivity::SensKind::Bandwidth) {
        causes.push((
            format!(
                "the bandwidth (the sensitivity study's best ω_n, {} rad/s)",
                sig(x, 3)
            ),
            v,
        ));
    }
    if let Some((x, v)) = largest_limit {
        causes.push((
            format!("the thrust limit (× {}, the largest tried)", sig(x, 3)),
            v,
        ));
    }
    if let Some((x, v)) = largest_rate {
        causes.push((
            format!("the tilt-rate limit (× {}, the largest tried)", sig(x, 3)),
            v,
        ));
    }
    causes
}

/// The cause that removes most of claim 2's error.
pub fn claim2_dominant(d: &ReportData) -> Option<(String, f64)> {
    claim2_causes(d)
        .into_iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

fn claim2_budget(d: &ReportData) -> String {
    let Some(base) = d.res("baseline").map(trans_rms) else {
        return String::new();
    };
    let causes = claim2_causes(d);
    let Some((top, top_v)) = claim2_dominant(d) else {
        return String::new();
    };
    let items: Vec<String> = causes
        .iter()
        .map(|(what, v)| {
            let change = v / base - 1.0;
            let sign = if change > 0.0 { "+" } else { "" };
            format!("{what}: {} m ({sign}{})", sig(*v, 3), pct(change))
        })
        .collect();
    format!(
        "**Claim 2's error budget.** The baseline's largest translational RMS after the transient, {} m, with one cause removed at a time: {}. The dominant cause is {top}, which leaves {} m ({} of the baseline's).\n\n",
        sig(base, 3),
        items.join("; "),
        sig(top_v, 3),
        pct(top_v / base)
    )
}

/// Section 3: one row per spiral configuration.
pub fn section(d: &ReportData) -> Section {
    let tr = sig(d.transient_s(), 3);
    let late = sig(super::metrics::LATE_WINDOW_S, 3);
    let settling = d
        .baseline_grid_run()
        .map(|r| {
            r.settling_s.map_or_else(
                || {
                    "The baseline's start from rest never settles into the grid subsection's band"
                        .to_owned()
                },
                |t| {
                    format!(
                        "The baseline's start from rest settles at {} s (grid subsection)",
                        sig(t, 3)
                    )
                },
            )
        })
        .unwrap_or_else(|| "The baseline has no grid run".to_owned());
    let mut md = format!(
        "RMS error per DOF for t ≥ {tr} s (x, y, z in m; φ, θ, ψ in degrees), the largest rotational NRMSE (by range of η_d), the RMS attitude angle 2·acos|q_d·q|, the allocator's NaN periods, the control periods in which the actuators limited a step (a thrust clipped, a servo at its rate limit or a tilt at a range end) and the mean wrench residual ‖τ̄_applied − τ_cmd‖/‖τ_cmd‖ over the periods (τ̄_applied the period's mean applied wrench). Each row changes one thing from the baseline unless it says otherwise. {settling}; the last column, over t ≥ {late} s (computed from the time series), compares the configurations later in the run.\n\n\
         | run | change | x | y | z | φ | θ | ψ | rot NRMSE max | att. angle | NaN periods | actuator-limited periods | wrench residual | t ≥ {late} s: trans RMS max, rot NRMSE max | status |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut header = vec![
        "id".to_owned(),
        "group".into(),
        "label".into(),
        "status".into(),
    ];
    for n in Dof::ALL.map(Dof::name) {
        for m in ["rms", "max_abs", "nrmse_range", "nrmse_rms"] {
            header.push(format!("{n}_{m}"));
        }
    }
    header.extend(
        [
            "rot_nrmse_range_max",
            "trans_rms_max_m",
            "attitude_angle_rms_rad",
            "alloc_nan_periods",
            "alloc_limited_periods",
            "actuator_limited_periods",
            "mean_wrench_residual",
            "trans_rms_max_m_t_ge_20s",
            "rot_nrmse_range_max_t_ge_20s",
            "conditions",
        ]
        .map(String::from),
    );
    let mut csv = csv_line(&header);
    for r in &d.ablations {
        let cond = r.scenario.as_ref().map(conditions).unwrap_or_default();
        match &r.outcome {
            runs::Outcome::Done(x) => {
                let a = &x.metrics.after_transient;
                let w20 = late_window(r);
                let _ = writeln!(
                    md,
                    "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {}° | {} | {} of {} | {} | {} m, {} | ok |",
                    r.spec.id,
                    cell(r.spec.label),
                    sig(rms_disp(&a[Dof::X], Dof::X), 3),
                    sig(rms_disp(&a[Dof::Y], Dof::Y), 3),
                    sig(rms_disp(&a[Dof::Z], Dof::Z), 3),
                    sig(rms_disp(&a[Dof::Roll], Dof::Roll), 3),
                    sig(rms_disp(&a[Dof::Pitch], Dof::Pitch), 3),
                    sig(rms_disp(&a[Dof::Yaw], Dof::Yaw), 3),
                    pct(rot_nrmse(x)),
                    sig(x.metrics.attitude_angle_after_transient.rms * DEG, 3),
                    x.alloc_nan_periods,
                    x.actuator_limited_periods,
                    x.control_steps,
                    pct(x.mean_wrench_residual),
                    sig(window_trans_rms(&w20), 3),
                    pct(window_rot_nrmse(&w20))
                );
                let mut f = vec![
                    r.spec.id.to_owned(),
                    r.spec.group.into(),
                    r.spec.label.into(),
                    "ok".into(),
                ];
                for m in a {
                    f.extend([m.rms, m.max_abs, m.nrmse_range, m.nrmse_rms].map(|v| sig(v, 6)));
                }
                f.extend([
                    sig(rot_nrmse(x), 6),
                    sig(trans_rms(x), 6),
                    sig(x.metrics.attitude_angle_after_transient.rms, 6),
                ]);
                f.extend([
                    x.alloc_nan_periods.to_string(),
                    x.alloc_limited_periods.to_string(),
                    x.actuator_limited_periods.to_string(),
                    sig(x.mean_wrench_residual, 6),
                    sig(window_trans_rms(&w20), 6),
                    sig(window_rot_nrmse(&w20), 6),
                    cond,
                ]);
                csv.push_str(&csv_line(&f));
            }
            runs::Outcome::Failed(m) => {
                let _ = writeln!(
                    md,
                    "| `{}` | {} | — | — | — | — | — | — | — | — | — | — | — | — | **failed**: {} |",
                    r.spec.id,
                    cell(r.spec.label),
                    cell(&m.to_string())
                );
                let mut f = vec![
                    r.spec.id.to_owned(),
                    r.spec.group.into(),
                    r.spec.label.into(),
                    format!("failed: {m}"),
                ];
                f.extend(std::iter::repeat_n(String::new(), 24 + 8));
                f.push(cond);
                csv.push_str(&csv_line(&f));
            }
        }
    }
    md.push('\n');
    md.push_str(&claim2_budget(d));
    md.push_str(&tuning_comparison(d));
    Section { markdown: md, csv }
}

/// The tuned PID's figures on the judged spiral with its held-out gains
/// (the ones every bundled scenario flies) beside gains tuned on that
/// spiral itself: how much of the tuned figure is fitting.
fn tuning_comparison(d: &ReportData) -> String {
    let (Some(held), Some(inside)) = (
        d.res("controller_pid_tuned"),
        d.res("controller_pid_tuned_in_sample"),
    ) else {
        return format!(
            "\nThe tuned gains cannot be compared: {}; {}.\n",
            d.failure("controller_pid_tuned"),
            d.failure("controller_pid_tuned_in_sample")
        );
    };
    let tr = sig(d.transient_s(), 3);
    let whole_rot = |r: &RunResult| {
        max_over(
            Dof::ROTATIONAL
                .iter()
                .map(|&k| r.metrics.whole[k].nrmse_range),
        )
    };
    let omega = d.baseline_omega_name();
    let mut md = format!(
        "Tuned gains on the judged spiral (ω = {omega}, from rest), tuned held out (`controller_pid_tuned`: on ω = π/16, r_ψ = 0.15 rad/s; the gains every bundled scenario flies) and in sample (`controller_pid_tuned_in_sample`: on this spiral), both with the constrained allocator they fly with:\n\n\
         | gains | rot NRMSE max, t ≥ {tr} s | rot NRMSE max, whole run | trans RMS max, t ≥ {tr} s (m) |\n|---|---|---|---|\n"
    );
    for (name, r) in [("held out", held), ("in sample", inside)] {
        let _ = writeln!(
            md,
            "| {name} | {} | {} | {} |",
            pct(r.metrics.rotational_nrmse_range_max()),
            pct(whole_rot(r)),
            sig(r.metrics.translational_rms_max_m(), 3)
        );
    }
    md
}
