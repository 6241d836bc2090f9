//! Section 1, after the claims table: claims 2–4 over the grid of the
//! report's own choices (configurations × windows × normalisations), the
//! verdict rule, and per configuration the whole-run and windowed numbers
//! and the settling time; grid.csv.

use std::fmt::Write as _;

use super::data::ReportData;
use super::types::Section;
use crate::format::{cell, csv_line, omega_name, pct, sig};
use crate::grid::{
    self, Config, ConfigRun, Gains, Norm, Start, Tally, Verdict, WINDOW_STARTS_S, claim2_metric,
    claim3_metric, configs,
};
use crate::thresholds::{CLAIM_THRESHOLD, SETTLING_BAND_M, SETTLING_BAND_RAD, ZERO_DEVIATION_M};

/// The window of the per-configuration table besides the whole run (an
/// index into [`WINDOW_STARTS_S`]: t ≥ 10 s, the scenarios' transient).
const SHOWN_WINDOW: usize = 2;

/// "holds over the grid: holds at k of N measured points (p)", with the
/// points not measured counted apart and their configurations named.
pub fn verdict_text(t: &Tally) -> String {
    let word = match t.verdict() {
        Verdict::Holds => "holds",
        Verdict::Fails => "fails",
        Verdict::Inconclusive => "inconclusive",
        Verdict::NotMeasured => "not measured",
    };
    let mut text = format!(
        "{word} over the grid: holds at {} of {} measured points ({})",
        t.holds,
        t.measured(),
        pct(t.fraction())
    );
    if t.not_measured > 0 {
        let names: Vec<String> = t
            .not_measured_configs
            .iter()
            .map(|(c, why)| format!("{} ({why})", config_text(c)))
            .collect();
        let _ = write!(
            text,
            "; {} points not measured, their runs stopped: {}",
            t.not_measured,
            names.join("; ")
        );
    }
    text
}

/// The configuration's label ("ω = π/10, at rest, tuned").
pub fn config_label(r: &ConfigRun) -> String {
    config_text(&r.config)
}

/// A configuration's label ("ω = π/10, at rest, tuned").
fn config_text(c: &Config) -> String {
    format!(
        "ω = {}, {}, {}",
        omega_name(c.omega_rad_s),
        c.start.label(),
        c.gains.label()
    )
}

fn windows_label() -> String {
    WINDOW_STARTS_S
        .iter()
        .map(|&w| {
            if w > 0.0 {
                format!("t ≥ {} s", sig(w, 2))
            } else {
                "whole run".to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The grid section and grid.csv.
pub fn section(d: &ReportData) -> Section {
    let mut md = String::new();
    let n_cfg = configs().len();
    let omegas: Vec<String> = grid::OMEGAS_RAD_S.iter().map(|&w| omega_name(w)).collect();
    let starts: Vec<String> = Start::ALL
        .iter()
        .map(|&s| match s {
            Start::SmoothEntry => format!(
                "{} (from rest, the reference blended onto Eq. 22 over {} s by a quintic smoothstep, `simulation.entry_s`)",
                s.label(),
                sig(grid::ENTRY_S, 3)
            ),
            _ => s.label().to_owned(),
        })
        .collect();
    let gains: Vec<String> = Gains::ALL
        .iter()
        .map(|g| format!("{} (`{}`)", g.label(), g.scenario()))
        .collect();
    let norms: Vec<&str> = Norm::ALL.iter().map(|n| n.label()).collect();
    let _ = write!(
        md,
        "### Verdicts across the report's choices (claims 2–4)\n\n\
         The verdicts above use one window (after the scenario's transient), one normalisation and one configuration. Here each of claims 2–4 is evaluated on a grid: \
         {n_cfg} configurations (ω ∈ {{{}}} × start {{{}}} × gains {{{}}}; one closed-loop run each) × {} windows ({}) × the claim's metric variants — \
         claim 2: the largest translational RMS below {} m; claim 3: the largest rotational error below {} normalised {} \
         (by amplitude: 2A for φ_d and θ_d, and for the ramp ψ_d its change over one spiral period, 2π r_ψ/ω, so that it does not grow with the run; \
         attitude angle: the RMS geodesic angle between desired and actual attitude over π); claim 4: θ's error the largest of φ, θ, ψ in absolute RMS or normalised by range, amplitude or RMS of η_d. \
         **Rule:** a claim holds where every measured grid point agrees that it holds, fails where every measured point agrees that it fails, and is inconclusive otherwise; a configuration whose run stopped early has not measured the claim at any of its points, which are counted apart and named, neither holding nor failing.\n\n\
         | claim | points | holds at (of the measured) | verdict |\n|---|---|---|---|\n",
        omegas.join(", "),
        starts.join(", "),
        gains.join(", "),
        WINDOW_STARTS_S.len(),
        windows_label(),
        sig(ZERO_DEVIATION_M, 2),
        pct(CLAIM_THRESHOLD),
        norms.join(", "),
    );
    for (name, t) in [
        ("2: zero translational deviation", grid::claim2(&d.grid)),
        ("3: rotational error below 5 %", grid::claim3(&d.grid)),
        ("4: most deviation in pitch", grid::claim4(&d.grid)),
    ] {
        let _ = writeln!(
            md,
            "| {name} | {} | {} of {} ({}) | **{}** |",
            t.points(),
            t.holds,
            t.measured(),
            pct(t.fraction()),
            cell(&verdict_text(&t))
        );
    }
    let _ = write!(
        md,
        "\nPer configuration, whole run and t ≥ {late_s} s: claim 3's metric by range, by amplitude and as attitude angle / π; claim 2's translational RMS; \
         and the settling time (the first time after which every position error stays within {} m and the attitude angle within {}° to the end).\n\n\
         | configuration | rot. by range, whole | t ≥ {late_s} s | by amplitude, whole | t ≥ {late_s} s | angle/π, whole | t ≥ {late_s} s | trans. RMS whole | t ≥ {late_s} s | settling time |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
        sig(SETTLING_BAND_M, 2),
        sig(SETTLING_BAND_RAD.to_degrees(), 2),
        late_s = sig(WINDOW_STARTS_S[SHOWN_WINDOW], 2),
    );
    let mut csv = csv_line(
        &[
            "omega_rad_s",
            "start",
            "gains",
            "window_start_s",
            "rot_by_range",
            "rot_by_amplitude",
            "rot_by_reference_rms",
            "attitude_angle_over_pi",
            "trans_rms_max_m",
            "settling_s",
            "error",
        ]
        .map(String::from),
    );
    for r in &d.grid {
        let label = config_label(r);
        let settle = r
            .settling_s
            .map(|t| format!("{} s", sig(t, 3)))
            .unwrap_or_else(|| "never".into());
        match (&r.windows, &r.spiral) {
            (Ok(ws), Some(s)) => {
                let m = |k: usize, n: Norm| pct(claim3_metric(&ws[k], s, n));
                let tr = |k: usize| format!("{} m", sig(claim2_metric(&ws[k]), 3));
                let late = SHOWN_WINDOW;
                let _ = writeln!(
                    md,
                    "| {label} | {} | {} | {} | {} | {} | {} | {} | {} | {settle} |",
                    m(0, Norm::Range),
                    m(late, Norm::Range),
                    m(0, Norm::Amplitude),
                    m(late, Norm::Amplitude),
                    m(0, Norm::AttitudeAngle),
                    m(late, Norm::AttitudeAngle),
                    tr(0),
                    tr(late)
                );
                for w in ws {
                    let mut f = vec![
                        format!("{:?}", r.config.omega_rad_s),
                        r.config.start.label().to_owned(),
                        r.config.gains.label().to_owned(),
                        format!("{:?}", w.start_s),
                    ];
                    f.extend(
                        Norm::ALL
                            .iter()
                            .map(|&n| format!("{:?}", claim3_metric(w, s, n))),
                    );
                    f.push(format!("{:?}", claim2_metric(w)));
                    f.push(r.settling_s.map(|t| format!("{t:?}")).unwrap_or_default());
                    f.push(String::new());
                    csv.push_str(&csv_line(&f));
                }
            }
            (outcome, _) => {
                let e = match outcome {
                    Err(e) => e.to_string(),
                    Ok(_) => "no spiral to normalise by".to_owned(),
                };
                let _ = writeln!(
                    md,
                    "| {label} | run failed: {} | | | | | | | | — |",
                    cell(&e)
                );
                let mut f = vec![
                    format!("{:?}", r.config.omega_rad_s),
                    r.config.start.label().to_owned(),
                    r.config.gains.label().to_owned(),
                ];
                f.extend(std::iter::repeat_n(String::new(), 7));
                f.push(e);
                csv.push_str(&csv_line(&f));
            }
        }
    }
    md.push_str("\n![claim 3 over the grid](figures/grid_claim3.png)\n\n");
    Section { markdown: md, csv }
}
