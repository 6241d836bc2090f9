//! The thruster stage of the closed loop (paper Fig. 3, "allocation" and
//! "actuators") for any layout: a demand in, the wrench the thrusters apply
//! out.
//!
//! A [`ThrusterStage`] owns everything between the controller and the
//! dynamics:
//!
//! * the **allocator** ([`crate::Allocator`], designed on the
//!   nominal layout; it may differ from the plant's, which is what
//!   robustness studies perturb),
//! * the **actuators** ([`Actuators`], the plant's thrusters: lag,
//!   servo rate limit, saturation) or, with [`ActuatorModel::Ideal`], none,
//! * the **NaN policy** for the as-published Eq. 19–20 and the held
//!   command it falls back on,
//! * the counts of NaN, limit-bound and actuator-limited periods, and,
//!   with [`ThrusterStage::checking_commands`], of the commands beyond
//!   the autopilot's own limits ([`crate::count_beyond`]: the commands,
//!   before the actuators clip them),
//! * with [`ThrusterStage::with_prediction`], the **autopilot's own
//!   prediction** of the wrench its commands deliver: the same commands
//!   driving actuators of the allocator's nominal layout (its limits, time
//!   constants and servo rates, not the plant's), for a disturbance
//!   observer on a vehicle without thrust sensing,
//! * the **faults** struck ([`ThrusterStage::strike`]: the plant's
//!   thrusters act on the commands as their faults say,
//!   [`crate::FaultSet`]) and those the autopilot was told of
//!   ([`ThrusterStage::report`]: the allocator is rebuilt on the layout
//!   without them, and the prediction knows them).
//!
//! A demand is either a body wrench ([`Demand::Wrench`], allocated
//! here) or thrust and tilt commands ([`Demand::Commands`], for a
//! controller that plans the thrusters itself and skips allocation).
//!
//! Timing (zero-order hold of the commands over one control period T_c):
//! [`ThrusterStage::command`] turns the period's demand into commands
//! and holds them; the integrator then alternates
//! [`ThrusterStage::wrench`] — the wrench τ = B u(states) the thrusters
//! produce at the start of each integration step, held over that step —
//! and [`ThrusterStage::advance`], which moves the actuators on by the
//! step under the held commands (exactly, for a constant command: see
//! [`crate::Actuators`]). So the plant sees the actuators as they
//! are, step by step, neither a period early nor late. Ideal actuators
//! apply τ = B u(commands) from the moment of the command. The wrench is
//! always computed from the actuators' states (or the commands, when
//! ideal), never copied from the demand.

use hmauv_model::BodyWrench;
use hmauv_model::PerThruster;

use super::actuators::{ActuatorError, ActuatorState, Actuators, Command, TiltDirections};
use super::command_check::{CommandLimitCounts, count_beyond};
use super::faults::{Fault, FaultError, FaultKind, FaultSet};
use crate::allocate::{AllocError, Allocation, BoxedAllocator, components_of, wrench_of};
use crate::layout::Layout;

/// What the controller asks of the thrusters for one control period (an
/// outside agent, such as the Gymnasium environments, gives the closed
/// loop the same).
// Built once per control period on the stack; boxing the commands would
// allocate every period, which the closed loop's step must not.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Demand {
    /// A body wrench [X Y Z K M N], N and N·m, to be allocated.
    Wrench(BodyWrench),
    /// Thrust and tilt commands, applied without allocation.
    Commands(Command),
    /// Fin angles and propeller revolutions, for a vehicle with control
    /// surfaces ([`crate::SurfaceStage`]); a thruster stage refuses it.
    Surfaces(crate::SurfaceCommand),
}

/// The thruster stage (module docs).
#[derive(Debug, Clone)]
pub struct ThrusterStage {
    allocator: BoxedAllocator,
    actuators: Actuators,
    model: ActuatorModel,
    nan_policy: NanPolicy,
    /// The commands held over the current period (under
    /// [`NanPolicy::HoldLast`] the last finite ones; the servos' angle for
    /// the allocator when ideal).
    held: Command,
    /// The directions of `held` when it is a fresh allocation: the
    /// actuators reuse them where a servo lands on its tilt.
    held_directions: TiltDirections,
    /// The last allocation, written in place every period.
    allocation: Allocation,
    /// The wrench the thrusters produce now.
    wrench: BodyWrench,
    nan_periods: u64,
    limited_periods: u64,
    /// Periods done in which the actuators themselves limited a step.
    actuator_limited_periods: u64,
    /// Whether they did so in the period under way.
    period_saturated: bool,
    /// Whether the period under way's allocation had a binding limit.
    allocation_limited: bool,
    b6: Option<nalgebra::Matrix6<f64>>,
    /// The control period the commands are checked for, and the counts of
    /// commands beyond the nominal limits ([`ThrusterStage::checking_commands`]).
    check: Option<(f64, CommandLimitCounts)>,
    /// The autopilot's prediction ([`ThrusterStage::with_prediction`]).
    prediction: Option<Box<Prediction>>,
    /// The faults struck and reported (`None`: none struck, and the
    /// commands drive the thrusters as they are).
    faults: Option<Box<Faults>>,
}

/// The faults of a stage: what the plant's thrusters do, what the
/// autopilot knows, and the commands each acts on.
#[derive(Debug, Clone)]
struct Faults {
    /// The plant's thrusters' faults.
    plant: FaultSet,
    /// The faults the autopilot was told of.
    known: FaultSet,
    /// Whether it was told of any.
    any_known: bool,
    /// The commands the plant's thrusters act on: `plant` applied to the
    /// held ones.
    delivered: Command,
    /// The commands the prediction acts on: `known` applied to the held
    /// ones.
    predicted: Command,
    /// The plant's layout before any fault.
    plant_nominal: Layout,
    /// The allocator's layout before any fault.
    allocator_nominal: Layout,
}

/// The wrench the held commands deliver by the autopilot's own model: the
/// nominal layout's actuators (dynamic), or B u(commands) on it (ideal).
#[derive(Debug, Clone)]
struct Prediction {
    actuators: Actuators,
    b6: Option<nalgebra::Matrix6<f64>>,
    wrench: BodyWrench,
}

impl ThrusterStage {
    /// The stage with `allocator` driving the plant's thrusters `plant` (at
    /// rest). `None` if the allocator's layout and the plant's have
    /// different numbers of thrusters.
    pub fn new(
        allocator: BoxedAllocator,
        plant: Layout,
        model: ActuatorModel,
        nan_policy: NanPolicy,
    ) -> Option<Self> {
        let n = plant.len();
        if allocator.layout().len() != n || allocator.layout().components() != plant.components() {
            return None;
        }
        let actuators = Actuators::new(plant);
        Some(Self {
            allocation: Allocation::zeros(allocator.layout()),
            allocator,
            wrench: actuators.produced_wrench(),
            b6: actuators.layout().b6(),
            held: Command::zeros(n)?,
            held_directions: TiltDirections::none(n),
            actuators,
            model,
            nan_policy,
            nan_periods: 0,
            limited_periods: 0,
            actuator_limited_periods: 0,
            period_saturated: false,
            allocation_limited: false,
            check: None,
            prediction: None,
            faults: None,
        })
    }

    /// The plant's thrusters suffer `fault` from now on ([`crate::FaultSet`]):
    /// they act on the commands as it says (a slowed servo moves slower).
    /// The autopilot does not know of it until [`ThrusterStage::report`].
    pub fn strike(&mut self, fault: &Fault) -> Result<(), FaultError> {
        let state = self.state();
        let n = self.layout().len();
        let plant_layout = self.actuators.layout().clone();
        let f = self.faults.get_or_insert_with(|| {
            Box::new(Faults {
                plant: FaultSet::none(n),
                known: FaultSet::none(n),
                any_known: false,
                delivered: self.held,
                predicted: self.held,
                plant_nominal: plant_layout,
                allocator_nominal: self.allocator.layout().clone(),
            })
        });
        f.plant.strike(fault, &f.plant_nominal, &state)?;
        if matches!(fault.kind, FaultKind::ServoSlowed { .. }) {
            self.actuators
                .set_dynamics(f.plant.plant_layout(&f.plant_nominal));
        }
        self.take_held(false);
        Ok(())
    }

    /// The autopilot is told of the fault struck on thruster
    /// `thruster` ([`ThrusterStage::strike`] first): the allocator is
    /// rebuilt on the layout without it ([`crate::FaultSet::allocator_layout`];
    /// a stuck thrust's wrench is taken off each demand, a degraded
    /// thruster's command divided by its efficiency), and the prediction
    /// knows it. Returns the rebuilt allocator's layout (what it can still
    /// produce: [`Layout::working_actuation`]).
    pub fn report(&mut self, thruster: usize) -> Result<Layout, ThrusterError> {
        let Some(f) = self.faults.as_mut() else {
            return Err(ThrusterError::NotStruck { thruster });
        };
        if thruster >= f.plant_nominal.len() {
            return Err(ThrusterError::NotStruck { thruster });
        }
        f.known.adopt(&f.plant, thruster);
        f.any_known = true;
        let layout = f.known.allocator_layout(&f.allocator_nominal);
        self.allocator = self.allocator.reconfigured(layout.clone())?;
        if let Some(p) = &mut self.prediction {
            p.actuators
                .set_dynamics(f.known.plant_layout(&f.allocator_nominal));
        }
        self.take_held(false);
        Ok(layout)
    }

    /// The same stage counting, at every [`ThrusterStage::command`], the
    /// commands beyond the limits of the allocator's (nominal) layout for a
    /// control period of `control_period_s` ([`crate::count_beyond`]).
    pub fn checking_commands(mut self, control_period_s: f64) -> Self {
        self.check = Some((control_period_s, CommandLimitCounts::default()));
        self
    }

    /// Commands beyond a limit so far (`None` unless
    /// [`ThrusterStage::checking_commands`]).
    pub fn command_limit_counts(&self) -> Option<CommandLimitCounts> {
        self.check.map(|(_, c)| c)
    }

    /// The same stage also predicting the wrench its commands deliver on
    /// the allocator's nominal layout (module docs), at rest now.
    pub fn with_prediction(mut self) -> Self {
        let actuators = Actuators::new(self.allocator.layout().clone());
        self.prediction = Some(Box::new(Prediction {
            b6: actuators.layout().b6(),
            wrench: actuators.produced_wrench(),
            actuators,
        }));
        self
    }

    /// The wrench the held commands deliver now by the autopilot's own
    /// model, body frame, N and N·m (`None` unless
    /// [`ThrusterStage::with_prediction`]). No plant quantity enters it:
    /// only the commands and the nominal layout.
    #[inline]
    pub fn predicted_wrench(&self) -> Option<BodyWrench> {
        self.prediction.as_ref().map(|p| p.wrench)
    }

    /// The allocator's name (`exact`, `constrained`, …).
    pub fn allocator_name(&self) -> &'static str {
        self.allocator.name()
    }

    /// The servo farthest from the command it acts on, and how far, rad
    /// (the error the servo turns through: wrapped to (−π, π] for a
    /// continuous servo, to the clamped command for a limited one).
    /// `None` without servos, with ideal actuators (which reach every
    /// command at once), and after a step in which no actuator was limited
    /// (every servo then stands on its command).
    #[inline]
    pub fn servo_lag(&self) -> Option<(usize, f64)> {
        // A last step without saturation landed every servo on its
        // (unclamped) command: no lag to look for.
        if self.model == ActuatorModel::Ideal || !self.actuators.saturated() {
            return None;
        }
        let target = self.delivered();
        let state = self.actuators.state();
        let mut worst: Option<(usize, f64)> = None;
        let servos = self
            .actuators
            .layout()
            .thrusters()
            .iter()
            .zip(target.tilt_rad.iter().zip(state.tilt_rad.iter()))
            .enumerate();
        for (i, (t, (&cmd, &now))) in servos {
            let crate::layout::Mount::Tilting { tilt_range_rad, .. } = t.mount() else {
                continue;
            };
            let lag = match tilt_range_rad {
                None => hmauv_model::wrap_angle(cmd - now).abs(),
                Some([lo, hi]) => (cmd.clamp(*lo, *hi) - now).abs(),
            };
            if worst.is_none_or(|(_, w)| lag > w) {
                worst = Some((i, lag));
            }
        }
        worst
    }

    /// Whether the allocation or the actuators limited the period under
    /// way (its allocation had a binding limit, or a step of it was
    /// limited by the actuators so far).
    #[inline]
    pub fn period_limited(&self) -> bool {
        self.allocation_limited || self.period_saturated
    }

    /// The plant's layout.
    pub fn layout(&self) -> &Layout {
        self.actuators.layout()
    }

    /// The actuator model.
    pub fn model(&self) -> ActuatorModel {
        self.model
    }

    /// Control periods in which the allocator gave NaN and the last command
    /// was held.
    pub fn nan_periods(&self) -> u64 {
        self.nan_periods
    }

    /// Control periods in which an allocation had a binding limit.
    pub fn limited_periods(&self) -> u64 {
        self.limited_periods
    }

    /// Control periods (the one under way included) in which the actuators
    /// themselves limited at least one integration step: a thrust command
    /// clipped to its limits, a servo at its rate limit, a tilt at a range
    /// end ([`Actuators::saturated`]). Always 0 for ideal actuators.
    /// An allocator that stays within the limits (`constrained`) reports
    /// its limits in [`ThrusterStage::limited_periods`] instead; one that
    /// does not (`exact`) leaves them to the actuators, and they are counted
    /// here.
    pub fn actuator_limited_periods(&self) -> u64 {
        self.actuator_limited_periods + u64::from(self.period_saturated)
    }

    /// The wrench the thrusters produce now, body frame, N and N·m: B u of
    /// the actuator states (of the held commands when ideal).
    #[inline]
    pub fn wrench(&self) -> BodyWrench {
        self.wrench
    }

    /// The thrusts and tilts now: the actuator states, or the held commands
    /// when ideal.
    pub fn state(&self) -> ActuatorState {
        match self.model {
            ActuatorModel::Ideal => {
                let c = self.delivered();
                ActuatorState {
                    thrust_n: c.thrust_n,
                    tilt_rad: c.tilt_rad,
                }
            }
            ActuatorModel::Dynamic => *self.actuators.state(),
        }
    }

    /// The commands the plant's thrusters act on: the held ones, or what
    /// their faults make of them.
    #[inline]
    fn delivered(&self) -> &Command {
        match &self.faults {
            Some(f) => &f.delivered,
            None => &self.held,
        }
    }

    /// The servos' present angles as the allocator should see them: the
    /// actuator states, or the last command when ideal.
    fn tilt_now(&self) -> PerThruster<f64> {
        match self.model {
            ActuatorModel::Ideal => self.delivered().tilt_rad,
            ActuatorModel::Dynamic => self.actuators.state().tilt_rad,
        }
    }

    /// Starts a control period: allocates the demand (or takes its
    /// commands) under the NaN policy and holds the commands until the next
    /// call. Returns the wrench asked for: the demand's, or B u of its
    /// commands. On error nothing is held anew.
    ///
    /// Under [`NanPolicy::HoldLast`] a NaN allocation re-holds the previous
    /// commands as commands (their wrench from B u, the servos' directions
    /// evaluated), as a period without an allocation behind it.
    pub fn command(&mut self, demand: &Demand) -> Result<BodyWrench, ThrusterError> {
        // A new period starts: the one that ended is counted.
        if self.period_saturated {
            self.actuator_limited_periods += 1;
            self.period_saturated = false;
        }
        self.allocation_limited = false;
        let tilt_now = self.tilt_now();
        let asked = match demand {
            Demand::Wrench(tau) => {
                self.command_wrench(tau, &tilt_now)?;
                *tau
            }
            Demand::Commands(cmd) => {
                let n = self.layout().len();
                if cmd.thrust_n.len() != n || cmd.tilt_rad.len() != n {
                    return Err(ActuatorError::CommandCount {
                        expected: n,
                        got: cmd.thrust_n.len().min(cmd.tilt_rad.len()),
                    }
                    .into());
                }
                cmd.check_finite()?;
                self.hold(&cmd.thrust_n, &cmd.tilt_rad);
                command_b_u(self.layout(), self.b6.as_ref(), cmd)
            }
            Demand::Surfaces(_) => return Err(ThrusterError::SurfaceDemand),
        };
        if let Some((period_s, counts)) = &mut self.check {
            *counts += count_beyond(self.allocator.layout(), *period_s, &tilt_now, &self.held);
        }
        Ok(asked)
    }

    fn command_wrench(
        &mut self,
        tau: &BodyWrench,
        tilt_now: &PerThruster<f64>,
    ) -> Result<(), ThrusterError> {
        // A thrust the autopilot knows is stuck is not asked of the others.
        let asked = match &self.faults {
            Some(f) if f.any_known && f.known.has_stuck_thrust() => {
                let u = f.known.stuck_components(&f.allocator_nominal, tilt_now);
                BodyWrench(tau.0 - wrench_of(&f.allocator_nominal, None, &u).0)
            }
            _ => *tau,
        };
        self.allocator
            .allocate_into(&asked, tilt_now, &mut self.allocation)?;
        if self.allocation.is_nan() {
            return match self.nan_policy {
                NanPolicy::Fail => Err(ThrusterError::AllocationNan),
                NanPolicy::HoldLast => {
                    self.nan_periods += 1;
                    self.take_held(false);
                    Ok(())
                }
            };
        }
        // A failed thruster (both limits zero, after a reported fault) sits
        // at its limits by construction: that is not a limit binding. (Only
        // a stage with faults can have one: the allocator's layout is the
        // nominal one until a report.)
        if self.allocation.binding.iter().any(|b| b.any()) {
            let binds = match &self.faults {
                None => true,
                Some(_) => {
                    let layout = self.allocator.layout();
                    self.allocation
                        .binding
                        .iter()
                        .enumerate()
                        .any(|(i, b)| b.any() && !layout.is_failed(i))
                }
            };
            if binds {
                self.limited_periods += 1;
                self.allocation_limited = true;
            }
        }
        self.held.thrust_n.assign(&self.allocation.thrust_n);
        self.held.tilt_rad.assign(&self.allocation.tilt_rad);
        if let Some(f) = &self.faults
            && f.any_known
        {
            // A known degraded thruster is commanded what gives the
            // allocated thrust (a thruster at efficiency 0 is lost).
            for i in 0..self.held.thrust_n.len() {
                let k = f.known.efficiency(i);
                if k.to_bits() != 1.0_f64.to_bits() {
                    let a = self.allocation.thrust_n[i];
                    self.held.thrust_n[i] = if k > 0.0 { a / k } else { 0.0 };
                }
            }
        }
        self.take_held(true);
        Ok(())
    }

    /// Holds the commands `thrust_n`, `tilt_rad` of a demand, copied into
    /// the held ones in place (a control period moves no whole command or
    /// allocation).
    fn hold(&mut self, thrust_n: &PerThruster<f64>, tilt_rad: &PerThruster<f64>) {
        self.held.thrust_n.assign(thrust_n);
        self.held.tilt_rad.assign(tilt_rad);
        self.take_held(false);
    }

    /// Makes the held commands (the last allocation's when `fresh`) the
    /// actuators' target; ideal actuators take them at once.
    fn take_held(&mut self, fresh: bool) {
        if self.faults.is_some() {
            self.take_held_faulted();
            return;
        }
        let fresh = fresh.then_some(&self.allocation);
        match self.model {
            ActuatorModel::Ideal => {
                self.wrench = match fresh {
                    Some(a) => a.produced,
                    None => command_b_u(self.actuators.layout(), self.b6.as_ref(), &self.held),
                };
                // The allocation's produced wrench is B u on the nominal
                // layout already; otherwise B u on the nominal layout.
                if let Some(p) = &mut self.prediction {
                    p.wrench = match fresh {
                        Some(a) => a.produced,
                        None => command_b_u(p.actuators.layout(), p.b6.as_ref(), &self.held),
                    };
                }
            }
            ActuatorModel::Dynamic => {
                self.held_directions.set(fresh, self.actuators.layout());
            }
        }
    }

    /// [`ThrusterStage::take_held`] with faults struck: the plant's
    /// thrusters act on the delivered commands and the prediction on the
    /// known faults' (always evaluated: no allocation's shortcut, whose
    /// tilts and thrusts the faults may have replaced).
    fn take_held_faulted(&mut self) {
        let f = self.faults.as_mut().expect("faults struck");
        f.plant
            .deliver(&f.plant_nominal, &self.held, &mut f.delivered);
        f.known
            .deliver(&f.allocator_nominal, &self.held, &mut f.predicted);
        match self.model {
            ActuatorModel::Ideal => {
                self.wrench = command_b_u(self.actuators.layout(), self.b6.as_ref(), &f.delivered);
                if let Some(p) = &mut self.prediction {
                    p.wrench = command_b_u(p.actuators.layout(), p.b6.as_ref(), &f.predicted);
                }
            }
            ActuatorModel::Dynamic => {
                self.held_directions.set(None, self.actuators.layout());
            }
        }
    }

    /// Moves the actuators on by `dt_s` under the held commands (a no-op
    /// for ideal actuators; with faults, the commands they deliver) and
    /// updates [`ThrusterStage::wrench`].
    #[inline]
    pub fn advance(&mut self, dt_s: f64) -> Result<(), ThrusterError> {
        if self.model == ActuatorModel::Dynamic {
            let (target, predicted) = match &self.faults {
                Some(f) => (&f.delivered, &f.predicted),
                None => (&self.held, &self.held),
            };
            self.actuators
                .step_toward(target, &self.held_directions, dt_s)?;
            self.period_saturated |= self.actuators.saturated();
            self.wrench = self.actuators.produced_wrench();
            if let Some(p) = &mut self.prediction {
                p.actuators
                    .step_toward(predicted, &self.held_directions, dt_s)?;
                p.wrench = p.actuators.produced_wrench();
            }
        }
        Ok(())
    }
}

/// B u(commands) on `layout`: u = f for a fixed thruster, (f cos α, f sin α)
/// for a tilting one.
fn command_b_u(layout: &Layout, b6: Option<&nalgebra::Matrix6<f64>>, cmd: &Command) -> BodyWrench {
    wrench_of(
        layout,
        b6,
        &components_of(layout, &cmd.thrust_n, &cmd.tilt_rad),
    )
}

/// How the thrusters respond to their commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActuatorModel {
    /// Commands take effect at once, unsaturated: τ = B u(commands).
    #[default]
    Ideal,
    /// Thrust lag, tilt-rate limit and saturation
    /// ([`crate::Actuators`]).
    Dynamic,
}

/// What to do when the allocator returns NaN (only the as-published
/// Eq. 19–20 can).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NanPolicy {
    /// Refuse the period with [`ThrusterError::AllocationNan`]: the NaN would
    /// otherwise propagate into the state.
    #[default]
    Fail,
    /// Keep the previous command for the period and count it.
    HoldLast,
}

/// Why the thruster stage refused a period.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThrusterError {
    /// The allocator refused its input.
    #[error("allocation: {0}")]
    Allocation(#[from] AllocError),
    /// The allocator returned NaN under [`NanPolicy::Fail`].
    #[error(
        "allocation: the as-published formulas gave NaN (negative radicand in Eq. 19); \
         set allocation.nan_policy = \"hold_last\" to count such periods instead"
    )]
    AllocationNan,
    /// The actuators refused a command or the period.
    #[error("actuators: {0}")]
    Actuator(#[from] ActuatorError),
    /// Fin and propeller commands given to thrusters.
    #[error("fin and propeller commands given to a vehicle with thrusters")]
    SurfaceDemand,
    /// A fault reported that was not struck.
    #[error("thruster {thruster}: a fault reported before it was struck")]
    NotStruck {
        /// The thruster.
        thruster: usize,
    },
}
