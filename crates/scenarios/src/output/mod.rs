//! Run outputs: `timeseries.csv` and `summary.json`, and how every output
//! of the workspace is written (`file`: one file, atomically, only over a
//! regular file it may replace; `folder`: a run's result folder, replaced
//! as a whole under a lock).

mod file;
mod folder;

pub use file::{AtomicFile, Ours, check_replaceable, write_atomic, write_replacing};
pub use folder::{FolderError, ResultFolder, ensure_folder};

use crate::sim::authority::AuthorityWarning;
use std::io::Write;

use serde::Serialize;

use crate::config::Scenario;
use crate::trajectory::HeldOutside;
use hmauv_model::Dof;

use crate::sim::metrics::Metrics;
use crate::sim::record::{LogRow, RunResult, SolveTimes, SolverStats};

/// CSV header of a three-thruster (or thruster-less) run: t, η, ν, η_d and
/// the applied wrench, then thrusts and tilts, then
/// the commanded wrench, then the wrapped angle errors. The angles of η and
/// η_d are continuous in time in every attitude state; `e_phi`, `e_theta`,
/// `e_psi` are wrap(η_d − η) in (−π, π] ([`LogRow`]).
pub const CSV_HEADER: [&str; 40] = [
    "t",
    "x",
    "y",
    "z",
    "phi",
    "theta",
    "psi",
    "u",
    "v",
    "w",
    "p",
    "q",
    "r",
    "x_d",
    "y_d",
    "z_d",
    "phi_d",
    "theta_d",
    "psi_d",
    "tau_x",
    "tau_y",
    "tau_z",
    "tau_k",
    "tau_m",
    "tau_n",
    "thrust_1",
    "thrust_2",
    "thrust_3",
    "tilt_1",
    "tilt_2",
    "tilt_3",
    "tau_cmd_x",
    "tau_cmd_y",
    "tau_cmd_z",
    "tau_cmd_k",
    "tau_cmd_m",
    "tau_cmd_n",
    "e_phi",
    "e_theta",
    "e_psi",
];

/// Columns of [`CSV_HEADER`] before the thrusts, and from the commanded
/// wrench on.
const BEFORE_THRUSTERS: usize = 25;
const AFTER_THRUSTERS: usize = 31;

/// The CSV header of a run with `thrusters` thrusters: [`CSV_HEADER`]'s
/// columns with `thrust_1..m`, `tilt_1..m` in place of the three (for
/// m = 3, and for a run without thrusters, whose log holds three zeros,
/// exactly [`CSV_HEADER`]). A fixed thruster's tilt is logged as 0.
pub fn csv_header(thrusters: usize) -> Vec<String> {
    let named = |prefix: &'static str| (1..=thrusters).map(move |i| format!("{prefix}_{i}"));
    CSV_HEADER[..BEFORE_THRUSTERS]
        .iter()
        .map(|c| (*c).to_owned())
        .chain(named("thrust"))
        .chain(named("tilt"))
        .chain(
            CSV_HEADER[AFTER_THRUSTERS..]
                .iter()
                .map(|c| (*c).to_owned()),
        )
        .collect()
}

/// The columns an estimated-state run appends to its time series: the
/// estimate η̂ (angles continuous beside the truth's) and ν̂, then the
/// filter's σ of the position per NED axis (m) and of the attitude error
/// δθ per body axis (rad) ([`crate::EstimateRow`]).
pub const ESTIMATE_COLUMNS: [&str; 18] = [
    "x_hat",
    "y_hat",
    "z_hat",
    "phi_hat",
    "theta_hat",
    "psi_hat",
    "u_hat",
    "v_hat",
    "w_hat",
    "p_hat",
    "q_hat",
    "r_hat",
    "sigma_x",
    "sigma_y",
    "sigma_z",
    "sigma_att_x",
    "sigma_att_y",
    "sigma_att_z",
];

/// [`csv_header`] and, for an estimated-state run, [`ESTIMATE_COLUMNS`].
pub fn csv_header_with(thrusters: usize, estimated: bool) -> Vec<String> {
    let mut h = csv_header(thrusters);
    if estimated {
        h.extend(ESTIMATE_COLUMNS.iter().map(|c| (*c).to_owned()));
    }
    h
}

/// The time series as CSV text (SI units, radians). Floats are written in
/// their shortest round-trip form by `ryu` (`0.0`, `-0.25`, `1.5e-7`,
/// `NaN`), so the text is deterministic and lossless, and cheap: formatting
/// is most of the cost of a logged run.
///
/// Every field is a number, so nothing needs quoting: the text is written
/// directly (comma-separated, `\n`-terminated, as the `csv` crate writes
/// such records) into one buffer, with no allocation per value.
pub fn timeseries_csv(rows: &[LogRow]) -> Vec<u8> {
    let thrusters = rows.first().map_or(3, |r| r.actuators.thrust_n.len());
    let estimated = rows.first().is_some_and(|r| r.estimate.is_some());
    // ~20 characters per value.
    let mut out = Vec::with_capacity((rows.len() + 1) * (34 + 2 * thrusters) * 20);
    let mut w = CsvRows::with_columns(&mut out, thrusters, estimated).expect("writing to memory");
    for r in rows {
        w.push(r).expect("writing to memory");
    }
    out
}

/// The time series written row by row (the header first), as
/// [`timeseries_csv`] writes it: for a run streamed to a file, whose rows
/// are never all in memory.
pub struct CsvRows<W: Write> {
    out: W,
    buf: ryu::Buffer,
    estimated: bool,
}

impl<W: Write> CsvRows<W> {
    /// Writes the header of a three-thruster run ([`CSV_HEADER`]).
    pub fn new(out: W) -> std::io::Result<Self> {
        Self::with_thrusters(out, 3)
    }

    /// Writes the header of a run with `thrusters` thrusters
    /// ([`csv_header`]); each row must then hold that many.
    pub fn with_thrusters(out: W, thrusters: usize) -> std::io::Result<Self> {
        Self::with_columns(out, thrusters, false)
    }

    /// Writes the header of a run with `thrusters` thrusters and, when
    /// `estimated`, the estimate's columns ([`csv_header_with`]); a row
    /// without an estimate then writes NaN in them.
    pub fn with_columns(mut out: W, thrusters: usize, estimated: bool) -> std::io::Result<Self> {
        out.write_all(csv_header_with(thrusters, estimated).join(",").as_bytes())?;
        out.write_all(b"\n")?;
        Ok(Self {
            out,
            buf: ryu::Buffer::new(),
            estimated,
        })
    }

    /// Writes one row.
    pub fn push(&mut self, r: &LogRow) -> std::io::Result<()> {
        self.out.write_all(self.buf.format(r.t_s).as_bytes())?;
        for v in r
            .eta
            .0
            .iter()
            .chain(&r.nu.0)
            .chain(&r.eta_d.0)
            .chain(&r.tau_applied.0)
            .chain(r.actuators.thrust_n.iter())
            .chain(r.actuators.tilt_rad.iter())
            .chain(&r.tau_cmd.0)
            .chain(&r.angle_errors())
        {
            self.out.write_all(b",")?;
            self.out.write_all(self.buf.format(*v).as_bytes())?;
        }
        if self.estimated {
            let nan = [f64::NAN; 6];
            let (eta, nu, sigma) = match &r.estimate {
                Some(e) => (e.eta.0.as_slice(), e.nu.0.as_slice(), &e.sigma[..]),
                None => (&nan[..], &nan[..], &nan[..]),
            };
            for v in eta.iter().chain(nu).chain(sigma) {
                self.out.write_all(b",")?;
                self.out.write_all(self.buf.format(*v).as_bytes())?;
            }
        }
        self.out.write_all(b"\n")
    }

    /// The writer back.
    pub fn into_inner(self) -> W {
        self.out
    }
}

/// `summary.json`: the run's settings and its metrics.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Scenario file.
    pub scenario_file: String,
    /// Vehicle file.
    pub vehicle_file: String,
    /// Integrator (`euler`, `rk4`).
    pub integrator: String,
    /// Integration step, s.
    pub dt_s: f64,
    /// Control period, s.
    pub control_period_s: f64,
    /// Attitude state (`euler`, `quaternion`).
    pub attitude: String,
    /// Controller.
    pub controller: String,
    /// Allocator.
    pub allocator: String,
    /// Actuators.
    pub actuators: String,
    /// Duration, s.
    pub duration_s: f64,
    /// DOF order of the metric arrays.
    pub dof: [&'static str; 6],
    /// Metrics.
    pub metrics: Metrics,
    /// The fixed scales by which a DOF with a constant desired signal is
    /// normalised (its metrics' `nrmse_range_by` / `nrmse_rms_by` then
    /// read `fixed_scale`).
    pub fixed_scales: FixedScales,
    /// The paper's "rotational error below 5 %", evaluated as the largest
    /// after-transient NRMSE (by range of the desired signal) of φ, θ, ψ.
    pub rotational_nrmse_range_max: f64,
    /// The paper's "zero translational deviation", as the largest
    /// after-transient RMS of x, y, z, m.
    pub translational_rms_max_m: f64,
    /// Control periods in which as-published allocation gave NaN.
    pub alloc_nan_periods: u64,
    /// Control periods in which a thruster limit bound the allocation.
    pub alloc_limited_periods: u64,
    /// Control periods in which the actuators themselves clipped a thrust
    /// command, moved a servo at its rate limit or held a tilt at a range
    /// end.
    pub actuator_limited_periods: u64,
    /// Commands beyond the autopilot's own limits, before the actuators
    /// clip them: thrusts outside [f_min, f_max], tilts farther than
    /// ω_max T_c from the servo's angle, tilts outside a limited range (one
    /// per thruster and control period).
    pub commands_beyond_limits: hmauv_alloc::CommandLimitCounts,
    /// What the disturbance observer is told the thrusters delivered
    /// (`model`: the autopilot's own prediction; `thrust_feedback`: the
    /// plant's thrusters, measured); absent without an observer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub observer_wrench_input: Option<String>,
    /// Mean ‖τ_applied − τ_cmd‖/‖τ_cmd‖.
    pub mean_wrench_residual: f64,
    /// Control periods.
    pub control_steps: u64,
    /// Integration steps.
    pub integration_steps: u64,
    /// η at the end of the run (t = duration; the CSV's last row is the
    /// last control instant before it).
    pub final_eta: [f64; 6],
    /// ν at the end of the run.
    pub final_nu: [f64; 6],
    /// Iterations of a controller that solves a problem each period (the
    /// NMPC); absent for the others. Deterministic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solver: Option<SolverStats>,
    /// Wall-clock solve times of that controller, s: **not deterministic**
    /// (differs from run to run); absent for the others.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solve_time_wall_clock: Option<SolveTimes>,
    /// Where the reference asks the thrusters for more than they have
    /// ([`crate::sim::authority::reference_authority`]); absent when it does not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub authority_warning: Option<AuthorityWarning>,
    /// The CSV tables (`hold_outside = true`) whose end poses the reference
    /// held because the run goes beyond their rows: which, their range and
    /// the spans held, on the run's clock
    /// ([`crate::TrajectorySpec::held_outside`]); absent when none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trajectory_held_outside: Vec<HeldOutside>,
    /// What the autopilot saw in an estimated-state run: the mode, the
    /// sensors' seed, the sensors and the estimation error; absent when it
    /// saw the truth. The metrics above are on the true state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub navigation: Option<NavigationSummary>,
    /// What each of the run's faults did (`[[faults]]`); absent without.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<crate::FaultRecord>,
    /// The first loss of control the loss-of-control monitor flagged:
    /// when, the cause, what it saw and the likely remedy; `null` when it
    /// flagged none (or `monitor.enabled = false`).
    pub loss_of_control: Option<crate::LossOfControl>,
    /// The largest values the monitor saw after the transient, how far
    /// the run was from each bound; absent with `monitor.enabled = false`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monitor: Option<crate::MonitorPeaks>,
    /// A vehicle steered by fins and propellers: the DOFs its autopilot
    /// controls and does not, its depth, heading and path errors, and
    /// each fin's activity; absent for thrusters.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torpedo: Option<crate::TorpedoMetrics>,
    /// What the command line changed in the scenario file (`--vehicle`,
    /// `--set key=value`, as typed); absent when nothing.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overrides: Option<crate::Overrides>,
}

/// `summary.json`'s `navigation`.
#[derive(Debug, Clone, Serialize)]
pub struct NavigationSummary {
    /// `estimated`.
    pub mode: &'static str,
    /// Seed of the sensors' draws.
    pub seed: u64,
    /// The sensors flown (the `[sensors]` table with its defaults filled).
    pub sensors: hmauv_nav::SensorsSpec,
    /// The estimation error over the control instants.
    pub error: crate::NavigationStats,
}

/// The fixed normalisation scales of [`crate::sim::metrics`], as declared in
/// `summary.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FixedScales {
    /// x, y, z, m.
    pub position_m: f64,
    /// φ, θ, ψ, rad.
    pub angle_rad: f64,
    /// The attitude angle, rad.
    pub attitude_angle_rad: f64,
}

impl FixedScales {
    /// The metrics module's constants.
    pub const METRICS: FixedScales = FixedScales {
        position_m: crate::sim::metrics::POSITION_SCALE_M,
        angle_rad: crate::sim::metrics::ANGLE_SCALE_RAD,
        attitude_angle_rad: crate::sim::metrics::ATTITUDE_ANGLE_SCALE_RAD,
    };
}

fn snake<T: Serialize>(x: &T) -> String {
    serde_json::to_value(x)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

impl Summary {
    /// From a scenario and its result.
    pub fn new(sc: &Scenario, r: &RunResult) -> Self {
        let s = &sc.spec;
        Self {
            scenario: s.scenario.name.clone(),
            scenario_file: sc.file.clone(),
            vehicle_file: sc.vehicle_path().display().to_string(),
            integrator: snake(&s.simulation.integrator),
            dt_s: s.simulation.dt_s,
            control_period_s: s.simulation.control_period_s,
            attitude: snake(&s.simulation.attitude),
            controller: s.controller.name().to_owned(),
            allocator: snake(&s.allocation.allocator),
            actuators: snake(&s.allocation.actuators),
            duration_s: s.scenario.duration_s,
            dof: Dof::ALL.map(Dof::name),
            metrics: r.metrics.clone(),
            fixed_scales: FixedScales::METRICS,
            rotational_nrmse_range_max: r.metrics.rotational_nrmse_range_max(),
            translational_rms_max_m: r.metrics.translational_rms_max_m(),
            alloc_nan_periods: r.alloc_nan_periods,
            alloc_limited_periods: r.alloc_limited_periods,
            actuator_limited_periods: r.actuator_limited_periods,
            commands_beyond_limits: r.commands_beyond_limits,
            observer_wrench_input: s.observer.map(|o| snake(&o.wrench_input)),
            mean_wrench_residual: r.mean_wrench_residual,
            control_steps: r.control_steps,
            integration_steps: r.integration_steps,
            final_eta: r.final_eta.0.into(),
            final_nu: r.final_nu.0.into(),
            solver: r.solver,
            solve_time_wall_clock: r.solve_time,
            authority_warning: None,
            trajectory_held_outside: s
                .trajectory
                .as_ref()
                .map_or_else(Vec::new, |t| t.held_outside(s.scenario.duration_s)),
            navigation: r.navigation.map(|error| NavigationSummary {
                mode: s.navigation.mode.name(),
                seed: s.navigation.seed,
                sensors: s.sensors(),
                error,
            }),
            faults: r.faults.clone(),
            loss_of_control: r.loss_of_control.clone(),
            monitor: r.monitor,
            torpedo: r.torpedo.clone(),
            overrides: (!sc.overrides.is_empty()).then(|| sc.overrides.clone()),
        }
    }

    /// The same summary with the reference's authority check (the
    /// set-up's [`crate::Setup::reference_authority`]).
    pub fn with_authority(mut self, warning: Option<AuthorityWarning>) -> Self {
        self.authority_warning = warning;
        self
    }

    /// Pretty JSON (NaN, which JSON lacks, becomes null).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("summary serialises")
    }
}
