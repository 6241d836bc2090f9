//! The figures of many runs: claim 3 over the grid, and the robustness
//! study's pass rates (forest), error distributions (box plots) and
//! one-at-a-time changes (tornado).

use hmauv_plot::{self as plots, Line, PanelSpec, PanelsFigure};

use super::FigureFiles;
use crate::grid::{self, Norm};
use crate::plots::{Distribution, DistributionFigure, ForestFigure, Metric, TornadoFigure};
use crate::report::data::ReportData;
use crate::report::grid::config_label;
use crate::report::types::ReportError;
use crate::study::{CONDITIONS, CONTROLLERS, CaseResult};
use crate::thresholds::{CLAIM_THRESHOLD, ZERO_DEVIATION_M};

/// The size of the figures of many panels, px.
const WIDE_PX: (u32, u32) = (1600, 900);
/// Bars per tornado panel.
const TORNADO_BARS: usize = 8;

/// Claim 3's metric against the window start, one line per configuration
/// of the grid, one panel per normalisation (range, attitude angle).
fn grid_figure(d: &ReportData) -> PanelsFigure {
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
                Some(Line::new(config_label(r), pts, plots::palette(i)).width(width))
            })
            .chain(std::iter::once(Line::new(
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
        PanelSpec::new(
            format!("largest rotational error, {}", n.label()),
            "window start, s (0: whole run)",
            "error, %",
            lines,
        )
    };
    PanelsFigure {
        title: "Claim 3 over the grid: each configuration's metric against the window start (thick: tuned gains)".into(),
        panels: vec![panel(Norm::Range), panel(Norm::AttitudeAngle)],
        columns: 1,
    }
}

/// `cells[controller][condition]` of the study, `None` where a controller
/// is not swept under a condition.
fn cells<T>(d: &ReportData, f: impl Fn(&CaseResult) -> Option<T>) -> Vec<Vec<Option<T>>> {
    (0..CONTROLLERS.len())
        .map(|ci| {
            CONDITIONS
                .iter()
                .map(|k| d.sweep_of(ci, k).and_then(&f))
                .collect()
        })
        .collect()
}

/// The sweeps' error distributions: one figure per claim's metric, a box
/// per sweep, a failed run counted as the worst.
fn distribution_figure(d: &ReportData, metric: Metric) -> DistributionFigure<'static> {
    DistributionFigure {
        rows: CONDITIONS.iter().map(|c| c.label).collect(),
        columns: CONTROLLERS.iter().map(|c| c.label).collect(),
        cells: cells(d, |s| {
            Distribution::of(s.runs.iter().map(|r| match metric {
                Metric::Rotational => r.rot.map(|v| 100.0 * v),
                Metric::Translational => r.trans_m,
            }))
        }),
        metric,
        threshold: match metric {
            Metric::Rotational => 100.0 * CLAIM_THRESHOLD,
            Metric::Translational => ZERO_DEVIATION_M,
        },
        runs: d.study.first().map_or(0, |s| s.summary.runs),
    }
}

/// Every figure of the grid and the robustness study.
pub fn draw(d: &ReportData, out: &mut FigureFiles) -> Result<(), ReportError> {
    out.push("grid_claim3", plots::render(&grid_figure(d)))?;
    let forest = ForestFigure {
        rows: CONDITIONS.iter().map(|c| c.label).collect(),
        columns: CONTROLLERS.iter().map(|c| c.label).collect(),
        cells: cells(d, |s| {
            s.summary
                .pass_rate_ci95
                .map(|ci95| (s.summary.pass_rate, ci95))
        }),
        runs: d.study.first().map_or(0, |s| s.summary.runs),
    };
    out.push("robustness_forest", plots::render(&forest))?;
    for (name, metric) in [
        ("robustness_rotational", Metric::Rotational),
        ("robustness_translational", Metric::Translational),
    ] {
        out.push(
            name,
            plots::render_sized(&distribution_figure(d, metric), WIDE_PX),
        )?;
    }
    out.push(
        "robustness_tornado",
        plots::render_sized(
            &TornadoFigure::worst_per_controller(&d.study, TORNADO_BARS),
            WIDE_PX,
        ),
    )?;
    Ok(())
}
