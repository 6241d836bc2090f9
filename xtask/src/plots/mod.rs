//! Every figure of the report, drawn with plotters (no `ttf` feature: text
//! through `ab_glyph` with DejaVu Sans embedded from the `dejavu` crate,
//! registered once), each as PNG and SVG bytes. This module holds what the
//! figures share (the [`Figure`] trait, [`render`], the font, the colours,
//! [`Line`] and the line panel); [`timeseries`] the paper's Fig. 4–6 and
//! other time series, [`bars`] the ablation chart, [`robustness`] the sweep
//! histograms and the sensitivity curves.

pub mod bars;
pub mod robustness;
pub mod timeseries;

pub use bars::{AblationFigure, Bar};
pub use robustness::{HistogramFigure, SensitivityFigure, TornadoFigure};
pub use timeseries::{ActuatorFigure, DofFigure, PanelsFigure, TrajectoryFigure, pitch_error_line};

use std::sync::OnceLock;

use hmauv_scenarios::LogRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Figure width and height, px.
pub const SIZE: (u32, u32) = (1200, 800);

/// The font family of every text (DejaVu Sans, see [`register_fonts`]).
const FONT: &str = "sans-serif";
/// Blue: desired signals, bars, passing values.
const BLUE: RGBColor = RGBColor(31, 90, 200);
/// Red: simulated signals, the baseline's bar, failing values.
const RED: RGBColor = RGBColor(210, 40, 40);
/// Desired signals.
const DESIRED: RGBColor = BLUE;
/// Simulated signals.
const SIMULATED: RGBColor = RED;
/// Light grid lines.
const GRID: RGBColor = RGBColor(235, 235, 235);
/// Light grid lines of the 3D axes.
const GRID_3D: RGBColor = RGBColor(230, 230, 230);
/// Markers (the sensitivity's crossings).
const GREY: RGBColor = RGBColor(120, 120, 120);
/// Colours of lines that are neither desired nor simulated, in order.
const PALETTE: [RGBColor; 6] = [
    BLUE,
    RED,
    RGBColor(30, 150, 60),
    RGBColor(230, 140, 20),
    RGBColor(120, 60, 170),
    RGBColor(20, 160, 170),
];

/// Black, for reference lines drawn as a [`Line`].
pub const BLACK_LINE: RGBColor = RGBColor(0, 0, 0);

/// The `i`-th colour of the palette (cycling).
pub fn palette(i: usize) -> RGBColor {
    const MORE: [RGBColor; 6] = [
        RGBColor(200, 60, 140),
        RGBColor(110, 110, 20),
        RGBColor(90, 90, 90),
        RGBColor(160, 90, 40),
        RGBColor(60, 110, 220),
        RGBColor(240, 100, 100),
    ];
    if i < PALETTE.len() {
        PALETTE[i]
    } else {
        MORE[(i - PALETTE.len()) % MORE.len()]
    }
}

/// Registers DejaVu Sans (regular, bold) under plotters' `sans-serif`
/// family, once per process.
pub fn register_fonts() -> Result<(), PlotError> {
    static DONE: OnceLock<Result<(), &'static str>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "regular")?;
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .map_err(|_| "bold")
    })
    .map_err(|style| PlotError::Font { style })
}

/// Why a figure could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// An embedded font was rejected (plotters' error says no more).
    #[error("DejaVu Sans {style}: invalid font")]
    Font {
        /// `regular` or `bold`.
        style: &'static str,
    },
    /// plotters could not draw. Its error type is generic over the
    /// backend (bitmap, SVG), so its text is kept.
    #[error("plotting: {0}")]
    Drawing(String),
    /// The PNG could not be encoded.
    #[error("PNG encoding: {0}")]
    Png(#[from] image::ImageError),
}

type R = Result<(), PlotError>;

fn e<T: std::fmt::Debug>(err: T) -> PlotError {
    PlotError::Drawing(format!("{err:?}"))
}

/// A figure that can draw on any plotters backend.
pub trait Figure {
    /// Draws onto the whole area.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R;
}

/// Renders a figure to (PNG bytes, SVG text).
pub fn render<F: Figure>(fig: &F) -> Result<(Vec<u8>, Vec<u8>), PlotError> {
    register_fonts()?;
    let (w, h) = SIZE;
    let mut rgb = vec![0_u8; (w * h * 3) as usize];
    {
        let area = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
        area.fill(&WHITE).map_err(e)?;
        fig.draw(&area)?;
        area.present().map_err(e)?;
    }
    let mut png = Vec::new();
    {
        let enc = image::codecs::png::PngEncoder::new(&mut png);
        image::ImageEncoder::write_image(enc, &rgb, w, h, image::ColorType::Rgb8)?;
    }
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        area.fill(&WHITE).map_err(e)?;
        fig.draw(&area)?;
        area.present().map_err(e)?;
    }
    Ok((png, svg.into_bytes()))
}

/// One line of a panel.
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
    fn segments(&self) -> Vec<&[(f64, f64)]> {
        let mut out = Vec::new();
        let mut start = 0;
        for i in 1..self.points.len() {
            if (self.points[i].1 - self.points[i - 1].1).abs() > self.break_over {
                out.push(&self.points[start..i]);
                start = i;
            }
        }
        out.push(&self.points[start..]);
        out
    }
}

pub(crate) fn range(lines: &[Line], pick: fn(&(f64, f64)) -> f64, equal_pad: bool) -> (f64, f64) {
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
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.06 * span
    } else {
        0.5_f64.max(lo.abs() * 0.1)
    };
    if equal_pad {
        (lo - pad, hi + pad)
    } else {
        (lo, hi)
    }
}

pub(crate) fn line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    lines: &[Line],
) -> R {
    line_panel_y(area, title, x_desc, y_desc, lines, false)
}

pub(crate) fn line_panel_y<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    lines: &[Line],
    invert_y: bool,
) -> R {
    let (x0, x1) = range(lines, |p| p.0, false);
    let (y0, y1) = range(lines, |p| p.1, true);
    let (y0, y1) = if invert_y { (y1, y0) } else { (y0, y1) };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .light_line_style(GRID)
        .draw()
        .map_err(e)?;
    for l in lines {
        let c = l.color;
        let segs = l.segments();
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
    legend(&mut chart)
}

/// The legend every figure uses: upper right, 14 px, on a translucent white
/// box.
fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> R {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font((FONT, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .draw()
        .map_err(e)?;
    Ok(())
}

/// Every `stride`-th row (the figures need no 100 Hz detail).
pub(crate) fn decimate(log: &[LogRow], stride: usize) -> impl Iterator<Item = &LogRow> {
    log.iter().step_by(stride.max(1))
}
