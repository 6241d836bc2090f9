//! What a run produces: one log row per control period, the result, or the
//! error that stopped it.

use core::f64::consts::TAU;
use hmauv_alloc::{ActuatorState, ThrusterError};
use hmauv_control::ControlError;

use hmauv_model::{BodyVelocity, BodyWrench, Dof, NedPose};
use hmauv_model::{EulerSingularity, wrap_angle};

use crate::sim::metrics::Metrics;

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The state became non-finite or left the stated bounds.
    #[error("diverged at t = {} s: {what}", hmauv_model::sig6(.t_s))]
    Diverged {
        /// Time, s.
        t_s: f64,
        /// Which quantity, with its value and the bound it broke.
        what: String,
    },
    /// The Euler-angle *state* reached θ = ±90° (the integrator's, not the
    /// controller's: a controller's singularity is [`RunError::Control`]).
    #[error(
        "at t = {} s: the attitude state (simulation.attitude = \"euler\"): {source}; set simulation.attitude = \"quaternion\" for motions through vertical",
        hmauv_model::sig6(.t_s)
    )]
    Singularity {
        /// Time, s.
        t_s: f64,
        /// Details.
        source: EulerSingularity,
    },
    /// The controller failed.
    #[error("{0}")]
    Control(#[from] ControlError),
    /// The thruster stage refused the period (allocation, NaN policy,
    /// actuators).
    #[error("at t = {} s: {source}", hmauv_model::sig6(.t_s))]
    Thrusters {
        /// Time, s.
        t_s: f64,
        /// Details.
        source: ThrusterError,
    },
    /// The disturbance observer refused its inputs.
    #[error("at t = {} s: {source}", hmauv_model::sig6(.t_s))]
    Observer {
        /// Time, s.
        t_s: f64,
        /// Details.
        source: hmauv_control::ObserverError,
    },
    /// The sensors of an estimated-state run could not be built (a set-up
    /// whose sensors do not fit its integration step).
    #[error("navigation: {source}")]
    Navigation {
        /// Details, naming the file and the key.
        source: hmauv_model::InputError,
    },
    /// A fault could not strike, or its report could not reconfigure the
    /// autopilot.
    #[error("t = {t_s} s: fault of thruster \"{thruster}\": {why}")]
    Fault {
        /// When, s.
        t_s: f64,
        /// The thruster's name.
        thruster: String,
        /// Why.
        why: String,
    },
    /// The allocator's layout and the plant's have different numbers of
    /// thrusters or force components (a set-up built by hand past
    /// [`crate::Setup::new`]'s check cannot get here).
    #[error("the allocator's thruster layout does not match the plant's")]
    LayoutMismatch,
    /// The controller commanded thrusters that the plant does not have.
    #[error("at t = {} s: the controller commands thrusters, but the plant has none", hmauv_model::sig6(.t_s))]
    NoThrusters {
        /// Time, s.
        t_s: f64,
    },
    /// The fins and propellers refused the controller's command.
    #[error("at t = {} s: control surfaces: {source}", hmauv_model::sig6(.t_s))]
    Surfaces {
        /// Time, s.
        t_s: f64,
        /// Why.
        source: hmauv_alloc::SurfaceError,
    },
    /// The controller asked a vehicle steered by fins and propellers for a
    /// wrench or for thruster commands.
    #[error(
        "at t = {} s: the vehicle steers with fins and propellers: its controller must command their angles and revolutions (controller.type = \"torpedo\")",
        hmauv_model::sig6(.t_s)
    )]
    SurfacesNeedCommands {
        /// Time, s.
        t_s: f64,
    },
    /// The wrench to be applied is not finite.
    #[error("at t = {} s: applied wrench component {index} is {value}", hmauv_model::sig6(.t_s))]
    NonFiniteWrench {
        /// Time, s.
        t_s: f64,
        /// X Y Z K M N index.
        index: usize,
        /// Value.
        value: f64,
    },
}

impl From<hmauv_model::DynamicsError> for RunError {
    fn from(e: hmauv_model::DynamicsError) -> Self {
        match e {
            hmauv_model::DynamicsError::Singularity { t, source } => {
                RunError::Singularity { t_s: t, source }
            }
        }
    }
}

/// One row of the time-series log: the state at a control instant t, the
/// demand of the period that starts there, and the thrusters' wrench and
/// state at t (dynamic actuators then move on within the period).
///
/// **One angle convention for every attitude state**: φ, θ, ψ of `eta` and
/// `eta_d` are continuous in time (never wrapped; the quaternion state's
/// angles are unwrapped by [`ContinuousAngles`]), and the wrapped errors
/// are [`LogRow::angle_errors`] (the CSV's `e_phi`, `e_theta`, `e_psi`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow {
    /// t, s.
    pub t_s: f64,
    /// η, with continuous Euler angles (the type docs).
    pub eta: NedPose,
    /// What the autopilot saw in an estimated-state run (the estimate and
    /// its σ); `None` when it saw the truth.
    pub estimate: Option<crate::sim::navigation::EstimateRow>,
    /// η_d.
    pub eta_d: NedPose,
    /// ν.
    pub nu: BodyVelocity,
    /// The wrench the controller asked for (for a controller that commands
    /// the thrusters, B u of its commands).
    pub tau_cmd: BodyWrench,
    /// The wrench the thrusters apply at t (ideal actuators or no
    /// thrusters: held over [t, t + T_c)).
    pub tau_applied: BodyWrench,
    /// Actual thrusts (N) and tilts (rad), one per thruster in the
    /// layout's order (three zeros without thrusters).
    pub actuators: ActuatorState,
    /// The period's allocation was NaN and the thrusters kept the last
    /// command (`nan_policy = "hold_last"`).
    pub allocation_held: bool,
}

/// The figures read a log row as one [`hmauv_plot::Sample`].
impl hmauv_plot::Sample for LogRow {
    fn t_s(&self) -> f64 {
        self.t_s
    }
    fn eta(&self) -> &NedPose {
        &self.eta
    }
    fn eta_d(&self) -> &NedPose {
        &self.eta_d
    }
    fn actuators(&self) -> &ActuatorState {
        &self.actuators
    }
    fn allocation_held(&self) -> bool {
        self.allocation_held
    }
}

impl LogRow {
    /// The angle errors wrap(η_d − η) of φ, θ, ψ, in (−π, π], rad: the
    /// errors the controllers and the metrics use.
    pub fn angle_errors(&self) -> [f64; 3] {
        Dof::ROTATIONAL.map(|d| wrap_angle(self.eta_d[d] - self.eta[d]))
    }
}

/// Euler angles made continuous in time: each new sample of φ, θ, ψ is
/// moved by the whole turns 2πk that bring it nearest to the previous one.
/// The Euler-angle state is continuous already (k = 0, the sample is
/// returned unchanged, bit for bit); the angles read off a quaternion are
/// wrapped to (−π, π], and this undoes it, so both attitude states log
/// angles of the same meaning. (At θ = ±90° the zyx angles themselves jump,
/// by π in φ and ψ; no choice of turns makes them continuous there.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousAngles {
    last: [f64; 3],
}

impl ContinuousAngles {
    /// Starting from the angles of `eta` (the run's initial pose).
    pub fn new(eta: &NedPose) -> Self {
        Self {
            last: Dof::ROTATIONAL.map(|d| eta[d]),
        }
    }

    /// `eta` with its angles moved by whole turns to be nearest the
    /// previous ones; remembers them.
    #[inline]
    pub fn follow(&mut self, eta: &NedPose) -> NedPose {
        let mut out = *eta;
        for (j, d) in Dof::ROTATIONAL.into_iter().enumerate() {
            let turns = ((self.last[j] - eta[d]) / TAU).round();
            if turns != 0.0 {
                out.0[d.index()] = eta[d] + TAU * turns;
            }
            self.last[j] = out[d];
        }
        out
    }
}

/// What a run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Tracking metrics.
    pub metrics: Metrics,
    /// Control periods in which the allocator gave NaN (held instead).
    pub alloc_nan_periods: u64,
    /// Control periods in which the allocator (`constrained`) hit a limit.
    pub alloc_limited_periods: u64,
    /// Control periods in which the actuators themselves limited a step
    /// (a thrust command clipped, a servo at its rate limit or a tilt at a
    /// range end): where an allocator that ignores the limits (`exact`)
    /// saturates.
    pub actuator_limited_periods: u64,
    /// Commands beyond the autopilot's own thrust, tilt-rate and tilt-range
    /// limits, counted before the actuators clip them, one per thruster
    /// and control period ([`hmauv_alloc::count_beyond`]).
    pub commands_beyond_limits: hmauv_alloc::CommandLimitCounts,
    /// Mean relative wrench residual ‖τ̄_applied − τ_cmd‖/‖τ_cmd‖ over the
    /// control periods with τ_cmd ≠ 0, τ̄_applied the period's mean applied
    /// wrench.
    pub mean_wrench_residual: f64,
    /// Control periods run.
    pub control_steps: u64,
    /// Integration steps run.
    pub integration_steps: u64,
    /// The estimation error of an estimated-state run (`None`: the
    /// autopilot saw the truth).
    pub navigation: Option<crate::sim::navigation::NavigationStats>,
    /// What each of the run's faults did (empty without faults).
    pub faults: Vec<crate::sim::faults::FaultRecord>,
    /// The first loss of control the monitor flagged (`None`: none, or
    /// the monitor disabled).
    pub loss_of_control: Option<crate::sim::monitor::LossOfControl>,
    /// The largest values the monitor saw after the transient (`None`:
    /// the monitor disabled).
    pub monitor: Option<crate::sim::monitor::MonitorPeaks>,
    /// Final η (continuous angles, as the log's).
    pub final_eta: NedPose,
    /// Final ν.
    pub final_nu: BodyVelocity,
    /// The solver's iterations, for a controller that solves a problem
    /// each period (the NMPC); deterministic.
    pub solver: Option<SolverStats>,
    /// The metrics of a vehicle steered by fins and propellers (`None`:
    /// thrusters).
    pub torpedo: Option<crate::sim::torpedo_metrics::TorpedoMetrics>,
    /// The solver's wall-clock solve times (the NMPC). **Not
    /// deterministic**: kept apart from everything that a rerun must
    /// reproduce bit for bit.
    pub solve_time: Option<SolveTimes>,
}

/// Iterations per solve over a run (deterministic: the solver stops on its
/// tolerance or iteration limit, never on time).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SolverStats {
    /// Solves (control periods).
    pub solves: u64,
    /// Median iterations per solve.
    pub iterations_median: f64,
    /// 99th percentile.
    pub iterations_p99: f64,
    /// Largest.
    pub iterations_max: u32,
    /// Mean.
    pub iterations_mean: f64,
    /// Solves stopped by the iteration limit.
    pub not_converged: u64,
}

/// Wall-clock solve times over a run, s (not deterministic).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SolveTimes {
    /// Median.
    pub median_s: f64,
    /// 99th percentile.
    pub p99_s: f64,
    /// Largest.
    pub max_s: f64,
    /// Sum over the run.
    pub total_s: f64,
}

/// The q-quantile of sorted values (nearest rank); 0 when empty.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

impl SolverStats {
    /// From a controller's solve log.
    pub fn from_log(log: &hmauv_control::SolveLog) -> Self {
        let mut it: Vec<f64> = log.iterations.iter().map(|&i| f64::from(i)).collect();
        it.sort_by(f64::total_cmp);
        Self {
            solves: it.len() as u64,
            iterations_median: quantile(&it, 0.5),
            iterations_p99: quantile(&it, 0.99),
            iterations_max: log.iterations.iter().copied().max().unwrap_or(0),
            iterations_mean: if it.is_empty() {
                0.0
            } else {
                it.iter().sum::<f64>() / it.len() as f64
            },
            not_converged: log.not_converged,
        }
    }
}

impl SolveTimes {
    /// From a controller's solve log.
    pub fn from_log(log: &hmauv_control::SolveLog) -> Self {
        let mut t = log.solve_time_s.clone();
        t.sort_by(f64::total_cmp);
        Self {
            median_s: quantile(&t, 0.5),
            p99_s: quantile(&t, 0.99),
            max_s: t.last().copied().unwrap_or(0.0),
            total_s: t.iter().sum(),
        }
    }
}
