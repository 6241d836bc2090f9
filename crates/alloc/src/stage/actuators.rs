//! Thruster and servo dynamics for any [`Layout`], and the commands that
//! drive them.
//!
//! Per thruster, over a step dt with the command held (zero-order hold):
//!
//! * **Saturation**: the thrust command is clamped to
//!   [`thrust_min_n`, `thrust_max_n`] (a failed thruster, 0 and 0, pushes
//!   nothing); a tilting thruster with a limited range has its tilt
//!   command clamped into it.
//! * **Thrust lag**: first order, T ḟ = f_cmd − f, discretised exactly:
//!   f ← f_cmd + (f − f_cmd) e^{−dt/T} (T = 0: f ← f_cmd). Exact for a
//!   constant command, so the result does not depend on how a period is
//!   split into steps.
//! * **Servo** (tilting thrusters only): moves toward the commanded tilt
//!   at most `tilt_rate_max_rad_s`·dt per step. A continuous servo goes
//!   the shortest way round (the error is wrapped to (−π, π]; exactly π
//!   turns positive) and its angle is kept in (−π, π]; a limited one moves
//!   straight within its range (commands are absolute angles there). A
//!   fixed thruster's tilt is 0 and its command's tilt is ignored.
//!
//! The wrench is B applied to the states' components (f for a fixed
//! thruster, (f cos α, f sin α) for a tilting one), never to the commands.
//! `step` allocates nothing.
//!
//! A servo that can reach its command within the step lands on it exactly.
//! The actuators keep (cos α, sin α) of each tilt state, so the produced
//! wrench costs no trigonometry: it is computed in the step when a servo
//! moves, or taken from the allocation's components (u_a, u_b)/f when
//! [`Actuators::step_toward`] lands a servo on the allocation's
//! unclamped tilt ([`TiltDirections`]; equal to (cos α, sin α) to
//! rounding).

use hmauv_model::BodyWrench;
use hmauv_model::wrap_angle;
use hmauv_model::{PerComponent, PerThruster};

use crate::allocate::{Allocation, wrench_of};
use crate::layout::{Layout, Mount};

/// Commands to the thrusters of a layout, layout order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Signed thrust command per thruster, N.
    pub thrust_n: PerThruster<f64>,
    /// Tilt command per thruster, rad (ignored for a fixed thruster).
    pub tilt_rad: PerThruster<f64>,
}

impl Command {
    /// Zero thrust, zero tilt for `n` thrusters (`None` if `n` exceeds
    /// [`hmauv_model::MAX_THRUSTERS`]).
    pub fn zeros(n: usize) -> Option<Self> {
        Some(Self {
            thrust_n: PerThruster::filled(n)?,
            tilt_rad: PerThruster::filled(n)?,
        })
    }

    /// Every thrust and tilt is finite.
    pub fn check_finite(&self) -> Result<(), ActuatorError> {
        // One pass first: x·0 is 0 for every finite x and NaN otherwise, so
        // the sum is 0 exactly when all are finite (the common case, once
        // per integration step); the loop below only names a bad value.
        let (f, a) = (self.thrust_n.as_slice(), self.tilt_rad.as_slice());
        let probe = f
            .iter()
            .zip(a)
            .fold(0.0_f64, |acc, (&x, &y)| acc + (x * 0.0 + y * 0.0));
        if probe == 0.0 && f.len() == a.len() {
            return Ok(());
        }
        for i in 0..self.thrust_n.len() {
            for (quantity, value) in [
                ("thrust_n", self.thrust_n[i]),
                ("tilt_rad", self.tilt_rad[i]),
            ] {
                if !value.is_finite() {
                    return Err(ActuatorError::NonFiniteCommand {
                        thruster: i,
                        quantity,
                        value,
                    });
                }
            }
        }
        Ok(())
    }
}

impl From<&Allocation> for Command {
    fn from(a: &Allocation) -> Self {
        Self {
            thrust_n: a.thrust_n,
            tilt_rad: a.tilt_rad,
        }
    }
}

/// (cos α, sin α) of an allocation's tilt commands, per thruster, read off
/// its components as u/f (for a tilting thruster with f ≠ 0; the
/// allocators return u = (f cos α, f sin α) to rounding), so that a servo
/// landing on its command needs no trigonometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltDirections(PerThruster<Option<(f64, f64)>>);

impl TiltDirections {
    /// None known, for `n` thrusters: every direction is evaluated from its
    /// angle.
    pub fn none(n: usize) -> Self {
        Self(PerThruster::filled(n).expect("layout size"))
    }

    /// The directions of an allocation's commands on `layout`.
    pub fn of(a: &Allocation, layout: &Layout) -> Self {
        let mut d = Self::none(layout.len());
        d.set(Some(a), layout);
        d
    }

    /// Becomes, in place, the directions of `fresh`'s commands on `layout`
    /// (each thruster's), or none known without an allocation.
    pub fn set(&mut self, fresh: Option<&Allocation>, layout: &Layout) {
        let n = layout.len();
        if self.0.len() != n {
            *self = Self::none(n);
        }
        for (i, d) in self.0.as_mut_slice().iter_mut().enumerate() {
            *d = fresh.and_then(|a| {
                if !layout.thrusters()[i].is_tilting() {
                    return None;
                }
                let f = a.thrust_n[i];
                let o = layout.offset(i);
                let (ua, ub) = (a.components[o], a.components[o + 1]);
                (f != 0.0 && f.is_finite()).then(|| (ua / f, ub / f))
            });
        }
    }
}

/// Actual thrusts and tilts of a layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorState {
    /// Signed thrust per thruster, N.
    pub thrust_n: PerThruster<f64>,
    /// Tilt per thruster, rad (0 for a fixed thruster).
    pub tilt_rad: PerThruster<f64>,
}

impl ActuatorState {
    /// Zero thrust, zero tilt for `n` thrusters (`None` if `n` exceeds
    /// [`hmauv_model::MAX_THRUSTERS`]).
    pub fn zeros(n: usize) -> Option<Self> {
        Some(Self {
            thrust_n: PerThruster::filled(n)?,
            tilt_rad: PerThruster::filled(n)?,
        })
    }
}

/// The actuators of a layout with their states (module docs).
#[derive(Debug, Clone)]
pub struct Actuators {
    layout: Layout,
    state: ActuatorState,
    /// e^(−dt/T_i) for the last dt seen.
    decay: Option<(f64, PerThruster<f64>)>,
    /// (cos α_i, sin α_i) of the tilt states.
    tilt_dir: PerThruster<(f64, f64)>,
    /// B when it is 6×6 (the fixed-size product).
    b6: Option<nalgebra::Matrix6<f64>>,
    /// Whether the last step clipped a thrust command to its limits, moved
    /// a servo at its rate limit or held a tilt command at a range end.
    saturated: bool,
}

/// (cos α, sin α).
#[inline]
fn direction(tilt_rad: f64) -> (f64, f64) {
    let (s, c) = tilt_rad.sin_cos();
    (c, s)
}

impl Actuators {
    /// At rest: zero thrust, zero tilt (clamped into a limited range).
    pub fn new(layout: Layout) -> Self {
        let n = layout.len();
        let mut state = ActuatorState {
            thrust_n: PerThruster::filled(n).expect("layout size"),
            tilt_rad: PerThruster::filled(n).expect("layout size"),
        };
        for (a, t) in state.tilt_rad.iter_mut().zip(layout.thrusters()) {
            if let Mount::Tilting {
                tilt_range_rad: Some([lo, hi]),
                ..
            } = t.mount()
            {
                *a = a.clamp(*lo, *hi);
            }
        }
        let tilt_dir = PerThruster::from_fn(n, |i| direction(state.tilt_rad[i])).expect("size");
        Self {
            b6: layout.b6(),
            layout,
            state,
            decay: None,
            tilt_dir,
            saturated: false,
        }
    }

    /// From a given state: one thrust and one tilt per thruster, finite,
    /// the thrust within its limits, a limited tilt within its range, a
    /// fixed thruster's tilt 0; a continuous tilt is wrapped into
    /// (−π, π].
    pub fn with_state(layout: Layout, state: ActuatorState) -> Result<Self, ActuatorError> {
        let n = layout.len();
        if state.thrust_n.len() != n || state.tilt_rad.len() != n {
            return Err(ActuatorError::StateCount {
                expected: n,
                got: state.thrust_n.len().min(state.tilt_rad.len()),
            });
        }
        let mut st = state;
        for (i, t) in layout.thrusters().iter().enumerate() {
            let f = st.thrust_n[i];
            if !(f >= t.thrust_min_n() && f <= t.thrust_max_n()) {
                return Err(ActuatorError::BadState {
                    thruster: i,
                    quantity: "thrust_n",
                    value: f,
                });
            }
            let a = st.tilt_rad[i];
            let ok = a.is_finite()
                && match t.mount() {
                    Mount::Fixed { .. } => a == 0.0,
                    Mount::Tilting { tilt_range_rad, .. } => {
                        tilt_range_rad.is_none_or(|[lo, hi]| a >= lo && a <= hi)
                    }
                };
            if !ok {
                return Err(ActuatorError::BadState {
                    thruster: i,
                    quantity: "tilt_rad",
                    value: a,
                });
            }
            st.tilt_rad[i] = match t.mount() {
                // +0, as at rest.
                Mount::Fixed { .. } => 0.0,
                Mount::Tilting {
                    tilt_range_rad: None,
                    ..
                } => wrap_angle(a),
                Mount::Tilting { .. } => a,
            };
        }
        let tilt_dir = PerThruster::from_fn(n, |i| direction(st.tilt_rad[i])).expect("size");
        Ok(Self {
            b6: layout.b6(),
            layout,
            state: st,
            decay: None,
            tilt_dir,
            saturated: false,
        })
    }

    /// Takes `layout`'s thrust limits, time constants and servo rates (a
    /// fault's: [`crate::FaultSet::plant_layout`]), keeping the states.
    /// The geometry must be this layout's (B is kept).
    pub(crate) fn set_dynamics(&mut self, layout: Layout) {
        assert!(
            layout.same_geometry(&self.layout),
            "set_dynamics keeps the geometry"
        );
        self.layout = layout;
        self.decay = None;
    }

    /// Whether the last step was limited by the actuators themselves: a
    /// thrust command beyond its limits (clipped), a servo moving at its
    /// rate limit, or a tilt command beyond its range. `false` before the
    /// first step.
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// The current state.
    #[inline]
    pub fn state(&self) -> &ActuatorState {
        &self.state
    }

    /// The layout.
    #[inline]
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Advances every actuator by `dt_s` under `cmd` (module docs). On
    /// error the state is unchanged.
    pub fn step(&mut self, cmd: &Command, dt_s: f64) -> Result<(), ActuatorError> {
        self.step_toward(cmd, &TiltDirections::none(self.layout.len()), dt_s)
    }

    /// [`Actuators::step`] toward `cmd`, taking (cos α, sin α) from
    /// `dirs` where a servo lands on its (unclamped) command (for commands
    /// held over several steps: the directions are computed once,
    /// [`TiltDirections::of`]).
    pub fn step_toward(
        &mut self,
        cmd: &Command,
        dirs: &TiltDirections,
        dt_s: f64,
    ) -> Result<(), ActuatorError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ActuatorError::BadStep { dt_s });
        }
        let n = self.layout.len();
        if cmd.thrust_n.len() != n || cmd.tilt_rad.len() != n {
            return Err(ActuatorError::CommandCount {
                expected: n,
                got: cmd.thrust_n.len().min(cmd.tilt_rad.len()),
            });
        }
        cmd.check_finite()?;
        if !matches!(self.decay, Some((dt, _)) if dt.to_bits() == dt_s.to_bits()) {
            let ts = self.layout.thrusters();
            let d = PerThruster::from_fn(n, |i| {
                let t = ts[i].thrust_time_constant_s();
                if t > 0.0 { (-dt_s / t).exp() } else { 0.0 }
            })
            .expect("layout size");
            self.decay = Some((dt_s, d));
        }
        // Borrowed, not copied: the step reads it beside the states it
        // writes (disjoint fields).
        let decay = &self.decay.as_ref().expect("set above").1;
        let mut saturated = false;
        for (i, t) in self.layout.thrusters().iter().enumerate() {
            let f_cmd = cmd.thrust_n[i].clamp(t.thrust_min_n(), t.thrust_max_n());
            saturated |= f_cmd.to_bits() != cmd.thrust_n[i].to_bits();
            let f = &mut self.state.thrust_n[i];
            *f = if t.thrust_time_constant_s() > 0.0 {
                f_cmd + (*f - f_cmd) * decay[i]
            } else {
                f_cmd
            };
            let Some(servo) = t.servo() else {
                continue;
            };
            let (tilt_range_rad, tilt_rate_max_rad_s) =
                (servo.tilt_range_rad, servo.tilt_rate_max_rad_s);
            let max_move = tilt_rate_max_rad_s * dt_s;
            let a = &mut self.state.tilt_rad[i];
            let tilt_cmd = cmd.tilt_rad[i];
            // The command the servo heads for, and whether it is the
            // allocation's own tilt (then its direction may be reused).
            let (target, unclamped) = match tilt_range_rad {
                None => (wrap_angle(tilt_cmd), true),
                Some([lo, hi]) => {
                    let c = tilt_cmd.clamp(lo, hi);
                    (c, c.to_bits() == tilt_cmd.to_bits())
                }
            };
            let err = match tilt_range_rad {
                None => wrap_angle(target - *a),
                Some(_) => target - *a,
            };
            saturated |= !unclamped;
            if err.abs() <= max_move {
                *a = target;
                self.tilt_dir[i] = match dirs.0.get(i).copied().flatten() {
                    Some(d) if unclamped => d,
                    _ => direction(target),
                };
            } else {
                saturated = true;
                let moved = *a + err.clamp(-max_move, max_move);
                *a = match tilt_range_rad {
                    None => wrap_angle(moved),
                    Some([lo, hi]) => moved.clamp(lo, hi),
                };
                self.tilt_dir[i] = direction(*a);
            }
        }
        self.saturated = saturated;
        Ok(())
    }

    /// u from the states (module docs).
    #[inline]
    pub fn components(&self) -> PerComponent {
        let mut u = PerComponent::filled(self.layout.components()).expect("layout size");
        for (i, t) in self.layout.thrusters().iter().enumerate() {
            let o = self.layout.offset(i);
            let f = self.state.thrust_n[i];
            match t.mount() {
                Mount::Fixed { .. } => u[o] = f,
                Mount::Tilting { .. } => {
                    let (c, s) = self.tilt_dir[i];
                    u[o] = f * c;
                    u[o + 1] = f * s;
                }
            }
        }
        u
    }

    /// τ = B u(states): the wrench the thrusters produce now. With a 6×6
    /// B, u is formed on the stack (six values, not a whole
    /// [`PerComponent`]) and multiplied as `wrench_of` does, so the bits
    /// are the same.
    #[inline]
    pub fn produced_wrench(&self) -> BodyWrench {
        let Some(b) = &self.b6 else {
            return wrench_of(&self.layout, None, &self.components());
        };
        let mut u = [0.0; 6];
        for (i, t) in self.layout.thrusters().iter().enumerate() {
            let o = self.layout.offset(i);
            let f = self.state.thrust_n[i];
            match t.mount() {
                Mount::Fixed { .. } => u[o] = f,
                Mount::Tilting { .. } => {
                    let (c, s) = self.tilt_dir[i];
                    u[o] = f * c;
                    u[o + 1] = f * s;
                }
            }
        }
        BodyWrench(b * nalgebra::Vector6::from_column_slice(&u))
    }
}

/// Bad input to the actuator model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ActuatorError {
    /// dt must be positive and finite.
    #[error("actuator step dt = {dt_s} s must be positive and finite")]
    BadStep {
        /// The step, s.
        dt_s: f64,
    },
    /// A command (e.g. NaN from the as-published allocator) is not finite.
    #[error("thruster {thruster}: {quantity} command is not finite: {value}")]
    NonFiniteCommand {
        /// Layout order.
        thruster: usize,
        /// `thrust_n` or `tilt_rad`.
        quantity: &'static str,
        /// The value.
        value: f64,
    },
    /// The command lists do not have one entry per thruster.
    #[error("expected one thrust and one tilt command per thruster ({expected}), got {got}")]
    CommandCount {
        /// Thrusters of the layout.
        expected: usize,
        /// Entries given (the shorter list).
        got: usize,
    },
    /// The state lists do not have one entry per thruster.
    #[error("expected one thrust and one tilt state per thruster ({expected}), got {got}")]
    StateCount {
        /// Thrusters of the layout.
        expected: usize,
        /// Entries given (the shorter list).
        got: usize,
    },
    /// An initial state is not finite or outside the thruster's limits (a
    /// fixed thruster's tilt is 0).
    #[error("thruster {thruster}: initial {quantity} = {value} is not finite or out of limits")]
    BadState {
        /// Layout order.
        thruster: usize,
        /// `thrust_n` or `tilt_rad`.
        quantity: &'static str,
        /// The value.
        value: f64,
    },
}
