//! The thruster stage of the closed loop (paper Fig. 3, "allocation" and
//! "actuators"): a demand in, the wrench the thrusters apply out.
//!
//! A [`Thrusters`] owns everything between the controller and the
//! dynamics:
//!
//! * the **allocator** (designed on the nominal layout; it may differ from
//!   the plant's, which is what robustness studies perturb),
//! * the **actuators** (the plant's thrusters: lag, servo rate limit,
//!   saturation) or, with [`ActuatorModel::Ideal`], none,
//! * the **NaN policy** for the as-published Eq. 19–20 and the held
//!   command it falls back on,
//! * the counts of NaN and limit-bound periods.
//!
//! A demand is either a body wrench ([`Demand::Wrench`], allocated here) or
//! thrust and tilt commands ([`Demand::Commands`], for a controller that
//! plans the thrusters itself and skips allocation).
//!
//! Timing (zero-order hold over one control period T_c): the actuators
//! advance over the period towards the commands and their end-of-period
//! wrench τ = B u(states) is returned, to be held over the period. Ideal
//! actuators apply τ = B u(commands) at once. The wrench is always computed
//! from the actuators' states (or the commands, when ideal), never copied
//! from the demand.

use hmauv_model::BodyWrench;

use crate::actuator::{ActuatorCommand, ActuatorError, ActuatorState, Actuators};
use crate::allocation::{AllocError, Allocation, Allocator, BoxedAllocator};
use crate::layout::ThrusterLayout;
use crate::matrix::ThrustComponents;

/// How the thrusters respond to their commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActuatorModel {
    /// Commands take effect at once, unsaturated: τ = B u(commands).
    #[default]
    Ideal,
    /// Thrust lag, tilt-rate limit and saturation ([`Actuators`]).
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

/// What the controller asks of the thrusters for one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Demand {
    /// A body wrench [X Y Z K M N], N and N·m, to be allocated.
    Wrench(BodyWrench),
    /// Thrust and tilt commands, applied without allocation.
    Commands(ActuatorCommand),
}

/// What the thrusters apply over one control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Applied {
    /// The wrench held over the period, body frame, N and N·m.
    pub wrench: BodyWrench,
    /// The wrench asked for: the demand's wrench, or B u(commands) for a
    /// command demand.
    pub demanded: BodyWrench,
    /// The thrusts and tilts that produce `wrench` (the actuator states, or
    /// the commands when ideal).
    pub state: ActuatorState,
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
}

/// The thruster stage: allocator, actuators, NaN policy and held command
/// (module docs).
#[derive(Debug, Clone)]
pub struct Thrusters {
    allocator: BoxedAllocator,
    actuators: Actuators,
    model: ActuatorModel,
    nan_policy: NanPolicy,
    /// The command of the last period (held under [`NanPolicy::HoldLast`];
    /// the servos' angle for the allocator when ideal).
    last_command: ActuatorCommand,
    nan_periods: u64,
    limited_periods: u64,
}

impl std::fmt::Debug for dyn Allocator + Send + Sync {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Allocator({})", self.name())
    }
}

impl Thrusters {
    /// The stage with `allocator` driving the plant's thrusters `plant`
    /// (at rest: zero thrust, zero tilt).
    pub fn new(
        allocator: BoxedAllocator,
        plant: ThrusterLayout,
        model: ActuatorModel,
        nan_policy: NanPolicy,
    ) -> Self {
        Self {
            allocator,
            actuators: Actuators::new(plant),
            model,
            nan_policy,
            last_command: ActuatorCommand::default(),
            nan_periods: 0,
            limited_periods: 0,
        }
    }

    /// The allocator.
    pub fn allocator(&self) -> &dyn Allocator {
        self.allocator.as_ref()
    }

    /// The plant's thruster layout (what the actuators obey).
    pub fn layout(&self) -> &ThrusterLayout {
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

    /// The servos' present angles as the allocator should see them: the
    /// actuator states, or the last command when ideal.
    fn tilt_now(&self) -> [f64; 3] {
        match self.model {
            ActuatorModel::Ideal => self.last_command.tilt_rad,
            ActuatorModel::Dynamic => self.actuators.state().tilt_rad,
        }
    }

    /// Serves one control period of `period_s` seconds (module docs). On
    /// error the stage may have counted the period but holds no NaN.
    pub fn apply(&mut self, demand: &Demand, period_s: f64) -> Result<Applied, ThrusterError> {
        match demand {
            Demand::Wrench(tau) => self.apply_wrench(tau, period_s),
            Demand::Commands(cmd) => {
                let demanded = self.command_wrench(cmd);
                self.last_command = *cmd;
                self.actuate(cmd, None, demanded, period_s)
            }
        }
    }

    fn apply_wrench(&mut self, tau: &BodyWrench, period_s: f64) -> Result<Applied, ThrusterError> {
        let allocation = self.allocator.allocate(tau, &self.tilt_now())?;
        // The commands, and the allocation they come from unless the last
        // commands are held.
        let (cmd, fresh) = if allocation.is_nan() {
            match self.nan_policy {
                NanPolicy::Fail => return Err(ThrusterError::AllocationNan),
                NanPolicy::HoldLast => {
                    self.nan_periods += 1;
                    (self.last_command, None)
                }
            }
        } else {
            if allocation.binding.iter().any(|b| b.any()) {
                self.limited_periods += 1;
            }
            (ActuatorCommand::from(&allocation), Some(&allocation))
        };
        self.last_command = cmd;
        self.actuate(&cmd, fresh, *tau, period_s)
    }

    /// B u(commands) on the plant's layout.
    fn command_wrench(&self, cmd: &ActuatorCommand) -> BodyWrench {
        self.layout()
            .matrix()
            .wrench(&ThrustComponents::from_polar(&cmd.thrust_n, &cmd.tilt_rad))
    }

    /// Drives the actuators with `cmd` (from `fresh` when it is a new
    /// allocation) and returns the wrench they apply.
    fn actuate(
        &mut self,
        cmd: &ActuatorCommand,
        fresh: Option<&Allocation>,
        demanded: BodyWrench,
        period_s: f64,
    ) -> Result<Applied, ThrusterError> {
        match self.model {
            // A fresh allocation has computed B u of its own components
            // already (`produced`); held or direct commands are turned
            // back into components.
            ActuatorModel::Ideal => Ok(Applied {
                wrench: match fresh {
                    Some(a) => a.produced,
                    None => self.command_wrench(cmd),
                },
                demanded,
                state: ActuatorState {
                    thrust_n: cmd.thrust_n,
                    tilt_rad: cmd.tilt_rad,
                },
            }),
            ActuatorModel::Dynamic => {
                match fresh {
                    Some(a) => self.actuators.step_allocation(a, period_s),
                    None => self.actuators.step(cmd, period_s),
                }?;
                Ok(Applied {
                    wrench: self.actuators.produced_wrench(),
                    demanded,
                    state: *self.actuators.state(),
                })
            }
        }
    }
}
