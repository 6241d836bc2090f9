//! Time-series figures: the paper's Fig. 4 (path), 5 and 6 (DOFs desired
//! against simulated), the actuators, and stacked line panels.

use hmauv_model::Dof;
use hmauv_model::wrap_angle;
use hmauv_scenarios::LogRow;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{
    DESIRED, FONT, Figure, GRID_3D, Line, PALETTE, R, SIMULATED, decimate, e, legend, line_panel,
    line_panel_y, range,
};
use crate::format::DEG_PER_RAD;

/// x, y, z or φ, θ, ψ, desired against simulated, three panels.
pub struct DofFigure<'a> {
    /// The run's time series.
    pub log: &'a [LogRow],
    /// The three DOFs shown: `Dof::TRANSLATIONAL` (m) or `Dof::ROTATIONAL` (deg).
    pub dofs: [Dof; 3],
    /// Figure title.
    pub title: &'a str,
}

impl Figure for DofFigure<'_> {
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
                .map(|r| (r.t_s, k * r.eta_d[i]))
                .collect();
            // Angles: the simulated one on the desired's 2π branch (the
            // Euler state is not wrapped; the metrics wrap the error).
            let sim: Vec<_> = decimate(self.log, 5)
                .map(|r| {
                    let v = if rot {
                        r.eta_d[i] - wrap_angle(r.eta_d[i] - r.eta[i])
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
            let i = self.dofs[j];
            let pts = decimate(self.log, 5)
                .map(|r| {
                    let d = r.eta_d[i] - r.eta[i];
                    let d = if rot { wrap_angle(d) } else { d };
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
            .map(|r| Dof::TRANSLATIONAL.map(|d| r.eta_d[d]))
            .collect();
        let sim: Vec<[f64; 3]> = decimate(self.log, 5)
            .map(|r| Dof::TRANSLATIONAL.map(|d| r.eta[d]))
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
    /// The thrust limit, N, drawn at ± (black).
    pub thrust_limit_n: f64,
}

impl Figure for ActuatorFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> R {
        let area = area.titled(self.title, (FONT, 24)).map_err(e)?;
        let panels = area.split_evenly((2, 1));
        let names = ["right (1)", "left (2)", "tail (3)"];
        let mut thrust: Vec<Line> = (0..3)
            .map(|i| {
                Line::new(
                    names[i],
                    decimate(self.log, 2)
                        .map(|r| (r.t_s, r.actuators.thrust_n[i]))
                        .collect(),
                    PALETTE[i],
                )
            })
            .collect();
        let (t0, t1) = (
            self.log.first().map_or(0.0, |r| r.t_s),
            self.log.last().map_or(0.0, |r| r.t_s),
        );
        for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
            let f = sign * self.thrust_limit_n;
            let name = if k == 0 { "thrust limit" } else { "" };
            thrust.push(Line::new(name, vec![(t0, f), (t1, f)], BLACK));
        }
        line_panel(&panels[0], "thrusts", "time t, s", "thrust f_i, N", &thrust)?;
        let deg = DEG_PER_RAD;
        let tilt: Vec<Line> = (0..3)
            .map(|i| {
                Line::new(
                    names[i],
                    decimate(self.log, 2)
                        .map(|r| (r.t_s, deg * wrap_angle(r.actuators.tilt_rad[i])))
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
    let deg = DEG_PER_RAD;
    let pts = decimate(log, 5)
        .map(|r| {
            (
                r.t_s,
                deg * wrap_angle(r.eta_d[Dof::Pitch] - r.eta[Dof::Pitch]),
            )
        })
        .collect();
    Line::new(name, pts, PALETTE[color_index % PALETTE.len()]).break_over(180.0)
}
