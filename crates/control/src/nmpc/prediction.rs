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

use hmauv_model::{Body, BodyVelocity, BodyWrench, Ned, Rotation, Vehicle};
use hmauv_model::{EulerTrig, EulerZyx, rotation_from_trig, sin_cos_series, t_from_trig};

use super::{ThrusterKind, ThrusterModel};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

mod adjoint;

pub(crate) use hmauv_model::{MAX_COMPONENTS, MAX_THRUSTERS};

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

/// The memory one prediction step holds in the NMPC's workspace (its predicted
/// state and its linearisation), bytes: the NMPC's memory grows with
/// stages × substeps times this.
pub const BYTES_PER_PREDICTION_STEP: usize =
    std::mem::size_of::<PredState>() + std::mem::size_of::<Local>();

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
        self.matrices_into(att.pitch_rad, l);
        for (i, d) in l.dir.iter_mut().enumerate().take(self.thrusters) {
            if self.tilt_slot[i].is_some() {
                let (s, c) = x.tilt_rad[i].sin_cos();
                *d = (c, s);
            }
        }
    }

    /// The [`Local`] of `x`, one step after `x_prev` (whose [`Local`] is
    /// `prev`), into `l`, with almost no trigonometric call: the Euler
    /// angles' sines and cosines by the addition theorems from the
    /// previous step's ([`EulerTrig::turned`]), and each tilting
    /// thruster's (cos α, sin α) turned by the step's (cos hω, sin hω)
    /// (`turn`, α⁺ = α + hω with ω constant over the stage):
    /// cos(α + δ) = cos α cos δ − sin α sin δ, sin(α + δ) = sin α cos δ +
    /// cos α sin δ. Equal to [`Self::local_into`] of `x` to a few ulps per
    /// step of the horizon (rounding of the products); the step and its
    /// adjoint read the same values, so the gradient stays exact for the
    /// prediction it differentiates.
    fn local_after(
        &self,
        prev: &Local,
        x_prev: &PredState,
        x: &PredState,
        turn: &[(f64, f64); MAX_THRUSTERS],
        l: &mut Local,
    ) {
        let delta = [
            x.eta[3] - x_prev.eta[3],
            x.eta[4] - x_prev.eta[4],
            x.eta[5] - x_prev.eta[5],
        ];
        l.trig = prev.trig.turned(delta);
        self.matrices_into(x.eta[4], l);
        for (i, &(cd, sd)) in turn.iter().enumerate().take(self.thrusters) {
            if self.tilt_slot[i].is_some() {
                let (c, s) = prev.dir[i];
                l.dir[i] = (c * cd - s * sd, s * cd + c * sd);
            }
        }
    }

    /// R(Θ) and T(Θ) of `l.trig` into `l` (`pitch_rad`: θ, for the
    /// singularity check).
    #[inline]
    fn matrices_into(&self, pitch_rad: f64, l: &mut Local) {
        l.r = *rotation_from_trig(&l.trig).matrix();
        l.t = match t_from_trig(&l.trig, pitch_rad) {
            Ok(t) => t,
            Err(_) => guarded_t(&l.trig),
        };
    }

    /// (cos hω, sin hω) of each tilting thruster for one stage's ω
    /// ((1, 0) for a fixed thruster: never read).
    fn turns(&self, omega: &[f64; MAX_THRUSTERS]) -> [(f64, f64); MAX_THRUSTERS] {
        let mut turn = [(1.0, 0.0); MAX_THRUSTERS];
        for (i, t) in turn.iter_mut().enumerate().take(self.thrusters) {
            if self.tilt_slot[i].is_some() {
                let d = self.h_s * omega[i];
                let (s, c) = sin_cos_series(d).unwrap_or_else(|| d.sin_cos());
                *t = (c, s);
            }
        }
        turn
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

    /// One integration step (module docs) from `x`, whose [`Local`] is `l`,
    /// into `out`, `f_cmd` and `omega` per thruster (a fixed thruster's ω
    /// is not read), whose thrusts and tilts past the layout's m (zero) are
    /// left as they are. In place: the rollout copies no states.
    fn step_into(
        &self,
        x: &PredState,
        f_cmd: &[f64; MAX_THRUSTERS],
        omega: &[f64; MAX_THRUSTERS],
        out: &mut PredState,
        l: &Local,
    ) {
        let h = self.h_s;
        let v = x.nu.fixed_rows::<3>(0);
        let w = x.nu.fixed_rows::<3>(3);
        let pos_dot = l.r * v;
        let att_dot = l.t * w;
        let tau = self.wrench(x, l) + self.disturbance;
        let rot = Rotation::<Ned, Body>::from_matrix_unchecked(l.r);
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
        self.local_into(&ws.x0, &mut ws.locals[0]);
        let steps = self.stages * self.substeps;
        for k in 0..self.stages {
            let (f_cmd, omega) = self.inputs(&z[k * self.nu_stage..(k + 1) * self.nu_stage]);
            let turn = self.turns(&omega);
            for j in 0..self.substeps {
                let idx = k * self.substeps + j;
                let (done, next) = ws.xs.split_at_mut(idx + 1);
                let (here, after) = ws.locals.split_at_mut(idx + 1);
                self.step_into(&done[idx], &f_cmd, &omega, &mut next[0], &here[idx]);
                if idx + 1 < steps {
                    self.local_after(&here[idx], &done[idx], &next[0], &turn, &mut after[0]);
                }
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmauv_alloc::Layout;

    /// The rollout's incremental trigonometry ([`Predictor::local_after`])
    /// against fresh `sin_cos` of every predicted state
    /// ([`Predictor::local_into`]), over a horizon whose angles turn by up
    /// to 0.02 rad per step and whose tilts turn at up to 0.6 ω_max. Each step
    /// rounds a few products (≤ 4 ulps of values ≤ 1), so 40 steps stay
    /// below 40 · 4 · 1.1e-16 ≈ 2e-14; 1e-13 leaves margin, while a wrong
    /// sign or a turn by the wrong stage's ω shows as ≥ 1e-3.
    #[test]
    fn val_incremental_trig_matches_fresh_evaluation() {
        let vehicle = Vehicle::load(&hmauv_testkit::paths::vehicle("hm_auv.toml")).unwrap();
        let model = ThrusterModel::from_layout(&Layout::hm_auv()).unwrap();
        let weights = Weights {
            eta: Vector6::repeat(1.0),
            nu: Vector6::repeat(1.0),
            thrust_rate: 0.0,
            tilt_rate: 0.0,
            terminal_factor: 1.0,
        };
        let (stages, substeps) = (10, 4);
        let p = Predictor::new(vehicle, &model, stages, 0.1, substeps, 40.0, weights);
        let mut ws = Workspace::new(stages, substeps);
        ws.x0.eta = Vector6::new(0.0, 0.0, 0.0, 0.3, -0.2, 2.9);
        ws.x0.nu = Vector6::new(0.3, 0.0, 0.1, 0.8, -0.4, 0.6);
        ws.x0.thrust_n[..3].copy_from_slice(&[10.0, -5.0, 3.0]);
        ws.x0.tilt_rad[..3].copy_from_slice(&[0.4, -1.0, 3.0]);
        let z: Vec<f64> = (0..p.n_vars())
            .map(|j| 0.6 * ((j as f64) * 0.37 + 0.2).sin())
            .collect();
        p.rollout(&z, &mut ws).unwrap();
        let mut worst: f64 = 0.0;
        let mut fresh = Local::zeros();
        for (x, l) in ws.xs.iter().zip(&ws.locals) {
            p.local_into(x, &mut fresh);
            let pairs = [
                (l.trig.roll(), fresh.trig.roll()),
                (l.trig.pitch(), fresh.trig.pitch()),
                (l.trig.yaw(), fresh.trig.yaw()),
            ];
            for ((s, c), (sf, cf)) in pairs {
                worst = worst.max((s - sf).abs()).max((c - cf).abs());
            }
            for i in 0..3 {
                worst = worst
                    .max((l.dir[i].0 - fresh.dir[i].0).abs())
                    .max((l.dir[i].1 - fresh.dir[i].1).abs());
            }
        }
        assert!(worst <= 1e-13, "largest difference {worst:e}");
        let turned = (ws.xs.last().unwrap().tilt_rad[0] - ws.x0.tilt_rad[0]).abs();
        assert!(turned > 0.1, "the tilts turn: {turned}");
    }
}
