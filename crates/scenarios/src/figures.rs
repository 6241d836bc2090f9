//! The figures of one run, as `hmauv plot` writes them and the Python
//! package returns them: the paper's Fig. 4–6 analogues, the actuators and
//! the attitude manoeuvre animated, drawn by `hmauv_plot`.

use hmauv_model::Dof;
use hmauv_plot::{
    ActuatorFigure, Animation, DofFigure, ErrorWindow, PlotError, TrajectoryFigure, render,
    render_gif,
};

use crate::sim::record::LogRow;
use crate::sim::setup::Setup;

/// How the run's figures are drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureSettings {
    /// Simulated time between the animation's frames, s (> 0); the
    /// animation covers the whole run, at most [`hmauv_plot::MAX_FRAMES`]
    /// frames.
    pub frame_step_s: f64,
    /// Each frame's shown time, ms.
    pub frame_delay_ms: u32,
    /// The animation's frame size, px.
    pub frame_px: (u32, u32),
}

impl Default for FigureSettings {
    /// 0.4 s per frame shown for 100 ms (four times real time), 480 px
    /// square: the report's roll animation.
    fn default() -> Self {
        Self {
            frame_step_s: 0.4,
            frame_delay_ms: 100,
            frame_px: (480, 480),
        }
    }
}

/// One drawn file: its name (no folder) and bytes.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureFile {
    /// `trajectory.png`, `roll.gif`, …
    pub name: String,
    /// The file's bytes.
    pub bytes: Vec<u8>,
}

/// The run's figures: `trajectory`, `translation`, `rotation` (error
/// panels scaled to the window after the scenario's transient, the
/// transient shaded) and, for a vehicle with thrusters, `actuators`, each
/// as PNG and SVG, and `roll.gif`. `log` is the run's time series (in time
/// order), `name` goes into the titles.
pub fn run_figures(
    setup: &Setup,
    log: &[LogRow],
    name: &str,
    settings: &FigureSettings,
) -> Result<Vec<FigureFile>, PlotError> {
    let mut out = Vec::new();
    let mut push = |stem: &str, (png, svg): (Vec<u8>, Vec<u8>)| {
        out.push(FigureFile {
            name: format!("{stem}.png"),
            bytes: png,
        });
        out.push(FigureFile {
            name: format!("{stem}.svg"),
            bytes: svg,
        });
    };
    let window = Some(ErrorWindow {
        start_s: setup.transient_s(),
        bands: [None; 3],
        band_label: String::new(),
    });
    let title = format!("Path, desired vs simulated — {name}");
    push(
        "trajectory",
        render(&TrajectoryFigure { log, title: &title })?,
    );
    let title = format!("Surge, sway, heave — {name}");
    push(
        "translation",
        render(&DofFigure {
            log,
            dofs: Dof::TRANSLATIONAL,
            title: &title,
            window: window.clone(),
        })?,
    );
    let title = format!("Roll, pitch, yaw — {name}");
    push(
        "rotation",
        render(&DofFigure {
            log,
            dofs: Dof::ROTATIONAL,
            title: &title,
            window,
        })?,
    );
    if let Some(layout) = setup.plant().layout() {
        let title = format!("Thrusts, tilt angles and tilt rates — {name}");
        push(
            "actuators",
            render(&ActuatorFigure {
                log,
                layout,
                title: &title,
            })?,
        );
        let last_s = log.last().map_or(0.0, |r| r.t_s);
        let title = format!("Body axes and thrusts — {name}");
        let gif = render_gif(&Animation {
            log,
            layout,
            title: &title,
            span_s: (log.first().map_or(0.0, |r| r.t_s), last_s),
            frame_step_s: settings.frame_step_s,
            frame_delay_ms: settings.frame_delay_ms,
            size_px: settings.frame_px,
        })?;
        out.push(FigureFile {
            name: "roll.gif".into(),
            bytes: gif,
        });
    }
    Ok(out)
}
