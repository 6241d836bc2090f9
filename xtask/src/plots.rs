//! Figures in the manner of the paper's Fig. 4–6, drawn with plotters
//! (no `ttf` feature: text through `ab_glyph` with DejaVu Sans embedded
//! from the `dejavu` crate, registered once), each as PNG and SVG bytes.

use std::sync::OnceLock;

use hmauv_scenarios::LogRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

/// Figure width and height, px.
pub const SIZE: (u32, u32) = (1200, 800);

const FONT: &str = "sans-serif";
const DESIRED: RGBColor = RGBColor(31, 90, 200);
const SIMULATED: RGBColor = RGBColor(210, 40, 40);
const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 90, 200),
    RGBColor(210, 40, 40),
    RGBColor(30, 150, 60),
    RGBColor(230, 140, 20),
    RGBColor(120, 60, 170),
    RGBColor(20, 160, 170),
];

/// Registers DejaVu Sans (regular, bold) under plotters' `sans-serif`
/// family, once per process.
pub fn register_fonts() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "DejaVu Sans regular: invalid font".to_owned())?;
        plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold())
            .map_err(|_| "DejaVu Sans bold: invalid font".to_owned())
    })
    .clone()
}

type R = Result<(), String>;

fn e<T: std::fmt::Debug>(err: T) -> String {
    format!("plotting: {err:?}")
}

/// A figure that can draw on any plotters backend.
pub trait Figure {
    /// Draws onto the whole area.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R;
}

/// Renders a figure to (PNG bytes, SVG text).
pub fn render<F: Figure>(fig: &F) -> Result<(Vec<u8>, Vec<u8>), String> {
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
        image::ImageEncoder::write_image(enc, &rgb, w, h, image::ColorType::Rgb8).map_err(e)?;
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

fn range(lines: &[Line], pick: fn(&(f64, f64)) -> f64, equal_pad: bool) -> (f64, f64) {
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

fn line_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    lines: &[Line],
) -> R {
    line_panel_y(area, title, x_desc, y_desc, lines, false)
}

fn line_panel_y<DB: DrawingBackend>(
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
        .light_line_style(RGBColor(235, 235, 235))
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
            if k == 0 {
                a.label(l.name.as_str()).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
                });
            }
        }
    }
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
fn decimate(log: &[LogRow], stride: usize) -> impl Iterator<Item = &LogRow> {
    log.iter().step_by(stride.max(1))
}

/// x, y, z or φ, θ, ψ, desired against simulated, three panels.
pub struct DofFigure<'a> {
    /// The run's time series.
    pub log: &'a [LogRow],
    /// 0 = translation (m), 3 = rotation (deg).
    pub first_dof: usize,
    /// Figure title.
    pub title: &'a str,
}

impl Figure for DofFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 24)).map_err(e)?;
        let panels = area.split_evenly((2, 2));
        let rot = self.first_dof >= 3;
        let names = if rot {
            ["roll φ", "pitch θ", "yaw ψ"]
        } else {
            ["surge x (north)", "sway y (east)", "heave z (down)"]
        };
        let unit = if rot { "deg" } else { "m" };
        let k = if rot {
            180.0 / std::f64::consts::PI
        } else {
            1.0
        };
        for (j, name) in names.iter().enumerate() {
            let i = self.first_dof + j;
            let des: Vec<_> = decimate(self.log, 5)
                .map(|r| (r.t_s, k * r.eta_d[i]))
                .collect();
            // Angles: the simulated one on the desired's 2π branch (the
            // Euler state is not wrapped; the metrics wrap the error).
            let sim: Vec<_> = decimate(self.log, 5)
                .map(|r| {
                    let v = if rot {
                        r.eta_d[i] - hmauv_model::frames::wrap_angle(r.eta_d[i] - r.eta[i])
                    } else {
                        r.eta[i]
                    };
                    (r.t_s, k * v)
                })
                .collect();
            let lines = [
                Line::new("desired", des, DESIRED).width(2),
                Line::new(
                    if rot {
                        "simulated (same 2π branch)"
                    } else {
                        "simulated"
                    },
                    sim,
                    SIMULATED,
                )
                .break_over(180.0),
            ];
            line_panel(
                &panels[j],
                name,
                "time t, s",
                &format!("{name}, {unit}"),
                &lines,
            )?;
        }
        // Fourth panel: the errors of the three.
        let mut lines = Vec::new();
        for (j, name) in names.iter().enumerate() {
            let i = self.first_dof + j;
            let pts = decimate(self.log, 5)
                .map(|r| {
                    let d = r.eta_d[i] - r.eta[i];
                    let d = if rot {
                        hmauv_model::frames::wrap_angle(d)
                    } else {
                        d
                    };
                    (r.t_s, k * d)
                })
                .collect();
            lines.push(Line::new(format!("e {name}"), pts, PALETTE[2 + j]).break_over(180.0));
        }
        line_panel(
            &panels[3],
            "tracking error e = η_d − η",
            "time t, s",
            &format!("error, {unit}"),
            &lines,
        )
    }
}

/// Fig. 4: the 3D path and two projections, desired against simulated.
pub struct TrajectoryFigure<'a> {
    /// The run's time series.
    pub log: &'a [LogRow],
    /// Figure title.
    pub title: &'a str,
}

impl Figure for TrajectoryFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 24)).map_err(e)?;
        let (left, right) = area.split_horizontally(640);
        let right = right.split_evenly((2, 1));
        let des: Vec<[f64; 3]> = decimate(self.log, 5)
            .map(|r| [r.eta_d[0], r.eta_d[1], r.eta_d[2]])
            .collect();
        let sim: Vec<[f64; 3]> = decimate(self.log, 5)
            .map(|r| [r.eta[0], r.eta[1], r.eta[2]])
            .collect();
        let both = [Line::new(
            "",
            des.iter().chain(&sim).map(|p| (p[0], p[1])).collect(),
            BLACK,
        )];
        let (x0, x1) = range(&both, |p| p.0, true);
        let (y0, y1) = range(&both, |p| p.1, true);
        let zs = [Line::new(
            "",
            des.iter().chain(&sim).map(|p| (p[2], 0.0)).collect(),
            BLACK,
        )];
        let (z0, z1) = range(&zs, |p| p.0, true);
        // 3D: plotters' vertical axis is the second; plot height −z so that
        // the dive goes down the page.
        let mut chart = ChartBuilder::on(&left)
            .caption("3D path (x north, y east; vertical: −z, m)", (FONT, 18))
            .margin(16)
            .build_cartesian_3d(x0..x1, -z1..-z0, y0..y1)
            .map_err(e)?;
        chart.with_projection(|mut p| {
            p.pitch = 0.35;
            p.yaw = 0.6;
            p.scale = 0.85;
            p.into_matrix()
        });
        chart
            .configure_axes()
            .label_style((FONT, 13))
            .light_grid_style(RGBColor(230, 230, 230))
            .max_light_lines(3)
            .draw()
            .map_err(e)?;
        for (name, pts, c, w) in [
            ("desired", &des, DESIRED, 2),
            ("simulated", &sim, SIMULATED, 1),
        ] {
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p[0], -p[2], p[1])),
                    c.stroke_width(w),
                ))
                .map_err(e)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], c.stroke_width(3))
                });
        }
        let lab = (FONT, 15).into_font().color(&BLACK);
        chart
            .draw_series([
                Text::new("x, m", (x1, -z1, y0), lab.clone()),
                Text::new("−z, m", (x0, -z0, y0), lab.clone()),
                Text::new("y, m", (x0, -z1, y1), lab),
            ])
            .map_err(e)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(e)?;
        let proj = |a: usize, b: usize| {
            [
                Line::new(
                    "desired",
                    des.iter().map(|p| (p[a], p[b])).collect(),
                    DESIRED,
                )
                .width(2),
                Line::new(
                    "simulated",
                    sim.iter().map(|p| (p[a], p[b])).collect(),
                    SIMULATED,
                ),
            ]
        };
        line_panel(
            &right[0],
            "top view (x–y)",
            "x (north), m",
            "y (east), m",
            &proj(0, 1),
        )?;
        line_panel_y(
            &right[1],
            "side view (x–z), depth down the page",
            "x (north), m",
            "z (down), m",
            &proj(0, 2),
            true,
        )
    }
}

/// Thrusts and tilt angles over time.
pub struct ActuatorFigure<'a> {
    /// The run's time series.
    pub log: &'a [LogRow],
    /// Figure title.
    pub title: &'a str,
}

impl Figure for ActuatorFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 24)).map_err(e)?;
        let panels = area.split_evenly((2, 1));
        let names = ["right (1)", "left (2)", "tail (3)"];
        let thrust: Vec<Line> = (0..3)
            .map(|i| {
                Line::new(
                    names[i],
                    decimate(self.log, 2)
                        .map(|r| (r.t_s, r.thrust_n[i]))
                        .collect(),
                    PALETTE[i],
                )
            })
            .collect();
        line_panel(&panels[0], "thrusts", "time t, s", "thrust f_i, N", &thrust)?;
        let deg = 180.0 / std::f64::consts::PI;
        let tilt: Vec<Line> = (0..3)
            .map(|i| {
                Line::new(
                    names[i],
                    decimate(self.log, 2)
                        .map(|r| (r.t_s, deg * hmauv_model::frames::wrap_angle(r.tilt_rad[i])))
                        .collect(),
                    PALETTE[i],
                )
                .break_over(180.0)
            })
            .collect();
        line_panel(
            &panels[1],
            "tilt angles (wrapped to ±180°)",
            "time t, s",
            "tilt α_i, deg",
            &tilt,
        )
    }
}

/// A bar of the ablation chart.
pub struct Bar {
    /// Configuration label.
    pub label: String,
    /// Rotational NRMSE (range), %, after the transient; None if failed.
    pub rot_pct: Option<f64>,
    /// Translational RMS, m, after the transient; None if failed.
    pub trans_m: Option<f64>,
}

/// Ablation bar chart: two log-scale panels.
pub struct AblationFigure<'a> {
    /// One bar per configuration, top to bottom.
    pub bars: &'a [Bar],
}

fn bar_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    bars: &[Bar],
    value: fn(&Bar) -> Option<f64>,
    show_labels: bool,
    limit: Option<f64>,
) -> R {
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
        .x_label_formatter(&|v| format!("{v:e}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .disable_y_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(e)?;
    for (k, b) in bars.iter().enumerate() {
        let i = n - 1 - k;
        match value(b) {
            Some(v) if v.is_finite() && v > 0.0 => {
                let color = if b.label.starts_with("baseline") {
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
        let area = area
            .titled(
                "Spiral ablations: errors after the 10 s transient (log scale; red = baseline)",
                (FONT, 22),
            )
            .map_err(e)?;
        let (l, r) = area.split_horizontally(800);
        bar_panel(
            &l,
            "largest rotational NRMSE by range of η_d (line: the paper's 5 %)",
            "NRMSE, %",
            self.bars,
            |b| b.rot_pct,
            true,
            Some(5.0),
        )?;
        bar_panel(
            &r,
            "largest translational RMS",
            "RMS, m",
            self.bars,
            |b| b.trans_m,
            false,
            None,
        )
    }
}

/// Panels of lines stacked vertically (titles, axis descriptions, lines).
pub struct PanelsFigure {
    /// Figure title.
    pub title: String,
    /// (panel title, x description, y description, lines).
    pub panels: Vec<(String, String, String, Vec<Line>)>,
}

impl Figure for PanelsFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(&self.title, (FONT, 24)).map_err(e)?;
        let parts = area.split_evenly((self.panels.len().max(1), 1));
        for (p, (t, x, y, lines)) in parts.iter().zip(&self.panels) {
            line_panel(p, t, x, y, lines)?;
        }
        Ok(())
    }
}

/// θ error over time of a run, deg (wrapped), every 5th sample.
pub fn pitch_error_line(name: &str, log: &[LogRow], color_index: usize) -> Line {
    let deg = 180.0 / std::f64::consts::PI;
    let pts = decimate(log, 5)
        .map(|r| {
            (
                r.t_s,
                deg * hmauv_model::frames::wrap_angle(r.eta_d[4] - r.eta[4]),
            )
        })
        .collect();
    Line::new(name, pts, PALETTE[color_index % PALETTE.len()]).break_over(180.0)
}
