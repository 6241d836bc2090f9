//! Figures and animations of HM-AUV runs, drawn with plotters (no `ttf`
//! feature: text through `ab_glyph` with DejaVu Sans embedded from the
//! `dejavu` crate), each figure as PNG and SVG bytes and the attitude
//! manoeuvre as a GIF. The report (`cargo xtask report`), the `hmauv plot`
//! command and the Python package draw through here.
//!
//! A run is read through [`Sample`] (the simulation's log row implements
//! it); the figures know nothing of scenarios or sweeps. Units: m, N, s;
//! angles drawn in degrees, angular rates in rad/s; NED with z down, drawn
//! with depth down the page.
//!
//! - [`Figure`] and [`render`]: any figure to PNG and SVG; [`raster`] to
//!   pixels.
//! - [`Line`], [`Panel`]: line panels (a line breaks at a non-finite
//!   point, a jump, or the edge of the y range shown).
//! - [`DofFigure`], [`TrajectoryFigure`], [`ActuatorFigure`]: the paper's
//!   Fig. 4–6 and the actuators; [`PanelsFigure`] of [`PanelSpec`]s: line panels
//!   in rows and columns.
//! - [`Animation`], [`render_gif`]: body axes and thrust vectors over time.

mod animation;
mod figure;
mod format;
mod panel;
mod sample;
mod timeseries;

pub use animation::{Animation, MAX_FRAMES, render_frame_rgb, render_gif};
pub use figure::{
    BLACK_LINE, BLUE, DESIRED, FONT, Figure, GREY, GRID, GRID_3D, HELD, PALETTE, PlotError, R, RED,
    SHADE, SIMULATED, SIZE, e, palette, raster, register_fonts, render, render_sized,
};
pub use format::{sig, tick};
pub use panel::{Line, Panel, legend, line_panel, range, y_range_from};
pub use sample::{ActuatorTrack, Sample, actuator_tracks, tilt_rate_rad_s};
pub use timeseries::{
    ActuatorFigure, ClaimBands, DofFigure, ErrorWindow, PanelSpec, PanelsFigure, TrajectoryFigure,
    held_marker, pitch_error_line, reference_ranges,
};
