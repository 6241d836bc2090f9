//! The figures of single runs: the paper's Fig. 4–6 and the actuators for
//! each controller, the roll animated, claim 5's pitch error, the
//! controllers' claim metrics overlaid, and claim 1's step responses.

use hmauv_model::Dof;
use hmauv_plot::{
    self as plots, ActuatorFigure, Animation, DofFigure, ErrorWindow, Line, PanelSpec,
    PanelsFigure, PlotError, TrajectoryFigure,
};
use hmauv_scenarios::LogRow;

use std::fmt::Write as _;

use super::FigureFiles;
use crate::format::DEG_PER_RAD;
use crate::report::data::ReportData;
use crate::report::types::Appendix;
use crate::report::types::ReportError;
use crate::runs::{RunRecord, STEP_TRANSIENT_S};
use crate::thresholds::{CLAIM_THRESHOLD, ZERO_DEVIATION_M};

/// The runs drawn as the paper's Fig. 4–6 with their actuators (run id,
/// file stem, what it is): the baseline, everything as printed, and each
/// controller of the ablations.
pub const FIG_RUNS: [(&str, &str, &str); 6] = [
    (
        "baseline",
        "baseline",
        "baseline (corrected PID, exact allocation, Euler-angle state)",
    ),
    ("all_as_published", "as_published", "everything as printed"),
    (
        "controller_pid_tuned",
        "pid_tuned",
        "tuned PID (constrained allocation, Euler-angle state)",
    ),
    (
        "controller_pid_ff",
        "pid_ff",
        "PID + computed-torque feedforward (Euler-angle state)",
    ),
    (
        "controller_smc",
        "smc",
        "sliding mode (constrained allocation, quaternion state)",
    ),
    (
        "controller_nmpc",
        "nmpc",
        "nonlinear MPC of the thrusters (Euler-angle state)",
    ),
];

/// The runs animated through the spiral's roll (file stems of
/// [`FIG_RUNS`]).
pub const ANIMATED: [&str; 2] = ["baseline", "nmpc"];
/// Simulated time between the animation's frames, s, and each frame's
/// shown time, ms: one spiral period of 20 s in 5 s of animation.
const FRAME_STEP_S: f64 = 0.4;
const FRAME_DELAY_MS: u32 = 100;
/// The animation's frame size, px.
const FRAME_PX: (u32, u32) = (480, 480);
/// Samples between the points of the overlay and step figures (every
/// 50 ms at the 10 ms control period; a figure needs no 100 Hz detail).
const STRIDE: usize = 5;

/// The DOFs' symbols on the step panels' axes.
const SYMBOL: [&str; 6] = ["x", "y", "z", "φ", "θ", "ψ"];

/// A finished run with its time series, by id.
fn logged<'a>(d: &'a ReportData, id: &str) -> Option<&'a RunRecord> {
    d.run(id).filter(|r| !r.log.is_empty())
}

/// The start of a run's claim window (its scenario's transient), s.
fn transient_s(rec: &RunRecord) -> Option<f64> {
    Some(rec.scenario.as_ref()?.scenario.transient_s)
}

/// The claims' bounds for a run's error panels: claim 2's on each
/// translational RMS, claim 3's (5 % of each angle's range of η_d after
/// the transient) on each rotational one, from the run's transient on.
fn error_window(rec: &RunRecord, dofs: [Dof; 3]) -> Option<ErrorWindow> {
    let bands = hmauv_plot::ClaimBands {
        rotational_fraction: CLAIM_THRESHOLD,
        translational_m: ZERO_DEVIATION_M,
    };
    Some(bands.window(&rec.log, dofs, transient_s(rec)?))
}

/// Points (t, value) of a line.
type Points = Vec<(f64, f64)>;

/// The claims' metrics over the window [t0, t] as t grows, every
/// [`STRIDE`]-th sample and at the last: the largest translational RMS, m
/// (claim 2), and the largest rotational RMS over each angle's range of
/// η_d over the whole window, % (claim 3). Each sample weighs the same (the
/// runner's accumulator weighs each by the control period), so the last
/// point is the window's metric.
pub fn running_claims(log: &[LogRow], t0_s: f64) -> (Points, Points) {
    let ranges = hmauv_plot::reference_ranges(log, Dof::ROTATIONAL, t0_s);
    let mut sums = [0.0_f64; 6];
    let (mut trans, mut rot) = (Vec::new(), Vec::new());
    let rows: Vec<&LogRow> = log.iter().filter(|r| r.t_s >= t0_s).collect();
    for (n, r) in rows.iter().enumerate() {
        let e = r.angle_errors();
        for (k, d) in Dof::TRANSLATIONAL.into_iter().enumerate() {
            sums[k] += (r.eta_d[d] - r.eta[d]).powi(2);
            sums[3 + k] += e[k] * e[k];
        }
        if n % STRIDE == 0 || n + 1 == rows.len() {
            let rms = |k: usize| (sums[k] / (n + 1) as f64).sqrt();
            trans.push((r.t_s, (0..3).map(rms).fold(f64::NAN, f64::max)));
            rot.push((
                r.t_s,
                (0..3)
                    .filter(|&k| ranges[k] > 0.0)
                    .map(|k| 100.0 * rms(3 + k) / ranges[k])
                    .fold(f64::NAN, f64::max),
            ));
        }
    }
    (trans, rot)
}

/// The roll animation of a run: one spiral period from the start.
fn roll_gif(d: &ReportData, rec: &RunRecord, what: &str) -> Result<Vec<u8>, PlotError> {
    let omega = d
        .spiral_omega_rad_s(rec.spec.id)
        .unwrap_or(std::f64::consts::PI / 10.0);
    let period_s = std::f64::consts::TAU / omega;
    let title = format!("The roll through ±180°: {what}");
    plots::render_gif(&Animation {
        log: &rec.log,
        layout: &d.layout,
        title: &title,
        span_s: (0.0, period_s),
        frame_step_s: FRAME_STEP_S,
        frame_delay_ms: FRAME_DELAY_MS,
        size_px: FRAME_PX,
    })
}

/// Fig. 4–6 and the actuators of each of [`FIG_RUNS`] that finished, and
/// the roll of [`ANIMATED`].
fn paper_figures(d: &ReportData, out: &mut FigureFiles) -> Result<(), ReportError> {
    for (id, stem, what) in FIG_RUNS {
        let Some(rec) = logged(d, id) else { continue };
        let log = &rec.log;
        let t1 = format!("Fig. 4: spiral, desired vs simulated — {what}");
        out.push(
            &format!("{stem}_trajectory"),
            plots::render(&TrajectoryFigure { log, title: &t1 }),
        )?;
        for (dofs, fig, kind) in [
            (Dof::TRANSLATIONAL, "Fig. 5", "surge, sway, heave"),
            (Dof::ROTATIONAL, "Fig. 6", "roll, pitch, yaw"),
        ] {
            let title = format!("{fig}: {kind} — {what}");
            let name = if dofs[0].is_rotational() {
                "rotation"
            } else {
                "translation"
            };
            out.push(
                &format!("{stem}_{name}"),
                plots::render(&DofFigure {
                    log,
                    dofs,
                    title: &title,
                    window: error_window(rec, dofs),
                }),
            )?;
        }
        let t4 = format!("Thrusts, tilt angles and tilt rates — {what}");
        out.push(
            &format!("{stem}_actuators"),
            plots::render(&ActuatorFigure {
                log,
                layout: &d.layout,
                title: &t4,
            }),
        )?;
        if ANIMATED.contains(&stem) {
            out.push_gif(&format!("{stem}_roll"), roll_gif(d, rec, what))?;
        }
    }
    Ok(())
}

/// Claim 5: the pitch error with and without Eq. 18's sway–yaw term, as
/// printed and corrected; the periods whose allocation held the last
/// command marked.
/// The start of the estimation-error figure's y scaling, s.
const ESTIMATE_SCALE_FROM_S: f64 = 5.0;

/// The estimate's position error per NED axis against the filter's own
/// ±3σ, one panel per axis, from an estimated-state run's log (every row
/// has its estimate; a row without one is left out).
fn estimation_error_figure(log: &[LogRow]) -> PanelsFigure {
    let axes = ["north x", "east y", "down z"];
    let panels = axes
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let rows = || log.iter().filter_map(|r| r.estimate.map(|e| (r, e)));
            let err: Vec<(f64, f64)> = rows()
                .map(|(r, e)| (r.t_s, 100.0 * (e.eta.0[i] - r.eta.0[i])))
                .collect();
            let band = |k: f64| -> Vec<(f64, f64)> {
                rows()
                    .map(|(r, e)| (r.t_s, k * 300.0 * e.sigma[i]))
                    .collect()
            };
            let lines = vec![
                Line::new("error of the estimate", err, plots::palette(0)),
                Line::new("±3σ of the filter", band(1.0), plots::palette(1)),
                Line::new("", band(-1.0), plots::palette(1)),
            ];
            // Scaled to the run after the first USBL fixes: P₀'s σ would
            // flatten the rest (the depth's σ falls to millimetres).
            let range = plots::y_range_from(&lines, ESTIMATE_SCALE_FROM_S);
            PanelSpec::new(
                format!("{name}: estimate − truth"),
                "time t, s",
                "position error, cm",
                lines,
            )
            .y_range(range)
        })
        .collect();
    PanelsFigure {
        title: "On what the vehicle knows: the estimate's position error and its 3σ bounds".into(),
        panels,
        columns: 1,
    }
}

fn eq18_figure(d: &ReportData) -> PanelsFigure {
    let panel = |title: String, pairs: [(&str, &str); 2]| {
        let runs: Vec<(&RunRecord, &str)> = pairs
            .iter()
            .filter_map(|(id, name)| logged(d, id).map(|r| (r, *name)))
            .collect();
        let mut lines: Vec<Line> = runs
            .iter()
            .enumerate()
            .map(|(k, (r, name))| plots::pitch_error_line(name, &r.log, k))
            .collect();
        // The first run's held periods, 6 % of the lines' span under them.
        let (floor, _) = plots::range(&lines, |p| p.1, true);
        if let Some((r, _)) = runs.first() {
            lines.extend(plots::held_marker(&r.log, floor));
        }
        PanelSpec::new(title, "time t, s", "pitch error e_θ, deg", lines)
    };
    let (with_id, without_id, state) = crate::report::claims::claim5_printed_pair(d);
    PanelsFigure {
        title: "Claim 5: pitch error with and without the sway–yaw term of Eq. 18".into(),
        panels: vec![
            panel(
                format!("allocation as printed (Eq. 17–20), {state} state"),
                [(with_id, "with Eq. 18"), (without_id, "without Eq. 18")],
            ),
            panel(
                "corrected superposition".into(),
                [
                    ("alloc_paper_corrected", "with the sway–yaw couple"),
                    ("eq18_corrected_without", "without"),
                ],
            ),
        ],
        columns: 1,
    }
}

/// The controllers' claim metrics over the growing window after the
/// transient ([`running_claims`]), one line per controller of
/// [`FIG_RUNS`], with the claims' thresholds.
fn overlay_figure(d: &ReportData) -> Option<PanelsFigure> {
    let runs: Vec<(&RunRecord, &str, f64)> = FIG_RUNS
        .iter()
        .filter(|(id, ..)| *id != "all_as_published")
        .filter_map(|(id, _, what)| {
            let r = logged(d, id)?;
            Some((r, *what, transient_s(r)?))
        })
        .collect();
    let t0 = runs.first()?.2;
    let t_end = runs
        .iter()
        .filter_map(|(r, ..)| r.log.last().map(|x| x.t_s))
        .fold(t0, f64::max);
    let mut trans = Vec::new();
    let mut rot = Vec::new();
    for (i, (r, what, t)) in runs.iter().enumerate() {
        let (tr, ro) = running_claims(&r.log, *t);
        let c = plots::palette(i);
        trans.push(Line::new(*what, tr, c).width(2));
        rot.push(Line::new(*what, ro, c).width(2));
    }
    let threshold = |v: f64| {
        Line::new(
            "the claim's bound",
            vec![(t0, v), (t_end, v)],
            plots::BLACK_LINE,
        )
        .width(2)
    };
    // The y range (log): the threshold and every line's value from 1 s
    // into the window (the first samples' RMS of few samples would set the
    // scale), padded by 1.5 either way.
    let span = |lines: &[Line], thr: f64| {
        let (lo, hi) = lines
            .iter()
            .flat_map(|l| &l.points)
            .filter(|p| p.0 >= t0 + 1.0 && p.1.is_finite() && p.1 > 0.0)
            .fold((thr, thr), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
        (lo / 1.5, hi * 1.5)
    };
    let (trans_span, rot_span) = (
        span(&trans, ZERO_DEVIATION_M),
        span(&rot, 100.0 * CLAIM_THRESHOLD),
    );
    trans.push(threshold(ZERO_DEVIATION_M));
    rot.push(threshold(100.0 * CLAIM_THRESHOLD));
    Some(PanelsFigure {
        title: format!(
            "The controllers' claim metrics over the window from {} s to t (the value at the end is the table's)",
            plots::tick(t0)
        ),
        panels: vec![
            PanelSpec::new(
                "claim 2: largest translational RMS",
                "end of the window t, s",
                "RMS, m (log)",
                trans,
            )
            .y_range(trans_span)
            .log_y(),
            PanelSpec::new(
                "claim 3: largest rotational RMS over the angle's range of η_d",
                "end of the window t, s",
                "NRMSE, % (log)",
                rot,
            )
            .y_range(rot_span)
            .log_y(),
        ],
        columns: 1,
    })
}

/// What the overlay shows, computed from the runs' results: which
/// controllers end each claim's window within its bound.
pub fn overlay_sentence(d: &ReportData) -> String {
    use crate::report::metrics::{rot_nrmse, trans_rms};
    let runs: Vec<(&str, &hmauv_scenarios::RunResult)> = FIG_RUNS
        .iter()
        .filter(|(id, ..)| *id != "all_as_published")
        .filter_map(|(id, _, what)| Some((*what, logged(d, id)?.result()?)))
        .collect();
    let within = |ok: &dyn Fn(&hmauv_scenarios::RunResult) -> bool| {
        let names: Vec<&str> = runs
            .iter()
            .filter(|(_, r)| ok(r))
            .map(|(w, _)| *w)
            .collect();
        if names.is_empty() {
            "none of them".to_owned()
        } else {
            names.join("; ")
        }
    };
    format!(
        "Of the {} controllers drawn, within claim 2's {} cm: {}. Within claim 3's {} %: {}.",
        runs.len(),
        plots::tick(100.0 * ZERO_DEVIATION_M),
        within(&|r| trans_rms(r) < ZERO_DEVIATION_M),
        plots::tick(100.0 * CLAIM_THRESHOLD),
        within(&|r| rot_nrmse(r) < CLAIM_THRESHOLD),
    )
}

/// Claim 1's step responses: each stepped DOF, desired and simulated, with
/// the transient the metric leaves out shaded.
fn steps_figure(d: &ReportData) -> Option<PanelsFigure> {
    let panels: Vec<PanelSpec> = d
        .steps
        .iter()
        .zip(Dof::ALL)
        .filter(|(r, _)| !r.log.is_empty())
        .map(|(r, dof)| {
            let (k, unit) = if dof.is_rotational() {
                (DEG_PER_RAD, "deg")
            } else {
                (1.0, "m")
            };
            let pts = |f: &dyn Fn(&LogRow) -> f64| {
                r.log
                    .iter()
                    .step_by(STRIDE)
                    .map(|x| (x.t_s, k * f(x)))
                    .collect::<Vec<_>>()
            };
            let desired = pts(&|x| x.eta_d[dof]);
            let simulated = pts(&|x| x.eta[dof]);
            PanelSpec::new(
                r.spec.label,
                "time t, s",
                format!("{}, {unit}", SYMBOL[dof.index()]),
                vec![
                    Line::new("desired", desired, plots::DESIRED).width(2),
                    Line::new("simulated", simulated, plots::SIMULATED).width(2),
                ],
            )
            .shade(0.0, STEP_TRANSIENT_S, "transient (claim 1 measures after)")
            .legend_lower()
        })
        .collect();
    (!panels.is_empty()).then(|| PanelsFigure {
        title: "Claim 1: each DOF's step response (baseline loop)".into(),
        panels,
        columns: 3,
    })
}

/// The appendix of every run's Fig. 4–6 and actuators (and roll, where
/// animated), one paragraph per run of [`FIG_RUNS`] that has a time
/// series, in that order.
pub fn gallery(d: &ReportData) -> Appendix {
    let mut md = String::from(
        "The paper's Fig. 4–6 for each controller of the ablations, and the actuators (desired blue, simulated red; the error panels scaled to the claims' window, the transient shaded; thrusts signed, tilts continuous, tilt rates against the servo limit). Each run's scenario file is named beside it, and its attitude state in its label.\n\n",
    );
    for (id, stem, what) in FIG_RUNS {
        let Some(rec) = logged(d, id) else { continue };
        let _ = writeln!(
            md,
            "**{}** (`{}`):",
            crate::format::sentence_case(what),
            rec.spec.base
        );
        let mut shown: Vec<String> = ["trajectory", "translation", "rotation", "actuators"]
            .iter()
            .map(|kind| format!("![{kind}](../figures/{stem}_{kind}.png)"))
            .collect();
        if ANIMATED.contains(&stem) {
            shown.push(format!("![roll](../figures/{stem}_roll.gif)"));
        }
        let _ = write!(md, "{}\n\n", shown.join(" "));
    }
    Appendix {
        file: "figures",
        title: "Fig. 4–6 for every controller",
        markdown: md,
    }
}

/// Every figure of single runs.
pub fn draw(d: &ReportData, out: &mut FigureFiles) -> Result<(), ReportError> {
    paper_figures(d, out)?;
    out.push("eq18_pitch", plots::render(&eq18_figure(d)))?;
    if let Ok(log) = &d.knows.figure_log {
        out.push(
            "estimation_error",
            plots::render(&estimation_error_figure(log)),
        )?;
    }
    if let Some(f) = overlay_figure(d) {
        out.push("controllers_claims", plots::render(&f))?;
    }
    if let Some(f) = steps_figure(d) {
        out.push("steps", plots::render(&f))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::metrics::{window_metrics, window_rot_nrmse, window_trans_rms};
    use hmauv_model::NedPose;

    fn row(t: f64, k: usize) -> LogRow {
        let s = (0.37 * k as f64).sin();
        let c = (0.11 * k as f64).cos();
        let eta_d = NedPose(nalgebra::Vector6::new(t, -t, 0.5 * t, 3.0 * s, c, 0.2 * t));
        let eta = NedPose(nalgebra::Vector6::new(
            t + 0.01 * c,
            -t - 0.03 * s,
            0.5 * t,
            3.0 * s + 0.02 * c,
            c - 0.05 * s,
            0.2 * t + 0.01,
        ));
        crate::test_rows::log_row(t, eta_d, eta)
    }

    /// The overlay's last points are the window's metrics as the runner's
    /// accumulator computes them (to rounding of the summation order):
    /// claim 2's largest translational RMS and claim 3's largest NRMSE by
    /// range. Fails on a window that starts at another sample, an angle
    /// normalised by the growing window's range instead of the whole
    /// window's, or a mean over the wrong count.
    #[test]
    fn val_running_claims_end_at_the_windows_metrics() {
        let log: Vec<LogRow> = (0..503).map(|k| row(0.01 * k as f64, k)).collect();
        let t0 = 1.0;
        let (trans, rot) = running_claims(&log, t0);
        let w = window_metrics(&log, 0.01, t0);
        let (t_end, tr) = *trans.last().unwrap();
        assert_eq!(t_end.to_bits(), log.last().unwrap().t_s.to_bits());
        approx::assert_relative_eq!(tr, window_trans_rms(&w), max_relative = 1e-12);
        approx::assert_relative_eq!(
            rot.last().unwrap().1,
            100.0 * window_rot_nrmse(&w),
            max_relative = 1e-12
        );
        assert!(trans[0].0 >= t0 && trans[0].0 < t0 + 0.01 + 1e-9);
    }
}
