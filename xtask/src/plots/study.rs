//! The robustness study's grids of panels, one panel per controller and
//! one row per condition: the pass rates with their intervals (forest) and
//! the error distributions (box plots), on shared axes.

use plotters::coord::Shift;
use plotters::prelude::*;

use hmauv_plot::{BLUE, FONT, Figure, GREY, GRID, R, RED, e};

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

/// Width of the row labels left of the first panel, px.
const LABELS_PX: u32 = 190;

/// One area per controller, left to right; the first is wider by the row
/// labels.
fn column_areas<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    columns: usize,
) -> Vec<DrawingArea<DB, Shift>> {
    let (w, _) = area.dim_in_pixel();
    let panel_px = w.saturating_sub(LABELS_PX) / columns.max(1) as u32;
    let mut out = Vec::with_capacity(columns);
    let mut rest = area.clone();
    for c in 0..columns {
        let (panel, right) = rest.split_horizontally(if c == 0 {
            LABELS_PX + panel_px
        } else {
            panel_px
        });
        out.push(panel);
        rest = right;
    }
    out
}

/// The label of the row drawn at height `y` (row 0 at the top, at
/// `rows.len() − 1`), or nothing between rows.
fn row_label(rows: &[&str], y: f64) -> String {
    let k = y.round();
    let n = rows.len() as f64;
    if (y - k).abs() < 1e-6 && k >= 0.0 && k < n {
        rows[(n - 1.0 - k) as usize].to_owned()
    } else {
        String::new()
    }
}

/// A panel of the grid, captioned with its controller; the first (`first`)
/// has room for the row labels.
fn grid_panel<'a, 'b, DB: DrawingBackend>(
    panel: &'a DrawingArea<DB, Shift>,
    name: &'b str,
    first: bool,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(panel);
    b.caption(name, (FONT, 12))
        .margin(4)
        .x_label_area_size(34)
        .y_label_area_size(if first { LABELS_PX } else { 4 });
    b
}

/// The mesh of a grid panel, with x ticks through `tick`, the condition
/// labels when `rows` is given (the first panel), no horizontal grid.
fn grid_mesh<'c, DB, X>(
    chart: &mut ChartContext<'c, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    rows: Option<&Vec<&str>>,
    x_desc: &str,
) -> R
where
    DB: DrawingBackend + 'c,
    X: Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let n = rows.map_or(0, |r| r.len());
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .x_labels(3)
        .y_labels(n.max(1))
        .y_label_formatter(&|y| rows.map(|r| row_label(r, *y)).unwrap_or_default())
        .x_label_formatter(&|v| hmauv_plot::tick(*v))
        .label_style((FONT, 11))
        .axis_desc_style((FONT, 11))
        .disable_y_mesh()
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    Ok(())
}

/// The height at which row `r` of `n` is drawn (row 0 at the top).
fn row_y(n: usize, r: usize) -> f64 {
    (n - 1 - r) as f64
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
        for (c, (panel, name)) in column_areas(&area, self.columns.len())
            .iter()
            .zip(&self.columns)
            .enumerate()
        {
            let mut chart = grid_panel(panel, name, c == 0)
                .build_cartesian_2d(-3.0..103.0, -0.5..(n as f64 - 0.5))
                .map_err(e)?;
            grid_mesh(&mut chart, (c == 0).then_some(&self.rows), "pass rate, %")?;
            for (r, cell) in self.cells[c].iter().enumerate() {
                let y = row_y(n, r);
                match cell {
                    Some((p, [lo, hi])) => {
                        let colour = if *hi < 1.0 { RED } else { BLUE };
                        chart
                            .draw_series([PathElement::new(
                                vec![(100.0 * lo, y), (100.0 * hi, y)],
                                colour.stroke_width(2),
                            )])
                            .map_err(e)?;
                        chart
                            .draw_series([Circle::new((100.0 * p, y), 3, colour.filled())])
                            .map_err(e)?;
                    }
                    None => not_run(&mut chart, 35.0, y)?,
                }
            }
        }
        Ok(())
    }
}

/// "not run" at (x, y) of a panel (linear or log x), for a sweep the
/// study does not run.
fn not_run<DB: DrawingBackend, X: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    x: f64,
    y: f64,
) -> R {
    chart
        .draw_series([Text::new(
            "not run",
            (x, y),
            (FONT, 10).into_font().color(&GREY),
        )])
        .map_err(e)?;
    Ok(())
}

/// The claim a [`DistributionFigure`] draws the metric of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Claim 3: the largest rotational NRMSE by range, %.
    Rotational,
    /// Claim 2: the largest translational RMS, m.
    Translational,
}

/// A sweep's distribution of one metric: nearest-rank percentiles 5, 25,
/// 50, 75 and 95 over every run, a failed run (or a non-finite value)
/// counted as the worst (+∞), so that the percentiles and the pass rates
/// count the same runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distribution {
    /// The percentiles 5, 25, 50, 75, 95 (+∞ where failed runs reach).
    pub percentiles: [f64; 5],
    /// Runs that gave no value.
    pub failed: usize,
}

impl Distribution {
    /// The percentiles drawn.
    pub const AT: [f64; 5] = [5.0, 25.0, 50.0, 75.0, 95.0];

    /// The distribution of `values` (`None`: a failed run); `None` when
    /// there is no run.
    pub fn of(values: impl Iterator<Item = Option<f64>>) -> Option<Self> {
        let mut v: Vec<f64> = values
            .map(|x| x.filter(|x| x.is_finite()).unwrap_or(f64::INFINITY))
            .collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        // Nearest rank: the smallest value with at least p % of the runs at
        // or below it.
        let at = |p: f64| v[((p / 100.0 * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(Self {
            percentiles: Self::AT.map(at),
            failed: v.iter().filter(|x| x.is_infinite()).count(),
        })
    }
}

/// Every sweep's distribution of one claim's metric: one panel per
/// controller, one row per condition, one shared log axis; a box from the
/// 25th to the 75th percentile with the median, whiskers to the 5th and
/// 95th, failed runs counted as the worst (a whisker or box reaching the
/// axis' right end), the claim's bound drawn.
pub struct DistributionFigure<'a> {
    /// Condition labels, top to bottom.
    pub rows: Vec<&'a str>,
    /// Controller labels, left to right.
    pub columns: Vec<&'a str>,
    /// `cells[column][row]`, `None` when the sweep is not in the study.
    pub cells: Vec<Vec<Option<Distribution>>>,
    /// Which claim's metric.
    pub metric: Metric,
    /// The claim's bound, in the metric's unit.
    pub threshold: f64,
    /// Runs per sweep, for the title.
    pub runs: usize,
}

impl DistributionFigure<'_> {
    /// The shared x range: every finite percentile and the bound, padded
    /// by a factor 1.5 either side (log axis).
    fn x_range(&self) -> (f64, f64) {
        let finite = self
            .cells
            .iter()
            .flatten()
            .flatten()
            .flat_map(|d| d.percentiles)
            .filter(|v| v.is_finite() && *v > 0.0);
        let (lo, hi) = finite.fold((self.threshold, self.threshold), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        (lo / 1.5, hi * 1.5)
    }
}

impl Figure for DistributionFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let (what, unit) = match self.metric {
            Metric::Rotational => ("Claim 3's largest rotational NRMSE (range)", "%"),
            Metric::Translational => ("Claim 2's largest translational RMS", "m"),
        };
        let area = area
            .titled(
                &format!(
                    "{what} in every sweep ({} runs): box 25–75th percentile, median, whiskers 5–95th, failed runs as the worst; red: 95th ≥ the bound (black)",
                    self.runs
                ),
                (FONT, 15),
            )
            .map_err(e)?;
        let n = self.rows.len();
        let (x0, x1) = self.x_range();
        for (c, (panel, name)) in column_areas(&area, self.columns.len())
            .iter()
            .zip(&self.columns)
            .enumerate()
        {
            let mut chart = grid_panel(panel, name, c == 0)
                .build_cartesian_2d((x0..x1).log_scale(), -0.5..(n as f64 - 0.5))
                .map_err(e)?;
            grid_mesh(
                &mut chart,
                (c == 0).then_some(&self.rows),
                &format!("{unit} (log)"),
            )?;
            chart
                .draw_series([PathElement::new(
                    vec![(self.threshold, -0.5), (self.threshold, n as f64 - 0.5)],
                    BLACK.stroke_width(1),
                )])
                .map_err(e)?;
            for (r, cell) in self.cells[c].iter().enumerate() {
                let y = row_y(n, r);
                let Some(dist) = cell else {
                    // Left of the bound's line, a fifth into the axis.
                    not_run(&mut chart, x0 * (x1 / x0).powf(0.2), y)?;
                    continue;
                };
                let [p5, p25, p50, p75, p95] = dist.percentiles.map(|v| v.min(x1));
                let colour = if dist.percentiles[4] >= self.threshold {
                    RED
                } else {
                    BLUE
                };
                chart
                    .draw_series([PathElement::new(
                        vec![(p5, y), (p95, y)],
                        colour.stroke_width(1),
                    )])
                    .map_err(e)?;
                chart
                    .draw_series([Rectangle::new(
                        [(p25, y - 0.3), (p75, y + 0.3)],
                        colour.mix(0.35).filled(),
                    )])
                    .map_err(e)?;
                chart
                    .draw_series([PathElement::new(
                        vec![(p50, y - 0.35), (p50, y + 0.35)],
                        colour.stroke_width(2),
                    )])
                    .map_err(e)?;
                if dist.failed > 0 {
                    chart
                        .draw_series([Text::new(
                            format!("{} failed", dist.failed),
                            (x0 * 1.05, y + 0.45),
                            (FONT, 10).into_font().color(&RED),
                        )])
                        .map_err(e)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Nearest-rank percentiles by hand, with a failed run counted as the
    /// worst: of 1..=19 and one failure, the 5th percentile is 1, the
    /// median 10, the 95th 19 and only the 100th would be the failure; two
    /// failures of 20 put the 95th at +∞. Fails on percentiles that leave
    /// the failed runs out (the 95th of 1..=18 is 18) or interpolate.
    #[test]
    fn val_distribution_counts_failures_as_worst() {
        let one_failed = (1..=19).map(|v| Some(f64::from(v))).chain([None]);
        let d = Distribution::of(one_failed).unwrap();
        assert_eq!(
            d.percentiles.map(f64::to_bits),
            [1.0, 5.0, 10.0, 15.0, 19.0].map(f64::to_bits)
        );
        assert_eq!(d.failed, 1);
        let two_failed = (1..=18)
            .map(|v| Some(f64::from(v)))
            .chain([None, Some(f64::NAN)]);
        let d = Distribution::of(two_failed).unwrap();
        assert_eq!(d.percentiles[4].to_bits(), f64::INFINITY.to_bits());
        assert_eq!(d.percentiles[2].to_bits(), 10.0_f64.to_bits());
        assert_eq!(d.failed, 2);
        assert!(Distribution::of(std::iter::empty()).is_none());
    }
}
