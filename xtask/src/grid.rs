//! The report's own choices as stated axes: claims 2–4 evaluated on every
//! point of a grid of configurations (ω, start, gains; one closed-loop run
//! each) × metric windows (whole run and later starts) × normalisations.
//! A claim *holds* where every measured point of the grid holds, *fails*
//! where every measured point fails, and is *inconclusive* otherwise; a
//! configuration whose run stopped early has *not measured* the claim at
//! any of its points ([`RunOutcome`]): those points are counted apart and
//! the configurations named, never taken as evidence either way.
//! Computation only; the report formats.
//!
//! Normalisations of the rotational error (claim 3), each compared with the
//! paper's 5 %:
//! * range: RMS(e)/(max η_d − min η_d) over the window (the runner's);
//! * amplitude: RMS(e)/S with S a scale that does not grow with the run —
//!   the peak-to-peak 2A of a sinusoidal reference, and the change over one
//!   period 2π/ω of the spiral for a ramp (ψ_d = r_ψ t: S = 2π r_ψ/ω);
//! * RMS of the reference: RMS(e)/RMS(η_d) over the window;
//! * attitude angle: RMS of the geodesic angle between desired and actual
//!   attitude over π, the largest possible attitude error (5 % = 9°).

use std::path::Path;

use hmauv_control::{Measurement, Reference};
use hmauv_model::{BodyVelocity, Dof, PerDof};
use hmauv_scenarios::InitialCondition;
use hmauv_scenarios::max_over;
use hmauv_scenarios::{
    DofMetrics, LogRow, Metrics, RunError, RunOutcome, Scenario, ScenarioError, Setup,
};
use hmauv_scenarios::{LogSpiral, TrajectorySpec};
use hmauv_scenarios::{MetricsAccumulator, attitude_error_angle};
use rayon::prelude::*;

use crate::thresholds::{CLAIM_THRESHOLD, SETTLING_BAND_M, SETTLING_BAND_RAD, ZERO_DEVIATION_M};

/// Window starts of the grid, s (0: the whole run).
pub const WINDOW_STARTS_S: [f64; 5] = [0.0, 5.0, 10.0, 15.0, 20.0];

/// The spiral's ω values of the grid (the printed ω is garbled between
/// these two), rad/s.
pub const OMEGAS_RAD_S: [f64; 2] = [std::f64::consts::PI / 16.0, std::f64::consts::PI / 10.0];

/// How a run starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// At rest at η_d(0) (the paper's).
    AtRest,
    /// On the trajectory: ν(0) from η̇_d(0).
    OnTrajectory,
    /// At rest, the reference entered smoothly over [`ENTRY_S`].
    SmoothEntry,
}

/// The smooth entry's blend time, s: the scenarios' 10 s transient, so that
/// from the usual window on the reference is the paper's.
pub const ENTRY_S: f64 = 10.0;

impl Start {
    /// Every start of the grid.
    pub const ALL: [Start; 3] = [Start::AtRest, Start::OnTrajectory, Start::SmoothEntry];

    /// Label.
    pub fn label(self) -> &'static str {
        match self {
            Start::AtRest => "at rest",
            Start::OnTrajectory => "on the trajectory",
            Start::SmoothEntry => "smooth entry",
        }
    }

    fn initial(self) -> (InitialCondition, Option<f64>) {
        match self {
            Start::AtRest => (InitialCondition::AtRest, None),
            Start::OnTrajectory => (InitialCondition::OnTrajectory, None),
            Start::SmoothEntry => (InitialCondition::AtRest, Some(ENTRY_S)),
        }
    }
}

/// Which gains the PID flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gains {
    /// Pole placement on the nominal model (`scenarios/spiral.toml`).
    PolePlacement,
    /// Nelder–Mead-tuned (`scenarios/spiral_tuned.toml`).
    Tuned,
}

impl Gains {
    /// Every gain set of the grid.
    pub const ALL: [Gains; 2] = [Gains::PolePlacement, Gains::Tuned];

    /// Label.
    pub fn label(self) -> &'static str {
        match self {
            Gains::PolePlacement => "pole placement",
            Gains::Tuned => "tuned",
        }
    }

    /// The base scenario.
    pub fn scenario(self) -> &'static str {
        match self {
            Gains::PolePlacement => "scenarios/spiral.toml",
            Gains::Tuned => "scenarios/spiral_tuned.toml",
        }
    }
}

/// A normalisation of the rotational error (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Norm {
    /// By the range of η_d over the window.
    Range,
    /// By a scale that does not grow with the run.
    Amplitude,
    /// By the RMS of η_d over the window.
    ReferenceRms,
    /// The geodesic attitude angle over π.
    AttitudeAngle,
}

impl Norm {
    /// Every normalisation of the grid.
    pub const ALL: [Norm; 4] = [
        Norm::Range,
        Norm::Amplitude,
        Norm::ReferenceRms,
        Norm::AttitudeAngle,
    ];

    /// Label.
    pub fn label(self) -> &'static str {
        match self {
            Norm::Range => "by range",
            Norm::Amplitude => "by amplitude",
            Norm::ReferenceRms => "by RMS of η_d",
            Norm::AttitudeAngle => "attitude angle / π",
        }
    }
}

/// One configuration: one closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// The spiral's ω, rad/s.
    pub omega_rad_s: f64,
    /// How it starts.
    pub start: Start,
    /// The PID's gains.
    pub gains: Gains,
}

/// Every configuration, ω outermost.
pub fn configs() -> Vec<Config> {
    let mut v = Vec::new();
    for &omega_rad_s in &OMEGAS_RAD_S {
        for start in Start::ALL {
            for gains in Gains::ALL {
                v.push(Config {
                    omega_rad_s,
                    start,
                    gains,
                });
            }
        }
    }
    v
}

/// Why a configuration gave no numbers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The base scenario could not be loaded or set up.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The base scenario does not fly the Eq. 22 spiral.
    #[error("{0}: the trajectory is not the log spiral")]
    NotSpiral(&'static str),
    /// The run stopped.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// The metrics of one window of one run.
#[derive(Debug, Clone)]
pub struct Window {
    /// Window start, s.
    pub start_s: f64,
    /// Per-DOF and attitude-angle metrics over t ≥ start.
    pub metrics: Metrics,
}

/// What one configuration gave.
#[derive(Debug, Clone)]
pub struct ConfigRun {
    /// The configuration.
    pub config: Config,
    /// Its spiral (for the amplitude scales).
    pub spiral: Option<LogSpiral>,
    /// The metrics of each window ([`WINDOW_STARTS_S`] order), or why
    /// the run failed.
    pub windows: Result<Vec<Window>, GridError>,
    /// The settling time: the first time after which every position error
    /// stays within [`SETTLING_BAND_M`] and the attitude angle within
    /// [`SETTLING_BAND_RAD`] to the end; `None` when it never settles.
    pub settling_s: Option<f64>,
    /// The loss-of-control monitor's line, when it flagged the run.
    pub lost: Option<String>,
}

fn spiral_scenario(c: &Config, root: &Path) -> Result<(Scenario, LogSpiral), GridError> {
    let file = c.gains.scenario();
    let mut sc = Scenario::load(&root.join(file))?;
    let Some(TrajectorySpec::LogSpiral(mut s)) = sc.spec.trajectory else {
        return Err(GridError::NotSpiral(file));
    };
    s.omega_rad_s = c.omega_rad_s;
    sc.spec.trajectory = Some(TrajectorySpec::LogSpiral(s));
    (sc.spec.simulation.initial, sc.spec.simulation.entry_s) = c.start.initial();
    Ok((sc, s))
}

/// The attitude angle of a logged row (desired vs actual).
fn row_angle(r: &LogRow) -> f64 {
    let actual = Measurement::from_euler(r.eta, BodyVelocity::zeros());
    attitude_error_angle(&r.eta_d.attitude(), actual.attitude())
}

/// The window metrics of a log: the scenarios crate's accumulator, the
/// window start as its transient.
fn windows(log: &[LogRow], period_s: f64) -> Vec<Window> {
    WINDOW_STARTS_S
        .iter()
        .map(|&start_s| {
            let mut acc = MetricsAccumulator::new(period_s, start_s);
            for r in log {
                acc.push(r.t_s, &Reference::hold(r.eta_d), &r.eta, row_angle(r));
            }
            Window {
                start_s,
                metrics: acc.finish(),
            }
        })
        .collect()
}

/// The settling time of a log (see [`ConfigRun::settling_s`]).
pub fn settling_time(log: &[LogRow]) -> Option<f64> {
    let inside = |r: &LogRow| {
        let e = MetricsAccumulator::pose_error(&r.eta_d, &r.eta);
        Dof::TRANSLATIONAL
            .iter()
            .all(|&d| e[d].abs() <= SETTLING_BAND_M)
            && row_angle(r) <= SETTLING_BAND_RAD
    };
    match log.iter().rposition(|r| !inside(r)) {
        None => log.first().map(|r| r.t_s),
        Some(k) => log.get(k + 1).map(|r| r.t_s),
    }
}

fn run_config(root: &Path, c: Config) -> ConfigRun {
    let mut spiral = None;
    let mut settling_s = None;
    let mut lost = None;
    let windows = spiral_scenario(&c, root).and_then(|(sc, s)| {
        spiral = Some(s);
        let setup = Setup::from_scenario(&sc)?;
        let mut log = Vec::new();
        let result = hmauv_scenarios::run(&setup, Some(&mut log))?;
        lost = result.loss_of_control.as_ref().map(|l| l.line());
        settling_s = settling_time(&log);
        Ok(windows(&log, sc.spec.simulation.control_period_s))
    });
    ConfigRun {
        config: c,
        spiral,
        windows,
        settling_s,
        lost,
    }
}

/// Runs every configuration (in parallel, fixed order).
pub fn run_grid(root: &Path) -> Vec<ConfigRun> {
    configs().par_iter().map(|&c| run_config(root, c)).collect()
}

/// The scale of a rotational DOF that does not grow with the run (module
/// docs): 2A for φ and θ, 2π r_ψ/ω for ψ.
pub fn amplitude_scale(s: &LogSpiral, d: Dof) -> f64 {
    match d {
        Dof::Roll => 2.0 * s.roll_amplitude_rad.abs(),
        Dof::Pitch => 2.0 * s.pitch_amplitude_rad.abs(),
        _ => std::f64::consts::TAU * s.yaw_rate_rad_s.abs() / s.omega_rad_s.abs(),
    }
}

fn per_rot(w: &PerDof<DofMetrics>, f: impl Fn(Dof, &DofMetrics) -> f64) -> [f64; 3] {
    Dof::ROTATIONAL.map(|d| f(d, &w[d]))
}

/// Per rotational DOF φ, θ, ψ, the normalised error (NaN for the attitude
/// angle, which has no DOF).
pub fn rot_normalised(w: &Window, s: &LogSpiral, n: Norm) -> [f64; 3] {
    let a = &w.metrics.after_transient;
    match n {
        Norm::Range => per_rot(a, |_, m| m.nrmse_range),
        Norm::Amplitude => per_rot(a, |d, m| m.rms / amplitude_scale(s, d)),
        Norm::ReferenceRms => per_rot(a, |_, m| m.nrmse_rms),
        Norm::AttitudeAngle => [f64::NAN; 3],
    }
}

/// Claim 3's metric at a window and normalisation: the largest normalised
/// rotational error (the attitude angle's RMS over π).
pub fn claim3_metric(w: &Window, s: &LogSpiral, n: Norm) -> f64 {
    match n {
        Norm::AttitudeAngle => w.metrics.attitude_angle_after_transient.rms / std::f64::consts::PI,
        _ => max_over(rot_normalised(w, s, n)),
    }
}

/// Claim 2's metric at a window: the largest translational RMS, m.
pub fn claim2_metric(w: &Window) -> f64 {
    hmauv_scenarios::translational_rms_max_m(&w.metrics.after_transient)
}

/// Claim 4 at a window: is θ's error the largest of φ, θ, ψ — in absolute
/// RMS (`None`) or under a per-DOF normalisation? Not measured where any
/// of the three is NaN.
pub fn claim4_outcome(w: &Window, s: &LogSpiral, n: Option<Norm>) -> RunOutcome {
    let v = claim4_values(w, s, n);
    // θ's error less the largest of the three: 0 exactly when θ's is the
    // largest, NaN when any is.
    RunOutcome::judge(Ok(v[1] - max_over(v)), |d| d >= 0.0)
}

/// Claim 4's per-DOF errors φ, θ, ψ: absolute RMS, rad (`None`), or
/// normalised.
pub fn claim4_values(w: &Window, s: &LogSpiral, n: Option<Norm>) -> [f64; 3] {
    match n {
        None => per_rot(&w.metrics.after_transient, |_, m| m.rms),
        Some(n) => rot_normalised(w, s, n),
    }
}

/// A claim's standing over the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Tally {
    /// Grid points where it holds.
    pub holds: usize,
    /// Grid points where it fails.
    pub fails: usize,
    /// Grid points not measured (their run stopped early or gave NaN).
    pub not_measured: usize,
    /// The configurations with a point not measured, with the reason (one
    /// entry per configuration, grid order).
    pub not_measured_configs: Vec<(Config, String)>,
    /// Grid points of runs that lost control (the loss-of-control
    /// monitor flagged them): neither holding nor failing.
    pub lost_control: usize,
    /// Those configurations, with the monitor's line.
    pub lost_control_configs: Vec<(Config, String)>,
}

/// The verdict rule (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Holds at every measured grid point.
    Holds,
    /// Fails at every measured grid point.
    Fails,
    /// Holds at some measured points only.
    Inconclusive,
    /// No point of the grid was measured.
    NotMeasured,
}

impl Tally {
    /// Grid points measured (holding or failing).
    pub fn measured(&self) -> usize {
        self.holds + self.fails
    }

    /// Every grid point, measured or not.
    pub fn points(&self) -> usize {
        self.measured() + self.not_measured + self.lost_control
    }

    /// The verdict of the whole grid (over its measured points).
    pub fn verdict(&self) -> Verdict {
        match (self.holds, self.fails) {
            (0, 0) => Verdict::NotMeasured,
            (_, 0) => Verdict::Holds,
            (0, _) => Verdict::Fails,
            _ => Verdict::Inconclusive,
        }
    }

    /// The fraction of the measured points where the claim holds (NaN when
    /// none was measured).
    pub fn fraction(&self) -> f64 {
        self.holds as f64 / self.measured() as f64
    }
}

/// Judges every grid point (configuration × window × `variants`) by
/// `judge`; a stopped run's points are not measured, with its error.
pub fn tally<V: Copy>(
    runs: &[ConfigRun],
    variants: &[V],
    judge: impl Fn(&Window, &LogSpiral, V) -> RunOutcome,
) -> Tally {
    let mut t = Tally {
        holds: 0,
        fails: 0,
        not_measured: 0,
        not_measured_configs: Vec::new(),
        lost_control: 0,
        lost_control_configs: Vec::new(),
    };
    for r in runs {
        let (mut why, mut lost) = (None, None);
        for k in 0..WINDOW_STARTS_S.len() {
            for &v in variants {
                let outcome = match (&r.windows, &r.spiral, &r.lost) {
                    (Ok(_), Some(_), Some(line)) => RunOutcome::LostControl(line.clone()),
                    (Ok(ws), Some(s), None) => judge(&ws[k], s, v),
                    (Err(e), _, _) => RunOutcome::NotMeasured(e.to_string()),
                    (Ok(_), None, _) => RunOutcome::NotMeasured("no spiral".to_owned()),
                };
                match outcome {
                    RunOutcome::Holds => t.holds += 1,
                    RunOutcome::Fails => t.fails += 1,
                    RunOutcome::LostControl(line) => {
                        t.lost_control += 1;
                        lost.get_or_insert(line);
                    }
                    RunOutcome::NotMeasured(reason) => {
                        t.not_measured += 1;
                        why.get_or_insert(reason);
                    }
                }
            }
        }
        if let Some(reason) = why {
            t.not_measured_configs.push((r.config, reason));
        }
        if let Some(line) = lost {
            t.lost_control_configs.push((r.config, line));
        }
    }
    t
}

/// Claim 2 over the grid (the normalisation does not apply).
pub fn claim2(runs: &[ConfigRun]) -> Tally {
    tally(runs, &[()], |w, _, ()| {
        RunOutcome::judge(Ok(claim2_metric(w)), |v| v < ZERO_DEVIATION_M)
    })
}

/// Claim 3 over the grid.
pub fn claim3(runs: &[ConfigRun]) -> Tally {
    tally(runs, &Norm::ALL, |w, s, n| {
        RunOutcome::judge(Ok(claim3_metric(w, s, n)), |v| v < CLAIM_THRESHOLD)
    })
}

/// Claim 4 over the grid (absolute RMS and the three per-DOF
/// normalisations).
pub fn claim4(runs: &[ConfigRun]) -> Tally {
    tally(runs, &CLAIM4_MEASURES, claim4_outcome)
}

/// A point of the grid: a configuration, a window, claim 3's
/// normalisation and claim 4's measure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// The run.
    pub config: Config,
    /// Index into [`WINDOW_STARTS_S`].
    pub window: usize,
    /// Claim 3's normalisation.
    pub norm: Norm,
    /// Claim 4's measure: the absolute RMS (`None`) or a per-DOF
    /// normalisation.
    pub measure4: Option<Norm>,
}

/// The grid point closest to the paper: ω = π/10 (the primary reading of
/// the garbled Eq. 22), from rest, gains tuned (as the paper tuned them in
/// Simulink), the whole 80 s as Fig. 6 plots it; claim 3 normalised by
/// range, claim 4 in the absolute RMS angle that Fig. 6 plots.
pub const PAPER_READING: Reading = Reading {
    config: Config {
        omega_rad_s: std::f64::consts::PI / 10.0,
        start: Start::AtRest,
        gains: Gains::Tuned,
    },
    window: 0,
    norm: Norm::Range,
    measure4: None,
};

/// Claim 4's measures (the grid's variants).
pub const CLAIM4_MEASURES: [Option<Norm>; 4] = [
    None,
    Some(Norm::Range),
    Some(Norm::Amplitude),
    Some(Norm::ReferenceRms),
];

/// A factor of the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factor {
    /// The spiral's ω.
    Omega,
    /// How the run starts.
    Start,
    /// The PID's gains.
    Gains,
    /// The metric window's start.
    Window,
    /// Claim 3's normalisation.
    Norm,
    /// Claim 4's measure.
    Measure4,
}

impl Factor {
    /// Every factor, in the order the report lists them.
    pub const ALL: [Factor; 6] = [
        Factor::Gains,
        Factor::Start,
        Factor::Window,
        Factor::Omega,
        Factor::Norm,
        Factor::Measure4,
    ];

    /// Whether the factor enters claim `claim`'s metric (2, 3 or 4).
    pub fn applies(self, claim: u8) -> bool {
        match self {
            Factor::Norm => claim == 3,
            Factor::Measure4 => claim == 4,
            _ => true,
        }
    }

    /// Label.
    pub fn label(self) -> &'static str {
        match self {
            Factor::Omega => "ω",
            Factor::Start => "start",
            Factor::Gains => "gains",
            Factor::Window => "window",
            Factor::Norm => "claim 3's normalisation",
            Factor::Measure4 => "claim 4's measure",
        }
    }

    /// `base` with this factor at each of its levels, the others held
    /// (one of them is `base` itself).
    pub fn levels(self, base: Reading) -> Vec<Reading> {
        let with = |f: &dyn Fn(&mut Reading)| {
            let mut r = base;
            f(&mut r);
            r
        };
        match self {
            Factor::Omega => OMEGAS_RAD_S
                .iter()
                .map(|&w| with(&|r| r.config.omega_rad_s = w))
                .collect(),
            Factor::Start => Start::ALL
                .iter()
                .map(|&s| with(&|r| r.config.start = s))
                .collect(),
            Factor::Gains => Gains::ALL
                .iter()
                .map(|&g| with(&|r| r.config.gains = g))
                .collect(),
            Factor::Window => (0..WINDOW_STARTS_S.len())
                .map(|k| with(&|r| r.window = k))
                .collect(),
            Factor::Norm => Norm::ALL.iter().map(|&n| with(&|r| r.norm = n)).collect(),
            Factor::Measure4 => CLAIM4_MEASURES
                .iter()
                .map(|&m| with(&|r| r.measure4 = m))
                .collect(),
        }
    }
}

/// The window and spiral of a reading's run, or why it has none.
pub fn point<'a>(
    runs: &'a [ConfigRun],
    r: &Reading,
) -> Result<(&'a Window, &'a LogSpiral), String> {
    let run = runs
        .iter()
        .find(|c| c.config == r.config)
        .ok_or_else(|| "not in the grid".to_owned())?;
    match (&run.windows, &run.spiral) {
        (Ok(ws), Some(s)) => Ok((&ws[r.window], s)),
        (Err(e), _) => Err(e.to_string()),
        (Ok(_), None) => Err("no spiral".to_owned()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmauv_model::NedPose;

    fn row(t: f64, x_err: f64, roll_err: f64) -> LogRow {
        let mut eta = NedPose(nalgebra::Vector6::zeros());
        eta.0[0] = x_err;
        eta.0[3] = roll_err;
        crate::test_rows::log_row(t, NedPose(nalgebra::Vector6::zeros()), eta)
    }

    /// Settling time by hand: out of band at t = 0 and 1, inside from 2 on
    /// → 2; out at the last sample → never; always inside → the first
    /// sample's time.
    #[test]
    fn val_settling_time_hand() {
        let big = 2.0 * SETTLING_BAND_M;
        let small = 0.5 * SETTLING_BAND_M;
        let log = [
            row(0.0, big, 0.0),
            row(1.0, 0.0, 1.0),
            row(2.0, small, 0.0),
            row(3.0, 0.0, 0.0),
        ];
        assert_eq!(settling_time(&log), Some(2.0));
        let tail = [row(0.0, 0.0, 0.0), row(1.0, big, 0.0)];
        assert_eq!(settling_time(&tail), None);
        assert_eq!(settling_time(&[row(0.5, 0.0, 0.0)]), Some(0.5));
    }

    /// The ramp's scale is its change over one spiral period: ψ_d = 0.25 t
    /// at ω = π/10 changes by 0.25 · 20 = 5 rad per period; φ's is 2π.
    #[test]
    fn val_amplitude_scales_hand() {
        let s = LogSpiral::paper(std::f64::consts::PI / 10.0);
        approx::assert_relative_eq!(amplitude_scale(&s, Dof::Yaw), 5.0, max_relative = 1e-12);
        approx::assert_relative_eq!(
            amplitude_scale(&s, Dof::Roll),
            std::f64::consts::TAU,
            max_relative = 1e-12
        );
    }

    /// The verdict rule, by hand: every measured point holds → holds, none
    /// → fails, some → inconclusive, none measured → not measured; points
    /// not measured never count as failing.
    #[test]
    fn val_verdict_rule() {
        let t = |holds, fails, not_measured| Tally {
            holds,
            fails,
            not_measured,
            not_measured_configs: Vec::new(),
            lost_control: 0,
            lost_control_configs: Vec::new(),
        };
        assert_eq!(t(4, 0, 0).verdict(), Verdict::Holds);
        assert_eq!(t(4, 0, 3).verdict(), Verdict::Holds);
        assert_eq!(t(0, 4, 0).verdict(), Verdict::Fails);
        assert_eq!(t(1, 3, 0).verdict(), Verdict::Inconclusive);
        assert_eq!(t(0, 0, 5).verdict(), Verdict::NotMeasured);
        approx::assert_relative_eq!(t(1, 3, 2).fraction(), 0.25);
        assert_eq!(t(1, 3, 2).points(), 6);
    }

    /// A configuration whose run stopped is not measured at each of its
    /// points, named once with its error; it is counted neither as holding
    /// nor as failing.
    #[test]
    fn val_stopped_run_is_not_measured() {
        let stopped = ConfigRun {
            config: configs()[0],
            spiral: Some(LogSpiral::paper(OMEGAS_RAD_S[0])),
            windows: Err(GridError::NotSpiral("x.toml")),
            settling_s: None,
            lost: None,
        };
        let t = claim3(&[stopped]);
        assert_eq!((t.holds, t.fails), (0, 0));
        assert_eq!(t.not_measured, WINDOW_STARTS_S.len() * Norm::ALL.len());
        assert_eq!(t.not_measured_configs.len(), 1);
        assert!(t.not_measured_configs[0].1.contains("x.toml"));
        assert_eq!(t.verdict(), Verdict::NotMeasured);
    }
}
