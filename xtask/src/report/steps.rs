//! Claim 1's per-DOF steps: the stepped DOF's error and the largest
//! coupling into the others.

use std::fmt::Write as _;

use hmauv_model::Dof;

use super::data::ReportData;
use super::types::Section;
use crate::format::{csv_line, deg, pct, sig};
use crate::runs::STEP_AMPLITUDE;

/// The steps' table and CSV.
pub fn section(d: &ReportData) -> Section {
    Section {
        markdown: format!(
            "{}\nEach stepped DOF against its desired step (the metric's transient shaded):\n\n![step responses](../figures/steps.png)\n",
            table(d)
        ),
        csv: csv(d),
    }
}

/// The steps' table (REPORT.md, under claim 1).
fn table(d: &ReportData) -> String {
    let tr = crate::format::sig(crate::runs::STEP_TRANSIENT_S, 3);
    let mut md = format!(
        "| step | max \\|e\\| of the stepped DOF for t ≥ {tr} s | relative to the step | largest other-DOF RMS for t ≥ {tr} s | status |\n|---|---|---|---|---|\n",
    );
    // The steps run in η order, one per DOF.
    for (&i, r) in Dof::ALL.iter().zip(&d.steps) {
        // Lengths in m, angles in degrees.
        let size = |k: Dof, x: f64| {
            if k.is_rotational() {
                deg(x, 3)
            } else {
                format!("{} m", sig(x, 3))
            }
        };
        match r.result() {
            Some(x) => {
                let a = &x.metrics.after_transient;
                let (j, other) = Dof::ALL
                    .into_iter()
                    .filter(|&j| j != i)
                    .map(|j| (j, a[j].rms))
                    .max_by(|p, q| p.1.total_cmp(&q.1))
                    .unwrap_or((Dof::X, 0.0));
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} ({}) | ok |",
                    r.spec.label,
                    size(i, a[i].max_abs),
                    pct(a[i].max_abs / STEP_AMPLITUDE[i]),
                    size(j, other),
                    j.name()
                );
            }
            None => {
                let _ = writeln!(
                    md,
                    "| {} | — | — | — | **{}** |",
                    r.spec.label,
                    d.failure(r.spec.id)
                );
            }
        }
    }
    md
}

/// steps.csv.
fn csv(d: &ReportData) -> String {
    let mut csv = csv_line(
        &[
            "id",
            "dof",
            "amplitude",
            "status",
            "rms_x",
            "rms_y",
            "rms_z",
            "rms_phi",
            "rms_theta",
            "rms_psi",
            "max_abs_stepped",
        ]
        .map(String::from),
    );
    for (&i, r) in Dof::ALL.iter().zip(&d.steps) {
        let mut f = vec![
            r.spec.id.to_owned(),
            i.name().into(),
            sig(STEP_AMPLITUDE[i], 6),
        ];
        match r.result() {
            Some(x) => {
                f.push("ok".into());
                f.extend(x.metrics.after_transient.iter().map(|m| sig(m.rms, 6)));
                f.push(sig(x.metrics.after_transient[i].max_abs, 6));
            }
            None => {
                f.push(d.failure(r.spec.id));
                f.extend(std::iter::repeat_n(String::new(), 7));
            }
        }
        csv.push_str(&csv_line(&f));
    }
    csv
}
