//! `constrained`: never exceeds a thrust, tilt-rate or tilt-range limit;
//! equals [`Exact`] (unit weights) whenever that is within every limit;
//! otherwise the attainable wrench closest to τ. Any layout.
//!
//! ## What is attainable in one control period
//!
//! A fixed thruster attains u_j iff f_min ≤ u_j ≤ f_max. A tilting thruster
//! at tilt α₀ can reach, within the period dt, the tilts
//! I = [α₀ − Δ, α₀ + Δ] with Δ = `tilt_rate_max_rad_s`·dt (intersected with
//! `tilt_range_rad` if the servo is not continuous; the whole circle if the
//! servo is continuous and Δ ≥ π). With signed thrust f ∈ [f_min, f_max] its
//! force vector v = (f_a, f_b) lies in the union of two opposite circular
//! sectors: directions I with ‖v‖ ≤ f_max (f > 0), and directions I + π with
//! ‖v‖ ≤ −f_min (f < 0; (−f, α + π) ≡ (f, α)). The union is not convex.
//!
//! ## Algorithm
//!
//! 1. u* = B⁺τ ([`Exact::least_squares`]; B⁻¹τ when B is square). If every
//!    thruster attains its part of u* (for a tilting one in the true,
//!    non-convex set), u* is returned ([`AllocStatus::ExactWithinLimits`]);
//!    where both signs attain it (Δ ≥ π/2), the one that moves the servo
//!    less. No QP is solved.
//! 2. Otherwise fix one sign per tilting thruster: the sector closest to
//!    its part of u* (Euclidean distance, closed form), ties broken by less
//!    servo motion. This greedy choice is a heuristic (the sign
//!    combinations are not all tried).
//! 3. Convexify each chosen sector C_i: a sector of opening ≤ π is convex —
//!    the disk ‖v‖ ≤ R (a second-order cone) intersected with two
//!    half-planes through the origin (linear). An opening > π (possible
//!    only when π/2 < Δ < π) is shrunk to π, centred as close to the
//!    wanted direction as fits: an **inner** approximation, so every point
//!    of it is attainable (sound), exact whenever Δ ≤ π/2 (the default
//!    HM-AUV at dt ≤ 0.25 s).
//! 4. Solve the convex program
//!
//!    ```text
//!    minimise   ‖W^{1/2}(B u − τ)‖₂² + ε‖u‖₂²      W = diag(weights), default I
//!    subject to f_min,j ≤ u_j ≤ f_max,j             (fixed thrusters)
//!               (u_a, u_b) ∈ C_i                    (tilting thrusters)
//!    ```
//!
//!    exactly (to rounding) with the dense active-set method of
//!    `active_set` (½uᵀPu + qᵀu, P = BᵀWB + εI, q = −BᵀWτ): a primal
//!    active-set method on the bounds and the sectors' half-planes
//!    (Nocedal & Wright 2006, Alg. 16.3; Härkegård 2002) started from u*
//!    projected onto each piece, whose subproblems keep the discs
//!    ‖(u_a, u_b)‖ ≤ R_i and solve them by projected Newton on their
//!    multipliers (the trust-region secular equation, Moré & Sorensen
//!    1983, safeguarded by a line search on the dual). No warm start from
//!    the previous period, so the result is a function of (τ, tilts) alone,
//!    bit for bit; no heap allocation. A few microseconds, against tens
//!    for an interior-point solve, and as a continuous function of τ (an
//!    interior-point answer at 1e-10 tolerances jumps by ~1e-6).
//!
//!    The default W = I weighs 1 N of force like 1 N·m of moment. When B
//!    is square and invertible BᵀWB is positive definite, the minimiser is
//!    unique and ε = 0. Otherwise (more components than rank B: a
//!    redundant or under-actuated layout) ε = [`REGULARISATION`]·max_j
//!    (BᵀWB)_jj makes it unique and picks the least thrust among the
//!    wrenches equally close; it moves the optimum's residual by a
//!    relative amount of order ε/σ_min².
//!
//!    Should the active-set method give up (its iteration caps, or a
//!    matrix not numerically positive definite: none in 2,000 random
//!    layouts in the tests), the second-order-cone program is handed to
//!    **Clarabel** (interior point, pure Rust; it allocates), counted by
//!    [`Constrained::clarabel_solves`]. [`QpSolver::Clarabel`] uses
//!    Clarabel throughout: the reference the tests compare with.
//! 5. Convert to (f, α) with the chosen sign, clamp α into I and f into its
//!    limits (removing the solver's rounding, or Clarabel's ~1e-8
//!    tolerance, so no limit is ever exceeded), and recompute the produced wrench as B u of those
//!    commands. [`crate::BindingLimits`] reports thrust at its limit, tilt
//!    moved the full Δ, tilt at a range end. A tilting thruster the optimum
//!    leaves at zero thrust turns its servo toward its part of u* instead
//!    of holding it: at zero thrust the tilt changes no force, and holding
//!    it can stall the allocator at zero thrust for seconds (neither
//!    reachable sector holds a useful force, so the next period's optimum
//!    is zero again).
//!
//! If Clarabel (fallback or reference) stalls with its default step, the
//! QP is solved again with a step of 0.9 of the way to the cone boundary. If that fails too, u* is
//! projected onto each thruster's piece ([`AllocStatus::SolverFallback`]),
//! which also respects every limit. A failed thruster (both thrust limits
//! 0) can only push 0 and the rest share its work as far as their rank and
//! limits allow.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT,
    SolverStatus, SupportedConeT,
};
use core::f64::consts::FRAC_PI_2;

use hmauv_model::{BodyWrench, PerComponent, PerThruster};
use nalgebra::{DMatrix, Matrix6, Vector6};

use super::active_set::{ActiveSet, Constraint, Wedge};
use super::sector::{
    BIND_TOL, Sector, TiltReach, choose_sector, command_one, exact_one, idle_tilt,
};
use super::{
    AllocError, AllocStatus, Allocation, Allocator, BindingLimits, Exact, require_full_rank,
    wrench_of,
};
use crate::layout::{Layout, TiltLimits};

/// ε relative to the largest diagonal entry of BᵀWB (module docs): small
/// enough to leave the residual at the solver's tolerance (1e-10), large
/// enough to make the QP strictly convex in f64.
pub const REGULARISATION: f64 = 1e-9;

/// Bᵀ W: 6×6 with the fixed-size kernels when B is square and
/// invertible, m×6 otherwise.
#[derive(Debug, Clone)]
enum Normal {
    Square(Box<Matrix6<f64>>),
    General(DMatrix<f64>),
}

/// One thruster's constraint in the QP.
#[derive(Debug, Clone, Copy)]
enum Piece {
    /// A fixed thruster: u ∈ [min, max].
    Interval { min: f64, max: f64 },
    /// A tilting thruster: its sector, from its reach.
    Sector(Sector, TiltReach),
}

impl Default for Piece {
    /// A placeholder for the unused slots of a [`PerThruster`].
    fn default() -> Self {
        Self::Interval { min: 0.0, max: 0.0 }
    }
}

/// Which solver answers step 4 (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum QpSolver {
    /// The active-set method with Newton on the disc multipliers; Clarabel
    /// only where it gives up ([`Constrained::clarabel_solves`]).
    #[default]
    ActiveSet,
    /// Clarabel for every QP: the reference the active-set method is
    /// checked against (tens of µs per QP, and it allocates).
    Clarabel,
}

/// The constrained allocator for any layout (module docs).
#[derive(Debug, Clone)]
pub struct Constrained {
    layout: Layout,
    exact: Exact,
    /// Per thruster: the tilt geometry of a tilting one.
    tilt_specs: Vec<Option<TiltLimits>>,
    dt_s: f64,
    weights: [f64; 6],
    /// Bᵀ W.
    bt_w: Normal,
    /// B when m = 6, for the fixed-size product τ = B u.
    b6: Option<Matrix6<f64>>,
    /// P = BᵀWB + εI, upper triangle, CSC (Clarabel).
    p: CscMatrix<f64>,
    /// The same P, dense m × m row-major (the active-set method).
    p_dense: Vec<f64>,
    /// The active-set method's workspace, sized at construction so that
    /// the saturated path allocates nothing.
    active_set: ActiveSet,
    solver: QpSolver,
    qp_solves: u64,
    clarabel_solves: u64,
    last_iterations: u32,
}

impl Constrained {
    /// For control period `dt_s` (> 0, finite), W = I; refuses an
    /// under-actuated layout ([`AllocError::Underactuated`] names the
    /// directions).
    pub fn new(layout: Layout, dt_s: f64) -> Result<Self, AllocError> {
        Self::with_weights(layout, dt_s, [1.0; 6])
    }

    /// With residual weights W = diag(`weights`) (X Y Z K M N; each > 0,
    /// finite); refuses an under-actuated layout.
    pub fn with_weights(layout: Layout, dt_s: f64, weights: [f64; 6]) -> Result<Self, AllocError> {
        require_full_rank(&layout, "constrained")?;
        Self::least_squares(layout, dt_s, weights)
    }

    /// Any rank: the attainable wrench closest to τ (the error then
    /// includes the directions B cannot produce).
    pub fn least_squares(layout: Layout, dt_s: f64, weights: [f64; 6]) -> Result<Self, AllocError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(AllocError::BadParameter {
                allocator: "constrained",
                name: "dt_s",
                value: dt_s,
            });
        }
        if let Some(&value) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
            return Err(AllocError::BadParameter {
                allocator: "constrained",
                name: "weights",
                value,
            });
        }
        let exact = Exact::least_squares(layout.clone(), &vec![1.0; layout.len()], [1.0; 6])?;
        let m = layout.components();
        let b6 = layout.b6();
        let square = b6.filter(|_| layout.actuation().is_full());
        // P = BᵀWB: the fixed-size kernels when B is square and invertible.
        let (bt_w, p_dense) = match square {
            Some(b) => {
                let w = Matrix6::from_diagonal(&Vector6::from_column_slice(&weights));
                let bt_w = b.transpose() * w;
                let p = bt_w * b;
                (
                    Normal::Square(Box::new(bt_w)),
                    DMatrix::from_fn(6, 6, |i, j| p[(i, j)]),
                )
            }
            None => {
                let b = layout.b();
                let bt_w = DMatrix::from_fn(m, 6, |j, k| b[(k, j)] * weights[k]);
                let p = &bt_w * b;
                (Normal::General(bt_w), p)
            }
        };
        // εI only where BᵀWB is singular (more components than rank B).
        let eps = if m > layout.actuation().rank() {
            REGULARISATION * (0..m).map(|j| p_dense[(j, j)]).fold(0.0, f64::max)
        } else {
            0.0
        };
        let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
        let mut dense = vec![0.0; m * m];
        for j in 0..m {
            for i in 0..=j {
                let mut v = 0.5 * (p_dense[(i, j)] + p_dense[(j, i)]);
                if i == j {
                    v += eps;
                }
                dense[i * m + j] = v;
                dense[j * m + i] = v;
                if v != 0.0 {
                    rowval.push(i);
                    nzval.push(v);
                }
            }
            colptr.push(rowval.len());
        }
        Ok(Self {
            tilt_specs: layout.thrusters().iter().map(|t| t.tilt_limits()).collect(),
            exact,
            layout,
            dt_s,
            weights,
            bt_w,
            b6,
            p: CscMatrix::new(m, m, colptr, rowval, nzval),
            p_dense: dense,
            active_set: ActiveSet::new(m),
            solver: QpSolver::ActiveSet,
            qp_solves: 0,
            clarabel_solves: 0,
            last_iterations: 0,
        })
    }

    /// The same allocator with step 4 answered by `solver`.
    pub fn with_solver(mut self, solver: QpSolver) -> Self {
        self.solver = solver;
        self
    }

    /// The solver of step 4.
    pub fn solver(&self) -> QpSolver {
        self.solver
    }

    /// The control period dt, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The residual weights W.
    pub fn weights(&self) -> &[f64; 6] {
        &self.weights
    }

    /// How many QPs have been solved so far (allocations that left the
    /// fast path of step 1), by either solver.
    pub fn qp_solves(&self) -> u64 {
        self.qp_solves
    }

    /// How many of those QPs Clarabel solved (or attempted): with
    /// [`QpSolver::ActiveSet`], the times the active-set method gave up
    /// (its iteration cap, or a matrix not numerically positive definite)
    /// and fell back to Clarabel; with [`QpSolver::Clarabel`], all.
    pub fn clarabel_solves(&self) -> u64 {
        self.clarabel_solves
    }

    /// Iterations of the last QP: for the active-set method the
    /// equality-constrained subproblems it solved (one Cholesky
    /// factorisation each, over all its Newton steps); for Clarabel its
    /// interior-point iterations.
    pub fn last_iterations(&self) -> u32 {
        self.last_iterations
    }

    /// Step 1: (thrust, tilt) per thruster if u* is within every limit.
    fn exact_if_attainable(
        &self,
        u: &[f64],
        reach: &[Option<TiltReach>],
    ) -> Option<(PerThruster<f64>, PerThruster<f64>)> {
        let n = self.layout.len();
        let mut thrust = PerThruster::filled(n)?;
        let mut tilt = PerThruster::filled(n)?;
        for (i, t) in self.layout.thrusters().iter().enumerate() {
            let o = self.layout.offset(i);
            match (&self.tilt_specs[i], &reach[i]) {
                (Some(spec), Some(r)) => {
                    (thrust[i], tilt[i]) = exact_one(spec, r, u[o], u[o + 1])?;
                }
                _ => {
                    let f = u[o];
                    if !(f >= t.thrust_min_n() && f <= t.thrust_max_n()) {
                        return None;
                    }
                    thrust[i] = f;
                }
            }
        }
        Some((thrust, tilt))
    }

    /// Step 2: each thruster's convex piece.
    fn pieces(&self, u: &[f64], reach: &[Option<TiltReach>]) -> PerThruster<Piece> {
        let thrusters = self.layout.thrusters();
        PerThruster::from_fn(thrusters.len(), |i| {
            let o = self.layout.offset(i);
            match (&self.tilt_specs[i], &reach[i]) {
                (Some(spec), Some(r)) => Piece::Sector(choose_sector(spec, r, u[o], u[o + 1]), *r),
                _ => Piece::Interval {
                    min: thrusters[i].thrust_min_n(),
                    max: thrusters[i].thrust_max_n(),
                },
            }
        })
        .expect("layout size")
    }

    /// q = −BᵀWτ, on the stack.
    fn linear_term(&self, tau: &BodyWrench) -> PerComponent {
        let m = self.layout.components();
        let mut q = PerComponent::filled(m).expect("layout size");
        match &self.bt_w {
            Normal::Square(bt_w) => {
                let v = -(**bt_w * tau.0);
                q.copy_from_slice(v.as_slice());
            }
            Normal::General(bt_w) => {
                for (j, qj) in q.iter_mut().enumerate() {
                    *qj = -(0..6).map(|k| bt_w[(j, k)] * tau.0[k]).sum::<f64>();
                }
            }
        }
        q
    }

    /// Step 4 with the active-set method, started from u* (module docs);
    /// `None` if it gives up.
    fn solve_active_set(
        &mut self,
        tau: &BodyWrench,
        pieces: &[Piece],
        u_exact: &PerComponent,
    ) -> Option<PerComponent> {
        let q = self.linear_term(tau);
        let cons = PerThruster::from_fn(pieces.len(), |i| {
            let index = self.layout.offset(i);
            match pieces[i] {
                Piece::Interval { min, max } => Constraint::Interval {
                    index,
                    lo: min,
                    hi: max,
                },
                Piece::Sector(s, _) => Constraint::Sector {
                    index,
                    radius: s.radius,
                    wedge: wedge_of(&s),
                },
            }
        })
        .expect("layout size");
        let mut u = *u_exact;
        let solved = self
            .active_set
            .solve(&self.p_dense, &q, &cons, &mut u)
            .ok()?;
        self.last_iterations = solved.factorisations;
        Some(u)
    }

    /// The SOCP with Clarabel; `None` if the solver fails.
    fn solve_qp(&mut self, tau: &BodyWrench, pieces: &[Piece]) -> Option<Vec<f64>> {
        let m = self.layout.components();
        let q: Vec<f64> = match &self.bt_w {
            Normal::Square(bt_w) => (-(**bt_w * tau.0)).iter().copied().collect(),
            Normal::General(bt_w) => (-(bt_w * tau.0)).iter().copied().collect(),
        };
        let (mut ti, mut tj, mut tv, mut b) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut row = 0;
        // Linear rows first (one nonnegative cone): s = b − A u ≥ 0.
        for (i, piece) in pieces.iter().enumerate() {
            let o = self.layout.offset(i);
            match piece {
                Piece::Interval { min, max } => {
                    ti.extend([row, row + 1]);
                    tj.extend([o, o]);
                    tv.extend([1.0, -1.0]);
                    b.extend([*max, -*min]);
                    row += 2;
                }
                Piece::Sector(s, _) if !s.full => {
                    // cross(d_lo, v) ≥ 0 and cross(v, d_hi) ≥ 0.
                    let (slo, clo) = (s.mid - s.half).sin_cos();
                    let (shi, chi) = (s.mid + s.half).sin_cos();
                    for (ca, cb) in [(slo, -clo), (-shi, chi)] {
                        ti.extend([row, row]);
                        tj.extend([o, o + 1]);
                        tv.extend([ca, cb]);
                        b.push(0.0);
                        row += 1;
                    }
                }
                Piece::Sector(..) => {}
            }
        }
        let n_lin = row;
        let mut cones: Vec<SupportedConeT<f64>> = Vec::new();
        if n_lin > 0 {
            cones.push(NonnegativeConeT(n_lin));
        }
        for (i, piece) in pieces.iter().enumerate() {
            if let Piece::Sector(s, _) = piece {
                let o = self.layout.offset(i);
                b.extend([s.radius, 0.0, 0.0]);
                ti.extend([row + 1, row + 2]);
                tj.extend([o, o + 1]);
                tv.extend([-1.0, -1.0]);
                row += 3;
                cones.push(SecondOrderConeT(3));
            }
        }
        let a = CscMatrix::new_from_triplets(row, m, ti, tj, tv);
        // Clarabel's default step (0.99 of the way to the cone boundary)
        // stalls on rare instances (about 1 in 20,000 random wrenches on the
        // HM-AUV: the duality gap stops closing and the iteration limit is
        // hit); a more cautious step of 0.9 solves those. It is tried only
        // then, so the common path is Clarabel's default.
        for max_step_fraction in [None, Some(0.9)] {
            let mut builder = DefaultSettingsBuilder::default();
            builder
                .verbose(false)
                .tol_gap_abs(1e-10)
                .tol_gap_rel(1e-10)
                .tol_feas(1e-10);
            if let Some(f) = max_step_fraction {
                builder.max_step_fraction(f);
            }
            let settings = builder.build().ok()?;
            let mut solver = DefaultSolver::new(&self.p, &q, &a, &b, &cones, settings).ok()?;
            solver.solve();
            self.last_iterations = solver.solution.iterations;
            if let SolverStatus::Solved | SolverStatus::AlmostSolved = solver.solution.status {
                let x = &solver.solution.x;
                return x.iter().all(|v| v.is_finite()).then(|| x.clone());
            }
        }
        None
    }

    /// Step 5: clamped commands, their components and binding limits; a
    /// tilting thruster left at zero thrust turns toward its part of u*
    /// ([`idle_tilt`]).
    fn to_commands(
        &self,
        u: &[f64],
        u_exact: &[f64],
        pieces: &[Piece],
    ) -> (
        PerThruster<f64>,
        PerThruster<f64>,
        PerThruster<BindingLimits>,
        PerComponent,
    ) {
        let n = self.layout.len();
        let mut thrust = PerThruster::filled(n).expect("layout size");
        let mut tilt = PerThruster::filled(n).expect("layout size");
        let mut binding: PerThruster<BindingLimits> = PerThruster::filled(n).expect("layout size");
        let mut comps = PerComponent::filled(self.layout.components()).expect("layout size");
        for (i, piece) in pieces.iter().enumerate() {
            let o = self.layout.offset(i);
            match piece {
                Piece::Interval { min, max } => {
                    let f = u[o].clamp(*min, *max);
                    thrust[i] = f;
                    comps[o] = f;
                    // At its limit (a failed thruster's zero limit always is).
                    let reach = if u[o] >= 0.0 { *max } else { -*min };
                    binding[i].thrust = f.abs() >= reach * (1.0 - BIND_TOL);
                }
                Piece::Sector(s, r) => {
                    let spec = self.tilt_specs[i].as_ref().expect("a tilting thruster");
                    let (f, a, bind) = command_one(spec, s, r, u[o], u[o + 1], self.dt_s);
                    let a = if f == 0.0 {
                        idle_tilt(spec, r, u_exact[o], u_exact[o + 1])
                    } else {
                        a
                    };
                    thrust[i] = f;
                    tilt[i] = a;
                    binding[i] = bind;
                    let (sa, ca) = a.sin_cos();
                    comps[o] = f * ca;
                    comps[o + 1] = f * sa;
                }
            }
        }
        (thrust, tilt, binding, comps)
    }

    /// Where the QP fails: each thruster's part projected onto its piece.
    fn project(&self, u: &PerComponent, pieces: &[Piece]) -> PerComponent {
        let mut v = *u;
        for (i, piece) in pieces.iter().enumerate() {
            let o = self.layout.offset(i);
            match piece {
                Piece::Interval { min, max } => v[o] = u[o].clamp(*min, *max),
                Piece::Sector(s, _) => {
                    let p = s.project([u[o], u[o + 1]]);
                    v[o] = p[0];
                    v[o + 1] = p[1];
                }
            }
        }
        v
    }
}

/// A sector's half-planes n·v ≥ 0 (inward normals): none for a full disc;
/// one, (cos mid, sin mid), for an opening of exactly π (its two edges are
/// one line, and two copies of it would make the working set degenerate);
/// else cross(d_lo, v) ≥ 0 and cross(v, d_hi) ≥ 0, as Clarabel's rows.
fn wedge_of(s: &Sector) -> Wedge {
    if s.full {
        return Wedge::Disc;
    }
    if s.half >= FRAC_PI_2 {
        let (sm, cm) = s.mid.sin_cos();
        return Wedge::Half([cm, sm]);
    }
    let (slo, clo) = (s.mid - s.half).sin_cos();
    let (shi, chi) = (s.mid + s.half).sin_cos();
    Wedge::Cone([[-slo, clo], [shi, -chi]])
}

impl Allocator for Constrained {
    fn name(&self) -> &'static str {
        "constrained"
    }
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn reconfigured(&self, layout: Layout) -> Result<super::BoxedAllocator, AllocError> {
        if !layout.same_geometry(&self.layout) {
            return Err(AllocError::OtherGeometry {
                allocator: "constrained",
            });
        }
        Ok(Box::new(
            Self::least_squares(layout, self.dt_s, self.weights)?.with_solver(self.solver),
        ))
    }
    fn allocate_finite(&mut self, tau: &BodyWrench, current_tilt_rad: &[f64]) -> Allocation {
        let u_exact = self.exact.components(tau);
        // Per thruster, on the stack: the fast path allocates nothing.
        let reach: PerThruster<Option<TiltReach>> = PerThruster::from_fn(self.layout.len(), |i| {
            self.tilt_specs[i]
                .as_ref()
                .map(|s| TiltReach::new(s, current_tilt_rad[i], self.dt_s))
        })
        .expect("layout size");
        if let Some((thrust_n, tilt_rad)) = self.exact_if_attainable(&u_exact, &reach) {
            return Allocation {
                thrust_n,
                tilt_rad,
                components: u_exact,
                produced: wrench_of(&self.layout, self.b6.as_ref(), &u_exact),
                binding: PerThruster::filled(self.layout.len()).expect("layout size"),
                status: AllocStatus::ExactWithinLimits,
            };
        }
        let pieces = self.pieces(&u_exact, &reach);
        self.qp_solves += 1;
        let fast = match self.solver {
            QpSolver::ActiveSet => self.solve_active_set(tau, &pieces, &u_exact),
            QpSolver::Clarabel => None,
        };
        let solved = fast.or_else(|| {
            // The reference, and the active-set method's fallback.
            self.clarabel_solves += 1;
            let x = self.solve_qp(tau, &pieces)?;
            PerComponent::from_slice(&x)
        });
        let (u, status) = match solved {
            Some(u) => (u, AllocStatus::Optimized),
            None => (self.project(&u_exact, &pieces), AllocStatus::SolverFallback),
        };
        let (thrust_n, tilt_rad, binding, components) = self.to_commands(&u, &u_exact, &pieces);
        Allocation {
            thrust_n,
            tilt_rad,
            components,
            produced: wrench_of(&self.layout, self.b6.as_ref(), &components),
            binding,
            status,
        }
    }
}
