//! The nonlinear MPC against the targets it was built to
//! ([`crate::thresholds`]): the claim metrics of its run from rest, its
//! whole-run RMS error per DOF against the tuned PID's on the same run,
//! its commands checked against the thrust and tilt-rate limits at every
//! control instant, before the actuators clip them, and the observer variant's pass rate from the robustness
//! study. Formatting and counting only: the runs are `controller_nmpc`,
//! `controller_nmpc_sway_first` and `controller_pid_tuned` of
//! `crate::runs`.

use std::fmt::Write as _;

use hmauv_model::Dof;
use hmauv_scenarios::RunResult;

use super::data::ReportData;
use super::types::Section;
use crate::format::{RMS_COLUMNS, csv_line, pct, sig};
use crate::thresholds::{
    NMPC_LATE_ROT_NRMSE, NMPC_LATE_TRANS_RMS_M, NMPC_OBSERVER_PASS_RATE, NMPC_RMS_REDUCTION,
    NMPC_WHOLE_ROT_NRMSE,
};

/// The robustness study's sweep of the NMPC with the observer.
const OBSERVER_CASE: &str = "nmpc_dob_coef_10pct_cgcb_5mm";

/// One row of the targets table.
struct Target {
    what: String,
    bound: String,
    measured: String,
    met: bool,
}

/// The section (its Markdown; nmpc.csv holds the per-DOF comparison).
pub fn section(d: &ReportData) -> Section {
    let (Some(nmpc), Some(pid)) = (d.res("controller_nmpc"), d.res("controller_pid_tuned")) else {
        let why = format!(
            "{}; {}",
            d.failure("controller_nmpc"),
            d.failure("controller_pid_tuned")
        );
        return Section {
            markdown: format!("The NMPC's targets cannot be measured: {why}.\n"),
            csv: String::new(),
        };
    };
    let sway = d.res("controller_nmpc_sway_first");
    let mut targets = claim_targets(nmpc);
    let reductions = Dof::ALL.map(|k| reduction(pid, nmpc, k));
    let met_dofs: Vec<&str> = Dof::ALL
        .iter()
        .zip(&reductions)
        .filter(|(_, r)| **r >= NMPC_RMS_REDUCTION)
        .map(|(k, _)| k.name())
        .collect();
    targets.push(Target {
        what: "whole-run RMS error of each DOF below the tuned PID's".into(),
        bound: format!("≥ {} lower", pct(NMPC_RMS_REDUCTION)),
        measured: format!(
            "{}; met in {} of 6 ({})",
            Dof::ALL
                .iter()
                .zip(&reductions)
                .map(|(k, r)| format!("{} {}", k.name(), pct(*r)))
                .collect::<Vec<_>>()
                .join(", "),
            met_dofs.len(),
            if met_dofs.is_empty() {
                "none".to_owned()
            } else {
                met_dofs.join(", ")
            }
        ),
        met: met_dofs.len() == 6,
    });
    targets.push(limits_target(nmpc));
    targets.push(observer_target(d));
    let mut md = String::from(
        "The NMPC (`scenarios/spiral_nmpc.toml`, run `controller_nmpc`) from rest, against the targets it was built to (`xtask/src/thresholds.rs`); solve times are wall clock, not reproducible bit for bit, and are measured by `cargo bench -p hmauv-control --bench nmpc` and in each run's `summary.json`, not here.\n\n\
         | target | bound | measured | verdict |\n|---|---|---|---|\n",
    );
    for t in &targets {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |",
            t.what,
            t.bound,
            t.measured,
            if t.met { "met" } else { "**not met**" }
        );
    }
    md.push_str(&comparison(pid, nmpc, sway));
    Section {
        markdown: md,
        csv: csv(pid, nmpc, sway),
    }
}

/// The claim metrics' targets of the run.
fn claim_targets(r: &RunResult) -> Vec<Target> {
    let whole_rot = hmauv_scenarios::max_over(
        Dof::ROTATIONAL
            .iter()
            .map(|&k| r.metrics.whole[k].nrmse_range),
    );
    let late_rot = r.metrics.rotational_nrmse_range_max();
    let late_trans = r.metrics.translational_rms_max_m();
    let t = sig(r.metrics.transient_s, 3);
    vec![
        Target {
            what: "rotational NRMSE(range), largest of φ θ ψ, whole run".into(),
            bound: format!("≤ {}", pct(NMPC_WHOLE_ROT_NRMSE)),
            measured: pct(whole_rot),
            met: whole_rot <= NMPC_WHOLE_ROT_NRMSE,
        },
        Target {
            what: format!("rotational NRMSE(range), largest of φ θ ψ, t ≥ {t} s"),
            bound: format!("≤ {}", pct(NMPC_LATE_ROT_NRMSE)),
            measured: pct(late_rot),
            met: late_rot <= NMPC_LATE_ROT_NRMSE,
        },
        Target {
            what: format!("translational RMS, largest of x y z, t ≥ {t} s"),
            bound: format!("≤ {} m", sig(NMPC_LATE_TRANS_RMS_M, 3)),
            measured: format!("{} m", sig(late_trans, 3)),
            met: late_trans <= NMPC_LATE_TRANS_RMS_M,
        },
    ]
}

/// 1 − RMS_b/RMS_a of DOF `k` over the whole run.
fn reduction(a: &RunResult, b: &RunResult, k: Dof) -> f64 {
    1.0 - b.metrics.whole[k].rms / a.metrics.whole[k].rms
}

/// The NMPC + observer's claim-3 pass rate from the committed study.
fn observer_target(d: &ReportData) -> Target {
    let what = "with the observer, ±10 % coefficients + 5 mm CG/CB: claim-3 pass rate".to_owned();
    let bound = format!("≥ {}", pct(NMPC_OBSERVER_PASS_RATE));
    match d.study.iter().find(|c| c.case.name() == OBSERVER_CASE) {
        Some(c) => {
            let m = &c.summary;
            let ci = m.pass_rate_ci95.map_or("—".to_owned(), |[lo, hi]| {
                format!("[{}, {}]", pct(lo), pct(hi))
            });
            Target {
                what,
                bound,
                measured: format!(
                    "{}/{} = {} {ci} (95 % Wilson interval; sweep `{OBSERVER_CASE}`)",
                    m.passes,
                    m.runs,
                    pct(m.pass_rate)
                ),
                met: m.pass_rate >= NMPC_OBSERVER_PASS_RATE,
            }
        }
        None => Target {
            what,
            bound,
            measured: format!("sweep `{OBSERVER_CASE}` not in the study"),
            met: false,
        },
    }
}

/// The commands' limits: thrust commands within [f_min, f_max], tilt
/// commands within ω_max·T_c of the servo's angle (and a limited range),
/// counted on the commands before the actuators clip them
/// (`RunResult::commands_beyond_limits`; the actuator states are within
/// the limits whatever is commanded, so a log of them cannot fail).
fn limits_target(r: &RunResult) -> Target {
    let c = r.commands_beyond_limits;
    Target {
        what: "commands within the thrust limits, tilt commands within ω_max·T_c of the servo"
            .into(),
        bound: "at every control instant, before the actuators clip".into(),
        measured: format!(
            "{} thrust, {} tilt-rate and {} tilt-range commands beyond, over {} control instants",
            c.thrust, c.tilt_rate, c.tilt_range, r.control_steps
        ),
        met: c.total() == 0 && r.control_steps > 0,
    }
}

/// The whole-run RMS per DOF of the tuned PID, the NMPC and the NMPC with
/// its cost on y, with the reductions, and how much of the NMPC's squared
/// error accrues before the transient's end.
fn comparison(pid: &RunResult, nmpc: &RunResult, sway: Option<&RunResult>) -> String {
    let t = sig(nmpc.metrics.transient_s, 3);
    let mut md = format!(
        "\nWhole-run RMS error per DOF (m, rad), from rest; \"share before {t} s\" is the part of the NMPC's whole-run ∫e² that accrues before t = {t} s:\n\n\
         | run | x | y | z | φ | θ | ψ |\n|---|---|---|---|---|---|---|\n"
    );
    let rms = |r: &RunResult| Dof::ALL.map(|k| sig(r.metrics.whole[k].rms, 3));
    let less = |r: &RunResult| Dof::ALL.map(|k| pct(reduction(pid, r, k)));
    let mut rows = vec![
        ("tuned PID (`controller_pid_tuned`)".to_owned(), rms(pid)),
        ("NMPC (`controller_nmpc`)".to_owned(), rms(nmpc)),
        (
            "NMPC: reduction against the tuned PID".to_owned(),
            less(nmpc),
        ),
        (
            format!("NMPC: share before {t} s"),
            Dof::ALL.map(|k| pct(early_share(nmpc, k))),
        ),
    ];
    if let Some(s) = sway {
        rows.push((
            "NMPC, cost on y (`controller_nmpc_sway_first`)".to_owned(),
            rms(s),
        ));
        rows.push((
            "NMPC, cost on y: reduction against the tuned PID".to_owned(),
            less(s),
        ));
    }
    for (name, cells) in &rows {
        let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
    }
    if let Some(s) = sway {
        let _ = writeln!(
            md,
            "\nWith its cost on y, the same planner brings y's whole-run RMS to {} m ({} below the tuned PID's {} m; the target asks for at most {} m), and {} of that run's ∫e_y² accrues before t = {t} s.",
            sig(s.metrics.whole[Dof::Y].rms, 3),
            pct(reduction(pid, s, Dof::Y)),
            sig(pid.metrics.whole[Dof::Y].rms, 3),
            sig(
                (1.0 - NMPC_RMS_REDUCTION) * pid.metrics.whole[Dof::Y].rms,
                3
            ),
            pct(early_share(s, Dof::Y)),
        );
    }
    md
}

/// The share of DOF `k`'s whole-run ISE that accrues before the
/// transient's end.
fn early_share(r: &RunResult, k: Dof) -> f64 {
    let whole = r.metrics.whole[k].ise;
    let late = r.metrics.after_transient[k].ise;
    if whole > 0.0 {
        (whole - late) / whole
    } else {
        0.0
    }
}

/// nmpc.csv: the whole-run RMS per DOF of the three runs.
fn csv(pid: &RunResult, nmpc: &RunResult, sway: Option<&RunResult>) -> String {
    let mut header = vec!["run".to_owned()];
    header.extend(RMS_COLUMNS.map(String::from));
    let mut out = csv_line(&header);
    let runs = [
        Some(("controller_pid_tuned", pid)),
        Some(("controller_nmpc", nmpc)),
        sway.map(|s| ("controller_nmpc_sway_first", s)),
    ];
    for (name, r) in runs.into_iter().flatten() {
        let mut fields = vec![name.to_owned()];
        fields.extend(Dof::ALL.map(|k| sig(r.metrics.whole[k].rms, 6)));
        out.push_str(&csv_line(&fields));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmauv_model::{BodyVelocity, NedPose};
    use hmauv_scenarios::MetricsAccumulator;

    /// A run's result with `control_steps` periods and nothing beyond a
    /// limit (its metrics are those of no samples; the row reads none).
    fn run_result(control_steps: u64) -> RunResult {
        RunResult {
            torpedo: None,
            metrics: MetricsAccumulator::new(0.01, 0.0).finish(),
            alloc_nan_periods: 0,
            alloc_limited_periods: 0,
            actuator_limited_periods: 0,
            commands_beyond_limits: Default::default(),
            mean_wrench_residual: 0.0,
            control_steps,
            integration_steps: 10 * control_steps,
            navigation: None,
            faults: Vec::new(),
            loss_of_control: None,
            monitor: None,
            final_eta: NedPose(nalgebra::Vector6::zeros()),
            final_nu: BodyVelocity::zeros(),
            solver: None,
            solve_time: None,
        }
    }

    /// A run whose commands went beyond one limit once fails the row; a
    /// run with none passes; a run of no control instants cannot pass.
    #[test]
    fn val_limits_target_fails_on_any_command_beyond() {
        let clean = run_result(8000);
        assert!(limits_target(&clean).met);
        for k in 0..3 {
            let mut r = clean.clone();
            let c = &mut r.commands_beyond_limits;
            *[&mut c.thrust, &mut c.tilt_rate, &mut c.tilt_range][k] = 1;
            let t = limits_target(&r);
            assert!(!t.met, "{}", t.measured);
        }
        assert!(!limits_target(&run_result(0)).met);
    }
}
