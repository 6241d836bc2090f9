//! Time-series figures: the paper's Fig. 4 (path), 5 and 6 (DOFs desired
//! against simulated), the actuators, and stacked line panels.

use hmauv_alloc::Layout;
use hmauv_model::Dof;
use hmauv_model::wrap_angle;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::figure::{DESIRED, FONT, Figure, GRID_3D, HELD, PALETTE, R, SIMULATED, e};
use crate::format::tick;
use crate::panel::{Line, Panel, legend, line_panel, range, y_range_from};
use crate::sample::{Sample, actuator_tracks, decimate, tilt_rate_rad_s};

/// Degrees per radian.
const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

/// The range of η_d of each of `dofs` over t ≥ `t0_s` (claim 3's
/// normaliser), in the DOF's unit: m or rad.
pub fn reference_ranges<S: Sample>(log: &[S], dofs: [Dof; 3], t0_s: f64) -> [f64; 3] {
    dofs.map(|d| {
        let (lo, hi) = log
            .iter()
            .filter(|r| r.t_s() >= t0_s)
            .map(|r| r.eta_d()[d])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        hi - lo
    })
}

/// The paper's claims as bounds drawn on a run's error panels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClaimBands {
    /// Claim 3: the rotational RMS below this fraction of each angle's
    /// range of η_d (0.05).
    pub rotational_fraction: f64,
    /// Claim 2, "zero translational deviation", read as an RMS below this,
    /// m.
    pub translational_m: f64,
}

impl ClaimBands {
    /// The error window of a run's panels of `dofs` from `start_s` (the
    /// metrics window): claim 2's bound on each translational DOF, claim
    /// 3's (the fraction of each angle's range of η_d over t ≥ `start_s`,
    /// drawn in degrees) on each rotational one; no line for an angle whose
    /// reference is constant there.
    pub fn window<S: Sample>(&self, log: &[S], dofs: [Dof; 3], start_s: f64) -> ErrorWindow {
        if dofs[0].is_rotational() {
            let ranges = reference_ranges(log, dofs, start_s);
            ErrorWindow {
                start_s,
                bands: ranges
                    .map(|r| (r > 0.0).then_some(self.rotational_fraction * r * DEG_PER_RAD)),
                band_label: format!(
                    "±{} % of each angle's range (claim 3 bounds the RMS)",
                    tick(100.0 * self.rotational_fraction)
                ),
            }
        } else {
            ErrorWindow {
                start_s,
                bands: [Some(self.translational_m); 3],
                band_label: format!(
                    "±{} cm (claim 2 bounds the RMS)",
                    tick(100.0 * self.translational_m)
                ),
            }
        }
    }
}

/// What a claim measures of the errors: from when, and the bound it puts
/// on them, for the error panel.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorWindow {
    /// The claim's window starts here, s; the earlier transient is shaded
    /// and the error axis is scaled to the window.
    pub start_s: f64,
    /// Per DOF shown, a bound drawn at ± in the panel's unit (m or deg),
    /// dashed in the DOF's colour; `None`: no line.
    pub bands: [Option<f64>; 3],
    /// The bound lines' legend entry.
    pub band_label: String,
}

/// x, y, z or φ, θ, ψ, desired against simulated, three panels, and their
/// errors in a fourth.
pub struct DofFigure<'a, S: Sample> {
    /// The run's time series.
    pub log: &'a [S],
    /// The three DOFs shown: `Dof::TRANSLATIONAL` (m) or `Dof::ROTATIONAL` (deg).
    pub dofs: [Dof; 3],
    /// Figure title.
    pub title: &'a str,
    /// The claim's window and bound; `None`: the errors over the whole run.
    pub window: Option<ErrorWindow>,
}

impl<S: Sample> Figure for DofFigure<'_, S> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 24)).map_err(e)?;
        let panels = area.split_evenly((2, 2));
        let rot = self.dofs[0].is_rotational();
        let names = if rot {
            ["roll φ", "pitch θ", "yaw ψ"]
        } else {
            ["surge x (north)", "sway y (east)", "heave z (down)"]
        };
        let unit = if rot { "deg" } else { "m" };
        let k = if rot { DEG_PER_RAD } else { 1.0 };
        for (j, name) in names.iter().enumerate() {
            let i = self.dofs[j];
            let des: Vec<_> = decimate(self.log, 5)
                .map(|r| (r.t_s(), k * r.eta_d()[i]))
                .collect();
            // Angles: the simulated one on the desired's 2π branch (the
            // Euler state is not wrapped; the metrics wrap the error).
            let sim: Vec<_> = decimate(self.log, 5)
                .map(|r| {
                    let (d, a) = (r.eta_d()[i], r.eta()[i]);
                    let v = if rot { d - wrap_angle(d - a) } else { a };
                    (r.t_s(), k * v)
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
        // Fourth panel: the errors of the three, and the claim's bounds.
        let mut lines = Vec::new();
        for (j, name) in names.iter().enumerate() {
            let i = self.dofs[j];
            let pts = decimate(self.log, 5)
                .map(|r| {
                    let d = r.eta_d()[i] - r.eta()[i];
                    let d = if rot { wrap_angle(d) } else { d };
                    (r.t_s(), k * d)
                })
                .collect();
            lines.push(Line::new(format!("e {name}"), pts, PALETTE[2 + j]).break_over(180.0));
        }
        let (t0, t1) = (
            self.log.first().map_or(0.0, |r| r.t_s()),
            self.log.last().map_or(0.0, |r| r.t_s()),
        );
        let mut panel_lines = lines;
        let mut y_range = None;
        let mut shade = None;
        if let Some(w) = &self.window {
            let mut range = y_range_from(&panel_lines, w.start_s);
            for (j, band) in w.bands.iter().enumerate() {
                let Some(b) = band.filter(|b| b.is_finite()) else {
                    continue;
                };
                // Dashed in the DOF's colour; one legend entry for all.
                for (n, sign) in [1.0, -1.0].into_iter().enumerate() {
                    let first = n == 0 && !panel_lines.iter().any(|l| l.name == w.band_label);
                    let name = if first {
                        w.band_label.clone()
                    } else {
                        String::new()
                    };
                    let pts = dashed(t0.max(w.start_s), t1, sign * b);
                    panel_lines.push(Line::new(name, pts, PALETTE[2 + j]));
                }
                range = (range.0.min(-1.1 * b), range.1.max(1.1 * b));
            }
            y_range = Some(range);
            shade = Some((t0, w.start_s, "transient (not in the claim)"));
        }
        let title = if self.window.is_some() {
            "tracking error e = η_d − η (axis scaled after the transient)"
        } else {
            "tracking error e = η_d − η"
        };
        let y_desc = format!("error, {unit}");
        Panel {
            y_range,
            shade,
            ..Panel::new(title, "time t, s", &y_desc, &panel_lines)
        }
        .draw(&panels[3])
    }
}

/// A horizontal dashed line at y from x0 to x1: dashes of 1/80 of the span
/// separated by NaN points (a [`Line`] breaks at a non-finite point).
fn dashed(x0: f64, x1: f64, y: f64) -> Vec<(f64, f64)> {
    const DASHES: usize = 40;
    let step = (x1 - x0) / (2 * DASHES) as f64;
    (0..DASHES)
        .flat_map(|k| {
            let a = x0 + 2.0 * k as f64 * step;
            [(a, y), (a + step, y), (a + step, f64::NAN)]
        })
        .collect()
}

/// Fig. 4: the 3D path and two projections, desired against simulated.
pub struct TrajectoryFigure<'a, S: Sample> {
    /// The run's time series.
    pub log: &'a [S],
    /// Figure title.
    pub title: &'a str,
}

impl<S: Sample> Figure for TrajectoryFigure<'_, S> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 24)).map_err(e)?;
        let (left, right) = area.split_horizontally(640);
        let right = right.split_evenly((2, 1));
        let des: Vec<[f64; 3]> = decimate(self.log, 5)
            .map(|r| Dof::TRANSLATIONAL.map(|d| r.eta_d()[d]))
            .collect();
        let sim: Vec<[f64; 3]> = decimate(self.log, 5)
            .map(|r| Dof::TRANSLATIONAL.map(|d| r.eta()[d]))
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
        let tick = |v: &f64| tick(*v);
        chart
            .configure_axes()
            .x_formatter(&tick)
            .y_formatter(&tick)
            .z_formatter(&tick)
            .label_style((FONT, 13))
            .light_grid_style(GRID_3D)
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
        legend(&mut chart)?;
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
        let side = proj(0, 2);
        Panel {
            invert_y: true,
            ..Panel::new(
                "side view (x–z), depth down the page",
                "x (north), m",
                "z (down), m",
                &side,
            )
        }
        .draw(&right[1])
    }
}

/// Thrusts, tilt angles and tilt rates over time, against their limits,
/// in the convention of [`actuator_tracks`] (signed thrust, continuous
/// tilt).
pub struct ActuatorFigure<'a, S: Sample> {
    /// The run's time series.
    pub log: &'a [S],
    /// The vehicle's thrusters: names, thrust limits, servo rate limits.
    pub layout: &'a Layout,
    /// Figure title.
    pub title: &'a str,
}

impl<S: Sample> Figure for ActuatorFigure<'_, S> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 24)).map_err(e)?;
        let panels = area.split_evenly((3, 1));
        let tracks = actuator_tracks(self.log, self.layout);
        let thrusters = self.layout.thrusters();
        let (t0, t1) = (
            self.log.first().map_or(0.0, |r| r.t_s()),
            self.log.last().map_or(0.0, |r| r.t_s()),
        );
        let every = |v: &[f64], t: &[f64], k: f64| -> Vec<(f64, f64)> {
            t.iter()
                .zip(v)
                .step_by(2)
                .map(|(&t, &v)| (t, k * v))
                .collect()
        };
        let colour = |i: usize| crate::figure::palette(i);
        let mut thrust: Vec<Line> = tracks
            .iter()
            .zip(thrusters)
            .enumerate()
            .map(|(i, (tr, th))| Line::new(th.name(), every(&tr.thrust_n, &tr.t_s, 1.0), colour(i)))
            .collect();
        // Each thruster's own limits, dashed in its colour, when they
        // differ; one black pair when all are the same.
        let same = thrusters.windows(2).all(|w| {
            w[0].thrust_max_n().to_bits() == w[1].thrust_max_n().to_bits()
                && w[0].thrust_min_n().to_bits() == w[1].thrust_min_n().to_bits()
        });
        for (i, th) in thrusters.iter().enumerate() {
            if same && i > 0 {
                break;
            }
            let c = if same { BLACK } else { colour(i) };
            for (n, f) in [th.thrust_max_n(), th.thrust_min_n()]
                .into_iter()
                .enumerate()
            {
                let name = if i == 0 && n == 0 {
                    "thrust limits"
                } else {
                    ""
                };
                thrust.push(Line::new(name, dashed(t0, t1, f), c));
            }
        }
        // Just under the lines, 6 % of their span below.
        let (floor, _) = range(&thrust, |p| p.1, true);
        thrust.extend(held_marker(self.log, floor));
        line_panel(
            &panels[0],
            "thrusts (signed)",
            "time t, s",
            "thrust f_i, N",
            &thrust,
        )?;
        let tilting: Vec<usize> = (0..thrusters.len())
            .filter(|&i| thrusters[i].is_tilting())
            .collect();
        let tilt: Vec<Line> = tilting
            .iter()
            .map(|&i| {
                let tr = &tracks[i];
                Line::new(
                    thrusters[i].name(),
                    every(&tr.tilt_rad, &tr.t_s, DEG_PER_RAD),
                    colour(i),
                )
            })
            .collect();
        line_panel(
            &panels[1],
            "tilt angles (continuous; α and α + 180° with −f are one force)",
            "time t, s",
            "tilt α_i, deg",
            &tilt,
        )?;
        let mut rate: Vec<Line> = tilting
            .iter()
            .map(|&i| {
                let tr = &tracks[i];
                Line::new(
                    thrusters[i].name(),
                    every(&tilt_rate_rad_s(tr), &tr.t_s, 1.0),
                    colour(i),
                )
            })
            .collect();
        let limits: Vec<f64> = tilting
            .iter()
            .filter_map(|&i| thrusters[i].servo())
            .map(|s| s.tilt_rate_max_rad_s)
            .filter(|r| r.is_finite())
            .collect();
        if let Some(&lim) = limits.first() {
            let all_same = limits.iter().all(|l| l.to_bits() == lim.to_bits());
            let name = if all_same {
                "servo rate limit"
            } else {
                "servo rate limit (first servo)"
            };
            for (n, sign) in [1.0, -1.0].into_iter().enumerate() {
                rate.push(Line::new(
                    if n == 0 { name } else { "" },
                    dashed(t0, t1, sign * lim),
                    BLACK,
                ));
            }
        }
        let rate_title = if limits.is_empty() {
            "tilt rates (ideal servos: no limit)"
        } else {
            "tilt rates against the servo limit"
        };
        line_panel(
            &panels[2],
            rate_title,
            "time t, s",
            "tilt rate α̇_i, rad/s",
            &rate,
        )
    }
}

/// One panel of a [`PanelsFigure`], owning its texts and lines; the
/// settings of [`Panel`] that a figure of several panels sets per panel.
#[derive(Debug, Clone)]
pub struct PanelSpec {
    /// Panel title.
    pub title: String,
    /// x axis description (quantity, unit).
    pub x_desc: String,
    /// y axis description (quantity, unit).
    pub y_desc: String,
    /// The lines, in legend order.
    pub lines: Vec<Line>,
    /// The y range shown; `None`: the lines' range, padded.
    pub y_range: Option<(f64, f64)>,
    /// An x interval shaded grey, with its label.
    pub shade: Option<(f64, f64, String)>,
    /// A log y axis (when the y range is positive).
    pub log_y: bool,
    /// The legend in the lower right corner instead of the upper.
    pub legend_lower: bool,
}

impl PanelSpec {
    /// A panel with the lines' own ranges and nothing shaded.
    pub fn new(
        title: impl Into<String>,
        x_desc: impl Into<String>,
        y_desc: impl Into<String>,
        lines: Vec<Line>,
    ) -> Self {
        Self {
            title: title.into(),
            x_desc: x_desc.into(),
            y_desc: y_desc.into(),
            lines,
            y_range: None,
            shade: None,
            log_y: false,
            legend_lower: false,
        }
    }

    /// With the legend in the lower right corner.
    pub fn legend_lower(mut self) -> Self {
        self.legend_lower = true;
        self
    }

    /// With a log y axis (a linear one where the range reaches 0).
    pub fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }

    /// Shows y over `range` only (a line breaks where it leaves it).
    pub fn y_range(mut self, range: (f64, f64)) -> Self {
        self.y_range = Some(range);
        self
    }

    /// Shades x over `[x0, x1]` with the legend entry `label`.
    pub fn shade(mut self, x0: f64, x1: f64, label: impl Into<String>) -> Self {
        self.shade = Some((x0, x1, label.into()));
        self
    }

    fn panel(&self) -> Panel<'_> {
        Panel {
            y_range: self.y_range,
            shade: self.shade.as_ref().map(|(a, b, l)| (*a, *b, l.as_str())),
            log_y: self.log_y,
            legend_at: if self.legend_lower {
                SeriesLabelPosition::LowerRight
            } else {
                SeriesLabelPosition::UpperRight
            },
            ..Panel::new(&self.title, &self.x_desc, &self.y_desc, &self.lines)
        }
    }
}

/// Panels of lines, row by row in `columns` columns (1: stacked).
pub struct PanelsFigure {
    /// Figure title.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<PanelSpec>,
    /// Panels per row (0 counts as 1).
    pub columns: usize,
}

impl Figure for PanelsFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(&self.title, (FONT, 24)).map_err(e)?;
        let columns = self.columns.max(1);
        let rows = self.panels.len().div_ceil(columns).max(1);
        let parts = area.split_evenly((rows, columns));
        for (p, spec) in parts.iter().zip(&self.panels) {
            spec.panel().draw(p)?;
        }
        Ok(())
    }
}

/// The steps whose allocation failed and held the last command, as a thick
/// line at height `y` that is drawn over those steps only; `None` when the
/// run never held.
pub fn held_marker<S: Sample>(log: &[S], y: f64) -> Option<Line> {
    log.iter().any(Sample::allocation_held).then(|| {
        let pts = log
            .iter()
            .map(|r| (r.t_s(), if r.allocation_held() { y } else { f64::NAN }))
            .collect();
        Line::new("allocation NaN: last command held", pts, HELD).width(4)
    })
}

/// θ error over time of a run, deg (wrapped), every 5th sample.
pub fn pitch_error_line<S: Sample>(name: &str, log: &[S], color_index: usize) -> Line {
    let deg = DEG_PER_RAD;
    let pts = decimate(log, 5)
        .map(|r| {
            (
                r.t_s(),
                deg * wrap_angle(r.eta_d()[Dof::Pitch] - r.eta()[Dof::Pitch]),
            )
        })
        .collect();
    Line::new(name, pts, PALETTE[color_index % PALETTE.len()]).break_over(180.0)
}
