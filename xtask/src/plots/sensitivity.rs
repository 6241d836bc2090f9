//! The sensitivity curves: the spiral's errors against PID bandwidth,
//! thrust limit and tilt-rate limit, with the claim's crossings.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::format::sig;
use crate::sensitivity::{SensKind, SensPoint, crossings};
use crate::thresholds::CLAIM_THRESHOLD;
use hmauv_plot::{BLUE, FONT, Figure, GREY, GRID, R, RED, e};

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
