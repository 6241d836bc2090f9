//! The regression snapshot: the metric tables at 3 significant figures,
//! so that a change in any crate shows up as a reviewable diff.

use std::fmt::Write as _;

use super::data::ReportData;
use super::metrics::{rot_nrmse, trans_rms};
use crate::format::snap;

/// The metric tables rounded to 3 significant figures (`~0` for
/// round-off), for the insta snapshot of the regression test.
pub fn snapshot(d: &ReportData) -> String {
    let mut s = String::from(
        "# metric tables, 3 significant figures (regenerate: cargo xtask report; review with cargo insta review)\n\n## ablations: id status | rms after transient x y z (m) phi theta psi (rad) | rot_nrmse_max trans_rms_max nan_periods\n",
    );
    for r in d.ablations.iter().chain(&d.steps) {
        match r.result() {
            Some(x) => {
                let a = &x.metrics.after_transient;
                let _ = writeln!(
                    s,
                    "{} ok | {} | {} {} {}",
                    r.spec.id,
                    a.iter()
                        .map(|m| snap(m.rms, 3))
                        .collect::<Vec<_>>()
                        .join(" "),
                    snap(rot_nrmse(x), 3),
                    snap(trans_rms(x), 3),
                    x.alloc_nan_periods
                );
            }
            None => {
                let _ = writeln!(s, "{} failed", r.spec.id);
            }
        }
    }
    let e = &d.energy;
    let _ = writeln!(
        s,
        "\n## energy drift: correct_rk4 eq10_rk4 correct_euler eq10_euler\n{} {} {} {}",
        snap(e.correct_rk4, 3),
        snap(e.eq10_rk4, 3),
        snap(e.correct_euler, 3),
        snap(e.eq10_euler, 3)
    );
    let _ = writeln!(
        s,
        "\n## J label swap: mean max\n{} {}",
        snap(d.swap.mean, 3),
        snap(d.swap.max, 3)
    );
    let _ = writeln!(
        s,
        "\n## B: rank cond sigma_min\n{} {} {}",
        d.ctrl.rank,
        snap(d.ctrl.cond, 3),
        snap(d.ctrl.sigma_min, 3)
    );
    let _ = writeln!(
        s,
        "\n## robustness: sweep completed failed passes/runs ci95_lo ci95_hi rot_p50 rot_p95 trans_p50"
    );
    for r in &d.study {
        let m = &r.summary;
        let [lo, hi] = m.pass_rate_ci95.unwrap_or([f64::NAN; 2]);
        let _ = writeln!(
            s,
            "{} {} {} {}/{} {} {} {} {} {}",
            r.case.name(),
            m.completed,
            m.failures.len(),
            m.passes,
            m.runs,
            snap(lo, 3),
            snap(hi, 3),
            snap(m.rotational_nrmse_percentiles[1], 3),
            snap(m.rotational_nrmse_percentiles[2], 3),
            snap(m.translational_rms_percentiles_m[1], 3)
        );
    }
    let _ = writeln!(
        s,
        "\n## verdict grid: claim holds/measured points, not measured"
    );
    for (name, t) in [
        ("claim2", crate::grid::claim2(&d.grid)),
        ("claim3", crate::grid::claim3(&d.grid)),
        ("claim4", crate::grid::claim4(&d.grid)),
    ] {
        let _ = writeln!(s, "{name} {}/{}, {}", t.holds, t.measured(), t.not_measured);
    }
    let _ = writeln!(
        s,
        "\n## verdict grid runs: config whole_rot_range rot_range_10s settling_s"
    );
    for r in &d.grid {
        let label = super::grid::config_label(r);
        match (&r.windows, &r.spiral) {
            (Ok(ws), Some(sp)) => {
                let m = |k: usize| {
                    snap(
                        crate::grid::claim3_metric(&ws[k], sp, crate::grid::Norm::Range),
                        3,
                    )
                };
                let _ = writeln!(
                    s,
                    "{label}: {} {} {}",
                    m(0),
                    m(2),
                    r.settling_s.map_or("never".to_owned(), |t| snap(t, 3))
                );
            }
            _ => {
                let _ = writeln!(s, "{label}: failed");
            }
        }
    }
    let _ = writeln!(s, "\n## sensitivity: parameter value rot trans");
    for p in &d.sens {
        match &p.outcome {
            Ok((rot, tr)) => {
                let _ = writeln!(
                    s,
                    "{} {} {} {}",
                    p.kind.key(),
                    p.x,
                    snap(*rot, 3),
                    snap(*tr, 3)
                );
            }
            Err(_) => {
                let _ = writeln!(s, "{} {} failed", p.kind.key(), p.x);
            }
        }
    }
    let _ = writeln!(s, "\n## allocation: name nan_count mean median");
    for (n, st) in &d.alloc {
        let _ = writeln!(
            s,
            "{n} {} {} {}",
            st.nan_count,
            snap(st.mean, 3),
            snap(st.median, 3)
        );
    }
    s
}
