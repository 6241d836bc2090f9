//! The NMPC's prediction model and its exact gradient (a hand-written
//! discrete adjoint).
//!
//! State x = (η, ν, f, α): the pose (NED position, zyx Euler angles), the
//! body velocity, the m thrusts (N) and the tilts (rad) of the tilting
//! thrusters (a fixed thruster has no tilt: its entry stays 0). Input per
//! stage: each thruster's thrust command f_cmd (N), then each tilting
//! thruster's tilt rate ω (rad/s). One integration step of length h (the
//! stage split into `substeps`):
//!
//! ```text
//! η⁺ = η + h J(η) ν                                   (explicit Euler)
//! ν⁺ = ν + h ν̇(ν, Θ, τ),  τ = B u(f, α)                (Vehicle::acceleration)
//! f⁺ = f_cmd + (f − f_cmd) e^{−h/T}                    (thrust lag, exact)
//! α⁺ = α + h ω                                         (servo at rate ω, exact)
//! ```
//!
//! with u the force components, thruster by thruster: (f cos α, f sin α)
//! in a tilting thruster's tilt plane, f along a fixed thruster's
//! direction, and B (6 × c, c = Σ components) the configuration matrix
//! (Fossen 2021, Eq. 11.3: column [ê; r × ê] per component). ν̇ is the model's
//! own [`Vehicle::acceleration`] (still water); its derivatives are written
//! here from the same terms (C(ν)ν from p = Mν, D(ν)ν, g(η)) and are checked
//! against finite differences (`val_gradient_matches_finite_differences`).
//!
//! Cost: at the end of every stage k = 1…N,
//! ½ Σ q_η,i (η_i − η_d,i)² + ½ Σ q_ν,i (ν_i − ν_d,i)² (the last stage
//! times `terminal_factor`), plus ½ r_f Σ (Δf_cmd / f_s)² (thrust command
//! change between stages, the first against the previous command) and
//! ½ r_ω Σ (ω / ω_max)² over the tilting thrusters. Decision variables are
//! scaled: z_f = f_cmd / f_s with f_s = max(|f_min|, f_max) over all
//! thrusters, z_ω = ω / ω_max.
//!
//! Storage is fixed-capacity ([`MAX_THRUSTERS`] thrusters,
//! [`MAX_COMPONENTS`] components): the rollout and the adjoint allocate
//! nothing. Sums over B's columns run in column order j = 0, 1, …, c − 1,
//! the order of nalgebra's static matrix–vector product, so that the
//! three-thruster layout predicts the same bits as before the layout was
//! generalised.

use hmauv_model::frames::{EulerTrig, EulerZyx, rotation_from_trig, t_from_trig};
use hmauv_model::{BodyVelocity, BodyWrench, Vehicle};

use super::{ThrusterKind, ThrusterModel};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The most thrusters the NMPC plans for.
pub const MAX_THRUSTERS: usize = 16;

/// The most force components (columns of B): every thruster tilting.
pub const MAX_COMPONENTS: usize = 2 * MAX_THRUSTERS;

/// One predicted state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredState {
    /// η: NED position, m; zyx Euler angles, rad (not wrapped).
    pub eta: Vector6<f64>,
    /// ν, m/s and rad/s.
    pub nu: Vector6<f64>,
    /// Thrusts, N, in thruster order (entries past the layout's m are 0).
    pub thrust_n: [f64; MAX_THRUSTERS],
    /// Tilts, rad (not wrapped), in thruster order; 0 for a fixed thruster
    /// and past the layout's m.
    pub tilt_rad: [f64; MAX_THRUSTERS],
}

impl PredState {
    /// All zeros.
    pub fn zeros() -> Self {
        Self {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
            thrust_n: [0.0; MAX_THRUSTERS],
            tilt_rad: [0.0; MAX_THRUSTERS],
        }
    }
}

/// The adjoint of a [`PredState`] (same layout).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Adjoint {
    eta: Vector6<f64>,
    nu: Vector6<f64>,
    thrust: [f64; MAX_THRUSTERS],
    tilt: [f64; MAX_THRUSTERS],
}

impl Adjoint {
    fn zeros() -> Self {
        Self {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
            thrust: [0.0; MAX_THRUSTERS],
            tilt: [0.0; MAX_THRUSTERS],
        }
    }
}

/// The reference at the end of one stage: η_d (angles unwrapped to the
/// measured ones) and ν_d = J(η_d)⁻¹ η̇_d.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageReference {
    /// η_d.
    pub eta_d: Vector6<f64>,
    /// ν_d.
    pub nu_d: Vector6<f64>,
}

/// Weights of the cost (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// q_η per DOF.
    pub eta: Vector6<f64>,
    /// q_ν per DOF.
    pub nu: Vector6<f64>,
    /// r_f: change of the (scaled) thrust command between stages.
    pub thrust_rate: f64,
    /// r_ω: (scaled) tilt rate.
    pub tilt_rate: f64,
    /// Multiplier of the last stage's tracking weights.
    pub terminal_factor: f64,
}

/// Everything the prediction needs that does not change between solves.
#[derive(Debug, Clone)]
pub struct Predictor {
    pub(crate) vehicle: Vehicle,
    /// B's columns (the first `components`), each [ê; r × ê].
    b_cols: [[f64; 6]; MAX_COMPONENTS],
    components: usize,
    /// m: the number of thrusters.
    pub(crate) thrusters: usize,
    /// Each thruster's first column of B.
    offset: [usize; MAX_THRUSTERS],
    /// Each thruster's tilt-rate slot in a stage's decision variables
    /// (after the m thrust commands), `None` for a fixed thruster.
    pub(crate) tilt_slot: [Option<usize>; MAX_THRUSTERS],
    /// Decision variables per stage: m thrust commands, then one tilt rate
    /// per tilting thruster.
    pub(crate) nu_stage: usize,
    /// M (for the Coriolis derivative), M⁻¹.
    m: Matrix6<f64>,
    m_inv: Matrix6<f64>,
    /// (W − B), and L = W r_g − B r_b.
    w_minus_b: f64,
    lever: Vector3<f64>,
    pub(crate) stages: usize,
    pub(crate) substeps: usize,
    /// Integration step h, s.
    pub(crate) h_s: f64,
    /// e^{−h/T_i}.
    decay: [f64; MAX_THRUSTERS],
    /// f_s, N.
    pub(crate) thrust_scale_n: f64,
    /// Bounds of the scaled thrust commands, [f_min, f_max] / f_s.
    pub(crate) thrust_bounds: [(f64, f64); MAX_THRUSTERS],
    /// ω_max, rad/s, per thruster (0 for a fixed thruster).
    pub(crate) rate_scale_rad_s: [f64; MAX_THRUSTERS],
    pub(crate) weights: Weights,
    /// d̂, body frame, N and N·m: a disturbance wrench held over the horizon
    /// (from a disturbance observer; zero without one). Constant, so it
    /// adds to τ and leaves every derivative of the prediction unchanged.
    pub(crate) disturbance: Vector6<f64>,
}

/// Per-solve data: the initial state, the references, the previous thrust
/// command, and the rollout's storage.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// x₀.
    pub x0: PredState,
    /// One per stage end.
    pub refs: Vec<StageReference>,
    /// The thrust command before the horizon, N, in thruster order.
    pub prev_thrust_cmd_n: [f64; MAX_THRUSTERS],
    xs: Vec<PredState>,
    /// The trigonometry and matrices of each step's start state (for the
    /// adjoint).
    locals: Vec<Local>,
    /// The plan of the rollout in `xs`, when `rolled_valid`: the solver
    /// asks for the cost and then the gradient at the same point, which
    /// then rolls out once. Kept (not dropped) when invalid, so that only
    /// the first rollout allocates it.
    rolled: Vec<f64>,
    rolled_valid: bool,
}

impl Workspace {
    /// Storage for `stages` × `substeps` steps.
    pub fn new(stages: usize, substeps: usize) -> Self {
        Self {
            x0: PredState::zeros(),
            refs: vec![
                StageReference {
                    eta_d: Vector6::zeros(),
                    nu_d: Vector6::zeros()
                };
                stages
            ],
            prev_thrust_cmd_n: [0.0; MAX_THRUSTERS],
            xs: vec![PredState::zeros(); stages * substeps + 1],
            locals: vec![Local::zeros(); stages * substeps],
            rolled: Vec::new(),
            rolled_valid: false,
        }
    }

    /// Forgets the stored rollout: to be called whenever `x0` or `refs`
    /// change.
    pub fn invalidate(&mut self) {
        self.rolled_valid = false;
    }

    /// The predicted states of the last rollout (x₀ and the end of every
    /// integration step).
    pub fn states(&self) -> &[PredState] {
        &self.xs
    }
}

/// T(Θ) with cos θ held away from zero: only for iterates the solver
/// tries on its way (a plan through θ = ±90° is never the solution for a
/// reference within the Euler chart), so that every plan has a finite
/// cost. Outside 1 mrad of ±90° the model's own T(Θ) is used.
fn guarded_t(trig: &EulerTrig) -> Matrix3<f64> {
    let (sphi, cphi) = trig.roll();
    let (sth, cth) = trig.pitch();
    let cth = if cth >= 0.0 {
        cth.max(1e-3)
    } else {
        cth.min(-1e-3)
    };
    let tth = sth / cth;
    Matrix3::new(
        1.0,
        sphi * tth,
        cphi * tth,
        0.0,
        cphi,
        -sphi,
        0.0,
        sphi / cth,
        cphi / cth,
    )
}

/// Trigonometry and matrices of one state, shared by the step and its adjoint.
#[derive(Debug, Clone, Copy)]
struct Local {
    trig: EulerTrig,
    r: Matrix3<f64>,
    t: Matrix3<f64>,
    /// (cos α_i, sin α_i) of each tilting thruster ((1, 0) for a fixed one).
    dir: [(f64, f64); MAX_THRUSTERS],
}

impl Local {
    fn zeros() -> Self {
        Self {
            trig: EulerTrig::new(&EulerZyx::new(0.0, 0.0, 0.0)),
            r: Matrix3::identity(),
            t: Matrix3::identity(),
            dir: [(1.0, 0.0); MAX_THRUSTERS],
        }
    }
}

impl Predictor {
    /// `stage_s` split into `substeps` integration steps; the thrusters
    /// (`model`, validated by [`super::Nmpc::new`]: 1..=[`MAX_THRUSTERS`]
    /// of them, B 6 × Σ components, finite) and the thrust scale f_s (N).
    pub(crate) fn new(
        vehicle: Vehicle,
        model: &ThrusterModel,
        stages: usize,
        stage_s: f64,
        substeps: usize,
        thrust_scale_n: f64,
        weights: Weights,
    ) -> Self {
        let h_s = stage_s / substeps as f64;
        let hs = vehicle.hydrostatic();
        let m = model.thrusters.len();
        let mut offset = [0; MAX_THRUSTERS];
        let mut tilt_slot = [None; MAX_THRUSTERS];
        let mut decay = [0.0; MAX_THRUSTERS];
        let mut thrust_bounds = [(0.0, 0.0); MAX_THRUSTERS];
        let mut rate_scale_rad_s = [0.0; MAX_THRUSTERS];
        let mut components = 0;
        let mut tilting = 0;
        for (i, t) in model.thrusters.iter().enumerate() {
            offset[i] = components;
            components += t.components();
            if let ThrusterKind::Tilting {
                tilt_rate_max_rad_s,
            } = t.kind
            {
                tilt_slot[i] = Some(m + tilting);
                tilting += 1;
                rate_scale_rad_s[i] = tilt_rate_max_rad_s;
            }
            let tc = t.thrust_time_constant_s;
            decay[i] = if tc > 0.0 { (-h_s / tc).exp() } else { 0.0 };
            thrust_bounds[i] = (
                t.thrust_min_n / thrust_scale_n,
                t.thrust_max_n / thrust_scale_n,
            );
        }
        let mut b_cols = [[0.0; 6]; MAX_COMPONENTS];
        for (j, col) in b_cols.iter_mut().enumerate().take(components) {
            for (r, v) in col.iter_mut().enumerate() {
                *v = model.configuration[(r, j)];
            }
        }
        Self {
            m: *vehicle.mass_matrix(),
            m_inv: *vehicle.mass_matrix_inverse(),
            w_minus_b: hs.weight_n - hs.buoyancy_n,
            lever: hs.cg_m.xyz * hs.weight_n - hs.cb_m.xyz * hs.buoyancy_n,
            vehicle,
            b_cols,
            components,
            thrusters: m,
            offset,
            tilt_slot,
            nu_stage: m + tilting,
            stages,
            substeps,
            h_s,
            decay,
            thrust_bounds,
            thrust_scale_n,
            rate_scale_rad_s,
            weights,
            disturbance: Vector6::zeros(),
        }
    }

    /// Decision variables in all: m + (tilting thrusters) per stage.
    pub fn n_vars(&self) -> usize {
        self.stages * self.nu_stage
    }

    /// The [`Local`] of `x`, written into `l` (a fixed thruster's entry of
    /// `l.dir` is left as it was: it is never read).
    fn local_into(&self, x: &PredState, l: &mut Local) {
        let att = EulerZyx::new(x.eta[3], x.eta[4], x.eta[5]);
        l.trig = EulerTrig::new(&att);
        l.r = *rotation_from_trig(&l.trig).matrix();
        l.t = match t_from_trig(&l.trig, att.pitch_rad) {
            Ok(t) => t,
            Err(_) => guarded_t(&l.trig),
        };
        for (i, d) in l.dir.iter_mut().enumerate().take(self.thrusters) {
            if self.tilt_slot[i].is_some() {
                let (s, c) = x.tilt_rad[i].sin_cos();
                *d = (c, s);
            }
        }
    }

    /// τ = B u(f, α) (Fossen 2021, Eq. 11.3), summed over B's columns in
    /// order (module docs).
    fn wrench(&self, x: &PredState, l: &Local) -> Vector6<f64> {
        let mut u = [0.0; MAX_COMPONENTS];
        for i in 0..self.thrusters {
            let o = self.offset[i];
            if self.tilt_slot[i].is_some() {
                u[o] = x.thrust_n[i] * l.dir[i].0;
                u[o + 1] = x.thrust_n[i] * l.dir[i].1;
            } else {
                u[o] = x.thrust_n[i];
            }
        }
        let mut tau = Vector6::zeros();
        let b0 = &self.b_cols[0];
        for r in 0..6 {
            tau[r] = b0[r] * u[0];
        }
        for (col, uj) in self.b_cols[1..self.components].iter().zip(&u[1..]) {
            for r in 0..6 {
                tau[r] += col[r] * uj;
            }
        }
        tau
    }

    /// The stage's physical inputs from the scaled decision variables,
    /// saturated at the limits: f_cmd and ω per thruster (ω = 0 for a
    /// fixed thruster). Feasible plans pass unchanged; the solver's trial
    /// points off the box (PANOC's quasi-Newton steps are not projected)
    /// are predicted as the actuators would act on them, so that the
    /// prediction stays bounded.
    fn inputs(&self, z: &[f64]) -> ([f64; MAX_THRUSTERS], [f64; MAX_THRUSTERS]) {
        let mut f_cmd = [0.0; MAX_THRUSTERS];
        let mut omega = [0.0; MAX_THRUSTERS];
        for i in 0..self.thrusters {
            f_cmd[i] =
                z[i].clamp(self.thrust_bounds[i].0, self.thrust_bounds[i].1) * self.thrust_scale_n;
            if let Some(s) = self.tilt_slot[i] {
                omega[i] = z[s].clamp(-1.0, 1.0) * self.rate_scale_rad_s[i];
            }
        }
        (f_cmd, omega)
    }

    /// d(saturated z_j)/dz_j: 1 inside the box, 0 outside.
    fn inside(z: f64, (lo, hi): (f64, f64)) -> f64 {
        if z >= lo && z <= hi { 1.0 } else { 0.0 }
    }

    /// One integration step (module docs), `f_cmd` and `omega` per
    /// thruster (a fixed thruster's ω is not read).
    pub fn step(
        &self,
        x: &PredState,
        f_cmd: &[f64; MAX_THRUSTERS],
        omega: &[f64; MAX_THRUSTERS],
    ) -> PredState {
        let mut out = *x;
        self.step_into(x, f_cmd, omega, &mut out, &mut Local::zeros());
        out
    }

    /// [`Predictor::step`] from `x` into `out`, whose thrusts and tilts
    /// past the layout's m (zero) are left as they are, and the start
    /// state's [`Local`] into `l`. In place: the rollout copies no states.
    fn step_into(
        &self,
        x: &PredState,
        f_cmd: &[f64; MAX_THRUSTERS],
        omega: &[f64; MAX_THRUSTERS],
        out: &mut PredState,
        l: &mut Local,
    ) {
        self.local_into(x, l);
        let l = &*l;
        let h = self.h_s;
        let v = x.nu.fixed_rows::<3>(0);
        let w = x.nu.fixed_rows::<3>(3);
        let pos_dot = l.r * v;
        let att_dot = l.t * w;
        let tau = self.wrench(x, l) + self.disturbance;
        let rot = rotation_from_trig(&l.trig);
        let nu_dot = self
            .vehicle
            .acceleration(&BodyVelocity(x.nu), &rot, &BodyWrench(tau), None);
        out.eta = x.eta;
        for i in 0..3 {
            out.eta[i] += h * pos_dot[i];
            out.eta[3 + i] += h * att_dot[i];
        }
        for i in 0..self.thrusters {
            out.thrust_n[i] = f_cmd[i] + (x.thrust_n[i] - f_cmd[i]) * self.decay[i];
            out.tilt_rad[i] = if self.tilt_slot[i].is_some() {
                x.tilt_rad[i] + h * omega[i]
            } else {
                x.tilt_rad[i]
            };
        }
        out.nu = x.nu + h * nu_dot;
    }

    /// Rolls out the horizon from `ws.x0` under `z` into `ws.xs` (nothing
    /// to do when `ws` holds the rollout of this very `z`, bit for bit).
    pub fn rollout(&self, z: &[f64], ws: &mut Workspace) -> Result<(), &'static str> {
        if ws.rolled_valid && ws.rolled.as_slice() == z {
            return Ok(());
        }
        ws.rolled_valid = false;
        ws.xs[0] = ws.x0;
        for k in 0..self.stages {
            let (f_cmd, omega) = self.inputs(&z[k * self.nu_stage..(k + 1) * self.nu_stage]);
            for j in 0..self.substeps {
                let idx = k * self.substeps + j;
                let (done, next) = ws.xs.split_at_mut(idx + 1);
                self.step_into(
                    &done[idx],
                    &f_cmd,
                    &omega,
                    &mut next[0],
                    &mut ws.locals[idx],
                );
            }
        }
        ws.rolled.clear();
        ws.rolled.extend_from_slice(z);
        ws.rolled_valid = true;
        Ok(())
    }

    /// The tracking weight of stage k (0-based).
    fn stage_factor(&self, k: usize) -> f64 {
        if k + 1 == self.stages {
            self.weights.terminal_factor
        } else {
            1.0
        }
    }

    /// The cost of `z` (rolls out first).
    pub fn cost(&self, z: &[f64], ws: &mut Workspace) -> Result<f64, &'static str> {
        self.rollout(z, ws)?;
        Ok(self.cost_of_rollout(z, ws))
    }

    fn cost_of_rollout(&self, z: &[f64], ws: &Workspace) -> f64 {
        let wt = &self.weights;
        let mut j = 0.0;
        for k in 0..self.stages {
            let x = &ws.xs[(k + 1) * self.substeps];
            let r = &ws.refs[k];
            let e_eta = x.eta - r.eta_d;
            let e_nu = x.nu - r.nu_d;
            let s = self.stage_factor(k);
            j += 0.5
                * s
                * (wt.eta.component_mul(&e_eta).dot(&e_eta)
                    + wt.nu.component_mul(&e_nu).dot(&e_nu));
        }
        let nu = self.nu_stage;
        for k in 0..self.stages {
            let zk = &z[k * nu..(k + 1) * nu];
            for i in 0..self.thrusters {
                let before = if k == 0 {
                    ws.prev_thrust_cmd_n[i] / self.thrust_scale_n
                } else {
                    z[(k - 1) * nu + i]
                };
                let d = zk[i] - before;
                j += match self.tilt_slot[i] {
                    Some(s) => 0.5 * wt.thrust_rate * d * d + 0.5 * wt.tilt_rate * zk[s] * zk[s],
                    None => 0.5 * wt.thrust_rate * d * d,
                };
            }
        }
        j
    }

    /// The cost of `z` and its gradient into `grad` (rollout, then the
    /// discrete adjoint backwards through every integration step).
    pub fn cost_gradient(
        &self,
        z: &[f64],
        ws: &mut Workspace,
        grad: &mut [f64],
    ) -> Result<f64, &'static str> {
        self.rollout(z, ws)?;
        let cost = self.cost_of_rollout(z, ws);
        grad.iter_mut().for_each(|g| *g = 0.0);
        let wt = &self.weights;
        // Input terms.
        let nu = self.nu_stage;
        for k in 0..self.stages {
            for i in 0..self.thrusters {
                let before = if k == 0 {
                    ws.prev_thrust_cmd_n[i] / self.thrust_scale_n
                } else {
                    z[(k - 1) * nu + i]
                };
                let d = z[k * nu + i] - before;
                grad[k * nu + i] += wt.thrust_rate * d;
                if k > 0 {
                    grad[(k - 1) * nu + i] -= wt.thrust_rate * d;
                }
                if let Some(s) = self.tilt_slot[i] {
                    grad[k * nu + s] += wt.tilt_rate * z[k * nu + s];
                }
            }
        }
        // The adjoint of the dynamics.
        let mut lam = Adjoint::zeros();
        for k in (0..self.stages).rev() {
            // Stage-end cost.
            let x = &ws.xs[(k + 1) * self.substeps];
            let r = &ws.refs[k];
            let s = self.stage_factor(k);
            lam.eta += s * wt.eta.component_mul(&(x.eta - r.eta_d));
            lam.nu += s * wt.nu.component_mul(&(x.nu - r.nu_d));
            let mut g_f = [0.0; MAX_THRUSTERS];
            let mut g_w = [0.0; MAX_THRUSTERS];
            for j in (0..self.substeps).rev() {
                let idx = k * self.substeps + j;
                self.adjoint_step(&ws.xs[idx], &ws.locals[idx], &mut lam, &mut g_f, &mut g_w);
            }
            for i in 0..self.thrusters {
                let j = k * nu + i;
                grad[j] += Self::inside(z[j], self.thrust_bounds[i]) * g_f[i] * self.thrust_scale_n;
                if let Some(s) = self.tilt_slot[i] {
                    let j = k * nu + s;
                    grad[j] += Self::inside(z[j], (-1.0, 1.0)) * g_w[i] * self.rate_scale_rad_s[i];
                }
            }
        }
        Ok(cost)
    }

    /// λ of x from λ⁺ of the step's result, in place (`lam` holds λ⁺ on
    /// entry, λ on return); adds ∂J/∂f_cmd and ∂J/∂ω (physical units) of
    /// the step into `g_f`, `g_w`.
    fn adjoint_step(
        &self,
        x: &PredState,
        l: &Local,
        lam: &mut Adjoint,
        g_f: &mut [f64; MAX_THRUSTERS],
        g_w: &mut [f64; MAX_THRUSTERS],
    ) {
        let h = self.h_s;
        // λ⁺'s η and ν are read after λ's begin to change; the thrusts and
        // tilts are updated entry by entry from their own λ⁺.
        let lp_eta = lam.eta;
        let lp_nu = lam.nu;
        let out = lam;
        let v = Vector3::new(x.nu[0], x.nu[1], x.nu[2]);
        let w = Vector3::new(x.nu[3], x.nu[4], x.nu[5]);
        let lam_p = Vector3::new(lp_eta[0], lp_eta[1], lp_eta[2]);
        let lam_a = Vector3::new(lp_eta[3], lp_eta[4], lp_eta[5]);
        let (sphi, cphi) = l.trig.roll();
        let (sth, cth) = l.trig.pitch();
        let (spsi, cpsi) = l.trig.yaw();
        // T's cos θ, guarded as in `guarded_t` (no-op outside 1 mrad of ±90°).
        let cth_t = if cth >= 0.0 {
            cth.max(1e-3)
        } else {
            cth.min(-1e-3)
        };

        // η⁺ = η + h J(η) ν: through ν …
        let jt_p = l.r.transpose() * lam_p;
        let jt_a = l.t.transpose() * lam_a;
        for i in 0..3 {
            out.nu[i] += h * jt_p[i];
            out.nu[3 + i] += h * jt_a[i];
        }
        // … and through the angles: ∂(R v)/∂Θ and ∂(T ω)/∂Θ.
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cphi, -sphi, 0.0, sphi, cphi);
        let ry = Matrix3::new(cth, 0.0, sth, 0.0, 1.0, 0.0, -sth, 0.0, cth);
        let rz = Matrix3::new(cpsi, -spsi, 0.0, spsi, cpsi, 0.0, 0.0, 0.0, 1.0);
        let d_phi = l.r * Vector3::new(0.0, -v[2], v[1]);
        let a = rx * v;
        let d_theta = rz * ry * Vector3::new(a[2], 0.0, -a[0]);
        let rv = l.r * v;
        let d_psi = Vector3::new(-rv[1], rv[0], 0.0);
        let (q, r) = (w[1], w[2]);
        let aa = q * sphi + r * cphi;
        let bb = q * cphi - r * sphi;
        let tth = sth / cth_t;
        let c2 = cth_t * cth_t;
        let t_phi = Vector3::new(bb * tth, -aa, bb / cth_t);
        let t_theta = Vector3::new(aa / c2, 0.0, aa * sth / c2);
        out.eta[3] += h * (lam_p.dot(&d_phi) + lam_a.dot(&t_phi));
        out.eta[4] += h * (lam_p.dot(&d_theta) + lam_a.dot(&t_theta));
        out.eta[5] += h * lam_p.dot(&d_psi);

        // ν⁺ = ν + h M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)).
        let mu = self.m_inv * lp_nu;
        let mu1 = Vector3::new(mu[0], mu[1], mu[2]);
        let mu2 = Vector3::new(mu[3], mu[4], mu[5]);
        // Coriolis, C(ν)ν = [ν₂ × p₁; ν₁ × p₁ + ν₂ × p₂], p = Mν.
        let p = self.m * x.nu;
        let p1 = Vector3::new(p[0], p[1], p[2]);
        let p2 = Vector3::new(p[3], p[4], p[5]);
        let direct_1 = p1.cross(&mu2);
        let direct_2 = p1.cross(&mu1) + p2.cross(&mu2);
        let via_p1 = mu1.cross(&w) + mu2.cross(&v);
        let via_p2 = mu2.cross(&w);
        let via_p = self.m
            * Vector6::new(
                via_p1[0], via_p1[1], via_p1[2], via_p2[0], via_p2[1], via_p2[2],
            );
        let dmp = self.vehicle.damping();
        for i in 0..3 {
            out.nu[i] -= h * (direct_1[i] + via_p[i]);
            out.nu[3 + i] -= h * (direct_2[i] + via_p[3 + i]);
        }
        for i in 0..6 {
            let dd = dmp.linear[i] + 2.0 * dmp.quadratic[i] * x.nu[i].abs();
            out.nu[i] -= h * dd * mu[i];
        }
        // Restoring: −∂g/∂Θ = [(W − B) ∂k; L × ∂k], k = [−sθ, cθ sφ, cθ cφ].
        let k_phi = Vector3::new(0.0, cth * cphi, -cth * sphi);
        let k_theta = Vector3::new(-cth, -sth * sphi, -sth * cphi);
        out.eta[3] += h * (self.w_minus_b * mu1.dot(&k_phi) + mu2.dot(&self.lever.cross(&k_phi)));
        out.eta[4] +=
            h * (self.w_minus_b * mu1.dot(&k_theta) + mu2.dot(&self.lever.cross(&k_theta)));
        // Thrusters: τ = B u, u_i = f_i (cos α_i, sin α_i) for a tilting
        // thruster, u_i = f_i for a fixed one. σ = Bᵀ μ, each entry summed
        // over the rows in order (as nalgebra's Bᵀ μ).
        let mut sigma = [0.0; MAX_COMPONENTS];
        for (sj, col) in sigma.iter_mut().zip(&self.b_cols[..self.components]) {
            let mut acc = col[0] * mu[0];
            for r in 1..6 {
                acc += col[r] * mu[r];
            }
            *sj = acc;
        }
        for i in 0..self.thrusters {
            let o = self.offset[i];
            // f⁺ = f_cmd + (f − f_cmd) e.
            g_f[i] += (1.0 - self.decay[i]) * out.thrust[i];
            if self.tilt_slot[i].is_some() {
                let (c, s) = l.dir[i];
                let (sa, sb) = (sigma[o], sigma[o + 1]);
                let d_f = h * (sa * c + sb * s);
                let d_a = h * x.thrust_n[i] * (-sa * s + sb * c);
                // α⁺ = α + h ω.
                g_w[i] += h * out.tilt[i];
                out.thrust[i] = self.decay[i] * out.thrust[i] + d_f;
                out.tilt[i] += d_a;
            } else {
                out.thrust[i] = self.decay[i] * out.thrust[i] + h * sigma[o];
            }
        }
    }
}
