//! The report's figures, drawn with `crate::plots` from the report data:
//! the paper's Fig. 4–6 for the baseline and the as-printed loop, claim 5's
//! pitch error, the ablation bars, the sweep histograms and the
//! sensitivity.

use super::data::ReportData;
use super::grid::config_label;
use super::metrics::{rot_nrmse, trans_rms};
use super::types::{ReportError, ReportFile};
use crate::grid::{self, Norm};
use crate::plots::{
    AblationFigure, Bar, ForestFigure, HistogramFigure, SensitivityFigure, TornadoFigure,
};
use crate::runs::RunRecord;
use crate::study::{CaseResult, Group};
use crate::thresholds::{CLAIM_THRESHOLD, ZERO_DEVIATION_M};
use hmauv_plot::{
    self as plots, ActuatorFigure, Animation, DofFigure, ErrorWindow, PlotError, TrajectoryFigure,
};

/// The condition whose one-at-a-time study the figure shows (one panel per
/// controller); every sweep's is in its `tornado.csv`.
const TORNADO_CONDITION: &str = "coef_10pct_cgcb_5mm";
/// Bars per tornado panel.
const TORNADO_BARS: usize = 10;

/// Claim 3's metric against the window start, one line per configuration
/// of the grid, one panel per normalisation (range, attitude angle).
fn grid_figure(d: &ReportData) -> plots::PanelsFigure {
    let panel = |n: Norm| {
        let lines = d
            .grid
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                let (Ok(ws), Some(s)) = (&r.windows, &r.spiral) else {
                    return None;
                };
                let pts = ws
                    .iter()
                    .map(|w| (w.start_s, 100.0 * grid::claim3_metric(w, s, n)))
                    .collect();
                let width = if r.config.gains == grid::Gains::Tuned {
                    3
                } else {
                    1
                };
                Some(plots::Line::new(config_label(r), pts, plots::palette(i)).width(width))
            })
            .chain(std::iter::once(plots::Line::new(
                "the paper's 5 %",
                vec![
                    (grid::WINDOW_STARTS_S[0], 100.0 * CLAIM_THRESHOLD),
                    (
                        grid::WINDOW_STARTS_S[grid::WINDOW_STARTS_S.len() - 1],
                        100.0 * CLAIM_THRESHOLD,
                    ),
                ],
                plots::BLACK_LINE,
            )))
            .collect();
        (
            format!("largest rotational error, {}", n.label()),
            "window start, s (0: whole run)".to_owned(),
            "error, %".to_owned(),
            lines,
        )
    };
    plots::PanelsFigure {
        title: "Claim 3 over the grid: each configuration's metric against the window start (thick: tuned gains)".into(),
        panels: vec![panel(Norm::Range), panel(Norm::AttitudeAngle)],
    }
}
use hmauv_model::Dof;

/// The runs animated through the spiral's roll (id, file stem, what).
const ANIMATED: [(&str, &str, &str); 2] = [
    (
        "baseline",
        "baseline",
        "baseline (corrected PID, exact allocation)",
    ),
    ("controller_nmpc", "nmpc", "nonlinear MPC of the thrusters"),
];
/// Simulated time between the animation's frames, s, and each frame's
/// shown time, ms: one spiral period of 20 s in 5 s of animation.
const FRAME_STEP_S: f64 = 0.4;
const FRAME_DELAY_MS: u32 = 100;
/// The animation's frame size, px.
const FRAME_PX: (u32, u32) = (480, 480);

/// The claims' bounds for a run's error panels: claim 2's on each
/// translational RMS, claim 3's (5 % of each angle's range of η_d after
/// the transient) on each rotational one, from the run's transient on.
fn error_window(rec: &RunRecord, dofs: [Dof; 3]) -> Option<ErrorWindow> {
    let start_s = rec.scenario.as_ref()?.scenario.transient_s;
    if dofs[0].is_rotational() {
        let bands = dofs.map(|d| {
            let (lo, hi) = rec
                .log
                .iter()
                .filter(|r| r.t_s >= start_s)
                .map(|r| r.eta_d[d])
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                    (lo.min(v), hi.max(v))
                });
            (hi > lo).then(|| CLAIM_THRESHOLD * (hi - lo).to_degrees())
        });
        Some(ErrorWindow {
            start_s,
            bands,
            band_label: format!(
                "±{} % of each angle's range (claim 3 bounds the RMS)",
                plots::tick(100.0 * CLAIM_THRESHOLD)
            ),
        })
    } else {
        Some(ErrorWindow {
            start_s,
            bands: [Some(ZERO_DEVIATION_M); 3],
            band_label: format!(
                "±{} cm (claim 2 bounds the RMS)",
                plots::tick(100.0 * ZERO_DEVIATION_M)
            ),
        })
    }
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

/// Every figure as PNG and SVG files.
pub fn figures(d: &ReportData) -> Result<Vec<ReportFile>, ReportError> {
    let mut out = Vec::new();
    let mut push =
        |name: &str, r: Result<(Vec<u8>, Vec<u8>), PlotError>| -> Result<(), ReportError> {
            let (png, svg) = r.map_err(|source| ReportError::Figure {
                name: name.into(),
                source,
            })?;
            out.push(ReportFile {
                path: format!("figures/{name}.png"),
                bytes: png,
            });
            out.push(ReportFile {
                path: format!("figures/{name}.svg"),
                bytes: svg,
            });
            Ok(())
        };
    for (id, stem, what) in [
        (
            "baseline",
            "baseline",
            "baseline (corrected PID, exact allocation)",
        ),
        ("all_as_published", "as_published", "everything as printed"),
        ("controller_nmpc", "nmpc", "nonlinear MPC of the thrusters"),
    ] {
        let Some(rec) = d.run(id) else { continue };
        if rec.log.is_empty() {
            continue;
        }
        let log = &rec.log;
        let t1 = format!("Fig. 4: spiral, desired vs simulated — {what}");
        push(
            &format!("{stem}_trajectory"),
            plots::render(&TrajectoryFigure { log, title: &t1 }),
        )?;
        let t2 = format!("Fig. 5: surge, sway, heave — {what}");
        push(
            &format!("{stem}_translation"),
            plots::render(&DofFigure {
                log,
                dofs: Dof::TRANSLATIONAL,
                title: &t2,
                window: error_window(rec, Dof::TRANSLATIONAL),
            }),
        )?;
        let t3 = format!("Fig. 6: roll, pitch, yaw — {what}");
        push(
            &format!("{stem}_rotation"),
            plots::render(&DofFigure {
                log,
                dofs: Dof::ROTATIONAL,
                title: &t3,
                window: error_window(rec, Dof::ROTATIONAL),
            }),
        )?;
        let t4 = format!("Thrusts, tilt angles and tilt rates — {what}");
        push(
            &format!("{stem}_actuators"),
            plots::render(&ActuatorFigure {
                log,
                layout: &d.layout,
                title: &t4,
            }),
        )?;
    }

    let lines = |pairs: [(&str, &str); 2]| -> Vec<plots::Line> {
        pairs
            .iter()
            .enumerate()
            .filter_map(|(k, (id, name))| {
                d.run(id)
                    .filter(|r| !r.log.is_empty())
                    .map(|r| plots::pitch_error_line(name, &r.log, if k == 0 { 0 } else { 1 }))
            })
            .collect()
    };
    let (with_id, without_id, state) = super::claims::claim5_printed_pair(d);
    let eq18 = plots::PanelsFigure {
        title: "Claim 5: pitch error with and without the sway–yaw term of Eq. 18".into(),
        panels: vec![
            (
                format!("allocation as printed (Eq. 17–20), {state} state"),
                "time t, s".into(),
                "pitch error e_θ, deg".into(),
                lines([(with_id, "with Eq. 18"), (without_id, "without Eq. 18")]),
            ),
            (
                "corrected superposition".into(),
                "time t, s".into(),
                "pitch error e_θ, deg".into(),
                lines([
                    ("alloc_paper_corrected", "with the sway–yaw couple"),
                    ("eq18_corrected_without", "without"),
                ]),
            ),
        ],
    };
    push("eq18_pitch", plots::render(&eq18))?;
    let bars: Vec<Bar> = d
        .ablations
        .iter()
        .map(|r| Bar {
            label: r.spec.id.to_owned(),
            rot_pct: r.result().map(|x| 100.0 * rot_nrmse(x)),
            trans_m: r.result().map(trans_rms),
        })
        .collect();
    push(
        "ablations",
        plots::render(&AblationFigure {
            title: "Spiral ablations: errors after the 10 s transient (log scale; red = baseline)",
            bars: &bars,
            red_prefix: "baseline",
        }),
    )?;
    let shown = |groups: &[Group]| -> Vec<&CaseResult> {
        d.study
            .iter()
            .filter(|c| groups.contains(&c.case.condition.group))
            .collect()
    };
    let hist = shown(&[Group::Current, Group::Combined]);
    push(
        "robustness_histograms",
        plots::render(&HistogramFigure {
            columns: hist.len().div_ceil(3).max(1),
            sweeps: hist,
        }),
    )?;
    push("grid_claim3", plots::render(&grid_figure(d)))?;
    let forest = ForestFigure {
        rows: crate::study::CONDITIONS.iter().map(|c| c.label).collect(),
        columns: crate::study::CONTROLLERS.iter().map(|c| c.label).collect(),
        cells: (0..crate::study::CONTROLLERS.len())
            .map(|ci| {
                crate::study::CONDITIONS
                    .iter()
                    .map(|k| {
                        d.sweep_of(ci, k).and_then(|s| {
                            s.summary
                                .pass_rate_ci95
                                .map(|ci95| (s.summary.pass_rate, ci95))
                        })
                    })
                    .collect()
            })
            .collect(),
        runs: d.study.first().map_or(0, |s| s.summary.runs),
    };
    push("robustness_forest", plots::render(&forest))?;
    let fleet_bars: Vec<Bar> = d
        .fleet
        .iter()
        .chain(&d.fleet_limited)
        .map(|r| Bar {
            label: format!(
                "{}{} · {}",
                if r.vehicle.starts_with("bluerov2") {
                    "BlueROV2"
                } else {
                    "HM-AUV"
                },
                if r.vehicle_override.is_some() {
                    " ±30.4 N"
                } else {
                    ""
                },
                r.pairing.controller
            ),
            rot_pct: Some(100.0 * r.result.metrics.rotational_nrmse_range_max()),
            trans_m: Some(r.result.metrics.translational_rms_max_m()),
        })
        .collect();
    push(
        "fleet",
        plots::render(&AblationFigure {
            title: "Two vehicles on the spiral: errors after the transient (log scale; red = BlueROV2 Heavy)",
            bars: &fleet_bars,
            red_prefix: "BlueROV2",
        }),
    )?;
    push(
        "robustness_tornado",
        plots::render(&TornadoFigure {
            sweeps: d
                .study
                .iter()
                .filter(|c| c.case.condition.key == TORNADO_CONDITION)
                .collect(),
            bars: TORNADO_BARS,
        }),
    )?;
    push(
        "sensitivity",
        plots::render(&SensitivityFigure {
            points: &d.sens,
            nominal_thrust_n: d.nominal_thrust_limit_n(),
            nominal_tilt_rate_rad_s: d.nominal_tilt_rate_rad_s(),
        }),
    )?;
    for (id, stem, what) in ANIMATED {
        let Some(rec) = d.run(id).filter(|r| !r.log.is_empty()) else {
            continue;
        };
        let gif = roll_gif(d, rec, what).map_err(|source| ReportError::Figure {
            name: format!("{stem}_roll"),
            source,
        })?;
        out.push(ReportFile {
            path: format!("figures/{stem}_roll.gif"),
            bytes: gif,
        });
    }
    Ok(out)
}
