//! The fins and propellers in the closed loop: their commands, their states
//! (first-order responses within angle, rate and rpm limits) and the wrench
//! the flow makes of them.

use hmauv_model::{BodyWrench, PerThruster};
use nalgebra::Vector6;

use super::{AdvanceSpeed, Surfaces, fin_force};
use crate::stage::ActuatorState;

/// What the autopilot commands: each fin's angle (rad) and each
/// propeller's revolutions (rpm), in the layout's order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceCommand {
    /// Fin angle commands, rad.
    pub angle_rad: PerThruster<f64>,
    /// Propeller commands, rpm.
    pub rpm: PerThruster<f64>,
}

/// The fins' angles and the propellers' revolutions now (the same shape as
/// [`SurfaceCommand`]).
pub type SurfaceState = SurfaceCommand;

impl SurfaceCommand {
    /// All zero for `surfaces`.
    pub fn zeros(surfaces: &Surfaces) -> Self {
        Self {
            angle_rad: PerThruster::filled(surfaces.fins().len()).expect("validated count"),
            rpm: PerThruster::filled(surfaces.propellers().len()).expect("validated count"),
        }
    }
}

/// A command or state the fins and propellers cannot take.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceError {
    /// Not one angle per fin and one rpm per propeller.
    #[error(
        "expected {fins} fin angle(s) and {propellers} propeller rpm(s), got {got_fins} and {got_propellers}"
    )]
    Count {
        /// Fins of the layout.
        fins: usize,
        /// Propellers of the layout.
        propellers: usize,
        /// Angles given.
        got_fins: usize,
        /// Revolutions given.
        got_propellers: usize,
    },
    /// A value is NaN or infinite.
    #[error("{actuator}: {quantity} is not finite: {value}")]
    NonFinite {
        /// The fin's or propeller's name.
        actuator: String,
        /// `angle_rad` or `rpm`.
        quantity: &'static str,
        /// The value.
        value: f64,
    },
}

/// The actuators of a [`Surfaces`] layout with their states (module docs).
#[derive(Debug, Clone)]
pub struct SurfaceStage {
    surfaces: Surfaces,
    state: SurfaceState,
    command: SurfaceCommand,
    /// Commands beyond an angle or rpm limit so far (each clipped).
    beyond: u64,
}

impl SurfaceStage {
    /// The layout at rest: every angle and every revolution zero.
    pub fn new(surfaces: Surfaces) -> Self {
        let zero = SurfaceCommand::zeros(&surfaces);
        Self {
            surfaces,
            state: zero,
            command: zero,
            beyond: 0,
        }
    }

    /// The layout.
    pub fn surfaces(&self) -> &Surfaces {
        &self.surfaces
    }

    /// The states now.
    pub fn state(&self) -> &SurfaceState {
        &self.state
    }

    /// Replaces the states (each clipped to its limit), e.g. a cruise to
    /// start from.
    pub fn set_state(&mut self, state: &SurfaceState) -> Result<(), SurfaceError> {
        self.check(state)?;
        self.state = self.clipped(state).0;
        Ok(())
    }

    /// The command held now.
    pub fn command_held(&self) -> &SurfaceCommand {
        &self.command
    }

    /// Commands beyond an angle or rpm limit so far (each was clipped).
    pub fn commands_beyond_limits(&self) -> u64 {
        self.beyond
    }

    /// Takes the period's command: one angle per fin and one rpm per
    /// propeller, all finite (else refused, naming the first bad one); each
    /// clipped to its limit and counted when it was beyond.
    pub fn command(&mut self, cmd: &SurfaceCommand) -> Result<(), SurfaceError> {
        self.check(cmd)?;
        let (clipped, beyond) = self.clipped(cmd);
        self.command = clipped;
        self.beyond += beyond;
        Ok(())
    }

    fn check(&self, cmd: &SurfaceCommand) -> Result<(), SurfaceError> {
        let s = &self.surfaces;
        if cmd.angle_rad.len() != s.fins().len() || cmd.rpm.len() != s.propellers().len() {
            return Err(SurfaceError::Count {
                fins: s.fins().len(),
                propellers: s.propellers().len(),
                got_fins: cmd.angle_rad.len(),
                got_propellers: cmd.rpm.len(),
            });
        }
        for (k, &x) in cmd.angle_rad.iter().chain(cmd.rpm.iter()).enumerate() {
            if !x.is_finite() {
                // The names only for the message: a finite command (every
                // period) allocates nothing.
                return Err(SurfaceError::NonFinite {
                    actuator: s.names().swap_remove(k),
                    quantity: if k < s.fins().len() {
                        "angle_rad"
                    } else {
                        "rpm"
                    },
                    value: x,
                });
            }
        }
        Ok(())
    }

    /// `cmd` within the limits, and how many entries were beyond them.
    fn clipped(&self, cmd: &SurfaceCommand) -> (SurfaceCommand, u64) {
        let mut out = *cmd;
        let mut beyond = 0;
        for (a, f) in out.angle_rad.iter_mut().zip(self.surfaces.fins()) {
            if a.abs() > f.angle_max_rad {
                beyond += 1;
                *a = a.clamp(-f.angle_max_rad, f.angle_max_rad);
            }
        }
        for (n, p) in out.rpm.iter_mut().zip(self.surfaces.propellers()) {
            if n.abs() > p.rpm_max {
                beyond += 1;
                *n = n.clamp(-p.rpm_max, p.rpm_max);
            }
        }
        (out, beyond)
    }

    /// Moves every state on by `dt_s` toward the held command: the exact
    /// step of the first-order response ẋ = (x_c − x)/T with x_c constant,
    ///
    /// ```text
    /// x ← x_c + (x − x_c) e^(−dt/T)   (T = 0: x ← x_c)
    /// ```
    ///
    /// a fin's change then limited to rate_max · dt. The command is within
    /// the limits, so the state stays within them.
    pub fn advance(&mut self, dt_s: f64) {
        let lag = |x: f64, target: f64, t: f64| {
            if t > 0.0 {
                target + (x - target) * (-dt_s / t).exp()
            } else {
                target
            }
        };
        for ((x, c), f) in self
            .state
            .angle_rad
            .iter_mut()
            .zip(self.command.angle_rad.iter())
            .zip(self.surfaces.fins())
        {
            let step = lag(*x, *c, f.time_constant_s) - *x;
            let max = f.rate_max_rad_s.unwrap_or(f64::INFINITY) * dt_s;
            *x += step.clamp(-max, max);
        }
        for ((x, c), p) in self
            .state
            .rpm
            .iter_mut()
            .zip(self.command.rpm.iter())
            .zip(self.surfaces.propellers())
        {
            *x = lag(*x, *c, p.time_constant_s);
        }
    }

    /// The wrench of the fins and propellers at their states now, on a
    /// vehicle moving at ν (over ground) and ν_r (through the water):
    /// Σ [`fin_force`] + Σ [`super::Propeller::wrench`].
    pub fn wrench(&self, nu: &Vector6<f64>, nu_r: &Vector6<f64>) -> BodyWrench {
        self.wrench_of(&self.state, nu, nu_r)
    }

    /// The wrench the fins and propellers would make at `state` (e.g. the
    /// command held, for the wrench asked for).
    pub fn wrench_of(
        &self,
        state: &SurfaceState,
        nu: &Vector6<f64>,
        nu_r: &Vector6<f64>,
    ) -> BodyWrench {
        let rho = self.surfaces.water_density_kg_m3();
        let mut tau = Vector6::zeros();
        for (f, &a) in self.surfaces.fins().iter().zip(state.angle_rad.iter()) {
            tau += fin_force(f, a, rho, nu_r);
        }
        for (p, &n) in self.surfaces.propellers().iter().zip(state.rpm.iter()) {
            tau += p.wrench(n, advance_speed(p.advance_speed, nu, nu_r), rho);
        }
        BodyWrench(tau)
    }

    /// The states as a log's actuator columns, in the layout's order
    /// (fins, then propellers): `thrust_n` is a fin's lift along its lift
    /// direction or a propeller's thrust on the hull, (1 − t) T, at ν and
    /// ν_r; `tilt_rad` a fin's angle (0 for a propeller).
    pub fn log_state(&self, nu: &Vector6<f64>, nu_r: &Vector6<f64>) -> ActuatorState {
        let s = &self.surfaces;
        let rho = s.water_density_kg_m3();
        let n = s.len();
        let mut out = ActuatorState::zeros(n).expect("validated count");
        for (k, (f, &a)) in s.fins().iter().zip(self.state.angle_rad.iter()).enumerate() {
            let w = fin_force(f, a, rho, nu_r);
            let l = f.lift_direction;
            out.thrust_n[k] = w[0] * l[0] + w[1] * l[1] + w[2] * l[2];
            out.tilt_rad[k] = a;
        }
        let n_f = s.fins().len();
        for (k, (p, &r)) in s.propellers().iter().zip(self.state.rpm.iter()).enumerate() {
            let (t, _) = super::open_water(p, r, advance_speed(p.advance_speed, nu, nu_r), rho);
            out.thrust_n[n_f + k] = (1.0 - p.thrust_deduction) * t;
        }
        out
    }
}

/// The speed a propeller's advance ratio is taken from.
fn advance_speed(kind: AdvanceSpeed, nu: &Vector6<f64>, nu_r: &Vector6<f64>) -> f64 {
    match kind {
        AdvanceSpeed::ThroughWater => nu_r.fixed_rows::<3>(0).norm(),
        AdvanceSpeed::OverGround => nu.fixed_rows::<3>(0).norm(),
    }
}
