//! Section 6 of the report: the HM-AUV and the BlueROV2 Heavy side by side
//! on the paper's spiral under each bundled controller (`crate::fleet` runs
//! them): a generated conclusion and a chart in REPORT.md, the full table
//! in an appendix; formatting only.

use std::fmt::Write as _;

use hmauv_scenarios::max_over;

use super::conditions::{conditions, gains_text};
use super::data::ReportData;
use super::types::{Appendix, Section};
use crate::fleet::{BLUEROV2_VB2022_LIMITS, FleetRun, PowerUse, T200_POWER_CSV};
use crate::format::{RMS_COLUMNS, csv_line, deg, sig};

/// The section (the conclusion, the chart, the CSV) and its appendix (the
/// table and each pair's conditions).
pub fn section(d: &ReportData) -> (Section, Appendix) {
    let appendix = Appendix {
        file: "fleet",
        title: "Two vehicles on the spiral: every run",
        markdown: table(&d.fleet, &d.fleet_limited),
    };
    let markdown = format!(
        "{}\n\n![fleet](figures/fleet.png)\n\n{}\n",
        method(
            d.nominal_thrust_limit_n(),
            d.fleet_limited
                .first()
                .map_or(f64::NAN, |r| r.thrust_limit_n)
        ),
        conclusion(&d.fleet, &d.fleet_limited)
    );
    (
        Section {
            markdown,
            csv: csv(&d.fleet, &d.fleet_limited),
        },
        appendix,
    )
}

/// How the comparison is made, in one paragraph (the HM-AUV's and the
/// replaced BlueROV2's largest thrust limits, N).
fn method(hm_auv_limit_n: f64, vb2022_limit_n: f64) -> String {
    format!(
        "Each controller flies the spiral on both vehicles from a pair of files that differ in the vehicle only (the generator checks every other table before comparing; `crate::fleet::run_fleet`). Gains are designed the same way for each vehicle, on its own model: pole placement at one ω_n, or the same tuner (`hmauv tune`, the same evaluations) on the same held-out spiral from the same start, the two tuning files checked to differ in the vehicle only. Thrust limits: the BlueROV2's are the T200 datasheet's at 16 V (`vehicles/bluerov2_heavy.toml`), and every BlueROV2 file is flown again at the ±{} N of von Benzon et al. (2022) (`vehicles/{BLUEROV2_VB2022_LIMITS}`); the HM-AUV's ±{} N are a stated assumption. Electrical energy is ∫ Σ_i P(f_i) dt with P from the T200's published power against thrust at 16 V (`{T200_POWER_CSV}`, linear between its points); the HM-AUV's thrusters are unspecified and are assumed T200-like, with the forward branch's power for either sign. Mechanical work ∫ Σ_i |F_i · v_i| dt (zero while hovering) is in the [appendix](appendix/fleet.md) with every run.",
        sig(vb2022_limit_n, 3),
        sig(hm_auv_limit_n, 3)
    )
}

/// The largest position RMS (m) and attitude RMS (rad) of a run.
fn worst(r: &FleetRun) -> (f64, f64) {
    (
        max_over(r.rms[0..3].iter().copied()),
        max_over(r.rms[3..6].iter().copied()),
    )
}

/// "k of n" with the controllers it counts, or "none".
fn which(names: &[&str]) -> String {
    if names.is_empty() {
        "none".to_owned()
    } else {
        names.join(", ")
    }
}

/// The conclusion, from the numbers: under how many controllers each
/// vehicle tracks closer, what each spends, and what the cited paper's
/// thrust limits change.
fn conclusion(runs: &[FleetRun], limited: &[FleetRun]) -> String {
    let pairs: Vec<(&FleetRun, &FleetRun)> = runs
        .chunks(2)
        .filter_map(|p| match p {
            [a, b] => Some((a, b)),
            _ => None,
        })
        .collect();
    if pairs.is_empty() {
        return "No runs.".to_owned();
    }
    let n = pairs.len();
    let closer = |k: fn((f64, f64)) -> f64| -> Vec<&str> {
        pairs
            .iter()
            .filter(|(hm, rov)| k(worst(rov)) < k(worst(hm)))
            .map(|(hm, _)| hm.pairing.controller)
            .collect()
    };
    let position = closer(|w| w.0);
    let attitude = closer(|w| w.1);
    let ratios: Vec<f64> = pairs
        .iter()
        .map(|(hm, rov)| rov.electrical_energy_j / hm.electrical_energy_j)
        .collect();
    let (lo, hi) = (
        ratios.iter().copied().fold(f64::INFINITY, f64::min),
        ratios.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let spends = if lo >= 1.0 {
        format!(
            "more electrical energy under every controller, {}–{}× the HM-AUV's",
            sig(lo, 2),
            sig(hi, 2)
        )
    } else if hi < 1.0 {
        format!(
            "less electrical energy under every controller, {}–{}× the HM-AUV's",
            sig(lo, 2),
            sig(hi, 2)
        )
    } else {
        format!(
            "{}–{}× the HM-AUV's electrical energy, depending on the controller",
            sig(lo, 2),
            sig(hi, 2)
        )
    };
    let kj = |it: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = it.collect();
        format!(
            "{} to {} kJ",
            sig(min_of(v.iter().copied()) / 1e3, 3),
            sig(max_of(v.iter().copied()) / 1e3, 3)
        )
    };
    let mut s = format!(
        "**Conclusion (generated from the runs).** The BlueROV2 Heavy tracks the position more closely under {} of {n} controllers ({}) and the attitude under {} of {n} ({}), by the largest RMS after the transient. It spends {} ({} against {}).",
        position.len(),
        which(&position),
        attitude.len(),
        which(&attitude),
        spends,
        kj(&mut pairs.iter().map(|p| p.1.electrical_energy_j)),
        kj(&mut pairs.iter().map(|p| p.0.electrical_energy_j)),
    );
    // The cited paper's limits: the range of the relative change of either
    // largest RMS, and the periods the actuators limit.
    let changes: Vec<f64> = pairs
        .iter()
        .zip(limited)
        .flat_map(|((_, rov), lim)| {
            let (a, b) = (worst(rov), worst(lim));
            [b.0 / a.0 - 1.0, b.1 / a.1 - 1.0]
        })
        .collect();
    if !changes.is_empty() {
        let most = limited
            .iter()
            .map(|r| r.result.actuator_limited_periods)
            .max()
            .unwrap_or(0);
        let steps = limited.first().map_or(0, |r| r.result.control_steps);
        let signed = |x: f64| {
            let v = sig(100.0 * x, 2);
            if x > 0.0 {
                format!("+{v} %")
            } else {
                format!("{v} %")
            }
        };
        let _ = write!(
            s,
            " At von Benzon et al.'s ±{} N instead of the datasheet's limits, the BlueROV2's largest position and attitude RMS change by {} to {} across the controllers, and its actuators limit at most {most} of {steps} control periods.",
            sig(limited.first().map_or(f64::NAN, |r| r.thrust_limit_n), 3),
            signed(min_of(changes.iter().copied())),
            signed(max_of(changes.iter().copied())),
        );
    }
    s
}

fn min_of(it: impl Iterator<Item = f64>) -> f64 {
    it.fold(f64::INFINITY, f64::min)
}

fn max_of(it: impl Iterator<Item = f64>) -> f64 {
    it.fold(f64::NEG_INFINITY, f64::max)
}

/// Yes/no of what the layout cannot do independently, from `Actuation`.
fn cannot(r: &FleetRun) -> String {
    if r.full_rank {
        "none (rank B = 6)".to_owned()
    } else {
        r.actuation.clone()
    }
}

/// The vehicle column: its name, and the limits' source when replaced.
fn vehicle_cell(r: &FleetRun) -> String {
    match r.vehicle_override {
        Some(file) => format!("{} (`{file}`)", r.vehicle),
        None => r.vehicle.clone(),
    }
}

/// How a run's electrical energy was read off the power table.
fn power_note(r: &FleetRun) -> &'static str {
    match r.power_use {
        PowerUse::Signed => "T200",
        PowerUse::ForwardBothWays => "T200-like (assumed)",
    }
}

/// The appendix's Markdown: every run, then each pair's conditions.
fn table(runs: &[FleetRun], limited: &[FleetRun]) -> String {
    if runs.is_empty() {
        return "No runs.\n".to_owned();
    }
    let mut md = String::from(
        "`exact` allocation is B⁻¹ on a square B (the HM-AUV's three tilting thrusters) and the weighted minimum-norm B⁺ on any other. RMS errors after the transient; thrust and energy over the whole run at the control instants; mechanical work = ∫ Σ_i |F_i · v_i| dt, v_i = v + ω × r_i the velocity of thruster i's mount; electrical energy = ∫ Σ_i P(f_i) dt (`xtask/src/fleet/`).\n\n\
         | controller | scenario | vehicle | thrusters | RMS x (m) | y (m) | z (m) | φ | θ | ψ | peak \\|f\\| (N) | mean Σ\\|f\\| (N) | mechanical work (J) | electrical energy (kJ) | power model | actuator-limited periods | DOFs not independently controllable |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let rows = runs.iter().chain(limited);
    for r in rows {
        // Position in m, attitude in degrees (the columns' headers).
        let rms: Vec<String> = (0..6)
            .map(|k| {
                if k < 3 {
                    sig(r.rms[k], 3)
                } else {
                    deg(r.rms[k], 3)
                }
            })
            .collect();
        let rms = rms.join(" | ");
        let _ = writeln!(
            md,
            "| {} | `{}` | {} | {} | {rms} | {} | {} | {} | {} | {} | {} of {} | {} |",
            r.pairing.controller,
            r.scenario,
            vehicle_cell(r),
            r.layout,
            sig(r.peak_thrust_n, 3),
            sig(r.mean_total_thrust_n, 3),
            sig(r.energy_j, 3),
            sig(r.electrical_energy_j / 1e3, 3),
            power_note(r),
            r.result.actuator_limited_periods,
            r.result.control_steps,
            cannot(r)
        );
    }
    md.push_str("\nConditions of each pair, and how the two vehicles compare under it (the BlueROV2's figure over the HM-AUV's):\n\n");
    for pair in runs.chunks(2) {
        let [hm, rov] = pair else { continue };
        let note = |r: &FleetRun| {
            r.gains_produced_by
                .as_ref()
                .map(|n| format!(" (written by `{n}`)"))
                .unwrap_or_default()
        };
        let gains = match (gains_text(&hm.spec), gains_text(&rov.spec)) {
            (Some(a), Some(b)) if a == b => format!("; gains {a}"),
            (Some(a), Some(b)) => format!(
                "; gains {a}{} for the HM-AUV, {b}{} for the BlueROV2",
                note(hm),
                note(rov)
            ),
            _ => String::new(),
        };
        let _ = writeln!(
            md,
            "- **{}**: {}, {} s, transient {} s{gains}. {}",
            hm.pairing.controller,
            conditions(&hm.spec),
            sig(hm.spec.scenario.duration_s, 3),
            sig(hm.spec.scenario.transient_s, 3),
            ratios(hm, rov),
        );
    }
    md
}

/// The BlueROV2's figures over the HM-AUV's under one controller: the
/// largest position and attitude RMS, the mean total thrust and the
/// energies.
fn ratios(hm: &FleetRun, rov: &FleetRun) -> String {
    let ratio = |a: f64, b: f64| {
        if b > 0.0 {
            format!("{}×", sig(a / b, 3))
        } else {
            "n/a (zero on the HM-AUV)".to_owned()
        }
    };
    let (h, r) = (worst(hm), worst(rov));
    format!(
        "Largest position RMS {} ({} m against {} m), largest attitude RMS {} ({} against {}), mean total thrust {}, mechanical work {}, electrical energy {}.",
        ratio(r.0, h.0),
        sig(r.0, 3),
        sig(h.0, 3),
        ratio(r.1, h.1),
        deg(r.1, 3),
        deg(h.1, 3),
        ratio(rov.mean_total_thrust_n, hm.mean_total_thrust_n),
        ratio(rov.energy_j, hm.energy_j),
        ratio(rov.electrical_energy_j, hm.electrical_energy_j),
    )
}

/// fleet.csv: every run, the pairs first.
fn csv(runs: &[FleetRun], limited: &[FleetRun]) -> String {
    let mut header: Vec<String> = ["controller", "scenario", "vehicle", "thrusters"]
        .map(String::from)
        .to_vec();
    header.extend(RMS_COLUMNS.map(String::from));
    header.extend(
        [
            "peak_thrust_n",
            "mean_total_thrust_n",
            "energy_j",
            "electrical_energy_j",
            "actuator_limited_periods",
            "control_steps",
            "actuation",
        ]
        .map(String::from),
    );
    let mut csv = csv_line(&header);
    for r in runs.iter().chain(limited) {
        let mut fields = vec![
            r.pairing.controller.to_owned(),
            r.scenario.to_owned(),
            r.vehicle.clone(),
            r.layout.clone(),
        ];
        fields.extend(r.rms.iter().map(|x| sig(*x, 6)));
        fields.extend([
            sig(r.peak_thrust_n, 6),
            sig(r.mean_total_thrust_n, 6),
            sig(r.energy_j, 6),
            sig(r.electrical_energy_j, 6),
            r.result.actuator_limited_periods.to_string(),
            r.result.control_steps.to_string(),
            r.actuation.clone(),
        ]);
        csv.push_str(&csv_line(&fields));
    }
    csv
}
