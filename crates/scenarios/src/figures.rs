//! The figures of one run, as `hmauv plot` writes them and the Python
//! package returns them: the paper's Fig. 4–6 analogues, the actuators and
//! the attitude manoeuvre animated, drawn by `hmauv_plot`.

use hmauv_alloc::Layout;
use hmauv_model::Dof;
use hmauv_plot::{
    ActuatorFigure, Animation, ClaimBands, DofFigure, PlotError, Sample, TrajectoryFigure, render,
    render_gif,
};

use crate::sim::record::LogRow;
use crate::sim::setup::Setup;

/// The claims' bounds on a run's error panels: claim 3's 5 % of each
/// angle's range (the paper's number) and claim 2's "zero translational
/// deviation" read as 1 cm, as the report draws them.
pub const CLAIM_BANDS: ClaimBands = ClaimBands {
    rotational_fraction: 0.05,
    translational_m: 0.01,
};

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
/// transient shaded, the claims' bounds drawn: [`CLAIM_BANDS`]) and, for a
/// vehicle with thrusters, `actuators`, each as PNG and SVG, and
/// `roll.gif`. `log` is the run's time series (in time order), `name` goes
/// into the titles.
pub fn run_figures(
    setup: &Setup,
    log: &[LogRow],
    name: &str,
    settings: &FigureSettings,
) -> Result<Vec<FigureFile>, PlotError> {
    figures_of(
        log,
        setup.plant().layout(),
        setup.transient_s(),
        name,
        settings,
    )
}

/// [`run_figures`] of any run's samples (a run in memory, or one read back
/// from its folder, [`crate::RunLog`]): `layout` the plant's thrusters
/// (`None`: no actuator figure or animation), `transient_s` the start of
/// its metrics window.
pub fn figures_of<S: Sample>(
    log: &[S],
    layout: Option<&Layout>,
    transient_s: f64,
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
            window: Some(CLAIM_BANDS.window(log, Dof::TRANSLATIONAL, transient_s)),
        })?,
    );
    let title = format!("Roll, pitch, yaw — {name}");
    push(
        "rotation",
        render(&DofFigure {
            log,
            dofs: Dof::ROTATIONAL,
            title: &title,
            window: Some(CLAIM_BANDS.window(log, Dof::ROTATIONAL, transient_s)),
        })?,
    );
    if let Some(layout) = layout {
        let title = format!("Thrusts, tilt angles and tilt rates — {name}");
        push(
            "actuators",
            render(&ActuatorFigure {
                log,
                layout,
                title: &title,
            })?,
        );
        let last_s = log.last().map_or(0.0, Sample::t_s);
        let title = format!("Body axes and thrusts — {name}");
        let gif = render_gif(&Animation {
            log,
            layout,
            title: &title,
            span_s: (log.first().map_or(0.0, Sample::t_s), last_s),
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

/// The errors of several runs overlaid (`hmauv compare --plot`): the
/// position error ‖p_d − p‖, m, and the attitude error angle
/// 2·acos|q_d·q| ([`crate::attitude_error_angle`]), deg, over time, one
/// line per run in the order given (each `(label, samples)`); the first
/// run's metrics window starts at `transient_s` (the earlier part shaded).
/// PNG and SVG, as `compare_errors.png` and `.svg`.
pub fn compare_figure<S: Sample>(
    runs: &[(String, &[S])],
    transient_s: f64,
) -> Result<Vec<FigureFile>, PlotError> {
    use hmauv_model::AttitudeQuat;
    use hmauv_plot::{Line, PanelSpec, PanelsFigure};
    // One line per run of `value` over time, in the run's colour.
    let lines = |value: &dyn Fn(&S) -> f64| -> Vec<Line> {
        runs.iter()
            .enumerate()
            .map(|(k, (name, log))| {
                let points = log.iter().map(|r| (r.t_s(), value(r))).collect();
                let mut l = Line::new(name, points, hmauv_plot::palette(k));
                l.width = 2;
                l
            })
            .collect()
    };
    let position = lines(&|r| {
        let (d, a) = (r.eta_d(), r.eta());
        nalgebra::Vector3::new(
            d[Dof::X] - a[Dof::X],
            d[Dof::Y] - a[Dof::Y],
            d[Dof::Z] - a[Dof::Z],
        )
        .norm()
    });
    let attitude = lines(&|r| {
        let q = AttitudeQuat::from_euler(&r.eta().attitude());
        crate::attitude_error_angle(&r.eta_d().attitude(), &q).to_degrees()
    });
    let shade = Some((0.0, transient_s, "transient".to_owned()));
    let mut p = PanelSpec::new("Position error", "t (s)", "‖p_d − p‖ (m)", position);
    p.shade = shade.clone();
    let mut a = PanelSpec::new(
        "Attitude error",
        "t (s)",
        "attitude error angle (deg)",
        attitude,
    );
    a.shade = shade;
    let (png, svg) = render(&PanelsFigure {
        title: "Errors of the runs compared".into(),
        panels: vec![p, a],
        columns: 1,
    })?;
    Ok(vec![
        FigureFile {
            name: "compare_errors.png".into(),
            bytes: png,
        },
        FigureFile {
            name: "compare_errors.svg".into(),
            bytes: svg,
        },
    ])
}
