//! Nonlinear model-predictive control of the thrusters (the paper's future
//! work): [`Nmpc`] plans the thrusters' commands over a horizon on the
//! nominal 6-DOF model with the actuator dynamics, within the thrust and
//! tilt-rate limits, and commands the thrusters directly (no allocator in
//! its loop). Any layout of 1..=[`MAX_THRUSTERS`] thrusters, each fixed
//! (one force component along its direction; a thrust, no tilt) or
//! tilting (two components in its tilt plane; a thrust and a tilt): the
//! HM-AUV's three tilting thrusters, the BlueROV2 Heavy's eight fixed ones,
//! or a mix.
//!
//! * **Model** ([`prediction`]): η, ν from [`Vehicle::acceleration`] (one
//!   model), the thrusters' configuration matrix B (given as data,
//!   [`ThrusterModel`]: this crate does not depend on `hmauv-alloc`), the
//!   thrust lag and the servo.
//! * **Decision variables**: per stage, every thruster's thrust command
//!   f_cmd, then every tilting thruster's tilt rate ω (for three tilting
//!   thrusters [f₁ f₂ f₃ ω₁ ω₂ ω₃]), piecewise constant over a stage.
//! * **Constraints, exact**: signed thrust in [f_min, f_max] — for
//!   f_min = −f_max this is exactly the disc ‖(f_a, f_b)‖ ≤ f_max in the
//!   tilt plane, since (f, α) and (−f, α + π) are the same force; for a
//!   fixed thruster it is the segment of forces along its direction — and
//!   |ω| ≤ ω_max. Both are a box, projected onto exactly by PANOC; no
//!   augmented-Lagrangian layer is needed, and every iterate PANOC returns
//!   is feasible. The tilt command sent for a control period T_c is
//!   α_now + ω₀ T_c, so it is within ω_max T_c of the servo's angle by
//!   construction; a fixed thruster's tilt command is 0 (it has no servo;
//!   the actuators ignore it).
//! * **Solver**: `optimization_engine` (OpEn) PANOC with L-BFGS; cost and
//!   gradient from [`prediction::Predictor`] (exact, discrete adjoint).
//!   Warm start: the previous solution shifted by the elapsed control
//!   period (a fraction T_c/T_s of a stage, by linear interpolation
//!   between stages; exactly one stage when T_c = T_s), the last stage
//!   repeated.
//! * **Reference**: the controller reads the reference over the horizon
//!   through [`ReferencePreview`].
//!
//! Deterministic: the solver stops on its tolerance or its iteration
//! limit, never on time, so a rerun gives the same commands bit for bit.
//! Solve times are measured (wall clock) and reported apart
//! ([`SolveLog`]).

mod config;
pub mod prediction;
mod thrusters;

use std::time::Instant;

use hmauv_model::wrap_angle;
use hmauv_model::{BodyWrench, CoriolisModel, Jacobian, Vehicle};
use nalgebra::Vector6;
use optimization_engine::constraints::Rectangle;
use optimization_engine::panoc::{PANOCCache, PANOCOptimizer};
use optimization_engine::{Problem, SolverError};

use hmauv_alloc::{ActuatorState, Command};
use hmauv_model::PerThruster;

use crate::interface::{ControlError, Measurement, Reference, check_finite};
pub use config::{NmpcConfig, NmpcError};
use prediction::{MAX_THRUSTERS, PredState, Predictor, StageReference, Weights, Workspace};
pub use thrusters::{ThrusterKind, ThrusterLimits, ThrusterModel};

/// The reference over the horizon: η_d, η̇_d, η̈_d at any time ahead
/// (implemented by the trajectories of `hmauv-scenarios`).
pub trait ReferencePreview {
    /// The reference at time `t_s`, s.
    fn reference_at(&self, t_s: f64) -> Reference;
}

/// Solve statistics of a run: iterations (deterministic) and wall-clock
/// solve times (not deterministic).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SolveLog {
    /// PANOC iterations of each solve.
    pub iterations: Vec<u32>,
    /// Wall-clock time of each solve, s.
    pub solve_time_s: Vec<f64>,
    /// Solves stopped by the iteration limit.
    pub not_converged: u64,
}

/// The message of a solver error.
fn solver_reason(e: SolverError) -> &'static str {
    match e {
        SolverError::Cost(m)
        | SolverError::NotFiniteComputation(m)
        | SolverError::ProjectionFailed(m)
        | SolverError::LinearAlgebraFailure(m)
        | SolverError::InvalidProblemState(m) => m,
    }
}

/// The NMPC (module docs).
pub struct Nmpc {
    config: NmpcConfig,
    model: ThrusterModel,
    predictor: Predictor,
    ws: std::sync::Mutex<Workspace>,
    cache: PANOCCache,
    /// The current plan (scaled), and whether it is one.
    z: Vec<f64>,
    planned: bool,
    /// Scratch for the warm start.
    z_shift: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// The last thrust command, N.
    last_thrust_cmd_n: [f64; MAX_THRUSTERS],
    log: SolveLog,
}

impl std::fmt::Debug for Nmpc {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Nmpc")
            .field("config", &self.config)
            .field("planned", &self.planned)
            .finish_non_exhaustive()
    }
}

impl Clone for Nmpc {
    /// A copy in the freshly built state (the solver's cache is not
    /// copyable; a clone starts cold, as after [`Nmpc::reset`]).
    fn clone(&self) -> Self {
        Self::new(
            self.predictor.vehicle.clone(),
            self.model.clone(),
            self.config,
        )
        .expect("a built NMPC's settings are valid")
    }
}

impl Nmpc {
    /// An NMPC on the nominal `vehicle` (skew-symmetric Coriolis model)
    /// with the thrusters `model`.
    pub fn new(
        vehicle: Vehicle,
        model: ThrusterModel,
        config: NmpcConfig,
    ) -> Result<Self, NmpcError> {
        let c = &config;
        let stages = c.stages()?;
        if vehicle.coriolis_model() != CoriolisModel::SkewSymmetric {
            return Err(NmpcError::Unsupported(
                "the prediction needs the skew-symmetric Coriolis model (simulation.coriolis = \"skew_symmetric\")",
            ));
        }
        model.validate()?;
        let scale = model
            .thrusters
            .iter()
            .map(|t| t.thrust_max_n.max(-t.thrust_min_n))
            .fold(0.0, f64::max);
        let weights = Weights {
            eta: Vector6::from(c.eta_weight),
            nu: Vector6::from(c.nu_weight),
            thrust_rate: c.thrust_rate_weight,
            tilt_rate: c.tilt_rate_weight,
            terminal_factor: c.terminal_factor,
        };
        let predictor = Predictor::new(
            vehicle, &model, stages, c.stage_s, c.substeps, scale, weights,
        );
        let n = predictor.n_vars();
        let nu = predictor.nu_stage;
        let mut lower = vec![0.0; n];
        let mut upper = vec![0.0; n];
        for k in 0..stages {
            for (i, t) in model.thrusters.iter().enumerate() {
                lower[k * nu + i] = t.thrust_min_n / scale;
                upper[k * nu + i] = t.thrust_max_n / scale;
                if let Some(s) = predictor.tilt_slot[i] {
                    lower[k * nu + s] = -1.0;
                    upper[k * nu + s] = 1.0;
                }
            }
        }
        Ok(Self {
            config,
            model,
            ws: std::sync::Mutex::new(Workspace::new(stages, c.substeps)),
            cache: PANOCCache::new(n, c.tolerance, c.lbfgs_memory),
            z: vec![0.0; n],
            planned: false,
            z_shift: vec![0.0; n],
            lower,
            upper,
            last_thrust_cmd_n: [0.0; MAX_THRUSTERS],
            log: SolveLog::default(),
            predictor,
        })
    }

    /// A short name.
    pub fn name(&self) -> &str {
        "nmpc"
    }

    /// The settings.
    pub fn config(&self) -> &NmpcConfig {
        &self.config
    }

    /// The thruster model.
    pub fn thruster_model(&self) -> &ThrusterModel {
        &self.model
    }

    /// Stages in the horizon.
    pub fn stages(&self) -> usize {
        self.predictor.stages
    }

    /// Decision variables per stage: every thruster's thrust command, then
    /// every tilting thruster's tilt rate.
    pub fn vars_per_stage(&self) -> usize {
        self.predictor.nu_stage
    }

    /// The number of thrusters, m.
    pub fn thrusters(&self) -> usize {
        self.predictor.thrusters
    }

    /// The solve statistics so far.
    pub fn solve_log(&self) -> &SolveLog {
        &self.log
    }

    /// The current plan, scaled: per stage, thrust commands / f_s, then the
    /// tilting thrusters' tilt rates / ω_max.
    pub fn plan_scaled(&self) -> &[f64] {
        &self.z
    }

    /// The predicted states of the last solve's plan.
    pub fn predicted_states(&mut self) -> Vec<PredState> {
        self.ws
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .states()
            .to_vec()
    }

    /// Sets the disturbance wrench d̂ (body frame, N and N·m) the prediction
    /// adds to the thrusters' B u over the whole horizon, for the next
    /// plans: a disturbance observer's estimate makes the NMPC offset-free
    /// against a constant unmodelled wrench. Zero after construction and
    /// [`Nmpc::reset`]. Refuses a non-finite wrench.
    pub fn set_disturbance(&mut self, t_s: f64, d: &BodyWrench) -> Result<(), ControlError> {
        check_finite(t_s, "disturbance", &d.0)?;
        self.predictor.disturbance = d.0;
        self.ws
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .invalidate();
        Ok(())
    }

    /// Takes the limits of `layout`, the thrusters this NMPC was built on
    /// with a reported fault's limits
    /// ([`hmauv_alloc::FaultSet::allocator_layout`]): each thruster's
    /// thrust bounds, in the plan and in its commands (0 and 0: lost), and
    /// each servo's rate bound, as a share of the rate the prediction was
    /// built with (a stuck servo's ≈ 0). The thrust scale and the
    /// prediction's lags are kept, and the plan is started afresh within
    /// the new bounds. Refuses a layout of another thruster count.
    pub fn reconfigure(&mut self, layout: &hmauv_alloc::Layout) -> Result<(), NmpcError> {
        let p = &self.predictor;
        if layout.len() != p.thrusters {
            return Err(NmpcError::Unsupported(
                "a reconfigured layout must keep the thrusters",
            ));
        }
        let nu = p.nu_stage;
        let stages = p.stages;
        for (i, t) in layout.thrusters().iter().enumerate() {
            let lim = &mut self.model.thrusters[i];
            lim.thrust_min_n = t.thrust_min_n();
            lim.thrust_max_n = t.thrust_max_n();
            let share = match (t.servo(), p.tilt_slot[i]) {
                (Some(servo), Some(_)) if p.rate_scale_rad_s[i] > 0.0 => {
                    (servo.tilt_rate_max_rad_s / p.rate_scale_rad_s[i]).min(1.0)
                }
                _ => 1.0,
            };
            for k in 0..stages {
                self.lower[k * nu + i] = t.thrust_min_n() / p.thrust_scale_n;
                self.upper[k * nu + i] = t.thrust_max_n() / p.thrust_scale_n;
                if let Some(s) = p.tilt_slot[i] {
                    self.lower[k * nu + s] = -share;
                    self.upper[k * nu + s] = share;
                }
            }
        }
        for (z, (lo, hi)) in self.z.iter_mut().zip(self.lower.iter().zip(&self.upper)) {
            *z = z.clamp(*lo, *hi);
        }
        Ok(())
    }

    /// Forgets the plan, the last command and the statistics.
    pub fn reset(&mut self) {
        self.predictor.disturbance = Vector6::zeros();
        self.z.iter_mut().for_each(|v| *v = 0.0);
        self.planned = false;
        self.last_thrust_cmd_n = [0.0; MAX_THRUSTERS];
        self.log = SolveLog::default();
    }

    /// The cost and gradient of a plan `z` (scaled) from the problem of the
    /// last [`Nmpc::plan`] call (or of [`Nmpc::set_problem`]); for tests.
    pub fn cost_gradient(&mut self, z: &[f64], grad: &mut [f64]) -> Result<f64, &'static str> {
        self.predictor.cost_gradient(
            z,
            self.ws
                .get_mut()
                .unwrap_or_else(std::sync::PoisonError::into_inner),
            grad,
        )
    }

    /// The cost of a plan `z` (scaled); see [`Nmpc::cost_gradient`].
    pub fn cost(&mut self, z: &[f64]) -> Result<f64, &'static str> {
        self.predictor.cost(
            z,
            self.ws
                .get_mut()
                .unwrap_or_else(std::sync::PoisonError::into_inner),
        )
    }

    /// Lower and upper bounds of the scaled decision variables.
    pub fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }

    /// Sets up the problem of time `t_s`: the initial state from the
    /// measurement and the thrusters, the references at the end of each
    /// stage from `preview` (angles shifted by whole turns so that the
    /// error now is within (−π, π]). `thrusters` has one entry per thruster
    /// (refused otherwise); a fixed thruster's tilt is taken as 0.
    pub fn set_problem(
        &mut self,
        t_s: f64,
        preview: &dyn ReferencePreview,
        measured: &Measurement,
        thrusters: &ActuatorState,
    ) -> Result<(), ControlError> {
        let m = self.predictor.thrusters;
        for got in [thrusters.thrust_n.len(), thrusters.tilt_rad.len()] {
            if got != m {
                return Err(ControlError::ThrusterCount {
                    t_s,
                    expected: m,
                    got,
                });
            }
        }
        let ws = self
            .ws
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        ws.invalidate();
        let eta = measured.eta().0;
        let mut x0 = PredState::zeros();
        x0.eta = eta;
        x0.nu = measured.nu().0;
        for i in 0..m {
            x0.thrust_n[i] = thrusters.thrust_n[i];
            if self.predictor.tilt_slot[i].is_some() {
                x0.tilt_rad[i] = thrusters.tilt_rad[i];
            }
        }
        ws.x0 = x0;
        ws.prev_thrust_cmd_n = self.last_thrust_cmd_n;
        let r0 = preview.reference_at(t_s);
        let mut turns = [0.0; 3];
        for (i, turn) in turns.iter_mut().enumerate() {
            let d = eta[3 + i] - r0.eta_d.0[3 + i];
            *turn = core::f64::consts::TAU * (d / core::f64::consts::TAU).round();
        }
        for k in 0..self.predictor.stages {
            let t = t_s + (k + 1) as f64 * self.config.stage_s;
            let r = preview.reference_at(t);
            check_finite(t, "eta_d", &r.eta_d.0)?;
            check_finite(t, "eta_d_dot", &r.eta_d_dot.0)?;
            let nu_d = Jacobian::new(&r.eta_d.attitude())
                .map_err(|source| ControlError::Singularity { t_s: t, source })?
                .body_velocity(&r.eta_d_dot);
            let mut eta_d = r.eta_d.0;
            for i in 0..3 {
                eta_d[3 + i] += turns[i];
            }
            ws.refs[k] = StageReference {
                eta_d,
                nu_d: nu_d.0,
            };
        }
        Ok(())
    }

    /// Plans the horizon at time `t_s` and returns the commands for the
    /// control period `dt_s` that starts now (module docs).
    pub fn plan(
        &mut self,
        t_s: f64,
        dt_s: f64,
        preview: &dyn ReferencePreview,
        measured: &Measurement,
        thrusters: &ActuatorState,
    ) -> Result<Command, ControlError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ControlError::InvalidPeriod { t_s, dt_s });
        }
        check_finite(t_s, "eta", &measured.eta().0)?;
        check_finite(t_s, "nu", &measured.nu().0)?;
        for (quantity, v) in [
            ("thrust_n", thrusters.thrust_n.as_slice()),
            ("tilt_rad", thrusters.tilt_rad.as_slice()),
        ] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(ControlError::NonFinite {
                    t_s,
                    quantity,
                    index,
                    value: v[index],
                });
            }
        }
        self.set_problem(t_s, preview, measured, thrusters)?;
        self.warm_start(dt_s);
        let started = Instant::now();
        let status = self.solve();
        let elapsed = started.elapsed().as_secs_f64();
        let status = status.map_err(|e| ControlError::Solver {
            t_s,
            reason: solver_reason(e),
        })?;
        self.planned = true;
        self.log
            .iterations
            .push(u32::try_from(status.iterations()).unwrap_or(u32::MAX));
        self.log.solve_time_s.push(elapsed);
        if !status.has_converged() {
            self.log.not_converged += 1;
        }
        let p = &self.predictor;
        let mut cmd = Command {
            thrust_n: PerThruster::filled(p.thrusters).expect("at most MAX_THRUSTERS"),
            tilt_rad: PerThruster::filled(p.thrusters).expect("at most MAX_THRUSTERS"),
        };
        for (i, lim) in self.model.thrusters.iter().enumerate() {
            cmd.thrust_n[i] =
                (self.z[i] * p.thrust_scale_n).clamp(lim.thrust_min_n, lim.thrust_max_n);
            if let Some(s) = p.tilt_slot[i] {
                let omega = self.z[s].clamp(-1.0, 1.0) * p.rate_scale_rad_s[i];
                cmd.tilt_rad[i] = wrap_angle(thrusters.tilt_rad[i] + omega * dt_s);
            }
        }
        self.last_thrust_cmd_n[..p.thrusters].copy_from_slice(&cmd.thrust_n);
        Ok(cmd)
    }

    /// The initial guess: the previous plan shifted by `dt_s` (module
    /// docs), or, before the first plan, the thrust now held and the
    /// servos still.
    fn warm_start(&mut self, dt_s: f64) {
        let n = self.predictor.stages;
        let nu = self.predictor.nu_stage;
        if self.planned {
            let beta = (dt_s / self.config.stage_s).min(1.0);
            for k in 0..n {
                let next = (k + 1).min(n - 1);
                for j in 0..nu {
                    let a = self.z[k * nu + j];
                    let b = self.z[next * nu + j];
                    self.z_shift[k * nu + j] = a + beta * (b - a);
                }
            }
            std::mem::swap(&mut self.z, &mut self.z_shift);
        } else {
            let x0 = self
                .ws
                .get_mut()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .x0;
            for k in 0..n {
                for i in 0..self.predictor.thrusters {
                    self.z[k * nu + i] = x0.thrust_n[i] / self.predictor.thrust_scale_n;
                    if let Some(s) = self.predictor.tilt_slot[i] {
                        self.z[k * nu + s] = 0.0;
                    }
                }
            }
        }
        for (v, (lo, hi)) in self.z.iter_mut().zip(self.lower.iter().zip(&self.upper)) {
            *v = v.clamp(*lo, *hi);
        }
    }

    /// Solves the problem of the last [`Nmpc::set_problem`] from the plan
    /// `z0` (scaled; projected onto the box first), without a warm start;
    /// the solution is then [`Nmpc::plan_scaled`]. Returns PANOC's
    /// iterations and whether it converged. For tests and benchmarks.
    pub fn solve_from(&mut self, z0: &[f64]) -> Result<(usize, bool), ControlError> {
        for (i, v) in self.z.iter_mut().enumerate() {
            *v = z0[i].clamp(self.lower[i], self.upper[i]);
        }
        let s = self.solve().map_err(|e| ControlError::Solver {
            t_s: f64::NAN,
            reason: solver_reason(e),
        })?;
        Ok((s.iterations(), s.has_converged()))
    }

    /// PANOC from the current `z`.
    fn solve(&mut self) -> Result<optimization_engine::core::SolverStatus, SolverError> {
        let bounds = Rectangle::new(Some(&self.lower), Some(&self.upper));
        let predictor = &self.predictor;
        let ws = &self.ws;
        let df = |u: &[f64], grad: &mut [f64]| -> Result<(), SolverError> {
            predictor
                .cost_gradient(
                    u,
                    &mut ws.lock().unwrap_or_else(std::sync::PoisonError::into_inner),
                    grad,
                )
                .map(|_| ())
                .map_err(SolverError::Cost)
        };
        let f = |u: &[f64], c: &mut f64| -> Result<(), SolverError> {
            *c = predictor
                .cost(
                    u,
                    &mut ws.lock().unwrap_or_else(std::sync::PoisonError::into_inner),
                )
                .map_err(SolverError::Cost)?;
            Ok(())
        };
        let problem = Problem::new(&bounds, df, f);
        let mut opt =
            PANOCOptimizer::new(problem, &mut self.cache).with_max_iter(self.config.max_iterations);
        let status = opt.solve(&mut self.z)?;
        // Leave the workspace with the rollout of the returned plan.
        self.predictor
            .rollout(
                &self.z,
                self.ws
                    .get_mut()
                    .unwrap_or_else(std::sync::PoisonError::into_inner),
            )
            .map_err(SolverError::Cost)?;
        Ok(status)
    }
}
