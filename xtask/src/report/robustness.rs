//! Section 4 of the report, first part: the Monte Carlo sweeps (plant
//! perturbed, controller and allocator nominal) and their pass rates.

use std::fmt::Write as _;

use hmauv_model::Dof;

use super::data::ReportData;
use super::types::Section;
use crate::format::{cell, csv_line, pct, sig};
use crate::thresholds::CLAIM_THRESHOLD;

/// The sweeps' table, their failures, the deciding angle and the
/// histograms; robustness.csv.
pub fn section(d: &ReportData) -> Section {
    let thr = CLAIM_THRESHOLD;
    let mut md = String::new();
    let mut csv = csv_line(
        &[
            "controller",
            "condition",
            "sweep",
            "scenario",
            "runs",
            "completed",
            "failed",
            "pass_rate",
            "rot_nrmse_p5",
            "rot_nrmse_p50",
            "rot_nrmse_p95",
            "rot_nrmse_max",
            "median_nrmse_phi",
            "median_nrmse_theta",
            "median_nrmse_psi",
            "trans_rms_p5_m",
            "trans_rms_p50_m",
            "trans_rms_p95_m",
            "trans_rms_max_m",
            "error",
        ]
        .map(String::from),
    );
    let _ = write!(
        md,
        "Monte Carlo sweeps (`sweeps/*.toml`, seeded, the number of runs in the table's `runs` column, run in-process with `hmauv_scenarios::sweep`; \
         `cargo xtask sweep sweeps/<name>.toml` writes the per-run CSV). The *plant* is perturbed — every added-mass and damping derivative × (1 + U(−a, a)), \
         CG and CB each moved by up to a/20 m per axis (5 mm at ±10 %, 10 mm at ±20 %; as set in each sweep file), or a constant horizontal current from a uniformly random direction — while the controller and allocator keep the nominal model. \
         Controllers: the PID with Nelder–Mead-tuned gains (`scenarios/spiral_tuned.toml`; the paper also tuned its gains, in Simulink) and the strongest controller, sliding mode \
         (`scenarios/spiral_sliding_mode.toml`). Pass: the largest rotational NRMSE (by range of η_d, t ≥ 10 s) below {}; a failed run counts as not passing.\n\n\
         | controller | condition | runs | completed | failed | pass rate (rot. NRMSE < {}) | rot. NRMSE p50 | p95 | max | median NRMSE φ, θ, ψ | trans. RMS p50 | p95 | max |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        pct(thr),
        pct(thr)
    );
    let mut failures = Vec::new();
    for s in &d.sweeps {
        let c = &s.case;
        match &s.summary {
            Ok(m) => {
                let r = &m.rotational_nrmse_percentiles;
                let t = &m.translational_rms_percentiles_m;
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | **{}** | {} | {} | {} | {} | {} m | {} m | {} m |",
                    c.controller,
                    c.condition,
                    m.runs,
                    m.completed,
                    m.failures.len(),
                    pct(m.pass_rate),
                    pct(r[1]),
                    pct(r[2]),
                    pct(r[3]),
                    s.median_rot_dof().map(pct).join(", "),
                    sig(t[1], 3),
                    sig(t[2], 3),
                    sig(t[3], 3)
                );
                for (run, msg) in m.failures.iter().take(3) {
                    failures.push(format!("{} run {run}: {}", c.file, msg));
                }
                if m.failures.len() > 3 {
                    failures.push(format!("{}: {} more", c.file, m.failures.len() - 3));
                }
                let mut f = vec![
                    c.controller.to_owned(),
                    c.condition.to_owned(),
                    c.file.to_owned(),
                    s.scenario.clone(),
                    m.runs.to_string(),
                    m.completed.to_string(),
                    m.failures.len().to_string(),
                    format!("{:?}", m.pass_rate),
                ];
                f.extend(
                    r.iter()
                        .chain(&s.median_rot_dof())
                        .chain(t)
                        .map(|v| format!("{v:?}")),
                );
                f.push(String::new());
                csv.push_str(&csv_line(&f));
            }
            Err(e) => {
                let _ = writeln!(
                    md,
                    "| {} | {} | — | — | — | **sweep failed**: {} | — | — | — | — | — | — | — |",
                    c.controller,
                    c.condition,
                    cell(&e.to_string())
                );
                let mut f = vec![
                    c.controller.to_owned(),
                    c.condition.to_owned(),
                    c.file.to_owned(),
                    s.scenario.clone(),
                ];
                f.extend(std::iter::repeat_n(String::new(), 15));
                f.push(e.to_string());
                csv.push_str(&csv_line(&f));
            }
        }
    }
    md.push('\n');
    if failures.is_empty() {
        md.push_str("No run of any sweep failed.\n\n");
    } else {
        let _ = writeln!(md, "Failed runs (reason as recorded):\n");
        for f in &failures {
            let _ = writeln!(md, "- {}", cell(f));
        }
        md.push('\n');
    }
    let model_dofs: Vec<String> = d
        .sweeps
        .iter()
        .filter(|s| s.case.condition.contains("model") && !s.rot_dof.is_empty())
        .map(|s| {
            let m = s.median_rot_dof();
            let k = (0..3).max_by(|&a, &b| m[a].total_cmp(&m[b])).unwrap_or(0);
            format!("{}: {}", s.case.file, Dof::ALL[3 + k].name())
        })
        .collect();
    let _ = write!(
        md,
        "The median-per-DOF column shows which angle decides. Largest median under model uncertainty — {}. \
         A plausible cause (not isolated here): the CG and CB offsets add a restoring roll moment that the controllers' nominal model lacks, \
         acting on the vehicle's smallest inertia (I_x, K_ṗ = 0).\n\n",
        model_dofs.join("; ")
    );
    md.push_str("![robustness histograms](figures/robustness_histograms.png)\n\n");

    Section { markdown: md, csv }
}
