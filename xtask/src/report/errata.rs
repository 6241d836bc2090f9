//! Section 2 of the report: the paper's errata, each with the printed and
//! the correct form and, where one can be measured, its effect.

use hmauv_model::Dof;
use std::fmt::Write as _;

use hmauv_alloc::ResidualStats;
use hmauv_scenarios::RunResult;

use super::data::ReportData;
use super::metrics::{rot_nrmse, trans_rms};
use super::types::Section;
use crate::checks;
use crate::format::{DEG_PER_RAD as DEG, cell, csv_line, pct, sig};

fn short(r: Option<&RunResult>, failure: impl FnOnce() -> String) -> String {
    match r {
        Some(x) => format!(
            "rot NRMSE max {}, θ RMS {}°, trans RMS max {} m",
            pct(rot_nrmse(x)),
            sig(x.metrics.after_transient[Dof::Pitch].rms * DEG, 3),
            sig(trans_rms(x), 3)
        ),
        None => failure(),
    }
}

/// Section 2: the errata, printed against correct, with the measured
/// effect.
pub fn section(d: &ReportData) -> Section {
    let e = &d.energy;
    let run = |id: &str| short(d.res(id), || d.failure(id));
    let base = run("baseline");
    let ap = d.alloc_stat("as_published");
    let symbols = hmauv_alloc::PaperSymbols::from_geometry(
        &d.layout
            .paper_geometry()
            .expect("the report's vehicle is in the paper's arrangement"),
    );
    let wrench_box = checks::alloc_box(&d.layout);
    let ex = d.alloc_stat("exact");
    let pc = d.alloc_stat("paper_corrected");
    let stat = |s: Option<&ResidualStats>| {
        s.map_or("-".to_owned(), |s| {
            format!(
                "NaN {} of {} ({}), residual ‖Bu − τ‖/‖τ‖ mean {} (median {})",
                s.nan_count,
                s.n,
                pct(s.nan_rate),
                sig(s.mean, 3),
                sig(s.median, 3)
            )
        })
    };
    let nan_periods = d.res("alloc_as_published").map_or("-".to_owned(), |r| {
        format!(
            "{} of {} control periods NaN (held), mean wrench residual {}",
            r.alloc_nan_periods,
            r.control_steps,
            sig(r.mean_wrench_residual, 3)
        )
    });
    let rows: Vec<[String; 5]> = vec![
        ["Table 1".into(), "sway position `v`, yaw angle `W`, surge/heave positions `X`, `Z`, velocities `V`, `W`".into(), "positions x, y, z; angles φ, θ, ψ; velocities u, v, w".into(), "—".into(), "notation only".into()],
        ["Eq. 2 (text)".into(), "ν₁ = [u v w]ᵀ, ν₂ = [p q r]ᵀ called \"position and orientation … with respect to its body frame\"".into(), "linear and angular velocity expressed in the body frame".into(), "—".into(), "text only".into()],
        [
            "Eq. 4 / 6".into(),
            "J₂(η₂) for the rotation matrix (\"rotational velocities\"), J₁(η₁) for the Euler-rate matrix (\"translational velocity\"); Eq. 6 written η̇₁ = J₁(η₁)ν₁".into(),
            "R(Θ) (Fossen's J₁) maps ν₁ → ṗ; T(Θ) (J₂) maps ν₂ → Θ̇; both depend on Θ = η₂ only".into(),
            format!("using the labels as printed (T(Θ) on ν₁): position-rate error along the spiral mean {}, max {} of ‖ṗ‖ ({} samples)", pct(d.swap.mean), pct(d.swap.max), d.swap.samples),
            "kinematics".into(),
        ],
        [
            "Eq. 10, C_RB".into(),
            "inertia terms in the lower-left block, lower-right block zero, m-terms not mirrored: not skew-symmetric; entry (2,4) −m(y_g q + w)".into(),
            "C_RB = [[0, −S(m ν₁)], [−S(m ν₁), −S(I_b ν₂)]] (CG at CO; Fossen 2021 Eq. 3.63), skew-symmetric; (2,4) −m(y_g p + w)".into(),
            format!(
                "undamped, unforced, ν₀ = {:?}, {} s, RK4 h = {} ms: relative kinetic-energy change {} printed vs {} correct; closed loop (`coriolis_eq10`): {} (baseline {})",
                checks::ENERGY_NU0,
                checks::ENERGY_DURATION_S,
                sig(1e3 * checks::ENERGY_STEP_S, 2),
                sig(e.eq10_rk4, 3),
                sig(e.correct_rk4, 3),
                run("coriolis_eq10"),
                base
            ),
            "model".into(),
        ],
        ["Eq. 13, appendix".into(), "M_ADD entries X_u, Y_v, … (no dots in Eq. 13 and in part of the appendix); appendix rows list 5 symbols for 6 accelerations".into(), "X_u̇, X_v̇, … X_ṙ: derivatives with respect to accelerations".into(), "—".into(), "notation only".into()],
        ["Eq. 7 → 14 (text)".into(), "g dropped because weight equals buoyancy".into(), "the restoring *moments* vanish only if also CB = CG; stated as an assumption in vehicles/hm_auv.toml".into(), "— (g(η) = 0 with the assumption)".into(), "assumption".into()],
        ["Table 2".into(), "\"HM-AUV's Parameters\": empty".into(), "every parameter derived from stated geometry (appendix: vehicle parameters)".into(), "—".into(), "missing data".into()],
        ["Eq. 15, J(η)".into(), "J(η) = [J1(η), J2(η)]ᵀ (a stack of two 3×3 blocks)".into(), "J(η) = diag(R(Θ), T(Θ)), 6×6 block-diagonal".into(), "— (the printed form cannot be multiplied with ν)".into(), "kinematics".into()],
        ["Eq. 15, ė".into(), "ė = −η̇ = −J(η)ν".into(), "ė = η̇_d − J(η)ν (the desired signal moves)".into(), format!("`pid_eq15_derivative`: {} (baseline {})", run("pid_eq15_derivative"), base), "control".into()],
        ["Eq. 16".into(), "τ_c = Jᵀ(K_p e + K_i ∫e + K_p e): K_p twice, no derivative term; text \"K_p, K_i and K_p\"".into(), "τ_c = Jᵀ(K_p e + K_i ∫e + K_d ė)".into(), format!("`pid_eq16_as_printed`: {} (baseline {})", run("pid_eq16_as_printed"), base), "control".into()],
        ["Eq. 17 (text)".into(), "moments \"(K, M, and M)\"".into(), "K, M, N".into(), "—".into(), "text only".into()],
        [
            "Eq. 17 (text)".into(),
            "\"only the right and left thrusters contribute to the rolling and yawing motion\"".into(),
            "the tail's sway force f₃ᵧ at x₃ also yaws the vehicle (the very coupling Eq. 18 is meant to cancel)".into(),
            format!("B's yaw row, tail column: ∂N/∂f₃ᵧ = {} m", sig(d.layout.b()[(5, 4)], 3)),
            "allocation".into(),
        ],
        [
            "Eq. 17–20".into(),
            "roll K/w on each side (2K in total); yaw N/2x with equal signs (cancels); pitch arms 2l/l with the wrong sign; heave Z/3 makes pitch; √ of sums of squares of collinear parts; minus signs under √; N/w, M/2x, M/t mixed up; one-argument atan2; (Z − K)/3, (Z − M)/3; stray `)²`".into(),
            "u = B⁻¹τ (exact) or the superposition made consistent (`paper_corrected`, exact for this symmetric layout)".into(),
            format!(
                "symbols as the as-printed allocator maps them: w = {} m and x = x_r = x_l = {} m (half the side thrusters' lateral separation), l = t = {} m (the tail's |x|). \
                 {} random wrenches (seed {}, |F| ≤ {} N, |M| ≤ {} N·m): as printed {}; corrected {}; exact {}. Closed loop (`alloc_as_published`): {}; {}",
                sig(symbols.w_m, 3),
                sig(symbols.x_m, 3),
                sig(symbols.l_m, 3),
                checks::ALLOC_SAMPLES,
                checks::ALLOC_SEED,
                sig(wrench_box.0[0], 3),
                sig(wrench_box.0[3], 3),
                stat(ap),
                stat(pc),
                stat(ex),
                nan_periods,
                run("alloc_as_published")
            ),
            "allocation".into(),
        ],
        [
            "Eq. 18".into(),
            "f_addsway·2x = Y → f_addsway = Y/2x: a moment equated with a force (Y/2x has units N/m)".into(),
            "cancel the tail's yaw moment x₃Y with a side-thruster couple ∓x₃Y/(y₁ − y₂)".into(),
            format!("see claim 5; allocation residual without the term: printed {}; corrected {}", stat(d.alloc_stat("as_published_without_eq18")), stat(d.alloc_stat("paper_corrected_without_eq18"))),
            "allocation".into(),
        ],
        [
            "Eq. 21".into(),
            "ν̇ = −M⁻¹(C(ν₀)ν₀ + D(ν₀)ν₀) + M⁻¹τ_c0, integrated \"by taking the integral\" (explicit Euler, first order)".into(),
            "any consistent integrator; RK4 (fourth order) used here".into(),
            format!(
                "undamped energy test, h = {} ms: relative energy change {} Euler vs {} RK4; closed loop `integrator_euler`: {}; `integrator_euler_quaternion`: {} (baseline {})",
                sig(1e3 * checks::ENERGY_STEP_S, 2),
                sig(e.correct_euler, 3),
                sig(e.correct_rk4, 3),
                run("integrator_euler"),
                run("integrator_euler_quaternion"),
                base
            ),
            "numerics".into(),
        ],
        [
            "Eq. 22, ω".into(),
            "\"ω = π/16 π/10\" (garbled)".into(),
            format!("one value; both run, {} primary", d.baseline_omega_name()),
            format!(
                "`omega_pi16`: {} vs {} {}",
                run("omega_pi16"),
                d.baseline_omega_name(),
                base
            ),
            "trajectory".into(),
        ],
        ["Eq. 22 (labels)".into(), "x_Describe, y_Describe, …".into(), "x_d, y_d, … (desired)".into(), "—".into(), "notation only".into()],
        ["Introduction".into(), "\"position (x, y, z) and z) and attitude\"".into(), "position (x, y, z) and attitude".into(), "—".into(), "typesetting".into()],
    ];
    let mut md = String::from(
        "| # | where | printed | correct | measured effect | kind |\n|---|---|---|---|---|---|\n",
    );
    let mut csv = csv_line(
        &[
            "no",
            "where",
            "printed",
            "correct",
            "measured_effect",
            "kind",
        ]
        .map(String::from),
    );
    for (i, r) in rows.iter().enumerate() {
        let _ = writeln!(
            md,
            "| E{} | {} | {} | {} | {} | {} |",
            i + 1,
            cell(&r[0]),
            cell(&r[1]),
            cell(&r[2]),
            cell(&r[3]),
            cell(&r[4])
        );
        let mut f = vec![format!("E{}", i + 1)];
        f.extend(r.iter().cloned());
        csv.push_str(&csv_line(&f));
    }
    Section { markdown: md, csv }
}
