//! The ablation bar chart: rotational NRMSE and translational RMS per
//! configuration, log scale.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::thresholds::{CLAIM_THRESHOLD, ZERO_DEVIATION_M};
use hmauv_plot::{DESIRED, FONT, Figure, GRID, R, SIMULATED, e};

/// A bar of the ablation chart.
pub struct Bar {
    /// Configuration label.
    pub label: String,
    /// Rotational NRMSE (range), %, after the transient; None if failed.
    pub rot_pct: Option<f64>,
    /// Translational RMS, m, after the transient; None if failed.
    pub trans_m: Option<f64>,
}

/// A bar chart of errors: rotational NRMSE and translational RMS, two
/// log-scale panels with the claims' bounds drawn.
pub struct AblationFigure<'a> {
    /// The figure's title.
    pub title: &'a str,
    /// One bar per configuration, top to bottom.
    pub bars: &'a [Bar],
    /// Bars whose label starts with this are drawn red (the baseline, or
    /// one of two vehicles), the others blue.
    pub red_prefix: &'a str,
}

/// One panel of bars: what it shows and how.
struct BarPanel<'a> {
    title: &'a str,
    x_desc: &'a str,
    value: fn(&Bar) -> Option<f64>,
    show_labels: bool,
    limit: Option<f64>,
    red_prefix: &'a str,
}

fn bar_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, bars: &[Bar], p: &BarPanel) -> R {
    let BarPanel {
        title,
        x_desc,
        value,
        show_labels,
        limit,
        red_prefix,
    } = *p;
    let n = bars.len();
    let vals: Vec<f64> = bars
        .iter()
        .filter_map(value)
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let lo = vals
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .min(limit.unwrap_or(f64::INFINITY));
    let hi = vals
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max)
        .max(limit.unwrap_or(f64::NEG_INFINITY));
    let (lo, hi) = if lo.is_finite() {
        (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil()),
        )
    } else {
        (1e-3, 1.0)
    };
    let labels: Vec<String> = bars.iter().map(|b| b.label.clone()).collect();
    let fmt = move |v: &SegmentValue<usize>| match v {
        SegmentValue::CenterOf(i) if show_labels && *i < labels.len() => labels[n - 1 - *i].clone(),
        _ => String::new(),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 18))
        .margin(10)
        .x_label_area_size(42)
        .y_label_area_size(if show_labels { 330 } else { 8 })
        .build_cartesian_2d((lo..hi).log_scale(), (0..n).into_segmented())
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_labels(n)
        .y_label_formatter(&fmt)
        .x_label_formatter(&|v| hmauv_plot::tick(*v))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .disable_y_mesh()
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    for (k, b) in bars.iter().enumerate() {
        let i = n - 1 - k;
        match value(b) {
            Some(v) if v.is_finite() && v > 0.0 => {
                let color = if b.label.starts_with(red_prefix) {
                    SIMULATED
                } else {
                    DESIRED
                };
                let mut r = Rectangle::new(
                    [
                        (lo, SegmentValue::Exact(i)),
                        (v, SegmentValue::Exact(i + 1)),
                    ],
                    color.filled(),
                );
                r.set_margin(3, 3, 0, 0);
                chart.draw_series(std::iter::once(r)).map_err(e)?;
            }
            _ => {
                chart
                    .draw_series(std::iter::once(Text::new(
                        "failed (see table)",
                        (lo * 1.1, SegmentValue::CenterOf(i)),
                        (FONT, 13).into_font().color(&SIMULATED),
                    )))
                    .map_err(e)?;
            }
        }
    }
    if let Some(l) = limit {
        chart
            .draw_series(LineSeries::new(
                [(l, SegmentValue::Exact(0)), (l, SegmentValue::Exact(n))],
                BLACK.stroke_width(2),
            ))
            .map_err(e)?;
    }
    Ok(())
}

impl Figure for AblationFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 22)).map_err(e)?;
        let (l, r) = area.split_horizontally(800);
        let rot_title = format!(
            "largest rotational NRMSE by range of η_d (line: the paper's {} %)",
            hmauv_plot::tick(100.0 * CLAIM_THRESHOLD)
        );
        let trans_title = format!(
            "largest translational RMS (line: {} cm)",
            hmauv_plot::tick(100.0 * ZERO_DEVIATION_M)
        );
        bar_panel(
            &l,
            self.bars,
            &BarPanel {
                title: &rot_title,
                x_desc: "NRMSE, %",
                value: |b| b.rot_pct,
                show_labels: true,
                limit: Some(100.0 * CLAIM_THRESHOLD),
                red_prefix: self.red_prefix,
            },
        )?;
        bar_panel(
            &r,
            self.bars,
            &BarPanel {
                title: &trans_title,
                x_desc: "RMS, m",
                value: |b| b.trans_m,
                show_labels: false,
                limit: Some(ZERO_DEVIATION_M),
                red_prefix: self.red_prefix,
            },
        )
    }
}
