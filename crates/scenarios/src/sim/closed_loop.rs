//! The closed loop of the paper's Fig. 3, one control period at a time:
//! reference → controller → thrusters → integration → metrics.
//!
//! Timing (zero-order hold): at each control instant t_k = k·T_c the
//! controller sees the state and the thruster stage turns its demand into
//! commands held over the period ([`hmauv_alloc::ThrusterStage`], any
//! layout); the dynamics
//! then integrate T_c/h steps of size h under the period's current, each
//! step under the wrench of the actuator states at its start, the actuators
//! moving on with the steps (ideal actuators: the commands' wrench from
//! t_k). Time is always t₀ + k·h from an integer index.
//! Every integration step checks the state; a NaN, an infinity or a state
//! beyond the stated bounds stops the run with an error naming the time and
//! the state.
//!
//!
//! Navigation. With `navigation.mode = "estimated"` the sensors read the
//! true state after every integration step (and at t = 0), the filter
//! takes their readings, and at each control instant the controller, the
//! observer and the NMPC see the filter's estimate
//! ([`crate::sim::navigation`]); the metrics, the state checks and the
//! log's η and ν stay on the true state, and the log adds the estimate.
//! Truth mode runs the same code with the estimate taken as the truth.
//!
//! Faults and the monitor. A run's faults strike the plant's thrusters at
//! their integration steps, and a reported one reconfigures the autopilot
//! ([`crate::sim::faults`]); the loss-of-control monitor watches every
//! control period after the transient ([`crate::sim::monitor`]). Neither
//! changes a run that has no fault and whose monitor stays quiet.
//!
//! [`ClosedLoop::step`] is the only place the sequence is written: the
//! runner, the logged run, the sweeps and the benchmarks all drive it;
//! [`ClosedLoop::step_with`] (an outside agent's demand instead of the
//! controller's, for the Python environment) shares its body.

use hmauv_alloc::{
    ActuatorModel, ActuatorState, CommandLimitCounts, Demand, SurfaceStage, ThrusterStage,
};
use hmauv_control::{Measurement, Reference};
use hmauv_model::step_time;
use hmauv_model::{
    AttitudeQuat, BodyVelocity, BodyWrench, CurrentSample, Jacobian, NedPose, OdeSystem, Vehicle,
    current_in_body,
};
use nalgebra::SVector;

use crate::config::{InitialCondition, ObserverInput, SimulationSpec};
use crate::current::CurrentProcess;
use crate::sim::autopilot::{ControllerBox, Observer, PeriodInput};
use crate::sim::faults::FaultSchedule;
use crate::sim::metrics::{MetricsAccumulator, angle_between, attitude_error_angle};
use crate::sim::monitor::{Monitor, PeriodWatch, remedy, tilt_error_cos};
use crate::sim::navigation::{NavigationSetup, Navigator, truth_of};
use crate::sim::record::{ContinuousAngles, LogRow, RunError, RunResult, SolveTimes, SolverStats};
use crate::sim::schedule::Schedule;
use crate::sim::setup::Setup;
use crate::sim::state_rep::{EulerRep, QuatRep, StateRep};
use crate::sim::torpedo_metrics::TorpedoAccumulator;
use crate::trajectory::{Entry, Trajectory};

/// The closed loop with the Euler-angle state.
pub type EulerLoop<'a> = ClosedLoop<'a, 12, EulerRep>;
/// The closed loop with the quaternion state.
pub type QuatLoop<'a> = ClosedLoop<'a, 13, QuatRep>;

/// Where the controller's demand goes.
#[derive(Debug, Clone)]
enum Stage {
    /// No thrusters: the demanded wrench is applied as it is (held here).
    Direct(BodyWrench),
    /// The thruster stage (any layout).
    Thrusters(Box<ThrusterStage>),
    /// Fins and propellers: their wrench follows the flow, so it is taken
    /// at every integration step from the state at its start.
    Surfaces(Box<SurfaceStage>),
}

/// Counts of one run that the result reports.
#[derive(Debug, Clone, Copy, Default)]
struct Tally {
    residual_sum: f64,
    residual_n: u64,
}

/// One run in progress: the state, the controller's and the thrusters'
/// memory, the current process and the metrics, over a borrowed set-up.
#[derive(Debug, Clone)]
pub struct ClosedLoop<'a, const N: usize, R: StateRep<N>> {
    vehicle: &'a Vehicle,
    trajectory: Entry<'a>,
    simulation: &'a SimulationSpec,
    controller: ControllerBox,
    observer: Option<Observer>,
    /// The mean wrench the thrusters delivered over the last period, as the
    /// observer's input says (the autopilot's prediction, or the plant's
    /// thrust feedback): what the observer is told at the next control
    /// instant.
    delivered: BodyWrench,
    stage: Stage,
    current: CurrentProcess,
    /// The current of the period under way (`None` in still water), for
    /// the flow the fins and propellers see.
    current_now: Option<CurrentSample>,
    metrics: MetricsAccumulator,
    /// The logged angles, continuous in time in every attitude state.
    angles: ContinuousAngles,
    /// Integration step h, s.
    h_s: f64,
    /// Control period T_c = h · substeps, s.
    period_s: f64,
    substeps: u64,
    control_steps: u64,
    /// Control periods done.
    k: u64,
    /// Integration steps done.
    k_int: u64,
    x: SVector<f64, N>,
    tally: Tally,
    /// The navigation of an estimated-state run, and its sensors and
    /// filter in progress (`None`: the autopilot sees the truth).
    navigation: Option<&'a NavigationSetup>,
    nav: Option<Box<Navigator>>,
    /// The run's faults, when they strike and are reported, and what each
    /// did.
    faults: FaultSchedule<'a>,
    /// The step of the next fault event (`u64::MAX`: none left), read at
    /// every integration step.
    next_fault_step: u64,
    /// The loss-of-control monitor (`None`: disabled).
    monitor: Option<Box<Monitor>>,
    /// The metrics of a vehicle steered by fins (`None`: thrusters).
    torpedo: Option<Box<TorpedoAccumulator>>,
    _rep: std::marker::PhantomData<R>,
}

impl<'a, const N: usize, R: StateRep<N>> ClosedLoop<'a, N, R> {
    /// The loop at t = 0: the vehicle at η_d(0), at rest or moving with the
    /// trajectory (`simulation.initial`); the controller and thrusters as
    /// built. The attitude state is the type's (`EulerLoop`, `QuatLoop`);
    /// [`crate::run`] picks it from `simulation.attitude`.
    pub fn new(setup: &'a Setup) -> Result<Self, RunError> {
        let sim = setup.simulation();
        let Schedule {
            step_s: h_s,
            substeps,
            period_s,
            periods: control_steps,
        } = Schedule::new(sim, setup.duration_s());
        let (mut controller, allocator, mut observer) = setup.autopilot().clone().into_parts();
        controller.reset();
        if let Some(o) = &mut observer {
            o.reset();
        }
        let plant = setup.plant();
        // `Setup` guarantees that both or neither are there.
        debug_assert_eq!(allocator.is_some(), plant.layout().is_some());
        let predict = observer
            .as_ref()
            .is_some_and(|o| o.input() == ObserverInput::Model);
        let stage = match (allocator, plant.layout()) {
            (Some(a), Some(layout)) => {
                let th = ThrusterStage::new(
                    a,
                    layout.clone(),
                    plant.actuators(),
                    setup.autopilot().nan_policy(),
                )
                .ok_or(RunError::LayoutMismatch)?
                .checking_commands(period_s);
                Stage::Thrusters(Box::new(if predict { th.with_prediction() } else { th }))
            }
            _ => match plant.surfaces() {
                Some(s) => Stage::Surfaces(Box::new(SurfaceStage::new(s.clone()))),
                None => Stage::Direct(BodyWrench::zeros()),
            },
        };
        let trajectory = Entry::new(setup.trajectory(), sim.entry_s);
        let r0 = trajectory.reference(0.0);
        let nu0 = match sim.initial {
            InitialCondition::AtRest => BodyVelocity::zeros(),
            InitialCondition::OnTrajectory => Jacobian::new(&r0.eta_d.attitude())
                .map_err(|source| RunError::Singularity { t_s: 0.0, source })?
                .body_velocity(&r0.eta_d_dot),
        };
        let faults = FaultSchedule::new(setup.faults(), h_s);
        let names = plant.layout().map_or_else(Vec::new, |l| {
            l.thrusters().iter().map(|t| t.name().to_owned()).collect()
        });
        // The monitor judges a vehicle that holds its whole pose; a vehicle
        // steered by fins holds only what its layout controls (its
        // metrics say which), so it is not watched.
        let monitor = Monitor::new(
            setup.monitor(),
            setup.transient_s(),
            period_s,
            control_steps,
            names,
        )
        .filter(|_| plant.surfaces().is_none());
        let torpedo = plant.surfaces().map(|s| {
            let legs = match &controller {
                ControllerBox::Torpedo(c) => c.ilos().map(|g| g.legs().clone()),
                _ => None,
            };
            Box::new(TorpedoAccumulator::new(
                s,
                legs,
                setup.transient_s(),
                period_s,
            ))
        });
        let mut cl = Self {
            vehicle: plant.vehicle(),
            trajectory,
            simulation: sim,
            controller,
            observer,
            delivered: BodyWrench::zeros(),
            stage,
            current: CurrentProcess::new(*plant.current()),
            current_now: None,
            metrics: MetricsAccumulator::new(period_s, setup.transient_s()),
            angles: ContinuousAngles::new(&r0.eta_d),
            h_s,
            period_s,
            substeps,
            control_steps,
            k: 0,
            k_int: 0,
            x: R::initial(&r0.eta_d, &nu0),
            tally: Tally::default(),
            navigation: setup.navigation(),
            nav: None,
            next_fault_step: faults.next_step(),
            faults,
            monitor: monitor.map(Box::new),
            torpedo,
            _rep: std::marker::PhantomData,
        };
        cl.start_navigation()?;
        Ok(cl)
    }

    /// (Re)starts the sensors and the filter on the present state
    /// (estimated-state runs only). The acceleration the IMU reads at this
    /// first instant is that of the wrench applied now without the current
    /// (the period's current is drawn when the period starts); the filter
    /// uses it only in its first propagation.
    fn start_navigation(&mut self) -> Result<(), RunError> {
        let Some(nav) = self.navigation else {
            return Ok(());
        };
        let t = step_time(0.0, self.h_s, self.k_int);
        let sys = R::system(self.vehicle, self.wrench_now(), None);
        let truth = truth_of(
            &R::measure(&self.x),
            &nu_dot::<N, R>(&sys, t, &self.x),
            Some(nav.spec().seabed_depth_m - self.x[2]),
        );
        let n = Navigator::start(nav, self.h_s, &truth)
            .map_err(|source| RunError::Navigation { source })?;
        self.nav = Some(Box::new(n));
        Ok(())
    }

    /// Control periods in the run (duration / T_c, rounded).
    pub fn control_steps(&self) -> u64 {
        self.control_steps
    }

    /// Whether every control period of the run is done.
    pub fn is_done(&self) -> bool {
        self.k >= self.control_steps
    }

    /// The time of the next control instant, s.
    pub fn time_s(&self) -> f64 {
        step_time(0.0, self.period_s, self.k)
    }

    /// One control period (module docs): returns the state at its start,
    /// the reference, the demand, and the wrench and actuator state at its
    /// start.
    // Always inlined: the runner's loop then writes the row in place (a
    // call would copy it out through memcpy every period).
    #[inline(always)]
    pub fn step(&mut self) -> Result<LogRow, RunError> {
        self.period(|cl, t, reference, meas| {
            // The thrusters' state at the period's start, for a controller
            // that plans them (the NMPC's rate limits start from it).
            let thrusters_now = cl.actuators_now();
            let disturbance = cl.observe(t, meas)?;
            Ok(cl.controller.update(&PeriodInput {
                t_s: t,
                dt_s: cl.period_s,
                reference,
                preview: &cl.trajectory,
                measured: meas,
                thrusters: &thrusters_now,
                disturbance: disturbance.as_ref(),
            })?)
        })
    }

    /// The disturbance observer's estimate now, from the state measured now
    /// and the wrench delivered over the period that ended (`None` without
    /// an observer).
    #[inline]
    fn observe(&mut self, t_s: f64, meas: &Measurement) -> Result<Option<BodyWrench>, RunError> {
        let Some(o) = &mut self.observer else {
            return Ok(None);
        };
        o.update(self.period_s, meas, &self.delivered)
            .map(Some)
            .map_err(|source| RunError::Observer { t_s, source })
    }

    /// One control period as [`ClosedLoop::step`], with `demand` (from an
    /// outside agent: a wrench to allocate, or thruster commands) in place
    /// of the controller's; the controller is not updated. The same
    /// sequence otherwise: reference, metrics, thrusters, integration with
    /// the state checks.
    /// Thruster commands list every thruster (a list of another length is
    /// refused with the time).
    #[inline]
    pub fn step_with(&mut self, demand: &Demand) -> Result<LogRow, RunError> {
        self.period(|_, _, _, _| Ok(*demand))
    }

    /// Replaces the state (η, ν) at the present time, e.g. a randomised
    /// initial condition before the first step (an Euler η is converted to
    /// the quaternion state as [`ClosedLoop::new`] does); an estimated-state
    /// run restarts its sensors and filter on it.
    pub fn set_state(&mut self, eta: &NedPose, nu: &BodyVelocity) -> Result<(), RunError> {
        self.x = R::initial(eta, nu);
        self.angles = ContinuousAngles::new(eta);
        self.start_navigation()
    }

    /// The true state now (η, ν).
    pub fn measurement(&self) -> Measurement {
        R::measure(&self.x)
    }

    /// What the autopilot sees now: the filter's estimate in an
    /// estimated-state run, the true state otherwise.
    pub fn autopilot_view(&self) -> Measurement {
        match &self.nav {
            Some(n) => n.estimate(),
            None => R::measure(&self.x),
        }
    }

    /// The disturbance observer's latest estimate d̂ (body frame, N and
    /// N·m), or `None` without an observer.
    pub fn disturbance_estimate(&self) -> Option<BodyWrench> {
        self.observer.as_ref().map(|o| o.observer().estimate())
    }

    /// The fins' angles and the propellers' revolutions now (`None`: the
    /// vehicle has no control surfaces).
    pub fn surface_state(&self) -> Option<hmauv_alloc::SurfaceState> {
        match &self.stage {
            Stage::Surfaces(s) => Some(*s.state()),
            _ => None,
        }
    }

    /// The thrusters' state now (three zeros without thrusters).
    pub fn actuator_state(&self) -> ActuatorState {
        self.applied().1
    }

    /// The body of [`ClosedLoop::step`] and [`ClosedLoop::step_with`]:
    /// `demand` gives the period's demand from the time, the reference and
    /// the measurement.
    #[inline(always)]
    fn period(
        &mut self,
        demand: impl FnOnce(&mut Self, f64, &Reference, &Measurement) -> Result<Demand, RunError>,
    ) -> Result<LogRow, RunError> {
        let t = self.time_s();
        // The period's current, drawn first: the fins' flow of the log row
        // and of the command is the period's (the draws are the same ones
        // in the same order whatever the stage).
        self.current_now = self.current.next(self.period_s);
        let reference = self.trajectory.reference(t);
        let truth = R::measure(&self.x);
        let meas = match &self.nav {
            Some(n) => n.estimate(),
            None => truth,
        };
        // The desired attitude once, for the metrics and the monitor.
        let q_d = AttitudeQuat::from_euler(&reference.eta_d.attitude());
        let angle = angle_between(&q_d, truth.attitude());
        self.metrics.push(t, &reference, truth.eta(), angle);
        if self.torpedo.is_some() {
            self.push_torpedo(t, &reference, truth.eta());
        }
        let demand = demand(self, t, &reference, &meas)?;
        let held_before = self.nan_periods();
        let watching = self.monitor.as_ref().is_some_and(|m| m.watching(t));
        let tau_cmd = self.command(&demand, t)?;
        let allocation_held = self.nan_periods() > held_before;
        let (tau_now, actuators) = self.applied();
        let (tau_mean, predicted_mean) = self.integrate(&reference)?;
        if watching {
            let watch = PeriodWatch {
                t_s: t,
                tilt_error_cos: tilt_error_cos(&q_d, truth.attitude()),
                position_error_sq_m2: (reference.eta_d.0.fixed_rows::<3>(0)
                    - truth.eta().0.fixed_rows::<3>(0))
                .norm_squared(),
                limited: match &self.stage {
                    Stage::Thrusters(th) => th.period_limited(),
                    Stage::Direct(_) | Stage::Surfaces(_) => false,
                },
                servo_lag: match &self.stage {
                    Stage::Thrusters(th) => th.servo_lag(),
                    Stage::Direct(_) | Stage::Surfaces(_) => None,
                },
            };
            if let Some(m) = &mut self.monitor {
                m.watch(&watch);
            }
        }
        self.delivered = predicted_mean.unwrap_or(tau_mean);
        self.tally_residual(&tau_cmd, &tau_mean);
        self.k += 1;
        let eta = self.angles.follow(truth.eta());
        let estimate = self.nav.as_mut().map(|n| n.record(&truth, &meas, &eta));
        Ok(LogRow {
            t_s: t,
            eta,
            estimate,
            eta_d: reference.eta_d,
            nu: *truth.nu(),
            tau_cmd,
            tau_applied: tau_now,
            actuators,
            allocation_held,
        })
    }

    /// One control instant of a finned vehicle's metrics (out of line: the
    /// thruster vehicles' period keeps its size).
    #[inline(never)]
    fn push_torpedo(&mut self, t_s: f64, reference: &Reference, eta: &NedPose) {
        if let (Some(acc), Stage::Surfaces(s)) = (&mut self.torpedo, &self.stage) {
            acc.push(t_s, reference, eta, s.state().angle_rad.as_slice());
        }
    }

    /// The fault events due at the present integration step
    /// ([`FaultSchedule::fire`]).
    #[cold]
    fn fire_faults(&mut self) -> Result<(), RunError> {
        let t_s = step_time(0.0, self.h_s, self.k_int);
        let stage = match &mut self.stage {
            Stage::Thrusters(th) => Some(th.as_mut()),
            Stage::Direct(_) | Stage::Surfaces(_) => None,
        };
        self.next_fault_step = self
            .faults
            .fire(self.k_int, t_s, stage, &mut self.controller)?;
        Ok(())
    }

    /// The periods so far whose allocation was NaN and held the last
    /// command (0 without thrusters).
    fn nan_periods(&self) -> u64 {
        match &self.stage {
            Stage::Direct(_) | Stage::Surfaces(_) => 0,
            Stage::Thrusters(th) => th.nan_periods(),
        }
    }

    /// Hands the period's demand to the thrusters; returns the wrench asked
    /// for.
    #[inline]
    fn command(&mut self, demand: &Demand, t_s: f64) -> Result<BodyWrench, RunError> {
        match (&mut self.stage, demand) {
            (Stage::Direct(held), Demand::Wrench(tau)) => {
                *held = *tau;
                Ok(*tau)
            }
            (Stage::Direct(_), Demand::Commands(_) | Demand::Surfaces(_)) => {
                Err(RunError::NoThrusters { t_s })
            }
            (Stage::Surfaces(s), Demand::Surfaces(cmd)) => {
                command_surfaces::<N, R>(s, cmd, &self.x, self.current_now.as_ref(), t_s)
            }
            (Stage::Surfaces(_), _) => Err(RunError::SurfacesNeedCommands { t_s }),
            (Stage::Thrusters(th), demand) => th
                .command(demand)
                .map_err(|source| RunError::Thrusters { t_s, source }),
        }
    }

    /// The wrench applied now (of the fins and propellers: at the flow of
    /// the state now and the period's current).
    #[inline(always)]
    fn wrench_now(&self) -> BodyWrench {
        match &self.stage {
            Stage::Direct(tau) => *tau,
            Stage::Thrusters(th) => th.wrench(),
            Stage::Surfaces(s) => surfaces_wrench::<N, R>(s, &self.x, self.current_now.as_ref()),
        }
    }

    /// The wrench applied now and the thrusters' state (without
    /// thrusters three zeros, the log's columns as they always were).
    #[inline]
    fn applied(&self) -> (BodyWrench, ActuatorState) {
        (self.wrench_now(), self.actuators_now())
    }

    /// The actuators' state now: the thrusters', three zeros without
    /// thrusters, or the fins' and propellers' log columns.
    #[inline(always)]
    fn actuators_now(&self) -> ActuatorState {
        match &self.stage {
            Stage::Direct(_) => ActuatorState::zeros(3).expect("three fit"),
            Stage::Thrusters(th) => th.state(),
            Stage::Surfaces(s) => surfaces_state::<N, R>(s, &self.x, self.current_now.as_ref()),
        }
    }

    /// Adds ‖τ̄_applied − τ_cmd‖/‖τ_cmd‖ to the mean (τ_cmd ≠ 0 only).
    #[inline]
    fn tally_residual(&mut self, tau_cmd: &BodyWrench, tau_applied: &BodyWrench) {
        let cmd_norm = tau_cmd.0.norm();
        if cmd_norm > 0.0 {
            self.tally.residual_sum += (tau_applied.0 - tau_cmd.0).norm() / cmd_norm;
            self.tally.residual_n += 1;
        }
    }

    /// The dynamics over the control period with the period's current: each
    /// integration step sees the thrusters' wrench at its start, then the
    /// actuators move on by the step. Returns the period's mean applied
    /// wrench (the held wrench itself when it cannot change within the
    /// period: no thrusters, or ideal actuators) and, when the stage
    /// predicts, the mean of the autopilot's predicted wrench taken at the
    /// same instants.
    #[inline]
    fn integrate(
        &mut self,
        reference: &Reference,
    ) -> Result<(BodyWrench, Option<BodyWrench>), RunError> {
        let cur = self.current_now;
        let h = self.h_s;
        let (held, predicted_held) = match &self.stage {
            Stage::Direct(tau) => (Some(*tau), None),
            Stage::Thrusters(th) if th.model() == ActuatorModel::Ideal => {
                (Some(th.wrench()), th.predicted_wrench())
            }
            Stage::Thrusters(_) | Stage::Surfaces(_) => (None, None),
        };
        let mut sum = BodyWrench::zeros();
        let mut predicted_sum = BodyWrench::zeros();
        for _ in 0..self.substeps {
            if self.k_int >= self.next_fault_step {
                self.fire_faults()?;
            }
            let ti = step_time(0.0, h, self.k_int);
            let tau = self.wrench_now();
            check_wrench(&tau, ti)?;
            sum.0 += tau.0;
            if let Stage::Thrusters(th) = &self.stage
                && let Some(p) = th.predicted_wrench()
            {
                predicted_sum.0 += p.0;
            }
            let sys = R::system(self.vehicle, tau, cur);
            self.x = self.simulation.integrator.step(&sys, ti, h, &self.x)?;
            match &mut self.stage {
                Stage::Thrusters(th) => th
                    .advance(h)
                    .map_err(|source| RunError::Thrusters { t_s: ti, source })?,
                Stage::Surfaces(s) => s.advance(h),
                Stage::Direct(_) => {}
            }
            self.k_int += 1;
            let t_next = step_time(0.0, h, self.k_int);
            self.check_state(t_next, reference)?;
            if let (Some(nav), Some(spec)) = (&mut self.nav, self.navigation) {
                let x = &self.x;
                let seabed_m = spec.spec().seabed_depth_m;
                nav.sense(self.k_int, || {
                    truth_of(
                        &R::measure(x),
                        &nu_dot::<N, R>(&sys, t_next, x),
                        Some(seabed_m - x[2]),
                    )
                });
            }
        }
        let mean = |s: BodyWrench| BodyWrench(s.0 / self.substeps as f64);
        let predicted = match &self.stage {
            Stage::Thrusters(th) if th.predicted_wrench().is_some() => {
                Some(predicted_held.unwrap_or(mean(predicted_sum)))
            }
            _ => None,
        };
        Ok((held.unwrap_or(mean(sum)), predicted))
    }

    /// Finite, within `max_position_error_m` of the reference and within
    /// `max_speed`.
    #[inline]
    fn check_state(&self, t: f64, reference: &Reference) -> Result<(), RunError> {
        let (x, sim) = (&self.x, self.simulation);
        for (i, v) in x.iter().enumerate() {
            if !v.is_finite() {
                return Err(RunError::Diverged {
                    t_s: t,
                    what: format!("state[{i}] ({}) = {v}", R::state_name(i)),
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
                        R::state_name(i),
                        R::state_name(i),
                        sim.max_position_error_m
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

    /// Ends the run: the final state joins the metrics.
    pub fn finish(mut self) -> RunResult {
        let t_end = self.time_s();
        let r_end = self.trajectory.reference(t_end);
        let m_end = R::measure(&self.x);
        let angle = attitude_error_angle(&r_end.eta_d.attitude(), m_end.attitude());
        self.metrics.push(t_end, &r_end, m_end.eta(), angle);
        self.push_torpedo(t_end, &r_end, m_end.eta());
        let (nan, limited, actuator_limited, beyond) = match &self.stage {
            Stage::Direct(_) | Stage::Surfaces(_) => (0, 0, 0, CommandLimitCounts::default()),
            Stage::Thrusters(th) => (
                th.nan_periods(),
                th.limited_periods(),
                th.actuator_limited_periods(),
                th.command_limit_counts().unwrap_or_default(),
            ),
        };
        let t = self.tally;
        let allocator = match &self.stage {
            Stage::Thrusters(th) => Some(th.allocator_name()),
            Stage::Direct(_) | Stage::Surfaces(_) => None,
        };
        let loss_of_control = self
            .monitor
            .as_mut()
            .and_then(|m| m.take_event())
            .map(|mut e| {
                e.remedy = remedy(&e, allocator, self.faults.records());
                e
            });
        let (solver, solve_time) = match self.controller.solve_log() {
            Some(log) => (
                Some(SolverStats::from_log(log)),
                Some(SolveTimes::from_log(log)),
            ),
            None => (None, None),
        };
        RunResult {
            torpedo: self.torpedo.map(|a| {
                a.finish(match &self.stage {
                    Stage::Surfaces(s) => s.commands_beyond_limits(),
                    _ => 0,
                })
            }),
            solver,
            solve_time,
            metrics: self.metrics.finish(),
            alloc_nan_periods: nan,
            alloc_limited_periods: limited,
            actuator_limited_periods: actuator_limited,
            commands_beyond_limits: beyond,
            mean_wrench_residual: if t.residual_n > 0 {
                t.residual_sum / t.residual_n as f64
            } else {
                0.0
            },
            control_steps: self.k,
            integration_steps: self.k_int,
            navigation: self.nav.as_ref().map(|n| n.stats()),
            faults: self.faults.into_records(),
            loss_of_control,
            monitor: self.monitor.as_ref().map(|m| m.peaks()),
            final_eta: self.angles.follow(m_end.eta()),
            final_nu: *m_end.nu(),
        }
    }
}

/// ν̇ of the dynamics `sys` at (t, x): the last six components of ẋ (NaN
/// where the dynamics refuse the state, which the state checks have
/// already stopped).
#[inline]
fn nu_dot<const N: usize, R: StateRep<N>>(
    sys: &R::Sys<'_>,
    t_s: f64,
    x: &SVector<f64, N>,
) -> [f64; 6] {
    match sys.derivative(t_s, x) {
        Ok(d) => std::array::from_fn(|i| d[N - 6 + i]),
        Err(_) => [f64::NAN; 6],
    }
}

/// The fins' and propellers' parts of the loop, each out of line: the
/// thruster vehicles' hot path keeps its size (and its inlining).
///
/// The wrench of the fins and propellers at the flow of `x` in `current`.
#[inline(never)]
fn surfaces_wrench<const N: usize, R: StateRep<N>>(
    s: &SurfaceStage,
    x: &SVector<f64, N>,
    current: Option<&CurrentSample>,
) -> BodyWrench {
    let (nu, nu_r) = flow_of::<N, R>(x, current);
    s.wrench(&nu, &nu_r)
}

/// The fins' and propellers' log columns at the flow of `x`.
#[inline(never)]
fn surfaces_state<const N: usize, R: StateRep<N>>(
    s: &SurfaceStage,
    x: &SVector<f64, N>,
    current: Option<&CurrentSample>,
) -> ActuatorState {
    let (nu, nu_r) = flow_of::<N, R>(x, current);
    s.log_state(&nu, &nu_r)
}

/// Takes the period's fin and propeller command; returns the wrench it
/// asks for at the flow of `x` (the commanded angles and rpm).
#[inline(never)]
fn command_surfaces<const N: usize, R: StateRep<N>>(
    s: &mut SurfaceStage,
    cmd: &hmauv_alloc::SurfaceCommand,
    x: &SVector<f64, N>,
    current: Option<&CurrentSample>,
    t_s: f64,
) -> Result<BodyWrench, RunError> {
    s.command(cmd)
        .map_err(|source| RunError::Surfaces { t_s, source })?;
    let (nu, nu_r) = flow_of::<N, R>(x, current);
    Ok(s.wrench_of(s.command_held(), &nu, &nu_r))
}

/// ν and ν_r = ν − ν_c of the state `x` in the current `current`
/// ([`current_in_body`]).
#[inline]
fn flow_of<const N: usize, R: StateRep<N>>(
    x: &SVector<f64, N>,
    current: Option<&CurrentSample>,
) -> (nalgebra::Vector6<f64>, nalgebra::Vector6<f64>) {
    let m = R::measure(x);
    let nu = m.nu().0;
    match current {
        None => (nu, nu),
        Some(_) => {
            let r = m.attitude().rotation_ned_from_body();
            (nu, nu - current_in_body(&nu, &r, current).0)
        }
    }
}

/// Every component of the applied wrench is finite.
#[inline]
fn check_wrench(tau: &BodyWrench, t_s: f64) -> Result<(), RunError> {
    for (i, v) in tau.0.iter().enumerate() {
        if !v.is_finite() {
            return Err(RunError::NonFiniteWrench {
                t_s,
                index: i,
                value: *v,
            });
        }
    }
    Ok(())
}
