//! Appendix D of the report: the vehicle's parameters with their
//! provenance (the paper's Table 2 is empty).

use std::fmt::Write as _;

use hmauv_alloc::Mount;

use super::data::ReportData;
use super::types::Appendix;
use crate::format::sig;

/// The parameter table of appendix D.
pub fn table(d: &ReportData) -> String {
    let p = &d.params;
    let rb = &p.rigid_body;
    let i = &rb.inertia_kg_m2;
    let am = &p.added_mass.derivatives;
    let mut md = String::from("| quantity | value | provenance |\n|---|---|---|\n");
    let mut row = |q: &str, v: String, prov: &str| {
        let _ = writeln!(md, "| {q} | {v} | {prov} |");
    };
    row(
        "mass m",
        format!("{} kg", sig(rb.mass_kg, 6)),
        "ρ·(4/3)πab², prolate spheroid L = 1.0 m, D = 0.2 m, ρ = 1025 kg/m³ (neutrally buoyant)",
    );
    row(
        "CG r_g",
        format!("{:?} m", rb.cg_m),
        "body origin at the CG (paper)",
    );
    row(
        "I_x, I_y, I_z",
        format!(
            "{}, {}, {} kg·m²",
            sig(i.ixx, 5),
            sig(i.iyy, 5),
            sig(i.izz, 5)
        ),
        "uniform solid spheroid",
    );
    row(
        "X_u̇, Y_v̇, Z_ẇ",
        format!(
            "{}, {}, {} kg",
            sig(am[0][0], 5),
            sig(am[1][1], 5),
            sig(am[2][2], 5)
        ),
        "Lamb's k-factors at L/D = 5 (Fossen 2021 §8.4.2)",
    );
    row(
        "K_ṗ, M_q̇, N_ṙ",
        format!(
            "{}, {}, {} kg·m²",
            sig(am[3][3], 5),
            sig(am[4][4], 5),
            sig(am[5][5], 5)
        ),
        "K_ṗ = 0 (body of revolution); −k′I_y",
    );
    let lin = p.damping.linear.map(|v| sig(v, 4)).join(", ");
    row(
        "linear damping X_u … N_r",
        format!("[{lin}]"),
        "stated assumption (the paper gives none)",
    );
    let quad = p.damping.quadratic.map(|v| sig(v, 4)).join(", ");
    row(
        "quadratic damping X_u\\|u\\| … N_r\\|r\\|",
        format!("[{quad}]"),
        "paper Eq. 11, −½ρAC_D (C_D 0.2 axial, 1.1 cross-flow), strip theory for pitch/yaw, roll assumed",
    );
    for (k, t) in d.layout.thrusters().iter().enumerate() {
        row(
            &format!("thruster {} ({})", k + 1, t.name()),
            format!(
                "r = {:?} m, tilt about {}, thrust [{}, {}] N, servo {} rad/s, T = {} s",
                t.position_m(),
                tilt_axis_name(t.mount()),
                sig(t.thrust_min_n(), 3),
                sig(t.thrust_max_n(), 3),
                sig(t.servo().map_or(f64::NAN, |s| s.tilt_rate_max_rad_s), 4),
                sig(t.thrust_time_constant_s(), 3)
            ),
            "stated assumption (the paper gives no thruster geometry or limits)",
        );
    }
    md
}

/// The body axis a tilting thruster's plane is normal to (`X`, `Y`, `Z`),
/// its tilt axis as the paper names it; `fixed` for a fixed thruster, the
/// axis vector itself for any other plane.
fn tilt_axis_name(m: &Mount) -> String {
    match m {
        Mount::Fixed { .. } => "fixed".to_owned(),
        Mount::Tilting { e_a, e_b, .. } => {
            let k = e_a.xyz.cross(&e_b.xyz);
            // A body axis: one component ±1 (exactly, for unit basis
            // vectors along body axes), the others 0.
            match (0..3).find(|&i| (k[i].abs() - 1.0).abs() < 1e-12) {
                Some(i) => ["X", "Y", "Z"][i].to_owned(),
                None => format!("{:?}", [k[0], k[1], k[2]]),
            }
        }
    }
}

/// Appendix D: the vehicle's parameters with their provenance, and the
/// vehicle file itself.
pub fn appendix(d: &ReportData) -> Appendix {
    Appendix {
        file: "vehicle",
        title: "Vehicle parameters",
        markdown: format!(
            "The paper's Table 2 is empty; every number is derived from stated geometry or is a stated assumption (`vehicles/hm_auv.toml`, reproduced below).\n\n{}\n\
             <details><summary>vehicles/hm_auv.toml</summary>\n\n```toml\n{}```\n\n</details>\n",
            table(d),
            d.vehicle_text
        ),
    }
}
