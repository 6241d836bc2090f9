//! The thruster stage of the closed loop (paper Fig. 3, "allocation" and
//! "actuators") for a layout of any size: a demand in, the wrench the
//! thrusters apply out.
//!
//! A [`GeneralThrusters`] owns everything between the controller and the
//! dynamics:
//!
//! * the **allocator** ([`crate::GeneralAllocator`], designed on the
//!   nominal layout; it may differ from the plant's, which is what
//!   robustness studies perturb; the three-thruster allocators, the
//!   paper's among them, sit behind [`crate::ThreeThruster`]),
//! * the **actuators** ([`GeneralActuators`], the plant's thrusters: lag,
//!   servo rate limit, saturation) or, with [`ActuatorModel::Ideal`], none,
//! * the **NaN policy** for the as-published Eq. 19–20 and the held
//!   command it falls back on,
//! * the counts of NaN, limit-bound and actuator-limited periods, and,
//!   with [`GeneralThrusters::checking_commands`], of the commands beyond
//!   the autopilot's own limits ([`crate::command_check`]: the commands,
//!   before the actuators clip them),
//! * with [`GeneralThrusters::with_prediction`], the **autopilot's own
//!   prediction** of the wrench its commands deliver: the same commands
//!   driving actuators of the allocator's nominal layout (its limits, time
//!   constants and servo rates, not the plant's), for a disturbance
//!   observer on a vehicle without thrust sensing.
//!
//! A demand is either a body wrench ([`GeneralDemand::Wrench`], allocated
//! here) or thrust and tilt commands ([`GeneralDemand::Commands`], for a
//! controller that plans the thrusters itself and skips allocation).
//!
//! Timing (zero-order hold of the commands over one control period T_c):
//! [`GeneralThrusters::command`] turns the period's demand into commands
//! and holds them; the integrator then alternates
//! [`GeneralThrusters::wrench`] — the wrench τ = B u(states) the thrusters
//! produce at the start of each integration step, held over that step —
//! and [`GeneralThrusters::advance`], which moves the actuators on by the
//! step under the held commands (exactly, for a constant command: see
//! [`crate::general_actuator`]). So the plant sees the actuators as they
//! are, step by step, neither a period early nor late. Ideal actuators
//! apply τ = B u(commands) from the moment of the command. The wrench is
//! always computed from the actuators' states (or the commands, when
//! ideal), never copied from the demand.
//!
//! On the HM-AUV's three thrusters (with `exact` as [`crate::Exact`]
//! behind [`crate::ThreeThruster`] or as [`crate::WeightedPinv`],
//! `constrained`, `as_published` and `paper_corrected` behind
//! [`crate::ThreeThruster`]) the wrenches, states and counts are pinned
//! bit for bit, ideal and dynamic, to those of the three-thruster stage
//! this one replaced (`tests/regress_three_thruster_stage.rs`).

use hmauv_model::BodyWrench;

use crate::actuator::ActuatorError;
use crate::command_check::{CommandLimitCounts, count_beyond};
use crate::fixed_vec::PerComponent;
use crate::general::GeneralLayout;
use crate::general_actuator::{
    GeneralActuatorState, GeneralActuators, GeneralCommand, GeneralTiltDirections,
};
use crate::general_alloc::{BoxedGeneralAllocator, GeneralAllocation, general_wrench};
use crate::mount::Mount;
use crate::thrusters::{ActuatorModel, NanPolicy, ThrusterError};

/// What the controller asks of the thrusters for one control period.
// Built once per control period on the stack; boxing the commands would
// allocate every period, which the closed loop's step must not.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GeneralDemand {
    /// A body wrench [X Y Z K M N], N and N·m, to be allocated.
    Wrench(BodyWrench),
    /// Thrust and tilt commands, applied without allocation.
    Commands(GeneralCommand),
}

/// The thruster stage for any layout (module docs).
#[derive(Debug, Clone)]
pub struct GeneralThrusters {
    allocator: BoxedGeneralAllocator,
    actuators: GeneralActuators,
    model: ActuatorModel,
    nan_policy: NanPolicy,
    /// The commands held over the current period (under
    /// [`NanPolicy::HoldLast`] the last finite ones; the servos' angle for
    /// the allocator when ideal).
    held: GeneralCommand,
    /// The directions of `held` when it is a fresh allocation: the
    /// actuators reuse them where a servo lands on its tilt.
    held_directions: GeneralTiltDirections,
    /// The wrench the thrusters produce now.
    wrench: BodyWrench,
    nan_periods: u64,
    limited_periods: u64,
    /// Periods done in which the actuators themselves limited a step.
    actuator_limited_periods: u64,
    /// Whether they did so in the period under way.
    period_saturated: bool,
    b6: Option<nalgebra::Matrix6<f64>>,
    /// The control period the commands are checked for, and the counts of
    /// commands beyond the nominal limits ([`GeneralThrusters::checking_commands`]).
    check: Option<(f64, CommandLimitCounts)>,
    /// The autopilot's prediction ([`GeneralThrusters::with_prediction`]).
    prediction: Option<Box<Prediction>>,
}

/// The wrench the held commands deliver by the autopilot's own model: the
/// nominal layout's actuators (dynamic), or B u(commands) on it (ideal).
#[derive(Debug, Clone)]
struct Prediction {
    actuators: GeneralActuators,
    b6: Option<nalgebra::Matrix6<f64>>,
    wrench: BodyWrench,
}

impl GeneralThrusters {
    /// The stage with `allocator` driving the plant's thrusters `plant` (at
    /// rest). `None` if the allocator's layout and the plant's have
    /// different numbers of thrusters.
    pub fn new(
        allocator: BoxedGeneralAllocator,
        plant: GeneralLayout,
        model: ActuatorModel,
        nan_policy: NanPolicy,
    ) -> Option<Self> {
        let n = plant.len();
        if allocator.layout().len() != n || allocator.layout().components() != plant.components() {
            return None;
        }
        let actuators = GeneralActuators::new(plant);
        Some(Self {
            allocator,
            wrench: actuators.produced_wrench(),
            b6: actuators.layout().b6(),
            held: GeneralCommand::zeros(n)?,
            held_directions: GeneralTiltDirections::none(n),
            actuators,
            model,
            nan_policy,
            nan_periods: 0,
            limited_periods: 0,
            actuator_limited_periods: 0,
            period_saturated: false,
            check: None,
            prediction: None,
        })
    }

    /// The same stage counting, at every [`GeneralThrusters::command`], the
    /// commands beyond the limits of the allocator's (nominal) layout for a
    /// control period of `control_period_s` ([`crate::command_check`]).
    pub fn checking_commands(mut self, control_period_s: f64) -> Self {
        self.check = Some((control_period_s, CommandLimitCounts::default()));
        self
    }

    /// Commands beyond a limit so far (`None` unless
    /// [`GeneralThrusters::checking_commands`]).
    pub fn command_limit_counts(&self) -> Option<CommandLimitCounts> {
        self.check.map(|(_, c)| c)
    }

    /// The same stage also predicting the wrench its commands deliver on
    /// the allocator's nominal layout (module docs), at rest now.
    pub fn with_prediction(mut self) -> Self {
        let actuators = GeneralActuators::new(self.allocator.layout().clone());
        self.prediction = Some(Box::new(Prediction {
            b6: actuators.layout().b6(),
            wrench: actuators.produced_wrench(),
            actuators,
        }));
        self
    }

    /// The wrench the held commands deliver now by the autopilot's own
    /// model, body frame, N and N·m (`None` unless
    /// [`GeneralThrusters::with_prediction`]). No plant quantity enters it:
    /// only the commands and the nominal layout.
    #[inline]
    pub fn predicted_wrench(&self) -> Option<BodyWrench> {
        self.prediction.as_ref().map(|p| p.wrench)
    }

    /// The plant's layout.
    pub fn layout(&self) -> &GeneralLayout {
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
    /// end ([`GeneralActuators::saturated`]). Always 0 for ideal actuators.
    /// An allocator that stays within the limits (`constrained`) reports
    /// its limits in [`GeneralThrusters::limited_periods`] instead; one that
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
    pub fn state(&self) -> GeneralActuatorState {
        match self.model {
            ActuatorModel::Ideal => GeneralActuatorState {
                thrust_n: self.held.thrust_n,
                tilt_rad: self.held.tilt_rad,
            },
            ActuatorModel::Dynamic => *self.actuators.state(),
        }
    }

    /// The servos' present angles as the allocator should see them: the
    /// actuator states, or the last command when ideal.
    fn tilt_now(&self) -> crate::fixed_vec::PerThruster<f64> {
        match self.model {
            ActuatorModel::Ideal => self.held.tilt_rad,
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
    pub fn command(&mut self, demand: &GeneralDemand) -> Result<BodyWrench, ThrusterError> {
        // A new period starts: the one that ended is counted.
        if self.period_saturated {
            self.actuator_limited_periods += 1;
            self.period_saturated = false;
        }
        let tilt_now = self.tilt_now();
        let asked = match demand {
            GeneralDemand::Wrench(tau) => {
                self.command_wrench(tau, &tilt_now)?;
                *tau
            }
            GeneralDemand::Commands(cmd) => {
                let n = self.layout().len();
                if cmd.thrust_n.len() != n || cmd.tilt_rad.len() != n {
                    return Err(ActuatorError::CommandCount {
                        expected: n,
                        got: cmd.thrust_n.len().min(cmd.tilt_rad.len()),
                    }
                    .into());
                }
                cmd.check_finite()?;
                self.hold(*cmd, None);
                command_b_u(self.layout(), self.b6.as_ref(), cmd)
            }
        };
        if let Some((period_s, counts)) = &mut self.check {
            *counts += count_beyond(self.allocator.layout(), *period_s, &tilt_now, &self.held);
        }
        Ok(asked)
    }

    fn command_wrench(
        &mut self,
        tau: &BodyWrench,
        tilt_now: &crate::fixed_vec::PerThruster<f64>,
    ) -> Result<(), ThrusterError> {
        let allocation = self.allocator.allocate(tau, tilt_now)?;
        if allocation.is_nan() {
            return match self.nan_policy {
                NanPolicy::Fail => Err(ThrusterError::AllocationNan),
                NanPolicy::HoldLast => {
                    self.nan_periods += 1;
                    self.hold(self.held, None);
                    Ok(())
                }
            };
        }
        if allocation.binding.iter().any(|b| b.any()) {
            self.limited_periods += 1;
        }
        self.hold(GeneralCommand::from(&allocation), Some(&allocation));
        Ok(())
    }

    /// Holds `cmd` (from `fresh` when it is a new allocation); ideal
    /// actuators take it at once.
    fn hold(&mut self, cmd: GeneralCommand, fresh: Option<&GeneralAllocation>) {
        self.held = cmd;
        match self.model {
            ActuatorModel::Ideal => {
                self.wrench = match fresh {
                    Some(a) => a.produced,
                    None => command_b_u(self.layout(), self.b6.as_ref(), &cmd),
                };
                // The allocation's produced wrench is B u on the nominal
                // layout already; otherwise B u on the nominal layout.
                if let Some(p) = &mut self.prediction {
                    p.wrench = match fresh {
                        Some(a) => a.produced,
                        None => command_b_u(p.actuators.layout(), p.b6.as_ref(), &cmd),
                    };
                }
            }
            ActuatorModel::Dynamic => {
                let n = self.layout().len();
                self.held_directions = fresh.map_or(GeneralTiltDirections::none(n), |a| {
                    GeneralTiltDirections::of(a, self.actuators.layout())
                });
            }
        }
    }

    /// Moves the actuators on by `dt_s` under the held commands (a no-op
    /// for ideal actuators) and updates [`GeneralThrusters::wrench`].
    #[inline]
    pub fn advance(&mut self, dt_s: f64) -> Result<(), ThrusterError> {
        if self.model == ActuatorModel::Dynamic {
            self.actuators
                .step_toward(&self.held, &self.held_directions, dt_s)?;
            self.period_saturated |= self.actuators.saturated();
            self.wrench = self.actuators.produced_wrench();
            if let Some(p) = &mut self.prediction {
                p.actuators
                    .step_toward(&self.held, &self.held_directions, dt_s)?;
                p.wrench = p.actuators.produced_wrench();
            }
        }
        Ok(())
    }
}

/// B u(commands) on `layout`: u = f for a fixed thruster, (f cos α, f sin α)
/// for a tilting one.
fn command_b_u(
    layout: &GeneralLayout,
    b6: Option<&nalgebra::Matrix6<f64>>,
    cmd: &GeneralCommand,
) -> BodyWrench {
    let mut u = PerComponent::filled(layout.components()).expect("layout size");
    for (i, t) in layout.thrusters().iter().enumerate() {
        let o = layout.offset(i);
        match t.mount() {
            Mount::Fixed { .. } => u[o] = cmd.thrust_n[i],
            Mount::Tilting { .. } => {
                let (s, c) = cmd.tilt_rad[i].sin_cos();
                u[o] = cmd.thrust_n[i] * c;
                u[o + 1] = cmd.thrust_n[i] * s;
            }
        }
    }
    general_wrench(layout, b6, &u)
}
