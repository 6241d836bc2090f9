//! The robustness figures: histograms of the sweeps' rotational NRMSE and
//! the sensitivity curves with the claim's crossings.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::attribution::bars_by_span;
use crate::format::sig;
use crate::sensitivity::{SensKind, SensPoint, crossings};
use crate::study::CaseResult;
use crate::thresholds::CLAIM_THRESHOLD;
use hmauv_plot::{BLUE, FONT, Figure, GREY, GRID, R, RED, e};

/// Histograms of the rotational NRMSE, one panel per sweep, `columns`
/// panels per row, with the 5 % line.
pub struct HistogramFigure<'a> {
    /// The sweeps, in panel order.
    pub sweeps: Vec<&'a CaseResult>,
    /// Panels per row.
    pub columns: usize,
}

fn histogram_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, s: &CaseResult) -> R {
    let thr = 100.0 * CLAIM_THRESHOLD;
    let vals: Vec<f64> = s.rot().iter().map(|v| 100.0 * v).collect();
    let vmax = vals
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    let x1 = (vmax.max(thr) * 1.08).max(1e-3);
    const BINS: usize = 25;
    let w = x1 / BINS as f64;
    let mut counts = [0_u32; BINS];
    for v in &vals {
        let k = ((v / w) as usize).min(BINS - 1);
        counts[k] += 1;
    }
    let cmax = counts.iter().copied().max().unwrap_or(0).max(1);
    let m = &s.summary;
    let failed = m.failures.len();
    let title = format!(
        "{}, {}: pass {:.0} %, {failed}/{} failed",
        s.case.controller.label,
        s.case.condition.label,
        100.0 * m.pass_rate,
        m.runs
    );
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 13))
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(40)
        .build_cartesian_2d(0.0..x1, 0.0..(cmax as f64 * 1.1))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("rot. NRMSE, %")
        .y_desc("runs")
        .x_labels(5)
        .y_labels(5)
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style((FONT, 11))
        .axis_desc_style((FONT, 12))
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    chart
        .draw_series(
            counts
                .iter()
                .enumerate()
                .filter(|(_, c)| **c > 0)
                .map(|(k, c)| {
                    let x0 = k as f64 * w;
                    let color = if x0 + w <= thr { BLUE } else { RED };
                    Rectangle::new([(x0, 0.0), (x0 + w, *c as f64)], color.filled())
                }),
        )
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(
            [(thr, 0.0), (thr, cmax as f64 * 1.1)],
            BLACK.stroke_width(2),
        ))
        .map_err(e)?;
    if failed > 0 {
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{failed} failed (not shown)"),
                (x1 * 0.45, cmax as f64 * 1.0),
                (FONT, 12).into_font().color(&RED),
            )))
            .map_err(e)?;
    }
    Ok(())
}

impl Figure for HistogramFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area
            .titled(
                "Monte Carlo sweeps: largest rotational NRMSE (range, after the transient) per run; black line: the paper's 5 %",
                (FONT, 18),
            )
            .map_err(e)?;
        let rows = self.sweeps.len().div_ceil(self.columns.max(1)).max(1);
        let parts = area.split_evenly((rows, self.columns.max(1)));
        for (p, s) in parts.iter().zip(&self.sweeps) {
            histogram_panel(p, s)?;
        }
        Ok(())
    }
}

/// One-at-a-time bars of sweeps, one panel each: each parameter alone at
/// its lower (blue) and upper (red) bound, from the midpoint's error, with
/// the 5 % line.
pub struct TornadoFigure<'a> {
    /// The sweeps, one panel each.
    pub sweeps: Vec<&'a CaseResult>,
    /// Bars per panel (the largest spans).
    pub bars: usize,
}

fn tornado_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &CaseResult,
    n_bars: usize,
) -> R {
    let thr = 100.0 * CLAIM_THRESHOLD;
    let bars: Vec<_> = bars_by_span(s).into_iter().take(n_bars).collect();
    let mid = s.tornado.mid.map(|v| 100.0 * v);
    let finite_max = bars
        .iter()
        .flat_map(|b| b.rot)
        .flatten()
        .map(|v| 100.0 * v)
        .chain(mid)
        .fold(thr, f64::max);
    let x1 = finite_max * 1.15;
    let n = bars.len().max(1) as f64;
    let labels: Vec<String> = bars.iter().map(|b| b.parameter.label()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "{}, {}: midpoint {}",
                s.case.controller.label,
                s.case.condition.label,
                mid.map(|v| format!("{} %", sig(v, 3)))
                    .unwrap_or_else(|| "failed".into())
            ),
            (FONT, 14),
        )
        .margin(8)
        .x_label_area_size(34)
        .y_label_area_size(120)
        .build_cartesian_2d(0.0..x1, -0.5..(n - 0.5))
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("rot. NRMSE, % (blue: lower bound, red: upper bound)")
        .y_labels(bars.len().max(1))
        .y_label_formatter(&|y| {
            let k = y.round();
            if (y - k).abs() < 1e-6 && k >= 0.0 {
                labels.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .label_style((FONT, 11))
        .axis_desc_style((FONT, 12))
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    let base = mid.unwrap_or(0.0);
    for (k, b) in bars.iter().enumerate() {
        let y = k as f64;
        for (end, color, dy) in [(b.rot[0], BLUE, -0.2), (b.rot[1], RED, 0.2)] {
            // A failed end is drawn to the axis' end.
            let x = end.map(|v| 100.0 * v).unwrap_or(x1);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(base.min(x), y + dy - 0.18), (base.max(x), y + dy + 0.18)],
                    color.filled(),
                )))
                .map_err(e)?;
        }
    }
    let lines = [
        (Some(thr), BLACK.stroke_width(2)),
        (mid, GREY.stroke_width(1)),
    ];
    for (x, style) in lines {
        if let Some(x) = x {
            chart
                .draw_series(LineSeries::new([(x, -0.5), (x, n - 0.5)], style))
                .map_err(e)?;
        }
    }
    Ok(())
}

impl Figure for TornadoFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area
            .titled(
                "One parameter at a time at its bounds (others at the sweep's midpoint, grey line); black line: the paper's 5 %",
                (FONT, 18),
            )
            .map_err(e)?;
        let parts = area.split_evenly((1, self.sweeps.len().max(1)));
        for (p, s) in parts.iter().zip(&self.sweeps) {
            tornado_panel(p, s, self.bars)?;
        }
        Ok(())
    }
}

/// Sensitivity: rotational NRMSE and translational RMS against PID
/// bandwidth, thrust limit and tilt-rate limit; 5 % line and the crossings.
pub struct SensitivityFigure<'a> {
    /// Points, as [`crate::sensitivity::sensitivity`] gives them.
    pub points: &'a [SensPoint],
    /// The nominal thrust limit (scale 1), N.
    pub nominal_thrust_n: f64,
    /// The nominal servo rate limit (scale 1), rad/s.
    pub nominal_tilt_rate_rad_s: f64,
}

fn sens_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &SensitivityFigure,
    kind: SensKind,
    rot: bool,
) -> R {
    let points = fig.points;
    let p: Vec<&SensPoint> = points.iter().filter(|p| p.kind == kind).collect();
    let val = |q: &SensPoint| {
        q.outcome
            .as_ref()
            .ok()
            .map(|v| if rot { 100.0 * v.0 } else { v.1 })
    };
    let ok: Vec<(f64, f64)> = p
        .iter()
        .filter_map(|q| val(q).map(|v| (q.x, v)))
        .filter(|(_, v)| v.is_finite() && *v > 0.0)
        .collect();
    let xs = p.iter().map(|q| q.x);
    let x0 = xs.clone().fold(f64::INFINITY, f64::min);
    let x1 = xs.fold(f64::NEG_INFINITY, f64::max);
    let pad = 0.04 * (x1 - x0).max(1e-9);
    let mut lo = ok.iter().map(|v| v.1).fold(f64::INFINITY, f64::min);
    let mut hi = ok.iter().map(|v| v.1).fold(f64::NEG_INFINITY, f64::max);
    if rot {
        lo = lo.min(100.0 * CLAIM_THRESHOLD);
        hi = hi.max(100.0 * CLAIM_THRESHOLD);
    }
    if !lo.is_finite() {
        (lo, hi) = (1e-3, 1.0);
    }
    let (lo, hi) = (lo / 1.5, hi * 1.5);
    let (xd, title) = match kind {
        SensKind::Bandwidth => (
            "PID pole-placement ω_n, rad/s".to_owned(),
            "against PID bandwidth",
        ),
        SensKind::ThrustLimit => (
            format!(
                "thrust limit / nominal (±{} N)",
                sig(fig.nominal_thrust_n, 3)
            ),
            "against thrust limit",
        ),
        SensKind::TiltRateLimit => (
            format!(
                "tilt-rate limit / nominal ({} rad/s)",
                sig(fig.nominal_tilt_rate_rad_s, 3)
            ),
            "against tilt-rate limit",
        ),
    };
    let (yd, what) = if rot {
        ("rot. NRMSE max, %", "rotational NRMSE")
    } else {
        ("trans. RMS max, m", "translational RMS")
    };
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{what} {title}"), (FONT, 14))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), (lo..hi).log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(xd.as_str())
        .y_desc(yd)
        .y_label_formatter(&|v| hmauv_plot::tick(*v))
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    // The line joins neighbouring runs that finished only: a failed run
    // between two breaks it (no line drawn across a crash).
    let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for q in &p {
        match val(q).filter(|v| v.is_finite() && *v > 0.0) {
            Some(v) => runs.last_mut().expect("one run at least").push((q.x, v)),
            None => runs.push(Vec::new()),
        }
    }
    for run in runs.iter().filter(|r| r.len() > 1) {
        chart
            .draw_series(LineSeries::new(run.iter().copied(), BLUE.stroke_width(2)))
            .map_err(e)?;
    }
    chart
        .draw_series(ok.iter().map(|&(x, y)| {
            let holds = !rot || y < 100.0 * CLAIM_THRESHOLD;
            Circle::new((x, y), 4, if holds { BLUE } else { RED }.filled())
        }))
        .map_err(e)?;
    for q in p.iter().filter(|q| q.outcome.is_err()) {
        chart
            .draw_series(std::iter::once(Text::new(
                "✕ failed",
                (q.x, lo * 1.3),
                (FONT, 12).into_font().color(&RED),
            )))
            .map_err(e)?;
    }
    if rot {
        let thr = 100.0 * CLAIM_THRESHOLD;
        chart
            .draw_series(LineSeries::new(
                [(x0 - pad, thr), (x1 + pad, thr)],
                BLACK.stroke_width(1),
            ))
            .map_err(e)?;
    }
    for (a, b, x, _) in crossings(points, kind) {
        let xc = x.unwrap_or(0.5 * (a + b));
        chart
            .draw_series(LineSeries::new([(xc, lo), (xc, hi)], GREY.stroke_width(1)))
            .map_err(e)?;
    }
    Ok(())
}

impl Figure for SensitivityFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area
            .titled(
                "Sensitivity of the spiral (t ≥ 10 s; red points: claim 3 fails; grey line: where it changes)",
                (FONT, 18),
            )
            .map_err(e)?;
        let parts = area.split_evenly((2, 3));
        let kinds = [
            SensKind::Bandwidth,
            SensKind::ThrustLimit,
            SensKind::TiltRateLimit,
        ];
        for (k, part) in parts.iter().enumerate() {
            sens_panel(part, self, kinds[k % 3], k < 3)?;
        }
        Ok(())
    }
}

/// A sweep's pass rate and its 95 % interval, as fractions.
pub type RateWithInterval = (f64, [f64; 2]);

/// Every sweep's claim-3 pass rate with its 95 % Wilson interval: one
/// panel per controller, one row per condition (a forest plot). A sweep
/// the study does not run is marked "not run".
pub struct ForestFigure<'a> {
    /// Condition labels, top to bottom.
    pub rows: Vec<&'a str>,
    /// Controller labels, left to right.
    pub columns: Vec<&'a str>,
    /// `cells[column][row]`: (pass rate, [lo, hi]) as fractions, or `None`
    /// when the sweep is not in the study.
    pub cells: Vec<Vec<Option<RateWithInterval>>>,
    /// Runs per sweep, for the title.
    pub runs: usize,
}

impl Figure for ForestFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area
            .titled(
                &format!(
                    "Claim 3's pass rate of every sweep, with its 95 % Wilson interval ({} runs each; red: the interval excludes 100 %)",
                    self.runs
                ),
                (FONT, 17),
            )
            .map_err(e)?;
        let n = self.rows.len();
        let labels_px = 190;
        let (w, _) = area.dim_in_pixel();
        let panel_px = (w.saturating_sub(labels_px)) / self.columns.len().max(1) as u32;
        let mut rest = area;
        for (c, name) in self.columns.iter().enumerate() {
            let width = if c == 0 {
                labels_px + panel_px
            } else {
                panel_px
            };
            let (panel, right) = rest.split_horizontally(width);
            rest = right;
            let rows = self.rows.clone();
            let fmt = move |v: &SegmentValue<usize>| match v {
                SegmentValue::CenterOf(i) if c == 0 && *i < rows.len() => {
                    rows[n - 1 - *i].to_owned()
                }
                _ => String::new(),
            };
            let mut chart = ChartBuilder::on(&panel)
                .caption(*name, (FONT, 12))
                .margin(4)
                .x_label_area_size(34)
                .y_label_area_size(if c == 0 { labels_px } else { 4 })
                .build_cartesian_2d(-3.0..103.0, (0..n).into_segmented())
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("pass rate, %")
                .x_labels(3)
                .y_labels(n)
                .y_label_formatter(&fmt)
                .x_label_formatter(&|v| hmauv_plot::tick(*v))
                .label_style((FONT, 11))
                .axis_desc_style((FONT, 11))
                .disable_y_mesh()
                .light_line_style(GRID)
                .draw()
                .map_err(e)?;
            for (r, cell) in self.cells[c].iter().enumerate() {
                let y = || SegmentValue::CenterOf(n - 1 - r);
                match cell {
                    Some((p, [lo, hi])) => {
                        let colour = if *hi < 1.0 { RED } else { BLUE };
                        chart
                            .draw_series([PathElement::new(
                                vec![(100.0 * lo, y()), (100.0 * hi, y())],
                                colour.stroke_width(2),
                            )])
                            .map_err(e)?;
                        chart
                            .draw_series([Circle::new((100.0 * p, y()), 3, colour.filled())])
                            .map_err(e)?;
                    }
                    None => {
                        chart
                            .draw_series([Text::new(
                                "not run",
                                (35.0, y()),
                                (FONT, 10).into_font().color(&GREY),
                            )])
                            .map_err(e)?;
                    }
                }
            }
        }
        Ok(())
    }
}
