//! The allocation residuals of Eq. 17–20: every allocator over the same
//! random wrenches.

use std::fmt::Write as _;

use super::data::ReportData;
use super::types::Section;
use crate::checks;
use crate::format::{csv_line, pct, sig};

/// The residuals' table and CSV.
pub fn section(d: &ReportData) -> Section {
    Section {
        markdown: table(d),
        csv: csv(d),
    }
}

/// The residuals' table (REPORT.md, under the errata).
fn table(d: &ReportData) -> String {
    let wrench_box = checks::alloc_box(&d.layout);
    let mut md = format!(
        "{} wrenches drawn uniformly from |X|, |Y|, |Z| ≤ {} N, |K|, |M|, |N| ≤ {} N·m (one thruster's largest thrust, and that thrust on the side thrusters' roll arm; ChaCha8 stream 0 of seed {}), tilts starting at 0; residual ‖B u − τ‖/‖τ‖ over the non-NaN results (`hmauv_alloc::residual_stats`).\n\n\
         | allocator | NaN | NaN rate | residual mean | median | p95 | max |\n|---|---|---|---|---|---|---|\n",
        checks::ALLOC_SAMPLES,
        sig(wrench_box.0[0], 3),
        sig(wrench_box.0[3], 3),
        checks::ALLOC_SEED
    );
    for (n, s) in &d.alloc {
        let _ = writeln!(
            md,
            "| `{n}` | {} | {} | {} | {} | {} | {} |",
            s.nan_count,
            pct(s.nan_rate),
            sig(s.mean, 3),
            sig(s.median, 3),
            sig(s.p95, 3),
            sig(s.max, 3)
        );
    }
    md
}

/// allocation.csv.
fn csv(d: &ReportData) -> String {
    let mut csv = csv_line(
        &[
            "allocator",
            "n",
            "nan_count",
            "nan_rate",
            "mean",
            "median",
            "p95",
            "max",
        ]
        .map(String::from),
    );
    for (n, s) in &d.alloc {
        csv.push_str(&csv_line(&[
            (*n).into(),
            s.n.to_string(),
            s.nan_count.to_string(),
            sig(s.nan_rate, 6),
            sig(s.mean, 6),
            sig(s.median, 6),
            sig(s.p95, 6),
            sig(s.max, 6),
        ]));
    }
    csv
}
