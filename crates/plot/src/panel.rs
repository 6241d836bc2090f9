//! Line panels: a [`Line`] of points, a panel of lines with axes and a
//! legend, and the legend every figure uses.

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::figure::{FONT, GRID, R, SHADE, e};
use crate::format::tick;

/// One line of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend entry.
    pub name: String,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
    /// Colour.
    pub color: RGBColor,
    /// Stroke width, px (1 for dense or jumpy data: plotters' miter joins
    /// of wider strokes spike at sharp reversals).
    pub width: u32,
    /// Break the line where consecutive |Δy| exceeds this (angle wraps).
    pub break_over: f64,
}

impl Line {
    /// A line of width 1 with no breaks.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            name: name.into(),
            points,
            color,
            width: 1,
            break_over: f64::INFINITY,
        }
    }
    /// With another stroke width.
    pub fn width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }
    /// Breaking at jumps larger than `b`.
    pub fn break_over(mut self, b: f64) -> Self {
        self.break_over = b;
        self
    }
    /// The runs of consecutive points to draw as one stroke: a point that
    /// is not finite (a failed run, a missing value) or lies outside
    /// `y_range` is left out and breaks the line, and so does a jump
    /// larger than [`Line::break_over`].
    fn segments(&self, y_range: (f64, f64)) -> Vec<&[(f64, f64)]> {
        let (lo, hi) = (y_range.0.min(y_range.1), y_range.0.max(y_range.1));
        let shown = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite() && p.1 >= lo && p.1 <= hi;
        let mut out = Vec::new();
        let mut start: Option<usize> = None;
        for i in 0..self.points.len() {
            let p = &self.points[i];
            let jump = i > 0 && (p.1 - self.points[i - 1].1).abs() > self.break_over;
            match start {
                Some(s) if !shown(p) || jump => {
                    out.push(&self.points[s..i]);
                    start = shown(p).then_some(i);
                }
                None if shown(p) => start = Some(i),
                _ => {}
            }
        }
        if let Some(s) = start {
            out.push(&self.points[s..]);
        }
        out
    }
}

/// The finite range of the lines' x (`pick = |p| p.0`) or y values, padded
/// by 6 % of the span on each side when `equal_pad`; (−1, 1) if there is
/// no finite value, and a constant widened by max(0.5, 10 %).
pub fn range(lines: &[Line], pick: fn(&(f64, f64)) -> f64, equal_pad: bool) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for l in lines {
        for p in &l.points {
            let v = pick(p);
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
    }
    padded(lo, hi, equal_pad)
}

/// [`range`]'s padding of [lo, hi].
fn padded(lo: f64, hi: f64, equal_pad: bool) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.06 * span
    } else {
        0.5_f64.max(lo.abs() * 0.1)
    };
    if equal_pad || span <= 0.0 {
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    }
}

/// The y range of the lines' points with x ≥ `from_x`, padded: the range
/// an error panel shows so that the start transient does not hide the
/// errors a claim measures.
pub fn y_range_from(lines: &[Line], from_x: f64) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in lines.iter().flat_map(|l| &l.points) {
        if p.0 >= from_x && p.1.is_finite() {
            lo = lo.min(p.1);
            hi = hi.max(p.1);
        }
    }
    padded(lo, hi, true)
}

/// A panel of lines: its texts, its lines and how its axes are set.
pub struct Panel<'a> {
    /// Panel title.
    pub title: &'a str,
    /// x axis description (quantity, unit).
    pub x_desc: &'a str,
    /// y axis description (quantity, unit).
    pub y_desc: &'a str,
    /// The lines, in legend order.
    pub lines: &'a [Line],
    /// y grows downward (depth down the page).
    pub invert_y: bool,
    /// The y range shown; `None`: the lines' range, padded. Points outside
    /// are left out (the line breaks there; none is drawn along the edge).
    pub y_range: Option<(f64, f64)>,
    /// An x interval shaded grey, with its label (the transient a claim
    /// leaves out).
    pub shade: Option<(f64, f64, &'a str)>,
    /// A log y axis (when the y range is positive).
    pub log_y: bool,
    /// The legend's corner (upper right unless set: a step response
    /// that settles at its top wants it lower down).
    pub legend_at: SeriesLabelPosition,
}

impl<'a> Panel<'a> {
    /// A panel with the lines' own ranges, y upward, nothing shaded.
    pub fn new(title: &'a str, x_desc: &'a str, y_desc: &'a str, lines: &'a [Line]) -> Self {
        Self {
            title,
            x_desc,
            y_desc,
            lines,
            invert_y: false,
            y_range: None,
            shade: None,
            log_y: false,
            legend_at: SeriesLabelPosition::UpperRight,
        }
    }

    /// Draws the panel onto the whole area.
    pub fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let (x0, x1) = range(self.lines, |p| p.0, false);
        let (y0, y1) = self
            .y_range
            .unwrap_or_else(|| range(self.lines, |p| p.1, true));
        let (ya, yb) = if self.invert_y { (y1, y0) } else { (y0, y1) };
        let builder = |area| {
            let mut b = ChartBuilder::on(area);
            b.caption(self.title, (FONT, 20))
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(64);
            b
        };
        if self.log_y && y0 > 0.0 {
            let mut chart = builder(area)
                .build_cartesian_2d(x0..x1, (ya..yb).log_scale())
                .map_err(e)?;
            self.fill(&mut chart, (x0, x1), (y0, y1))
        } else {
            let mut chart = builder(area)
                .build_cartesian_2d(x0..x1, ya..yb)
                .map_err(e)?;
            self.fill(&mut chart, (x0, x1), (y0, y1))
        }
    }

    /// The mesh, the shade and the lines on a built chart of either y
    /// scale.
    fn fill<'c, DB, Y>(
        &self,
        chart: &mut ChartContext<'c, DB, Cartesian2d<RangedCoordf64, Y>>,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
    ) -> R
    where
        DB: DrawingBackend + 'c,
        Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
    {
        chart
            .configure_mesh()
            .x_desc(self.x_desc)
            .y_desc(self.y_desc)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .light_line_style(GRID)
            .draw()
            .map_err(e)?;
        if let Some((s0, s1, label)) = self.shade {
            let (s0, s1) = (s0.max(x0), s1.min(x1));
            if s1 > s0 {
                let c = SHADE;
                chart
                    .draw_series([Rectangle::new([(s0, y0), (s1, y1)], c.filled())])
                    .map_err(e)?
                    .label(label)
                    .legend(move |(x, y)| {
                        Rectangle::new([(x, y - 5), (x + 22, y + 5)], c.filled())
                    });
            }
        }
        for l in self.lines {
            let c = l.color;
            let segs = l.segments((y0, y1));
            for (k, seg) in segs.iter().enumerate() {
                let a = chart
                    .draw_series(LineSeries::new(
                        seg.iter().copied(),
                        c.stroke_width(l.width),
                    ))
                    .map_err(e)?;
                // A line without a name (a second reference line) has no
                // legend entry.
                if k == 0 && !l.name.is_empty() {
                    a.label(l.name.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
                    });
                }
            }
        }
        legend_at(chart, self.legend_at.clone())
    }
}

/// A [`Panel`] with the lines' own ranges: title, axis descriptions, lines.
pub fn line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    lines: &[Line],
) -> R {
    Panel::new(title, x_desc, y_desc, lines).draw(area)
}

/// The legend every figure uses: upper right, 14 px, on a translucent white
/// box.
pub fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> R {
    legend_at(chart, SeriesLabelPosition::UpperRight)
}

/// [`legend`] in another corner.
pub fn legend_at<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> R {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(e)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed (NaN) point and points outside the y range shown break the
    /// line and are not drawn; a jump over `break_over` breaks it too. A
    /// panel that joined across them (the sensitivity line through a
    /// crashed point, an error drawn along the axis edge) fails this.
    #[test]
    fn val_lines_break_at_gaps_edges_and_jumps() {
        let pts = vec![
            (0.0, 0.0),
            (1.0, 1.0),
            (2.0, f64::NAN),
            (3.0, 1.0),
            (4.0, 9.0),
            (5.0, 1.0),
            (6.0, -1.0),
        ];
        let line = Line::new("l", pts, BLACK).break_over(1.5);
        let segs = line.segments((-5.0, 5.0));
        let xs: Vec<Vec<f64>> = segs
            .iter()
            .map(|s| s.iter().map(|p| p.0).collect())
            .collect();
        assert_eq!(xs, vec![vec![0.0, 1.0], vec![3.0], vec![5.0], vec![6.0]]);
        let wide = Line::new("l", line.points.clone(), BLACK);
        let xs: Vec<Vec<f64>> = wide
            .segments((-10.0, 10.0))
            .iter()
            .map(|s| s.iter().map(|p| p.0).collect())
            .collect();
        assert_eq!(xs, vec![vec![0.0, 1.0], vec![3.0, 4.0, 5.0, 6.0]]);
    }
}
