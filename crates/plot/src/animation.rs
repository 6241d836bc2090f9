//! The attitude manoeuvre, animated: the vehicle's body axes and thrust
//! vectors seen from a fixed earth-frame viewpoint, one frame per
//! `frame_step_s`, as a looping GIF.

use hmauv_alloc::{Layout, Mount};
use hmauv_model::{Body, Dof, Ned, Rotation, Vec3, rotation_ned_from_body};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::{FONT, Figure, GRID_3D, PlotError, R, e, raster};
use crate::format::{sig, tick};
use crate::sample::Sample;

/// Frames of one animation at most: a bound on the memory and the file a
/// mistaken step can ask for (80 s at 0.1 s is 800).
pub const MAX_FRAMES: usize = 1000;

/// What to animate and how.
pub struct Animation<'a, S: Sample> {
    /// The run's time series.
    pub log: &'a [S],
    /// The vehicle's thrusters (positions, mounts, thrust limits).
    pub layout: &'a Layout,
    /// The caption above every frame.
    pub title: &'a str,
    /// The first and last time shown, s.
    pub span_s: (f64, f64),
    /// Simulated time between frames, s (> 0).
    pub frame_step_s: f64,
    /// Shown time of each frame, ms (GIF delays are whole hundredths of a
    /// second; 100 ms = 10 frames per second).
    pub frame_delay_ms: u32,
    /// Frame width and height, px.
    pub size_px: (u32, u32),
}

/// The unit vectors of the body axes, body frame (x forward, y starboard,
/// z down).
const BODY_AXES: [(f64, f64, f64); 3] = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)];
/// Colours of x_b, y_b, z_b.
const AXIS_COLOURS: [RGBColor; 3] = [
    RGBColor(210, 40, 40),
    RGBColor(30, 150, 60),
    RGBColor(31, 90, 200),
];
/// Colour of the thrust vectors.
const THRUST: RGBColor = RGBColor(230, 140, 20);
/// Colour of the hull outline (a grey of the palette).
const GREY_HULL: RGBColor = RGBColor(128, 128, 128);

/// One frame: the sample nearest the frame's time.
struct RollFrame<'a, S: Sample> {
    sample: &'a S,
    layout: &'a Layout,
    title: &'a str,
    /// Half the side of the drawn cube, m.
    half_m: f64,
    /// Metres of arrow per newton.
    m_per_n: f64,
}

/// Plotters' 3D axes put the vertical second: (north, up, east).
fn view(v: Vec3<Ned>) -> (f64, f64, f64) {
    (v.xyz[0], -v.xyz[2], v.xyz[1])
}

/// R(Θ) of a pose: body to NED (Fossen 2021 Eq. 2.18).
fn rotation(pose: &hmauv_model::NedPose) -> Rotation<Ned, Body> {
    rotation_ned_from_body(&pose.attitude())
}

/// A thruster's force direction for tilt α, body frame: d̂ fixed, cos α ê_a
/// + sin α ê_b tilting.
fn force_direction(mount: &Mount, tilt_rad: f64) -> Vec3<Body> {
    match *mount {
        Mount::Fixed { direction } => direction,
        Mount::Tilting { e_a, e_b, .. } => {
            let (s, c) = tilt_rad.sin_cos();
            Vec3::from_vector(e_a.xyz * c + e_b.xyz * s)
        }
    }
}

impl<S: Sample> Figure for RollFrame<'_, S> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let s = self.sample;
        let (eta, eta_d) = (s.eta(), s.eta_d());
        // Whole degrees: the caption changes every frame, and a tenth of a
        // degree is below what a frame shows.
        let deg = |x: f64| format!("{}°", x.to_degrees().round() as i64);
        let (roll, roll_d) = (eta[Dof::Roll], eta_d[Dof::Roll]);
        let caption = format!(
            "t = {} s   φ = {} (desired {})   θ = {}   ψ = {}",
            sig(s.t_s(), 3),
            deg(hmauv_model::wrap_angle(roll)),
            deg(hmauv_model::wrap_angle(roll_d)),
            deg(eta[Dof::Pitch]),
            deg(hmauv_model::wrap_angle(eta[Dof::Yaw])),
        );
        let area = area.titled(self.title, (FONT, 17)).map_err(e)?;
        let h = self.half_m;
        let mut chart = ChartBuilder::on(&area)
            .caption(caption, (FONT, 14))
            .margin(6)
            .build_cartesian_3d(-h..h, -h..h, -h..h)
            .map_err(e)?;
        chart.with_projection(|mut p| {
            p.pitch = 0.3;
            p.yaw = 0.7;
            p.scale = 0.8;
            p.into_matrix()
        });
        // Tick labels through the one formatter (plotters' own prints
        // "-0.0").
        let tick = |v: &f64| tick(*v);
        chart
            .configure_axes()
            .label_style((FONT, 11))
            .light_grid_style(GRID_3D)
            .max_light_lines(2)
            .x_labels(5)
            .y_labels(5)
            .z_labels(5)
            .x_formatter(&tick)
            .y_formatter(&tick)
            .z_formatter(&tick)
            .draw()
            .map_err(e)?;
        let lab = (FONT, 13).into_font().color(&BLACK);
        chart
            .draw_series([
                Text::new("north, m", (h, -h, -h), lab.clone()),
                Text::new("up, m", (-h, h, -h), lab.clone()),
                Text::new("east, m", (-h, -h, h), lab),
            ])
            .map_err(e)?;
        let (r, r_d) = (rotation(eta), rotation(eta_d));
        let origin = (0.0, 0.0, 0.0);
        let len = 0.8 * h;
        for (k, (ax, c)) in BODY_AXES.iter().zip(AXIS_COLOURS).enumerate() {
            let unit = Vec3::<Body>::new(ax.0, ax.1, ax.2);
            let tip = |rot: &Rotation<Ned, Body>| {
                let v = view(*rot * unit);
                (len * v.0, len * v.1, len * v.2)
            };
            let name = ["x_b", "y_b", "z_b"][k];
            chart
                .draw_series([PathElement::new(vec![origin, tip(&r)], c.stroke_width(3))])
                .map_err(e)?
                .label(name)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
                });
            let faint = c.mix(0.45);
            let a = chart
                .draw_series([PathElement::new(
                    vec![origin, tip(&r_d)],
                    faint.stroke_width(2),
                )])
                .map_err(e)?;
            if k == 0 {
                a.label("desired (faint)").legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], faint.stroke_width(1))
                });
            }
        }
        // The hull, drawn as the outline through the thrusters' mounts.
        let mounts: Vec<(f64, f64, f64)> = self
            .layout
            .thrusters()
            .iter()
            .map(|t| view(r * t.position()))
            .collect();
        if mounts.len() >= 2 {
            let mut outline = mounts.clone();
            outline.push(mounts[0]);
            chart
                .draw_series([PathElement::new(outline, GREY_HULL.stroke_width(2))])
                .map_err(e)?;
        }
        let act = s.actuators();
        for (i, th) in self.layout.thrusters().iter().enumerate() {
            let (Some(&f), Some(&alpha)) = (act.thrust_n.get(i), act.tilt_rad.get(i)) else {
                continue;
            };
            if !f.is_finite() || !alpha.is_finite() {
                continue;
            }
            let at = view(r * th.position());
            let d = view(r * force_direction(th.mount(), alpha));
            let k = self.m_per_n * f;
            let tip = (at.0 + k * d.0, at.1 + k * d.1, at.2 + k * d.2);
            let a = chart
                .draw_series([PathElement::new(vec![at, tip], THRUST.stroke_width(2))])
                .map_err(e)?;
            if i == 0 {
                a.label("thrust").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], THRUST.stroke_width(2))
                });
            }
            chart
                .draw_series([Circle::new(at, 3, BLACK.filled())])
                .map_err(e)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(e)
    }
}

/// The sample nearest each frame time t₀, t₀ + Δ, … ≤ t₁ (a log in time
/// order).
fn frame_samples<'a, S: Sample>(
    log: &'a [S],
    a: &Animation<'_, S>,
) -> Result<Vec<&'a S>, PlotError> {
    let (t0, t1) = a.span_s;
    let step = a.frame_step_s;
    if !(step > 0.0 && step.is_finite() && t0.is_finite() && t1.is_finite() && t1 >= t0) {
        return Err(PlotError::Animation(format!(
            "frame step {} s over [{}, {}] s: the step must be > 0 and the span finite and ordered",
            sig(step, 3),
            sig(t0, 3),
            sig(t1, 3)
        )));
    }
    let frames = ((t1 - t0) / step).floor() + 1.0;
    if frames > MAX_FRAMES as f64 {
        return Err(PlotError::Animation(format!(
            "{} frames asked for (at most {MAX_FRAMES}): a larger frame step or a shorter span",
            sig(frames, 3)
        )));
    }
    let (Some(first), Some(last)) = (log.first(), log.last()) else {
        return Err(PlotError::Animation("the run has no sample".into()));
    };
    // A frame time more than half a step outside the run (it stopped
    // early, or starts late) shows nothing rather than repeating an end
    // sample.
    let inside = |t: f64| t >= first.t_s() - 0.5 * step && t <= last.t_s() + 0.5 * step;
    let mut out = Vec::with_capacity(frames as usize);
    let mut j = 0;
    for k in 0..frames as usize {
        let t = t0 + k as f64 * step;
        if !inside(t) {
            continue;
        }
        while j + 1 < log.len() && (log[j + 1].t_s() - t).abs() <= (log[j].t_s() - t).abs() {
            j += 1;
        }
        out.push(&log[j]);
    }
    if out.is_empty() {
        return Err(PlotError::Animation(
            "the run has no sample in the span".into(),
        ));
    }
    Ok(out)
}

/// Renders the animation as GIF bytes (looping; colours quantised per
/// frame, the same bytes for the same run).
pub fn render_gif<S: Sample>(a: &Animation<'_, S>) -> Result<Vec<u8>, PlotError> {
    let samples = frame_samples(a.log, a)?;
    let (half_m, m_per_n) = frame_scale(a.layout);
    let (w, h) = a.size_px;
    let (gw, gh) = (
        u16::try_from(w).map_err(|_| too_large(w))?,
        u16::try_from(h).map_err(|_| too_large(h))?,
    );
    let palette = Palette::new();
    let mut bytes = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut bytes, gw, gh, &palette.flat())
            .map_err(|err| PlotError::Animation(format!("GIF: {err}")))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(|err| PlotError::Animation(format!("GIF: {err}")))?;
        // GIF delays are hundredths of a second.
        let delay = u16::try_from(a.frame_delay_ms.div_ceil(10)).unwrap_or(u16::MAX);
        for s in samples {
            let frame = RollFrame {
                sample: s,
                layout: a.layout,
                title: a.title,
                half_m,
                m_per_n,
            };
            let rgb = raster(&frame, a.size_px)?;
            let indices = palette.indices(&rgb);
            let mut f = gif::Frame::from_indexed_pixels(gw, gh, indices, None);
            f.delay = delay;
            enc.write_frame(&f)
                .map_err(|err| PlotError::Animation(format!("GIF: {err}")))?;
        }
    }
    Ok(bytes)
}

/// (half the side of the drawn cube, m; metres of arrow per newton) for a
/// layout: the cube holds the body axes (0.8 of the half side) and a
/// full-thrust arrow from the farthest thruster.
fn frame_scale(layout: &Layout) -> (f64, f64) {
    let reach = layout
        .thrusters()
        .iter()
        .map(|t| t.thrust_max_n().max(-t.thrust_min_n()))
        .fold(0.0, f64::max);
    let span = layout
        .thrusters()
        .iter()
        .map(|t| t.position().norm())
        .fold(0.0, f64::max);
    let half_m = (1.6 * span).max(0.5);
    let m_per_n = if reach > 0.0 {
        0.9 * half_m / reach
    } else {
        0.0
    };
    (half_m, m_per_n)
}

/// One frame of the animation for `sample` alone, as [`render_gif`] draws
/// it (the same cube, arrows and caption): RGB, 8 bits per channel, row
/// major, `size_px` = (w, h), so `w · h · 3` bytes before quantisation to
/// the GIF's palette.
pub fn render_frame_rgb<S: Sample>(
    sample: &S,
    layout: &Layout,
    title: &str,
    size_px: (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let (half_m, m_per_n) = frame_scale(layout);
    let frame = RollFrame {
        sample,
        layout,
        title,
        half_m,
        m_per_n,
    };
    raster(&frame, size_px)
}

fn too_large(px: u32) -> PlotError {
    PlotError::Animation(format!(
        "a frame side of {px} px (a GIF holds at most 65535)"
    ))
}

/// The animation's fixed colours: white, greys, and each drawn colour
/// blended with white in steps (the anti-aliased edges). One palette for
/// every frame keeps a colour the same from frame to frame and the file
/// small (a few dozen colours compress far better than 256 per frame).
struct Palette {
    colours: Vec<[u8; 3]>,
}

impl Palette {
    fn new() -> Self {
        let mut colours: Vec<[u8; 3]> = (0..=8).map(|k| [(255 * k / 8) as u8; 3]).collect();
        let drawn = AXIS_COLOURS.iter().chain([&THRUST]);
        for c in drawn {
            for k in 1..=4 {
                let mix = |v: u8| (255 - (255 - u32::from(v)) * k / 4) as u8;
                colours.push([mix(c.0), mix(c.1), mix(c.2)]);
            }
        }
        // The 3D axes' light grid and panes.
        colours.push([GRID_3D.0, GRID_3D.1, GRID_3D.2]);
        Self { colours }
    }

    fn flat(&self) -> Vec<u8> {
        self.colours.iter().flatten().copied().collect()
    }

    /// Each RGB pixel's nearest palette colour (squared RGB distance; ties
    /// to the first), remembered per distinct colour.
    fn indices(&self, rgb: &[u8]) -> Vec<u8> {
        let mut seen = std::collections::HashMap::<[u8; 3], u8>::new();
        rgb.chunks_exact(3)
            .map(|p| {
                let key = [p[0], p[1], p[2]];
                *seen.entry(key).or_insert_with(|| self.nearest(key))
            })
            .collect()
    }

    fn nearest(&self, p: [u8; 3]) -> u8 {
        let d = |c: &[u8; 3]| -> u32 {
            (0..3)
                .map(|i| {
                    let x = i32::from(p[i]) - i32::from(c[i]);
                    (x * x) as u32
                })
                .sum()
        };
        let mut best = (u32::MAX, 0_usize);
        for (i, c) in self.colours.iter().enumerate() {
            let di = d(c);
            if di < best.0 {
                best = (di, i);
            }
        }
        best.1 as u8
    }
}
