//! Section 4 of the report, second part: the baseline spiral's errors
//! against the PID bandwidth and the thrust limit, and where claim 3
//! changes along each.

use std::fmt::Write as _;

use super::data::ReportData;
use super::types::Section;
use crate::format::{cell, csv_line, pct, sig};
use crate::robustness::{self, SensKind};
use crate::thresholds::CLAIM_THRESHOLD;

/// The sensitivity table, the crossings and the figure; sensitivity.csv.
pub fn section(d: &ReportData) -> Section {
    let thr = CLAIM_THRESHOLD;
    let nominal = d.nominal_thrust_limit_n();
    let mut md = String::new();
    let mut scsv = csv_line(
        &[
            "parameter",
            "value",
            "status",
            "rot_nrmse_range_max",
            "trans_rms_max_m",
            "claim3_holds",
            "error",
        ]
        .map(String::from),
    );
    let _ = write!(
        md,
        "### Sensitivity\n\n\
         The baseline spiral (`{}`, PID, exact allocation, dynamic actuators) with one thing changed: the PID's pole-placement bandwidth ω_n \
         (ζ = 1, integral pole at −ω_n/5; baseline 2 rad/s), or every thruster's thrust limit scaled from the nominal ±{nominal} N \
         (the plant's actuators saturate at the scaled limit; the allocator keeps the nominal layout, as in the sweeps). Errors after the 10 s transient.\n\n\
         | parameter | value | rot. NRMSE max | trans. RMS max | claim 3 (< {}) |\n|---|---|---|---|---|\n",
        robustness::SENS_BASE,
        pct(thr)
    );
    for p in &d.sens {
        let (name, val) = match p.kind {
            SensKind::Bandwidth => ("PID ω_n", format!("{} rad/s", sig(p.x, 3))),
            SensKind::ThrustLimit => (
                "thrust limit",
                format!("× {} (±{} N)", sig(p.x, 3), sig(nominal * p.x, 3)),
            ),
        };
        match &p.outcome {
            Ok((rot, tr)) => {
                let _ = writeln!(
                    md,
                    "| {name} | {val} | {} | {} m | {} |",
                    pct(*rot),
                    sig(*tr, 3),
                    if *rot < thr { "holds" } else { "fails" }
                );
                scsv.push_str(&csv_line(&[
                    p.kind.key().to_owned(),
                    format!("{:?}", p.x),
                    "ok".into(),
                    format!("{rot:?}"),
                    format!("{tr:?}"),
                    (*rot < thr).to_string(),
                    String::new(),
                ]));
            }
            Err(e) => {
                let _ = writeln!(
                    md,
                    "| {name} | {val} | — | — | **run failed**: {} |",
                    cell(&e.to_string())
                );
                scsv.push_str(&csv_line(&[
                    p.kind.key().to_owned(),
                    format!("{:?}", p.x),
                    "failed".into(),
                    String::new(),
                    String::new(),
                    "false".into(),
                    e.to_string(),
                ]));
            }
        }
    }
    md.push('\n');
    for (kind, what, unit) in [
        (SensKind::Bandwidth, "PID bandwidth ω_n", " rad/s"),
        (SensKind::ThrustLimit, "thrust-limit scale", ""),
    ] {
        let cr = robustness::crossings(&d.sens, kind);
        let txt = if cr.is_empty() {
            let all = d
                .sens
                .iter()
                .filter(|p| p.kind == kind)
                .all(|p| p.outcome.as_ref().is_ok_and(|v| v.0 < thr));
            if all {
                "the claim holds at every value tried".to_owned()
            } else {
                "the claim fails at every value tried".to_owned()
            }
        } else {
            cr.iter()
                .map(|(a, b, x, up)| {
                    let at = x.map_or("a failed run".to_owned(), |x| {
                        format!("≈ {}{unit} (interpolated)", sig(x, 3))
                    });
                    format!(
                        "between {}{unit} and {}{unit} the claim {} ({at})",
                        sig(*a, 3),
                        sig(*b, 3),
                        if *up {
                            "starts to hold"
                        } else {
                            "stops holding"
                        }
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let _ = writeln!(md, "- **{what}**: {txt}.");
    }
    md.push_str(
        "\nThe curves are not monotonic: as in the ablations, the violent start from rest decides the t ≥ 10 s numbers, \
         and a small change (ω_n, a thrust limit that clips the first seconds) can move them several times over; \
         the crossings above are those of this grid, not smooth thresholds.\n",
    );
    md.push_str("\n![sensitivity](figures/sensitivity.png)\n\nValues: `robustness.csv`, `attribution.csv`, `sensitivity.csv`; per run: `robustness/<sweep>/runs.csv`, `tornado.csv`.\n");
    Section {
        markdown: md,
        csv: scsv,
    }
}
