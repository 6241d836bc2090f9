//! Section 1, after the claims table: claims 2–4 over the grid of the
//! report's own choices (configurations × windows × normalisations), the
//! verdict rule, and per configuration the whole-run and windowed numbers
//! and the settling time; grid.csv.

use std::fmt::Write as _;

use super::data::ReportData;
use super::types::{Appendix, Section};
use crate::format::{cell, csv_line, deg, omega_name, pct, sig};
use crate::grid::{
    self, Config, ConfigRun, Factor, Gains, Norm, PAPER_READING, Reading, Start, Tally, Verdict,
    WINDOW_STARTS_S, claim2_metric, claim3_metric, claim4_outcome, claim4_values, configs,
};
use crate::thresholds::{CLAIM_THRESHOLD, SETTLING_BAND_M, SETTLING_BAND_RAD, ZERO_DEVIATION_M};
use hmauv_model::Dof;
use hmauv_scenarios::{RunOutcome, max_over};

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
    // The points no verdict counts, with their configurations and why.
    let apart = [
        (
            t.not_measured,
            "not measured, their runs stopped",
            &t.not_measured_configs,
        ),
        (
            t.lost_control,
            "of runs that lost control",
            &t.lost_control_configs,
        ),
    ];
    for (points, what, configs) in apart {
        if points > 0 {
            let names: Vec<String> = configs
                .iter()
                .map(|(c, why)| format!("{} ({why})", config_text(c)))
                .collect();
            let _ = write!(text, "; {points} points {what}: {}", names.join("; "));
        }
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

/// A window's label ("whole run", "t ≥ 10 s").
fn window_label(start_s: f64) -> String {
    if start_s > 0.0 {
        format!("t ≥ {} s", sig(start_s, 2))
    } else {
        "whole run".to_owned()
    }
}

/// The level of `factor` that reading `r` takes, as the table names it.
fn level_label(factor: Factor, r: &Reading) -> String {
    match factor {
        Factor::Omega => format!("ω = {}", omega_name(r.config.omega_rad_s)),
        Factor::Start => r.config.start.label().to_owned(),
        Factor::Gains => format!("{} gains", r.config.gains.label()),
        Factor::Window => window_label(WINDOW_STARTS_S[r.window]),
        Factor::Norm => r.norm.label().to_owned(),
        Factor::Measure4 => r
            .measure4
            .map_or("absolute RMS".to_owned(), |n| n.label().to_owned()),
    }
}

/// The paper's reading in words.
pub fn paper_reading_text() -> String {
    let r = PAPER_READING;
    format!(
        "ω = {}, {}, {} gains, {}, claim 3 {}, claim 4 by {}",
        omega_name(r.config.omega_rad_s),
        r.config.start.label(),
        r.config.gains.label(),
        window_label(WINDOW_STARTS_S[r.window]),
        r.norm.label(),
        level_label(Factor::Measure4, &r)
    )
}

/// Claim `claim`'s (2, 3 or 4) value at a reading, as a cell shows it,
/// and whether the claim holds there (`None`: not measured).
pub fn reading_value(d: &ReportData, claim: u8, r: &Reading) -> (String, Option<bool>) {
    let (w, s) = match grid::point(&d.grid, r) {
        Ok(p) => p,
        Err(e) => return (format!("not measured ({e})"), None),
    };
    let outcome = |o: RunOutcome| match o {
        RunOutcome::Holds => Some(true),
        RunOutcome::Fails => Some(false),
        RunOutcome::LostControl(_) | RunOutcome::NotMeasured(_) => None,
    };
    match claim {
        2 => {
            let v = claim2_metric(w);
            (
                format!("{} m", sig(v, 3)),
                v.is_finite().then_some(v < ZERO_DEVIATION_M),
            )
        }
        3 => {
            let v = claim3_metric(w, s, r.norm);
            (pct(v), v.is_finite().then_some(v < CLAIM_THRESHOLD))
        }
        _ => {
            let v = claim4_values(w, s, r.measure4);
            let k = (0..3).max_by(|&i, &j| v[i].total_cmp(&v[j])).unwrap_or(1);
            (
                format!("largest {}", Dof::ROTATIONAL[k].name()),
                outcome(claim4_outcome(w, s, r.measure4)),
            )
        }
    }
}

fn holds_word(h: Option<bool>) -> &'static str {
    match h {
        Some(true) => "holds",
        Some(false) => "fails",
        None => "not measured",
    }
}

/// What flips claim `claim`'s verdict at the paper's reading: one
/// generated sentence naming each single change of the grid's factors
/// that turns it, with its value.
pub fn decides(d: &ReportData, claim: u8) -> String {
    let (value, holds) = reading_value(d, claim, &PAPER_READING);
    let mut flips = Vec::new();
    let mut tried = Vec::new();
    for f in Factor::ALL.into_iter().filter(|f| f.applies(claim)) {
        tried.push(f.label());
        for r in f.levels(PAPER_READING) {
            let (v, h) = reading_value(d, claim, &r);
            if r != PAPER_READING && h != holds {
                flips.push(format!("{} ({v})", level_label(f, &r)));
            }
        }
    }
    let head = format!("{} at the paper's reading ({value})", holds_word(holds));
    if flips.is_empty() {
        format!(
            "{head}, and no single change of {} turns it",
            or_list(&tried)
        )
    } else {
        format!(
            "{head}; {} with {}",
            match holds {
                Some(true) => "fails",
                Some(false) => "holds",
                None => "is measured",
            },
            flips.join(", ")
        )
    }
}

/// "a, b or c".
fn or_list(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_owned(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// Each factor at each level, the others at the paper's reading (first
/// row, once).
fn breakdown(d: &ReportData, md: &mut String) {
    let _ = write!(
        md,
        "What flips a verdict: each factor of the grid at each of its other levels, the others held at the paper's reading ({}, the first row); a factor that does not enter a claim's metric shows —.\n\n\
         | factor | level | claim 2 | claim 3 | claim 4 |\n|---|---|---|---|---|\n",
        paper_reading_text()
    );
    let mut row = |factor: &str, level: &str, r: &Reading, applies: &dyn Fn(u8) -> bool| {
        let _ = write!(md, "| {factor} | {} |", cell(level));
        for claim in 2..=4 {
            if applies(claim) {
                let (v, h) = reading_value(d, claim, r);
                let _ = write!(md, " {}: {} |", cell(&v), holds_word(h));
            } else {
                md.push_str(" — |");
            }
        }
        md.push('\n');
    };
    row("all", "the paper's reading", &PAPER_READING, &|_| true);
    for f in Factor::ALL {
        for r in f
            .levels(PAPER_READING)
            .iter()
            .filter(|&&r| r != PAPER_READING)
        {
            row(f.label(), &level_label(f, r), r, &|c| f.applies(c));
        }
    }
    md.push('\n');
}

fn windows_label() -> String {
    WINDOW_STARTS_S
        .iter()
        .map(|&w| window_label(w))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Where claim 3's metric by range and by amplitude differ: they agree when
/// a window reaches both peaks of each angle (its range is twice the
/// amplitude), so one of them is a duplicate there.
fn range_vs_amplitude(d: &ReportData) -> String {
    let mut differ = 0;
    let mut total = 0;
    let mut omegas: Vec<String> = Vec::new();
    for r in &d.grid {
        let (Ok(ws), Some(s)) = (&r.windows, &r.spiral) else {
            continue;
        };
        for w in ws {
            total += 1;
            let (a, b) = (
                claim3_metric(w, s, Norm::Range),
                claim3_metric(w, s, Norm::Amplitude),
            );
            if a.to_bits() != b.to_bits() {
                differ += 1;
                let name = omega_name(r.config.omega_rad_s);
                if !omegas.contains(&name) {
                    omegas.push(name);
                }
            }
        }
    }
    if differ == 0 {
        format!("by range and by amplitude agree in all {total} configurations and windows")
    } else {
        format!(
            "by range and by amplitude differ in {differ} of {total} configurations and windows, all at ω = {}, and agree in the rest",
            omegas.join(", ")
        )
    }
}

/// The grid section and grid.csv.
/// Appendix A: every configuration's numbers.
pub const APPENDIX: Appendix = Appendix {
    file: "grid",
    title: "The verdict grid, configuration by configuration",
    markdown: String::new(),
};

/// The grid subsection of section 1, and appendix A.
pub fn section(d: &ReportData) -> (Section, Appendix) {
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
    md.push('\n');
    breakdown(d, &mut md);
    let _ = writeln!(
        md,
        "Every configuration's numbers, whole run and t ≥ {} s, and its settling time: [appendix]({}).\n",
        sig(WINDOW_STARTS_S[SHOWN_WINDOW], 2),
        APPENDIX.path()
    );
    let mut app = String::new();
    let _ = write!(
        app,
        "Per configuration, whole run and t ≥ {late_s} s: claim 3's metric under every normaliser (by range, by amplitude, by the RMS of η_d, and as attitude angle / π; {}), claim 2's translational RMS, the peaks beside the RMS (the largest |e| of φ, θ, ψ in degrees and of x, y, z in m), \
         and the settling time (the first time after which every position error stays within {} m and the attitude angle within {}° to the end).\n\n\
         | configuration | rot. by range, whole | t ≥ {late_s} s | by amplitude, whole | t ≥ {late_s} s | by RMS of η_d, whole | t ≥ {late_s} s | angle/π, whole | t ≥ {late_s} s | rot. peak, whole | t ≥ {late_s} s | trans. RMS whole | t ≥ {late_s} s | trans. peak, whole | t ≥ {late_s} s | settling time |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        range_vs_amplitude(d),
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
                let peak = |k: usize, dofs: [Dof; 3]| {
                    let a = &ws[k].metrics.after_transient;
                    max_over(dofs.map(|d| a[d].max_abs))
                };
                let rot_peak = |k: usize| deg(peak(k, Dof::ROTATIONAL), 3);
                let trans_peak = |k: usize| format!("{} m", sig(peak(k, Dof::TRANSLATIONAL), 3));
                let late = SHOWN_WINDOW;
                let _ = writeln!(
                    app,
                    "| {label} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {settle} |",
                    m(0, Norm::Range),
                    m(late, Norm::Range),
                    m(0, Norm::Amplitude),
                    m(late, Norm::Amplitude),
                    m(0, Norm::ReferenceRms),
                    m(late, Norm::ReferenceRms),
                    m(0, Norm::AttitudeAngle),
                    m(late, Norm::AttitudeAngle),
                    rot_peak(0),
                    rot_peak(late),
                    tr(0),
                    tr(late),
                    trans_peak(0),
                    trans_peak(late),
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
                    app,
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
    app.push_str("\n![claim 3 over the grid](../figures/grid_claim3.png)\n");
    (
        Section { markdown: md, csv },
        Appendix {
            markdown: app,
            ..APPENDIX
        },
    )
}
