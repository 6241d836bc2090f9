//! The one-at-a-time study as a tornado: for each controller its sweep
//! where one parameter alone moves the error most, each parameter at its
//! lower and upper bound as the change from the sweep's midpoint, sorted.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::format::sig;
use crate::study::{Bar, CONTROLLERS, CaseResult};
use crate::thresholds::CLAIM_THRESHOLD;
use hmauv_plot::{BLUE, FONT, Figure, GREY, GRID, R, RED, e};

/// The change of the rotational NRMSE from the midpoint at a bar's lower
/// and upper bound, percentage points; `None`: that run failed.
fn changes(mid: f64, b: &Bar) -> [Option<f64>; 2] {
    b.rot.map(|r| r.map(|v| 100.0 * (v - mid)))
}

/// The largest |change| of a bar, percentage points (+∞ when an end
/// failed: a failure is the largest change there is).
fn largest_change(mid: f64, b: &Bar) -> f64 {
    changes(mid, b)
        .iter()
        .map(|c| c.map_or(f64::INFINITY, f64::abs))
        .fold(0.0, f64::max)
}

/// A sweep's bars ordered by their largest change from the midpoint, the
/// largest first (a parameter that worsens the error at both bounds ranks
/// by the larger, not by the difference of its ends); empty without a
/// midpoint.
pub fn bars_by_change(c: &CaseResult) -> Vec<&Bar> {
    c.tornado
        .mid
        .map_or_else(Vec::new, |mid| order_by_change(mid, &c.tornado.bars))
}

/// `bars` ordered by [`largest_change`] from `mid`, the largest first (a
/// stable sort: equals keep their order).
fn order_by_change(mid: f64, bars: &[Bar]) -> Vec<&Bar> {
    let mut v: Vec<&Bar> = bars.iter().collect();
    v.sort_by(|a, b| largest_change(mid, b).total_cmp(&largest_change(mid, a)));
    v
}

/// For each controller of the study, its sweep with the largest change
/// from the midpoint (the first of equals), as panels.
pub struct TornadoFigure<'a> {
    /// One sweep per panel.
    pub sweeps: Vec<&'a CaseResult>,
    /// Bars per panel (the largest changes).
    pub bars: usize,
}

impl<'a> TornadoFigure<'a> {
    /// The worst sweep of each controller in `study` (sweeps without a
    /// one-at-a-time study left out).
    pub fn worst_per_controller(study: &'a [CaseResult], bars: usize) -> Self {
        let worst = |prefix: &str| {
            let score = |c: &CaseResult| {
                let mid = c.tornado.mid.unwrap_or(f64::NAN);
                c.tornado
                    .bars
                    .iter()
                    .map(|b| largest_change(mid, b))
                    .fold(0.0, f64::max)
            };
            study
                .iter()
                .filter(|c| c.case.controller.prefix == prefix && c.tornado.mid.is_some())
                .fold(None, |best: Option<&CaseResult>, c| match best {
                    Some(b) if score(b) >= score(c) => Some(b),
                    _ => Some(c),
                })
        };
        Self {
            sweeps: CONTROLLERS.iter().filter_map(|k| worst(k.prefix)).collect(),
            bars,
        }
    }
}

fn tornado_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &CaseResult,
    n_bars: usize,
) -> R {
    let Some(mid) = s.tornado.mid else {
        return Ok(());
    };
    let bars: Vec<&Bar> = bars_by_change(s).into_iter().take(n_bars).collect();
    let reach = bars
        .iter()
        .flat_map(|b| changes(mid, b))
        .flatten()
        .map(f64::abs)
        .fold(0.0, f64::max)
        .max(1e-6);
    let x1 = 1.25 * reach;
    let n = bars.len().max(1) as f64;
    let labels: Vec<String> = bars.iter().map(|b| b.parameter.label()).collect();
    let to_bound = 100.0 * (CLAIM_THRESHOLD - mid);
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!("{} · {}", s.case.controller.label, s.case.condition.label),
            (FONT, 13),
        )
        .margin(8)
        .x_label_area_size(40)
        .y_label_area_size(110)
        .build_cartesian_2d(-x1..x1, -0.5..(n - 0.5))
        .map_err(e)?;
    let desc = format!(
        "change from the midpoint's {} %, pp (5 % is {} pp away)",
        sig(100.0 * mid, 3),
        sig(to_bound, 3)
    );
    chart
        .configure_mesh()
        .x_desc(desc.as_str())
        .x_labels(5)
        .x_label_formatter(&|v| hmauv_plot::tick(*v))
        .y_labels(bars.len().max(1))
        .y_label_formatter(&|y| {
            let k = y.round();
            if (y - k).abs() < 1e-6 && k >= 0.0 {
                labels
                    .get(bars.len().saturating_sub(1 + k as usize))
                    .cloned()
                    .unwrap_or_default()
            } else {
                String::new()
            }
        })
        .label_style((FONT, 11))
        .axis_desc_style((FONT, 11))
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    for (k, b) in bars.iter().enumerate() {
        // The largest change at the top.
        let y = n - 1.0 - k as f64;
        for (change, (color, dy)) in changes(mid, b).into_iter().zip([(BLUE, 0.2), (RED, -0.2)]) {
            // A failed end is drawn to the axis' right end and labelled.
            let x = change.unwrap_or(x1);
            chart
                .draw_series([Rectangle::new(
                    [
                        (0.0_f64.min(x), y + dy - 0.17),
                        (0.0_f64.max(x), y + dy + 0.17),
                    ],
                    color.filled(),
                )])
                .map_err(e)?;
            if change.is_none() {
                chart
                    .draw_series([Text::new(
                        "failed",
                        (0.55 * x1, y + dy + 0.15),
                        (FONT, 10).into_font().color(&RED),
                    )])
                    .map_err(e)?;
            }
        }
    }
    chart
        .draw_series([PathElement::new(
            vec![(0.0, -0.5), (0.0, n - 0.5)],
            GREY.stroke_width(1),
        )])
        .map_err(e)?;
    if to_bound.abs() <= x1 {
        chart
            .draw_series([PathElement::new(
                vec![(to_bound, -0.5), (to_bound, n - 0.5)],
                BLACK.stroke_width(2),
            )])
            .map_err(e)?;
    }
    Ok(())
}

impl Figure for TornadoFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area
            .titled(
                "One parameter at its lower (blue) or upper (red) bound, the rest at the midpoint: the change of the rotational NRMSE in each controller's most sensitive sweep; black: the 5 % bound",
                (FONT, 15),
            )
            .map_err(e)?;
        let columns = self.sweeps.len().div_ceil(2).max(1);
        let parts = area.split_evenly((2, columns));
        for (p, s) in parts.iter().zip(&self.sweeps) {
            tornado_panel(p, s, self.bars)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmauv_scenarios::Parameter;

    /// A parameter that worsens the error at both bounds (the added-mass
    /// cliff: 0.7 % → 2.3 % and 2.1 %) ranks above one that moves it less
    /// but in opposite directions, and a failed end ranks first. Ordering by
    /// the difference of the two ends (|2.3 − 2.1| = 0.2 pp) would put the
    /// cliff last.
    #[test]
    fn val_bars_rank_by_their_largest_change_from_the_midpoint() {
        let bar = |k: usize, lo: Option<f64>, hi: Option<f64>| Bar {
            parameter: Parameter::all()[k],
            bounds: [0.8, 1.2],
            rot: [lo, hi],
        };
        let mid = 0.007;
        let bars = [
            bar(0, Some(0.006), Some(0.0095)),
            bar(1, Some(0.023), Some(0.021)),
            bar(2, Some(0.007), None),
        ];
        let order: Vec<Parameter> = order_by_change(mid, &bars)
            .iter()
            .map(|b| b.parameter)
            .collect();
        assert_eq!(order, [2, 1, 0].map(|k| bars[k].parameter));
        let c = changes(mid, &bars[1]);
        approx::assert_relative_eq!(c[0].unwrap(), 1.6, max_relative = 1e-12);
    }
}
