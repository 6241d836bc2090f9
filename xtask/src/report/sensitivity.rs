//! Section 4 of the report, second part: the baseline spiral's errors
//! against the PID bandwidth, the thrust limit and the tilt-rate limit, and
//! where claim 3 changes along each.

use std::fmt::Write as _;

use super::data::ReportData;
use super::types::{Appendix, Section};
use crate::format::{cell, csv_line, pct, sig};
use crate::sensitivity::{self, SensKind};
use crate::thresholds::CLAIM_THRESHOLD;

/// Appendix C: every value of the sensitivity study.
pub const APPENDIX: Appendix = Appendix {
    file: "sensitivity",
    title: "The sensitivity study, value by value",
    markdown: String::new(),
};

/// The crossings and the figure; sensitivity.csv; appendix C with the
/// table.
pub fn section(d: &ReportData) -> (Section, Appendix) {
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
         The baseline spiral (`{}`, gains {}) with one thing changed: the PID's pole-placement bandwidth ω_n \
         (ζ = {}, integral pole at −ω_n/{}), or every thruster's thrust limit scaled from the nominal ±{} N, \
         or every servo's tilt-rate limit scaled from the nominal {} rad/s \
         (the plant's actuators saturate at the scaled limit; the allocator keeps the nominal layout, as in the sweeps). Errors after the {} s transient; every value's numbers are in [its appendix]({}).\n\n",
        sensitivity::SENS_BASE,
        d.run("baseline")
            .and_then(|r| r.scenario.as_ref())
            .and_then(super::conditions::gains_text)
            .unwrap_or_else(|| "none".into()),
        sig(sensitivity::SENS_ZETA, 3),
        sig(sensitivity::SENS_INTEGRAL_RATIO, 3),
        sig(nominal, 3),
        sig(d.nominal_tilt_rate_rad_s(), 3),
        d.res("baseline").map_or_else(
            || "scenario's".to_owned(),
            |r| sig(r.metrics.transient_s, 3)
        ),
        APPENDIX.path()
    );
    let mut app = format!(
        "| parameter | value | rot. NRMSE max | trans. RMS max | claim 3 (< {}) |\n|---|---|---|---|---|\n",
        pct(thr)
    );
    for p in &d.sens {
        let (name, val) = match p.kind {
            SensKind::Bandwidth => ("PID ω_n", format!("{} rad/s", sig(p.x, 3))),
            SensKind::ThrustLimit => (
                "thrust limit",
                format!("× {} (±{} N)", sig(p.x, 3), sig(nominal * p.x, 3)),
            ),
            SensKind::TiltRateLimit => (
                "tilt-rate limit",
                format!(
                    "× {} ({} rad/s)",
                    sig(p.x, 3),
                    sig(d.nominal_tilt_rate_rad_s() * p.x, 3)
                ),
            ),
        };
        match &p.outcome {
            Ok((rot, tr)) => {
                let _ = writeln!(
                    app,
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
                    app,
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
    for (kind, what, unit) in [
        (SensKind::Bandwidth, "PID bandwidth ω_n", " rad/s"),
        (SensKind::ThrustLimit, "Thrust-limit scale", ""),
        (SensKind::TiltRateLimit, "Tilt-rate-limit scale", ""),
    ] {
        let cr = sensitivity::crossings(&d.sens, kind);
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
                        format!("interpolated ≈ {}{unit}", sig(x, 3))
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
    let shape = |kind: SensKind| {
        let v: Vec<f64> = d
            .sens
            .iter()
            .filter(|p| p.kind == kind)
            .map(|p| p.outcome.as_ref().map_or(f64::NAN, |o| o.0))
            .collect();
        let up = v.windows(2).all(|w| w[1] >= w[0]);
        let down = v.windows(2).all(|w| w[1] <= w[0]);
        if up || down {
            "monotonic"
        } else {
            "not monotonic"
        }
    };
    let baseline_settling = d
        .baseline_grid_run()
        .filter(|_| d.res("baseline").is_some())
        .map(|r| {
            r.settling_s.map_or("never settles".to_owned(), |t| {
                format!("settles at {} s", sig(t, 3))
            })
        })
        .unwrap_or_else(|| "has no grid run".to_owned());
    let _ = writeln!(
        md,
        "\nAlong ω_n the rotational NRMSE is {}, along the thrust limit {}, along the tilt-rate limit {}; the crossings above are between these points, not smooth thresholds. \
         The baseline configuration (ω = {}, from rest, pole placement) {baseline_settling} (settling band as in the grid subsection of section 1).",
        shape(SensKind::Bandwidth),
        shape(SensKind::ThrustLimit),
        shape(SensKind::TiltRateLimit),
        d.baseline_omega_name()
    );
    md.push_str("\n![sensitivity](figures/sensitivity.png)\n\nValues: `robustness.csv`, `attribution.csv`, `sensitivity.csv`; per run: `robustness/<sweep>/runs.csv`, `tornado.csv`.\n");
    (
        Section {
            markdown: md,
            csv: scsv,
        },
        Appendix {
            markdown: app,
            ..APPENDIX
        },
    )
}
