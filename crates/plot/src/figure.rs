//! What every figure shares: the [`Figure`] trait, [`render`] to PNG and
//! SVG, the embedded font and the colours.

use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Figure width and height, px.
pub const SIZE: (u32, u32) = (1200, 800);

/// The font family of every text (DejaVu Sans, see [`register_fonts`]).
pub const FONT: &str = "sans-serif";
/// Blue: desired signals, bars, passing values.
pub const BLUE: RGBColor = RGBColor(31, 90, 200);
/// Red: simulated signals, the baseline's bar, failing values.
pub const RED: RGBColor = RGBColor(210, 40, 40);
/// Desired signals.
pub const DESIRED: RGBColor = BLUE;
/// Simulated signals.
pub const SIMULATED: RGBColor = RED;
/// Light grid lines.
pub const GRID: RGBColor = RGBColor(235, 235, 235);
/// Light grid lines of the 3D axes.
pub const GRID_3D: RGBColor = RGBColor(230, 230, 230);
/// Markers (the sensitivity's crossings).
pub const GREY: RGBColor = RGBColor(120, 120, 120);
/// The shade of an interval a claim leaves out (the start transient).
pub const SHADE: RGBColor = RGBColor(225, 225, 225);
/// Colours of lines that are neither desired nor simulated, in order.
pub const PALETTE: [RGBColor; 6] = [
    BLUE,
    RED,
    RGBColor(30, 150, 60),
    RGBColor(230, 140, 20),
    RGBColor(120, 60, 170),
    RGBColor(20, 160, 170),
];

/// The marker of steps whose allocation failed and held the last command.
pub const HELD: RGBColor = RGBColor(200, 0, 160);

/// Black, for reference lines drawn as a [`crate::Line`].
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
    /// The PNG or GIF could not be encoded.
    #[error("image encoding: {0}")]
    Encoding(#[from] image::ImageError),
    /// An animation was asked for with nothing to draw.
    #[error("animation: {0}")]
    Animation(String),
}

/// What drawing a figure returns.
pub type R = Result<(), PlotError>;

/// A plotters error as a [`PlotError`] (`.map_err(e)` after each drawing
/// call).
pub fn e<T: std::fmt::Debug>(err: T) -> PlotError {
    PlotError::Drawing(format!("{err:?}"))
}

/// A figure that can draw on any plotters backend.
pub trait Figure {
    /// Draws onto the whole area.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R;
}

/// Draws a figure on a white `size` (w, h) px raster: RGB, 8 bits, row
/// major (the PNG's pixels and an animation's frame).
pub fn raster<F: Figure>(fig: &F, size: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    register_fonts()?;
    let (w, h) = size;
    let mut rgb = vec![0_u8; (w as usize) * (h as usize) * 3];
    {
        let area = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
        area.fill(&WHITE).map_err(e)?;
        fig.draw(&area)?;
        area.present().map_err(e)?;
    }
    Ok(rgb)
}

/// Renders a figure of [`SIZE`] to (PNG bytes, SVG text).
pub fn render<F: Figure>(fig: &F) -> Result<(Vec<u8>, Vec<u8>), PlotError> {
    render_sized(fig, SIZE)
}

/// Renders a figure of `size` (w, h) px to (PNG bytes, SVG text): for a
/// figure of many panels that [`SIZE`] would crowd.
pub fn render_sized<F: Figure>(fig: &F, size: (u32, u32)) -> Result<(Vec<u8>, Vec<u8>), PlotError> {
    let (w, h) = size;
    let rgb = raster(fig, size)?;
    let mut png = Vec::new();
    {
        let enc = image::codecs::png::PngEncoder::new(&mut png);
        image::ImageEncoder::write_image(enc, &rgb, w, h, image::ColorType::Rgb8)?;
    }
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        area.fill(&WHITE).map_err(e)?;
        fig.draw(&area)?;
        area.present().map_err(e)?;
    }
    Ok((png, svg.into_bytes()))
}
