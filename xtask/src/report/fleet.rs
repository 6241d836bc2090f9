//! Section 6 of the report: the HM-AUV and the BlueROV2 Heavy side by side
//! on the paper's spiral under each bundled controller (`crate::fleet` runs
//! them); formatting only.

use std::fmt::Write as _;

use hmauv_scenarios::max_over;

use super::conditions::{conditions, gains_text};
use super::data::ReportData;
use super::types::Section;
use crate::fleet::FleetRun;
use crate::format::{RMS_COLUMNS, csv_line, deg, sig};

/// The comparison's table and CSV.
pub fn section(d: &ReportData) -> Section {
    Section {
        markdown: table(&d.fleet),
        csv: csv(&d.fleet),
    }
}

/// Yes/no of what the layout cannot do independently, from `Actuation`.
fn cannot(r: &FleetRun) -> String {
    if r.full_rank {
        "none (rank B = 6)".to_owned()
    } else {
        r.actuation.clone()
    }
}

/// The section's Markdown.
fn table(runs: &[FleetRun]) -> String {
    if runs.is_empty() {
        return "No runs.\n".to_owned();
    }
    let mut md = String::from(
        "Each controller flies the spiral on both vehicles from a pair of files that differ in the vehicle only (the generator checks every other table before comparing; `crate::fleet::run_fleet`); gains and switching gains are designed on each vehicle's own model. `exact` allocation is B⁻¹ on a square B (the HM-AUV's three tilting thrusters) and the weighted minimum-norm B⁺ on any other. RMS errors after the transient; thrust and energy over the whole run at the control instants; energy = ∫ Σ_i |F_i · v_i| dt, v_i = v + ω × r_i the velocity of thruster i's mount (`xtask/src/fleet.rs`).\n\n\
         | controller | scenario | vehicle | thrusters | RMS x (m) | y (m) | z (m) | φ | θ | ψ | peak \\|f\\| (N) | mean Σ\\|f\\| (N) | energy (J) | actuator-limited periods | DOFs not independently controllable |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in runs {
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
            "| {} | `{}` | {} | {} | {rms} | {} | {} | {} | {} of {} | {} |",
            r.pairing.controller,
            r.scenario,
            r.vehicle,
            r.layout,
            sig(r.peak_thrust_n, 3),
            sig(r.mean_total_thrust_n, 3),
            sig(r.energy_j, 3),
            r.result.actuator_limited_periods,
            r.result.control_steps,
            cannot(r)
        );
    }
    md.push_str("\nConditions of each pair, and how the two vehicles compare under it (the BlueROV2's figure over the HM-AUV's):\n\n");
    for pair in runs.chunks(2) {
        let [hm, rov] = pair else { continue };
        let gains = gains_text(&hm.spec)
            .map(|g| format!("; gains {g}"))
            .unwrap_or_default();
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
/// largest position and attitude RMS, the mean total thrust and the energy.
fn ratios(hm: &FleetRun, rov: &FleetRun) -> String {
    let worst =
        |r: &FleetRun, range: std::ops::Range<usize>| max_over(r.rms[range].iter().copied());
    let ratio = |a: f64, b: f64| {
        if b > 0.0 {
            format!("{}×", sig(a / b, 3))
        } else {
            "n/a (zero on the HM-AUV)".to_owned()
        }
    };
    format!(
        "Largest position RMS {} ({} m against {} m), largest attitude RMS {} ({} against {}), mean total thrust {}, energy {}.",
        ratio(worst(rov, 0..3), worst(hm, 0..3)),
        sig(worst(rov, 0..3), 3),
        sig(worst(hm, 0..3), 3),
        ratio(worst(rov, 3..6), worst(hm, 3..6)),
        deg(worst(rov, 3..6), 3),
        deg(worst(hm, 3..6), 3),
        ratio(rov.mean_total_thrust_n, hm.mean_total_thrust_n),
        ratio(rov.energy_j, hm.energy_j),
    )
}

/// fleet.csv.
fn csv(runs: &[FleetRun]) -> String {
    let mut header: Vec<String> = ["controller", "scenario", "vehicle", "thrusters"]
        .map(String::from)
        .to_vec();
    header.extend(RMS_COLUMNS.map(String::from));
    header.extend(
        [
            "peak_thrust_n",
            "mean_total_thrust_n",
            "energy_j",
            "actuator_limited_periods",
            "control_steps",
            "actuation",
        ]
        .map(String::from),
    );
    let mut csv = csv_line(&header);
    for r in runs {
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
            r.result.actuator_limited_periods.to_string(),
            r.result.control_steps.to_string(),
            r.actuation.clone(),
        ]);
        csv.push_str(&csv_line(&fields));
    }
    csv
}
