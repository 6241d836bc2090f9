//! The closed loop of the paper's Fig. 3: trajectory → controller →
//! allocation → actuators → dynamics → integration.
//!
//! Timing (zero-order hold): at each control instant t_k = k·T_c the
//! controller sees the state, the allocator splits its wrench, the actuators
//! advance by one control period towards the commands, and the wrench they
//! then produce is held constant while the dynamics integrate T_c/h steps of
//! size h. Time is always t₀ + k·h from an integer index. Every integration
//! step checks the state; a NaN, an infinity or a state beyond the stated
//! bounds stops the run with an error naming the time and the state.

use hmauv_alloc::{
    ActuatorCommand, Actuators, AllocError, Allocator, AsPublished, Constrained, Exact,
    PaperCorrected, ThrustComponents, ThrusterLayout,
};
use hmauv_control::{
    AntiWindup, ControlError, Controller, DerivativeForm, GainsFile, Measurement, Pid, PidConfig,
    PidFeedforward, PidGains, PidLaw, PoleDesign, SlidingMode, SlidingModeGains,
};
use hmauv_model::dynamics::{EulerStateVector, QuatStateVector};
use hmauv_model::frames::EulerSingularity;
use hmauv_model::integrate::step_time;
use hmauv_model::{
    BodyVelocity, BodyWrench, CoriolisModel, EulerDynamics, EulerState, Jacobian, NedPose,
    OdeSystem, QuatDynamics, QuatState, Vehicle,
};
use nalgebra::{SVector, Vector6};

use crate::config::{
    ActuatorChoice, AllocatorChoice, AttitudeMode, ControllerSpec, CoriolisChoice,
    DerivativeChoice, GainsSpec, InitialCondition, NanPolicy, OpenLoopSpec, PidLawChoice, Scenario,
    ScenarioError, SimulationSpec,
};
use crate::current::{CurrentProcess, CurrentSpec};
use crate::metrics::{Metrics, MetricsAccumulator, attitude_error_angle};
use crate::trajectory::{StationKeeping, Trajectory, TrajectorySpec};

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// The state became non-finite or left the stated bounds.
    #[error("diverged at t = {t_s} s: {what}")]
    Diverged {
        /// Time, s.
        t_s: f64,
        /// Which quantity, with its value.
        what: String,
    },
    /// The Euler-angle state reached θ = ±90°.
    #[error("at t = {t_s} s: {source}; set simulation.attitude = \"quaternion\"")]
    Singularity {
        /// Time, s.
        t_s: f64,
        /// Details.
        source: EulerSingularity,
    },
    /// The controller failed.
    #[error("{0}")]
    Control(#[from] ControlError),
    /// The allocator refused its input.
    #[error("allocation at t = {t_s} s: {source}")]
    Alloc {
        /// Time, s.
        t_s: f64,
        /// Details.
        source: AllocError,
    },
    /// The allocator returned NaN (as-published Eq. 19–20) under
    /// `nan_policy = "fail"`.
    #[error(
        "allocation at t = {t_s} s: the as-published formulas gave NaN (negative radicand in Eq. 19); \
         set allocation.nan_policy = \"hold_last\" to count such periods instead"
    )]
    AllocNan {
        /// Time, s.
        t_s: f64,
    },
    /// The wrench to be applied is not finite.
    #[error("at t = {t_s} s: applied wrench component {index} is {value}")]
    NonFiniteWrench {
        /// Time, s.
        t_s: f64,
        /// X Y Z K M N index.
        index: usize,
        /// Value.
        value: f64,
    },
}

impl From<hmauv_model::dynamics::DynamicsError> for RunError {
    fn from(e: hmauv_model::dynamics::DynamicsError) -> Self {
        match e {
            hmauv_model::dynamics::DynamicsError::Singularity { t, source } => {
                RunError::Singularity { t_s: t, source }
            }
        }
    }
}

/// The controller, chosen at run time.
#[derive(Debug, Clone)]
pub enum ControllerBox {
    /// Open loop.
    None(OpenLoopSpec),
    /// PID.
    Pid(Pid),
    /// PID + feedforward.
    PidFeedforward(PidFeedforward),
    /// Sliding mode.
    SlidingMode(SlidingMode),
}

impl ControllerBox {
    fn reset(&mut self) {
        match self {
            ControllerBox::None(_) => {}
            ControllerBox::Pid(c) => c.reset(),
            ControllerBox::PidFeedforward(c) => c.reset(),
            ControllerBox::SlidingMode(c) => c.reset(),
        }
    }

    fn update(
        &mut self,
        t: f64,
        dt: f64,
        r: &hmauv_control::Reference,
        m: &Measurement,
    ) -> Result<BodyWrench, ControlError> {
        match self {
            ControllerBox::None(ol) => Ok(BodyWrench(Vector6::from_column_slice(&ol.wrench_at(t)))),
            ControllerBox::Pid(c) => c.update(t, dt, r, m),
            ControllerBox::PidFeedforward(c) => c.update(t, dt, r, m),
            ControllerBox::SlidingMode(c) => c.update(t, dt, r, m),
        }
    }
}

/// The allocator, chosen at run time.
pub enum AllocatorBox {
    /// No thrusters: τ applied directly.
    None,
    /// Any of the four allocators.
    Some(Box<dyn Allocator + Send>),
}

impl std::fmt::Debug for AllocatorBox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AllocatorBox::None => write!(f, "AllocatorBox::None"),
            AllocatorBox::Some(a) => write!(f, "AllocatorBox::Some({})", a.name()),
        }
    }
}

/// Everything a run needs, built from a [`Scenario`] (or by hand).
#[derive(Debug)]
pub struct Setup {
    /// The plant.
    pub vehicle: Vehicle,
    /// Thruster geometry and limits (None without thrusters).
    pub layout: Option<ThrusterLayout>,
    /// η_d(t).
    pub trajectory: TrajectorySpec,
    /// The controller.
    pub controller: ControllerBox,
    /// The allocator.
    pub allocator: AllocatorBox,
    /// Ideal or dynamic actuators.
    pub actuators: ActuatorChoice,
    /// NaN handling for the as-published allocator.
    pub nan_policy: NanPolicy,
    /// The current.
    pub current: CurrentSpec,
    /// Simulation settings.
    pub simulation: SimulationSpec,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Metrics window start, s.
    pub transient_s: f64,
}

/// Builds the allocator named by `choice` for `layout`.
pub fn make_allocator(
    choice: AllocatorChoice,
    layout: &ThrusterLayout,
    control_period_s: f64,
) -> Result<AllocatorBox, AllocError> {
    Ok(match choice {
        AllocatorChoice::None => AllocatorBox::None,
        AllocatorChoice::AsPublished => {
            AllocatorBox::Some(Box::new(AsPublished::new(layout.clone())?))
        }
        AllocatorChoice::PaperCorrected => {
            AllocatorBox::Some(Box::new(PaperCorrected::new(layout.clone())?))
        }
        AllocatorChoice::Exact => AllocatorBox::Some(Box::new(Exact::new(layout.clone()))),
        AllocatorChoice::Constrained => AllocatorBox::Some(Box::new(Constrained::new(
            layout.clone(),
            control_period_s,
        )?)),
    })
}

fn pid_config(
    gains: PidGains,
    law: PidLawChoice,
    derivative: DerivativeChoice,
    integral_limit: Option<[f64; 6]>,
) -> PidConfig {
    PidConfig {
        gains,
        derivative: match derivative {
            DerivativeChoice::PaperEq15 => DerivativeForm::PaperEq15,
            DerivativeChoice::Tracking => DerivativeForm::Tracking,
        },
        law: match law {
            PidLawChoice::Corrected => PidLaw::Corrected,
            PidLawChoice::AsPublishedEq16 => PidLaw::AsPublishedEq16,
        },
        anti_windup: match integral_limit {
            None => AntiWindup::None,
            Some(l) => AntiWindup::Clamp { integral_limit: l },
        },
    }
}

impl Setup {
    /// Loads the vehicle and builds every component the scenario names.
    pub fn from_scenario(sc: &Scenario) -> Result<Self, ScenarioError> {
        let comp =
            |e: &dyn std::fmt::Display| ScenarioError::Component(format!("{}: {e}", sc.file));
        let vpath = sc.vehicle_path();
        let vfile = vpath.display().to_string();
        let vehicle = Vehicle::load(&vpath).map_err(|e| ScenarioError::Component(e.to_string()))?;
        let vehicle = vehicle.with_coriolis(match sc.spec.simulation.coriolis {
            CoriolisChoice::SkewSymmetric => CoriolisModel::SkewSymmetric,
            CoriolisChoice::AsPublishedEq10 => CoriolisModel::AsPublishedEq10,
        });
        let alloc_choice = sc.spec.allocation.allocator;
        let layout = if alloc_choice == AllocatorChoice::None {
            None
        } else {
            Some(
                ThrusterLayout::from_vehicle(vehicle.params(), &vfile)
                    .map_err(|e| ScenarioError::Component(e.to_string()))?,
            )
        };
        let gains = |g: &GainsSpec| -> Result<PidGains, ScenarioError> {
            match g {
                GainsSpec::Explicit { kp, ki, kd } => {
                    let g = PidGains {
                        kp: *kp,
                        ki: *ki,
                        kd: *kd,
                    };
                    g.validate(&sc.file).map_err(|e| comp(&e))?;
                    Ok(g)
                }
                GainsSpec::File { path } => GainsFile::load(&sc.base_dir.join(path))
                    .map(|f| f.pid)
                    .map_err(|e| ScenarioError::Component(e.to_string())),
                GainsSpec::PolePlacement {
                    omega_n_rad_s,
                    zeta,
                    integral_ratio,
                } => PidGains::pole_placement(
                    &vehicle,
                    &PoleDesign::uniform(*omega_n_rad_s, *zeta, *integral_ratio),
                )
                .map_err(|e| comp(&e)),
            }
        };
        let controller = match &sc.spec.controller {
            ControllerSpec::None => ControllerBox::None(
                sc.spec
                    .open_loop
                    .clone()
                    .unwrap_or(OpenLoopSpec { schedule: vec![] }),
            ),
            ControllerSpec::Pid {
                gains: g,
                law,
                derivative,
                integral_limit,
            } => ControllerBox::Pid(
                Pid::new(pid_config(gains(g)?, *law, *derivative, *integral_limit))
                    .map_err(|e| comp(&e))?,
            ),
            ControllerSpec::PidFeedforward {
                gains: g,
                derivative,
                integral_limit,
            } => {
                let pid = Pid::new(pid_config(
                    gains(g)?,
                    PidLawChoice::Corrected,
                    *derivative,
                    *integral_limit,
                ))
                .map_err(|e| comp(&e))?;
                ControllerBox::PidFeedforward(PidFeedforward::new(pid, vehicle.clone()))
            }
            ControllerSpec::SlidingMode {
                lambda_rad_s,
                uncertainty_accel,
                boundary_layer,
            } => {
                let g = SlidingModeGains::design(
                    &vehicle,
                    *lambda_rad_s,
                    *uncertainty_accel,
                    *boundary_layer,
                );
                ControllerBox::SlidingMode(
                    SlidingMode::new(g, vehicle.clone()).map_err(|e| comp(&e))?,
                )
            }
        };
        let allocator = match &layout {
            None => AllocatorBox::None,
            Some(l) => make_allocator(alloc_choice, l, sc.spec.simulation.control_period_s)
                .map_err(|e| comp(&e))?,
        };
        let trajectory =
            sc.spec
                .trajectory
                .unwrap_or(TrajectorySpec::StationKeeping(StationKeeping {
                    pose: [0.0; 6],
                }));
        Ok(Self {
            vehicle,
            layout,
            trajectory,
            controller,
            allocator,
            actuators: sc.spec.allocation.actuators,
            nan_policy: sc.spec.allocation.nan_policy,
            current: sc.spec.current,
            simulation: sc.spec.simulation.clone(),
            duration_s: sc.spec.scenario.duration_s,
            transient_s: sc.spec.scenario.transient_s,
        })
    }
}

/// One row of the time-series log: the state at a control instant and the
/// wrench applied over the following control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow {
    /// t, s.
    pub t_s: f64,
    /// η (Euler angles; from the quaternion in quaternion mode).
    pub eta: [f64; 6],
    /// η_d.
    pub eta_d: [f64; 6],
    /// ν.
    pub nu: [f64; 6],
    /// Commanded wrench (controller output).
    pub tau_cmd: [f64; 6],
    /// Applied wrench, held over [t, t + T_c).
    pub tau_applied: [f64; 6],
    /// Actual thrusts, N (zeros without thrusters).
    pub thrust_n: [f64; 3],
    /// Actual tilts, rad.
    pub tilt_rad: [f64; 3],
}

/// What a run reports.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Tracking metrics.
    pub metrics: Metrics,
    /// Control periods in which the allocator gave NaN (held instead).
    pub alloc_nan_periods: u64,
    /// Control periods in which `constrained` hit a limit.
    pub alloc_limited_periods: u64,
    /// Mean relative wrench residual ‖τ_applied − τ_cmd‖/‖τ_cmd‖ over the
    /// control periods with τ_cmd ≠ 0.
    pub mean_wrench_residual: f64,
    /// Control periods run.
    pub control_steps: u64,
    /// Integration steps run.
    pub integration_steps: u64,
    /// Final η.
    pub final_eta: [f64; 6],
    /// Final ν.
    pub final_nu: [f64; 6],
}

/// How the integrator's state vector maps to what the controller sees, and
/// which ODE system integrates it.
trait StateRep<const N: usize> {
    /// The dynamics under a held wrench and current.
    type Sys<'a>: OdeSystem<N, Error = hmauv_model::dynamics::DynamicsError>;
    fn initial(eta: &NedPose, nu: &BodyVelocity) -> SVector<f64, N>;
    fn measure(x: &SVector<f64, N>) -> Measurement;
    fn system(
        vehicle: &Vehicle,
        tau: BodyWrench,
        current: Option<hmauv_model::CurrentSample>,
    ) -> Self::Sys<'_>;
}

struct EulerRep;
impl StateRep<12> for EulerRep {
    type Sys<'a> = EulerDynamics<'a>;
    fn initial(eta: &NedPose, nu: &BodyVelocity) -> EulerStateVector {
        EulerState { eta: *eta, nu: *nu }.to_vector()
    }
    #[inline]
    fn measure(x: &EulerStateVector) -> Measurement {
        let s = EulerState::from_vector(x);
        Measurement::from_euler(s.eta, s.nu)
    }
    #[inline]
    fn system(
        vehicle: &Vehicle,
        tau: BodyWrench,
        current: Option<hmauv_model::CurrentSample>,
    ) -> EulerDynamics<'_> {
        EulerDynamics {
            vehicle,
            tau,
            current,
        }
    }
}

struct QuatRep;
impl StateRep<13> for QuatRep {
    type Sys<'a> = QuatDynamics<'a>;
    fn initial(eta: &NedPose, nu: &BodyVelocity) -> QuatStateVector {
        QuatState::from_euler(&EulerState { eta: *eta, nu: *nu }).to_vector()
    }
    #[inline]
    fn measure(x: &QuatStateVector) -> Measurement {
        let s = QuatState::from_vector(x);
        let e = s.to_euler();
        Measurement {
            eta: e.eta,
            attitude: s.attitude,
            nu: s.nu,
        }
    }
    #[inline]
    fn system(
        vehicle: &Vehicle,
        tau: BodyWrench,
        current: Option<hmauv_model::CurrentSample>,
    ) -> QuatDynamics<'_> {
        QuatDynamics {
            vehicle,
            tau,
            current,
        }
    }
}

const STATE_NAMES: [&str; 13] = [
    "x",
    "y",
    "z",
    "phi|q_w",
    "theta|q_x",
    "psi|q_y",
    "u|q_z",
    "v",
    "w",
    "p",
    "q",
    "r",
    "-",
];

/// Runs the setup from t = 0 to its duration. `log` receives one row per
/// control period when given.
pub fn run(setup: &mut Setup, log: Option<&mut Vec<LogRow>>) -> Result<RunResult, RunError> {
    match setup.simulation.attitude {
        AttitudeMode::Euler => run_with::<12, EulerRep>(setup, log),
        AttitudeMode::Quaternion => run_with::<13, QuatRep>(setup, log),
    }
}

fn run_with<const N: usize, R: StateRep<N>>(
    setup: &mut Setup,
    mut log: Option<&mut Vec<LogRow>>,
) -> Result<RunResult, RunError> {
    let sim = setup.simulation.clone();
    let h = sim.dt_s;
    let substeps = (sim.control_period_s / h).round() as u64;
    let tc = h * substeps as f64;
    let n_control = (setup.duration_s / tc).round() as u64;
    setup.controller.reset();
    let mut actuators = setup.layout.clone().map(Actuators::new);
    let mut current = CurrentProcess::new(setup.current);
    let mut metrics = MetricsAccumulator::new(tc, setup.transient_s);

    let r0 = setup.trajectory.reference(0.0);
    let nu0 = match sim.initial {
        InitialCondition::AtRest => BodyVelocity::zeros(),
        InitialCondition::OnTrajectory => Jacobian::new(&r0.eta_d.attitude())
            .map_err(|source| RunError::Singularity { t_s: 0.0, source })?
            .body_velocity(&r0.eta_d_dot),
    };
    let mut x = R::initial(&r0.eta_d, &nu0);
    let mut last_cmd = ActuatorCommand::default();
    let mut nan_periods = 0_u64;
    let mut limited = 0_u64;
    let mut residual_sum = 0.0;
    let mut residual_n = 0_u64;
    let mut k_int = 0_u64;
    if let Some(log) = log.as_deref_mut() {
        // One row per control period: no reallocation while running.
        log.reserve(usize::try_from(n_control).unwrap_or(0));
    }

    for k in 0..n_control {
        let t = step_time(0.0, tc, k);
        let reference = setup.trajectory.reference(t);
        let meas = R::measure(&x);
        let angle = attitude_error_angle(&reference.eta_d.attitude(), &meas.attitude);
        metrics.push(t, &reference.eta_d.0.into(), &meas.eta.0.into(), angle);
        let tau_cmd = setup.controller.update(t, tc, &reference, &meas)?;

        // Allocation and actuators.
        let (tau_applied, thrust, tilt) = match (&mut setup.allocator, &mut actuators) {
            (AllocatorBox::None, _) | (_, None) => (tau_cmd, [0.0; 3], [0.0; 3]),
            (AllocatorBox::Some(alloc), Some(act)) => {
                let tilt_now = match setup.actuators {
                    ActuatorChoice::Ideal => last_cmd.tilt_rad,
                    ActuatorChoice::Dynamic => act.state().tilt_rad,
                };
                let a = alloc
                    .allocate(&tau_cmd, &tilt_now)
                    .map_err(|source| RunError::Alloc { t_s: t, source })?;
                // The commands, and the allocation they come from unless
                // the last commands are held.
                let (cmd, fresh) = if a.is_nan() {
                    match setup.nan_policy {
                        NanPolicy::Fail => return Err(RunError::AllocNan { t_s: t }),
                        NanPolicy::HoldLast => {
                            nan_periods += 1;
                            (last_cmd, None)
                        }
                    }
                } else {
                    if a.binding.iter().any(|b| b.any()) {
                        limited += 1;
                    }
                    (ActuatorCommand::from(&a), Some(&a))
                };
                last_cmd = cmd;
                match setup.actuators {
                    // Commands take effect at once, unsaturated: τ = B u(cmd).
                    // A fresh allocation has computed B u of its own
                    // components already (`produced`); held commands are
                    // turned back into components.
                    ActuatorChoice::Ideal => {
                        let tau = match fresh {
                            Some(a) => a.produced,
                            None => act.layout().matrix().wrench(&ThrustComponents::from_polar(
                                &cmd.thrust_n,
                                &cmd.tilt_rad,
                            )),
                        };
                        (tau, cmd.thrust_n, cmd.tilt_rad)
                    }
                    ActuatorChoice::Dynamic => {
                        match fresh {
                            Some(a) => act.step_allocation(a, tc),
                            None => act.step(&cmd, tc),
                        }
                        .map_err(|e| RunError::Diverged {
                            t_s: t,
                            what: e.to_string(),
                        })?;
                        (
                            act.produced_wrench(),
                            act.state().thrust_n,
                            act.state().tilt_rad,
                        )
                    }
                }
            }
        };
        for (i, v) in tau_applied.0.iter().enumerate() {
            if !v.is_finite() {
                return Err(RunError::NonFiniteWrench {
                    t_s: t,
                    index: i,
                    value: *v,
                });
            }
        }
        let cmd_norm = tau_cmd.0.norm();
        if cmd_norm > 0.0 {
            residual_sum += (tau_applied.0 - tau_cmd.0).norm() / cmd_norm;
            residual_n += 1;
        }
        if let Some(log) = log.as_deref_mut() {
            log.push(LogRow {
                t_s: t,
                eta: meas.eta.0.into(),
                eta_d: reference.eta_d.0.into(),
                nu: meas.nu.0.into(),
                tau_cmd: tau_cmd.0.into(),
                tau_applied: tau_applied.0.into(),
                thrust_n: thrust,
                tilt_rad: tilt,
            });
        }

        // Dynamics over the control period, wrench and current held.
        let cur = current.next(tc);
        for _ in 0..substeps {
            let ti = step_time(0.0, h, k_int);
            let sys = R::system(&setup.vehicle, tau_applied, cur);
            x = sim.integrator.step(&sys, ti, h, &x)?;
            k_int += 1;
            check_state(&x, step_time(0.0, h, k_int), &reference, &sim)?;
        }
    }
    // The final state is part of the metrics too.
    let t_end = step_time(0.0, tc, n_control);
    let r_end = setup.trajectory.reference(t_end);
    let m_end = R::measure(&x);
    let angle = attitude_error_angle(&r_end.eta_d.attitude(), &m_end.attitude);
    metrics.push(t_end, &r_end.eta_d.0.into(), &m_end.eta.0.into(), angle);
    Ok(RunResult {
        metrics: metrics.finish(),
        alloc_nan_periods: nan_periods,
        alloc_limited_periods: limited,
        mean_wrench_residual: if residual_n > 0 {
            residual_sum / residual_n as f64
        } else {
            0.0
        },
        control_steps: n_control,
        integration_steps: k_int,
        final_eta: m_end.eta.0.into(),
        final_nu: m_end.nu.0.into(),
    })
}

#[inline]
fn check_state<const N: usize>(
    x: &SVector<f64, N>,
    t: f64,
    reference: &hmauv_control::Reference,
    sim: &SimulationSpec,
) -> Result<(), RunError> {
    for (i, v) in x.iter().enumerate() {
        if !v.is_finite() {
            return Err(RunError::Diverged {
                t_s: t,
                what: format!("state[{i}] ({}) = {v}", STATE_NAMES[i.min(12)]),
            });
        }
    }
    for i in 0..3 {
        let e = (x[i] - reference.eta_d.0[i]).abs();
        if e > sim.max_position_error_m {
            return Err(RunError::Diverged {
                t_s: t,
                what: format!(
                    "|{} − {}_d| = {e:.3e} m exceeds simulation.max_position_error_m = {}",
                    STATE_NAMES[i], STATE_NAMES[i], sim.max_position_error_m
                ),
            });
        }
    }
    for i in (N - 6)..N {
        if x[i].abs() > sim.max_speed {
            return Err(RunError::Diverged {
                t_s: t,
                what: format!(
                    "ν[{}] = {:.3e} exceeds simulation.max_speed = {}",
                    i + 6 - N,
                    x[i],
                    sim.max_speed
                ),
            });
        }
    }
    Ok(())
}
