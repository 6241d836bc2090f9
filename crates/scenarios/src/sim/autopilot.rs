//! The autopilot of the closed loop: the controller and the allocator, both
//! designed on the nominal model (paper Fig. 3, "controller" and
//! "allocation"). The plant they drive is [`crate::sim::plant::Plant`].

use hmauv_alloc::{ActuatorState, Allocator, BoxedAllocator, Demand, NanPolicy};
use hmauv_control::{
    ControlError, Controller, DisturbanceObserver, Measurement, Nmpc, ObserverError, Pid,
    PidFeedforward, Reference, ReferencePreview, SlidingMode, SolveLog, TorpedoAutopilot,
};
use hmauv_model::{BodyWrench, Vehicle};
use nalgebra::Vector6;

use crate::config::{ObserverInput, OpenLoopSpec};

/// What the controller is given at the start of a control period.
#[derive(Clone, Copy)]
pub struct PeriodInput<'a> {
    /// The period's start, s.
    pub t_s: f64,
    /// The control period, s.
    pub dt_s: f64,
    /// The reference now.
    pub reference: &'a Reference,
    /// The reference ahead (for the NMPC).
    pub preview: &'a dyn ReferencePreview,
    /// What the vehicle measures now.
    pub measured: &'a Measurement,
    /// The thrusters' state now.
    pub thrusters: &'a ActuatorState,
    /// A disturbance observer's estimate d̂ (body frame), if there is one.
    pub disturbance: Option<&'a BodyWrench>,
}

/// The controller, chosen at run time.
#[derive(Debug, Clone)]
pub enum ControllerBox {
    /// Open loop: a wrench schedule.
    OpenLoop(OpenLoopSpec),
    /// PID.
    Pid(Pid),
    /// PID + feedforward.
    PidFeedforward(PidFeedforward),
    /// Sliding mode.
    SlidingMode(SlidingMode),
    /// Nonlinear MPC: commands the thrusters directly.
    Nmpc(Box<Nmpc>),
    /// Depth and heading autopilot: commands fins and propellers.
    Torpedo(Box<TorpedoAutopilot>),
    /// Any [`Controller`] of a library user ([`ControllerBox::custom`]).
    Custom(CustomController),
}

/// What a user's controller must also be to ride in a set-up: clonable
/// (sweeps clone the set-up per run), shareable across threads, printable.
/// Every `Controller + Clone + Sync + Debug` type is one.
pub trait UserController: Controller + Sync + std::fmt::Debug {
    /// A boxed copy.
    fn clone_box(&self) -> Box<dyn UserController>;
}

impl<T: Controller + Clone + Sync + std::fmt::Debug + 'static> UserController for T {
    fn clone_box(&self) -> Box<dyn UserController> {
        Box::new(self.clone())
    }
}

/// A user's controller in a [`ControllerBox`].
#[derive(Debug)]
pub struct CustomController(Box<dyn UserController>);

impl Clone for CustomController {
    fn clone(&self) -> Self {
        Self(self.0.clone_box())
    }
}

impl ControllerBox {
    /// A user's controller: anything that implements [`Controller`] (and
    /// `Clone + Sync + Debug`) flies in the closed loop as the bundled ones
    /// do; its wrench goes to the allocator.
    pub fn custom(controller: impl UserController + 'static) -> Self {
        ControllerBox::Custom(CustomController(Box::new(controller)))
    }
}

impl ControllerBox {
    /// Restores the freshly built state.
    pub fn reset(&mut self) {
        match self {
            ControllerBox::OpenLoop(_) => {}
            ControllerBox::Pid(c) => c.reset(),
            ControllerBox::PidFeedforward(c) => c.reset(),
            ControllerBox::SlidingMode(c) => c.reset(),
            ControllerBox::Nmpc(c) => c.reset(),
            ControllerBox::Torpedo(c) => c.reset(),
            ControllerBox::Custom(c) => c.0.reset(),
        }
    }

    /// Takes a reported fault: the PID (alone or with feedforward) stops
    /// integrating error along the wrench directions `lost`
    /// ([`Pid::set_lost_directions`]), the NMPC takes `layout`'s limits
    /// ([`Nmpc::reconfigure`]); the sliding mode (no integral), an open
    /// loop and a user's controller are unchanged.
    pub fn reconfigure(
        &mut self,
        layout: &hmauv_alloc::Layout,
        lost: &[[f64; 6]],
    ) -> Result<(), hmauv_control::NmpcError> {
        match self {
            ControllerBox::Pid(c) => c.set_lost_directions(lost),
            ControllerBox::PidFeedforward(c) => c.set_lost_directions(lost),
            ControllerBox::Nmpc(c) => c.reconfigure(layout)?,
            ControllerBox::SlidingMode(_)
            | ControllerBox::OpenLoop(_)
            | ControllerBox::Torpedo(_)
            | ControllerBox::Custom(_) => {}
        }
        Ok(())
    }

    /// The solver's statistics, for a controller that solves an
    /// optimisation problem each period (the NMPC).
    pub fn solve_log(&self) -> Option<&SolveLog> {
        match self {
            ControllerBox::Nmpc(c) => Some(c.solve_log()),
            _ => None,
        }
    }

    /// The demand on the thrusters for the period that `input` starts
    /// ([`PeriodInput`]): with a disturbance estimate d̂, a wrench
    /// controller's demand is τ − d̂ (the plant M ν̇ + n = τ + d then sees
    /// d − d̂), the NMPC predicts with B u + d̂.
    #[inline]
    pub fn update(&mut self, input: &PeriodInput<'_>) -> Result<Demand, ControlError> {
        let PeriodInput {
            t_s,
            dt_s,
            reference,
            preview,
            measured,
            thrusters,
            disturbance,
        } = *input;
        let tau = match self {
            ControllerBox::Nmpc(c) => {
                if let Some(d) = disturbance {
                    c.set_disturbance(t_s, d)?;
                }
                // Every thruster's state in, every thruster's command out
                // (the NMPC was built on this layout: the counts agree, and
                // a mismatch is refused by `Nmpc::plan`).
                let cmd = c.plan(t_s, dt_s, preview, measured, thrusters)?;
                return Ok(Demand::Commands(cmd));
            }
            ControllerBox::Torpedo(c) => {
                // No wrench, so no disturbance compensation (an observer
                // with this controller is refused by the scenario's checks).
                return Ok(Demand::Surfaces(c.update(t_s, dt_s, reference, measured)?));
            }
            ControllerBox::OpenLoop(ol) => {
                BodyWrench(Vector6::from_column_slice(&ol.wrench_at(t_s)))
            }
            ControllerBox::Pid(c) => c.update(t_s, dt_s, reference, measured)?,
            ControllerBox::PidFeedforward(c) => c.update(t_s, dt_s, reference, measured)?,
            ControllerBox::SlidingMode(c) => c.update(t_s, dt_s, reference, measured)?,
            ControllerBox::Custom(c) => c.0.update(t_s, dt_s, reference, measured)?,
        };
        Ok(Demand::Wrench(match disturbance {
            Some(d) => BodyWrench(tau.0 - d.0),
            None => tau,
        }))
    }
}

/// A disturbance observer with the model it measures the disturbance
/// against (the autopilot's nominal vehicle) and the wrench it is told the
/// thrusters delivered ([`ObserverInput`]).
#[derive(Debug, Clone)]
pub struct Observer {
    observer: DisturbanceObserver,
    model: Vehicle,
    input: ObserverInput,
}

impl Observer {
    /// The observer `observer` on the nominal `model`, told the wrench
    /// its own thruster model predicts ([`ObserverInput::Model`]).
    pub fn new(observer: DisturbanceObserver, model: Vehicle) -> Self {
        Self {
            observer,
            model,
            input: ObserverInput::Model,
        }
    }

    /// The same observer told `input` for the delivered wrench.
    pub fn with_input(mut self, input: ObserverInput) -> Self {
        self.input = input;
        self
    }

    /// What it is told the thrusters delivered.
    pub fn input(&self) -> ObserverInput {
        self.input
    }

    /// The observer.
    pub fn observer(&self) -> &DisturbanceObserver {
        &self.observer
    }

    /// Restores the freshly built state.
    pub fn reset(&mut self) {
        self.observer.reset();
    }

    /// d̂ after a period of `dt_s` over which the thrusters delivered
    /// `tau_delivered` (the period's mean wrench, as [`Observer::input`]
    /// says: the autopilot's own prediction of its commands' wrench, or
    /// measured thrust feedback), with the state measured now. Not the
    /// commanded wrench: the allocator's residual and the modelled lag are
    /// then not mistaken for a disturbance.
    #[inline]
    pub fn update(
        &mut self,
        dt_s: f64,
        measured: &Measurement,
        tau_delivered: &BodyWrench,
    ) -> Result<BodyWrench, ObserverError> {
        self.observer
            .update(dt_s, &self.model, measured, tau_delivered)
    }
}

/// The controller and allocator (module docs).
///
/// Without an allocator the controller's wrench is applied as it is (a
/// fully actuated ideal vehicle); a plant with thrusters needs one
/// (checked by [`crate::Setup::new`]).
#[derive(Debug, Clone)]
pub struct Autopilot {
    controller: ControllerBox,
    allocator: Option<BoxedAllocator>,
    nan_policy: NanPolicy,
    observer: Option<Observer>,
}

impl Autopilot {
    /// A controller with an allocator (or none) and the NaN policy for the
    /// as-published allocator.
    pub fn new(
        controller: ControllerBox,
        allocator: Option<BoxedAllocator>,
        nan_policy: NanPolicy,
    ) -> Self {
        Self {
            controller,
            allocator,
            nan_policy,
            observer: None,
        }
    }

    /// The same autopilot with a disturbance observer, whose estimate the
    /// controller compensates ([`ControllerBox::update`]).
    pub fn with_observer(mut self, observer: Observer) -> Self {
        self.observer = Some(observer);
        self
    }

    /// The disturbance observer, if any.
    pub fn observer(&self) -> Option<&Observer> {
        self.observer.as_ref()
    }

    /// The controller.
    pub fn controller(&self) -> &ControllerBox {
        &self.controller
    }

    /// The controller, to change its gains (tuning).
    pub fn controller_mut(&mut self) -> &mut ControllerBox {
        &mut self.controller
    }

    /// The allocator, if any.
    pub fn allocator(&self) -> Option<&(dyn Allocator + Send + Sync)> {
        self.allocator.as_deref()
    }

    /// The NaN policy.
    pub fn nan_policy(&self) -> NanPolicy {
        self.nan_policy
    }

    /// Splits into its parts (for building a closed loop).
    pub(crate) fn into_parts(self) -> (ControllerBox, Option<BoxedAllocator>, Option<Observer>) {
        (self.controller, self.allocator, self.observer)
    }
}
