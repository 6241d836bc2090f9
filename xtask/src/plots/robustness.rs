//! The robustness figures: histograms of the sweeps' rotational NRMSE and
//! the sensitivity curves with the claim's crossings.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{BLUE, FONT, Figure, GREY, GRID, R, RED, e};
use crate::format::sig;
use crate::robustness::{CONDITIONS, CONTROLLERS, SensKind, SensPoint, SweepResult, crossings};
use crate::thresholds::CLAIM_THRESHOLD;

/// Histograms of the rotational NRMSE, one panel per sweep (rows:
/// controllers, columns: conditions), with the 5 % line.
pub struct HistogramFigure<'a> {
    /// The sweeps, in [`crate::robustness::cases`] order.
    pub sweeps: &'a [SweepResult],
}

fn histogram_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, s: &SweepResult) -> R {
    let thr = 100.0 * CLAIM_THRESHOLD;
    let vals: Vec<f64> = s.rot.iter().map(|v| 100.0 * v).collect();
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
    let (runs, failed, pass) = match &s.summary {
        Ok(m) => (m.runs, m.failures.len(), m.pass_rate),
        Err(_) => (0, 0, f64::NAN),
    };
    let short = if s.case.controller.starts_with("PID") {
        "PID"
    } else {
        "SMC"
    };
    let title = match &s.summary {
        Ok(_) => format!(
            "{short}, {}: pass {:.0} %, {failed}/{runs} failed",
            s.case.condition,
            100.0 * pass,
        ),
        Err(_) => format!("{short}, {}: sweep failed", s.case.condition),
    };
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
    if failed > 0 || s.summary.is_err() {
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
                "Monte Carlo sweeps: largest rotational NRMSE (range, t ≥ 10 s) per run; black line: the paper's 5 %; top PID (tuned), bottom sliding mode",
                (FONT, 18),
            )
            .map_err(e)?;
        let parts = area.split_evenly((CONTROLLERS.len(), CONDITIONS.len()));
        for (p, s) in parts.iter().zip(self.sweeps) {
            histogram_panel(p, s)?;
        }
        Ok(())
    }
}

/// Sensitivity: rotational NRMSE and translational RMS against PID
/// bandwidth and thrust limit; 5 % line and the crossings.
pub struct SensitivityFigure<'a> {
    /// Points, as [`crate::robustness::sensitivity`] gives them.
    pub points: &'a [SensPoint],
    /// The nominal thrust limit (scale 1), N.
    pub nominal_thrust_n: f64,
}

fn sens_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[SensPoint],
    kind: SensKind,
    rot: bool,
    nominal_thrust_n: f64,
) -> R {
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
            format!("thrust limit / nominal (±{nominal_thrust_n} N)"),
            "against thrust limit (baseline PID)",
        ),
    };
    let (yd, what) = if rot {
        ("rot. NRMSE max, %", "rotational NRMSE")
    } else {
        ("trans. RMS max, m", "translational RMS")
    };
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{what} {title}"), (FONT, 16))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), (lo..hi).log_scale())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(xd.as_str())
        .y_desc(yd)
        .y_label_formatter(&|v| sig(*v, 2))
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    chart
        .draw_series(LineSeries::new(ok.iter().copied(), BLUE.stroke_width(2)))
        .map_err(e)?;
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
        let parts = area.split_evenly((2, 2));
        sens_panel(
            &parts[0],
            self.points,
            SensKind::Bandwidth,
            true,
            self.nominal_thrust_n,
        )?;
        sens_panel(
            &parts[1],
            self.points,
            SensKind::ThrustLimit,
            true,
            self.nominal_thrust_n,
        )?;
        sens_panel(
            &parts[2],
            self.points,
            SensKind::Bandwidth,
            false,
            self.nominal_thrust_n,
        )?;
        sens_panel(
            &parts[3],
            self.points,
            SensKind::ThrustLimit,
            false,
            self.nominal_thrust_n,
        )
    }
}
