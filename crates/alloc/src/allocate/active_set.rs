//! A small dense strictly convex quadratic program with bounds and convex
//! circular sectors on disjoint blocks of its variables, solved exactly
//! (to rounding) by a primal active-set method over the linear constraints
//! whose subproblems keep the discs, solved by projected Newton on the
//! discs' multipliers. Nothing here knows what the variables mean.
//!
//! ## The problem
//!
//! ```text
//! minimise   ½ xᵀH x + gᵀx                    H ≻ 0 (n × n, n ≤ MAX_VARS)
//! subject to lo ≤ x_j ≤ hi                      (an interval on one variable)
//!            v = (x_j, x_{j+1}):  ‖v‖ ≤ R,  n_k·v ≥ 0 for k < K, K ∈ {0, 1, 2}
//!                                                (a sector: a disc of radius R
//!                                                 cut by K half-planes through
//!                                                 its centre, opening ≤ π)
//! ```
//!
//! Each variable belongs to at most one constraint; the rest are free.
//!
//! ## Outer loop: a primal active-set method on the linear constraints
//!
//! The primal active-set method of Nocedal & Wright (2006), *Numerical
//! Optimization*, 2nd ed., Algorithm 16.3, in the form Härkegård (2002),
//! "Efficient active set algorithms for solving constrained least squares
//! problems in aircraft control allocation" (Proc. 41st IEEE CDC), gives it
//! for control allocation: from a feasible x with working set 𝒲 (linear
//! constraints held active), solve the subproblem for x̂; if x̂ is feasible,
//! move there and compute the multipliers of 𝒲; stop if all are ≥ 0,
//! otherwise release the most negative one; if x̂ is infeasible, move along
//! x̂ − x to the first constraint it crosses and add that one to 𝒲.
//!
//! Here the subproblem keeps every disc as an inequality: it minimises the
//! objective over 𝒲's equalities *and* the discs. Both x and x̂ lie in every
//! disc, hence so does the segment between them (a disc is convex), so only
//! linear constraints can block a step, and every iterate is feasible.
//!
//! Every linear constraint involves one block, so each working set is a
//! *parametrisation*: x = x_F + Z y, where x_F holds the fixed values (a
//! variable at a bound; a sector's vector at its apex is 0) and each column
//! of Z is a unit vector e_j (a free variable) or a sector's unit edge
//! direction d (its vector on that edge: v = t d, ‖v‖ = |t|). With
//! H_Z = ZᵀHZ ≻ 0 and c = Zᵀ(H x_F + g) (N&W §16.2, Eq. 16.18–16.19) the
//! subproblem is
//!
//! ```text
//! minimise ½ yᵀH_Z y + cᵀy   subject to ‖y_i‖ ≤ R_i for each disc i,
//! ```
//!
//! y_i being disc i's one or two coordinates of y (disjoint). With the
//! Lagrangian's Hessian H̃ = H + M(μ), M(μ) = μ_i I on sector i's two
//! variables, and r = H̃ x̂ + g, the linear multipliers (N&W Eq. 12.34,
//! r = Σ λ_k a_k over 𝒲) are: λ = r_j at a lower bound, −r_j at an upper
//! one, n·r_v on a sector's edge with inward normal n, and at the apex
//! (both edges) the solution of [n₀ n₁] λ = r_v. A constraint released with
//! a multiplier negative only by rounding can block the very next step at
//! length 0; then it is re-added and the point accepted (anti-cycling; the
//! point is optimal to rounding).
//!
//! The start is the given point projected block by block onto its
//! constraint (a clamp; the nearest point of the sector's cone, scaled into
//! the disc), which is feasible, with 𝒲 the linear constraints the
//! projection made active.
//!
//! ## Inner loop: projected Newton on the discs' multipliers
//!
//! The subproblem's dual (Boyd & Vandenberghe 2004, §5.2) in the discs'
//! multipliers μ ≥ 0 is smooth and concave:
//!
//! ```text
//! y(μ) = −(H_Z + M_Z(μ))⁻¹ c,     d(μ) = ½ cᵀy(μ) − ½ Σ μ_i R_i²,
//! ∂d/∂μ_i = ½(‖y_i‖² − R_i²),     ∂²d/∂μ_i∂μ_j = −G_ij,
//! G_ij = s_i·s_j,  s_i = L⁻¹ w_i,  L Lᵀ = H_Z + M_Z(μ),
//! ```
//!
//! w_i being y with every coordinate but disc i's zeroed; G ≻ 0 (the w_i
//! have disjoint supports). μ maximises d over μ ≥ 0 exactly when every
//! disc holds, μ_i ≥ 0 and μ_i(‖y_i‖ − R_i) = 0, and then y(μ) solves the
//! subproblem (strong duality: the discs have interior points).
//!
//! Each Newton step works on the discs that are violated or have μ_i > 0.
//! It first tries the step of the *secular equation* φ_i(μ) = 1/‖y_i(μ)‖ −
//! 1/R_i = 0, nearly linear in μ (Moré & Sorensen 1983, "Computing a trust
//! region step", SIAM J. Sci. Stat. Comput. 4(3); N&W §4.3, Eq. 4.39–4.44):
//! ∂φ_i/∂μ_j = G_ij/‖y_i‖³, so G Δμ = b with b_i = ‖y_i‖²(‖y_i‖ − R_i)/R_i.
//! From μ = 0 it reaches one disc's multiplier from below without
//! overshoot, far faster than Newton on ∂d/∂μ. μ is clipped at 0 (a disc
//! whose multiplier would turn negative leaves the active discs). Where
//! the discs are not yet within [`LOCAL`] of their radius, the step must
//! raise d by the Armijo fraction of its first-order prediction; if not,
//! the Newton step on d itself (G Δμ = ∇d), halved until it does, and
//! failing that the projected gradient step (Bertsekas 1982, "Projected
//! Newton methods for optimization problems with simple constraints", SIAM
//! J. Control Optim. 20(2)); every accepted step raises the concave d, so
//! the discs' working set cannot cycle. Nearer than [`LOCAL`], d's increase
//! is lost in rounding, and the full step is taken (Newton converges there
//! quadratically). It stops when every disc holds to [`ARC_TOL`] with
//! complementarity, or at the rounding floor.
//!
//! ## Cost, caps, determinism
//!
//! Each evaluation of y(μ) is one Cholesky factorisation of a k × k matrix
//! (k ≤ n). The factorisations and Newton steps are capped
//! ([`MAX_SUBPROBLEMS`], [`MAX_NEWTON`]); the caller decides what to do on
//! [`Failure`]. No heap allocation: the workspace is sized when built,
//! everything else lives on the stack. The result depends on the inputs
//! alone (no warm start from an earlier call), bit for bit, and every
//! answer is the optimum up to rounding, so a tiny change of g moves it by
//! a comparably tiny amount.

/// Most variables of a problem.
pub(crate) const MAX_VARS: usize = 32;

/// Relative tolerance on an active disc, |‖v‖/R − 1|, and on a violated one:
/// a few hundred ulps. Newton converges quadratically, so the iterate that
/// meets it is typically at rounding level.
pub(crate) const ARC_TOL: f64 = 1e-13;

/// Largest |‖y_i‖/R_i − 1| at which a Newton step on μ is taken without a
/// line search: there d's increase, of order (‖y‖ − R)², is below its
/// rounding, and Newton converges quadratically.
pub(crate) const LOCAL: f64 = 1e-6;

/// Newton steps without halving the distance to the KKT conditions after
/// which, once within [`LOCAL`], the rounding floor is taken as reached
/// (above ARC_TOL only for a badly conditioned H, e.g. ε-regularised).
const STALL: u32 = 3;

/// A first-order gain of d below this fraction of its terms is within
/// their rounding (a few hundred ulps): the line search cannot judge it.
const NOISE: f64 = 1e-13;

/// Armijo's fraction of the predicted increase of d (N&W Eq. 3.4's c₁).
const ARMIJO: f64 = 1e-4;

/// Step halvings tried per direction in the line search on d.
const HALVINGS: u32 = 30;

/// Cap on the Newton steps on μ in one call (over all subproblems).
pub(crate) const MAX_NEWTON: u32 = 300;

/// Cap on the evaluations of y(μ) (Cholesky factorisations) in one call.
pub(crate) const MAX_SUBPROBLEMS: u32 = 1500;

/// One constraint on one block of variables.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Constraint {
    /// lo ≤ x_index ≤ hi (lo ≤ hi; lo = hi pins it).
    Interval { index: usize, lo: f64, hi: f64 },
    /// v = (x_index, x_index+1): ‖v‖ ≤ radius (≥ 0; 0 pins v at 0) and
    /// the half-planes of `wedge`.
    Sector {
        index: usize,
        radius: f64,
        wedge: Wedge,
    },
}

impl Default for Constraint {
    fn default() -> Self {
        Self::Interval {
            index: 0,
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
        }
    }
}

/// The half-planes n·v ≥ 0 of a sector (inward normals, any length > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Wedge {
    /// None: the whole disc.
    Disc,
    /// One half-plane: the half-disc (opening π).
    Half([f64; 2]),
    /// Two half-planes, not parallel: a cone of opening < π.
    Cone([[f64; 2]; 2]),
}

/// Why [`ActiveSet::solve`] gave up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Failure {
    /// A reduced Hessian or Newton matrix was not numerically positive
    /// definite.
    NotPositiveDefinite,
    /// [`MAX_NEWTON`] or [`MAX_SUBPROBLEMS`] reached.
    IterationLimit,
}

/// What a successful solve took.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Solved {
    /// Evaluations of y(μ) (one Cholesky factorisation each).
    pub(crate) factorisations: u32,
    /// Newton steps on the disc multipliers.
    pub(crate) newton_steps: u32,
}

/// Where a block's vector stands in the working set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// No linear constraint of the block active.
    Free,
    /// An interval at its lower end.
    Lower,
    /// An interval at its upper end.
    Upper,
    /// Fixed for good (an interval with lo = hi, a sector of radius 0).
    Pinned,
    /// A sector's vector on edge k: v = t d_k.
    Edge(usize),
    /// A cone's vector at the apex (both edges active).
    Origin,
}

/// No constraint.
const NONE: usize = usize::MAX;

/// The solver's workspace, sized for n variables when built.
#[derive(Debug, Clone)]
pub(crate) struct ActiveSet {
    n: usize,
    /// H_Z = ZᵀHZ, lower triangle, row-major k × k (k ≤ n).
    hz: Vec<f64>,
    /// Cholesky factor of H_Z + M_Z(μ), the same layout.
    chol: Vec<f64>,
    /// s_i = L⁻¹ Zᵀ E_i x per active disc, row-major (≤ n/2 rows of k).
    jac: Vec<f64>,
}

/// One column of Z: up to two nonzeros.
#[derive(Debug, Clone, Copy, Default)]
struct Column {
    index: [usize; 2],
    coef: [f64; 2],
    len: usize,
}

impl Column {
    fn unit(j: usize) -> Self {
        Self {
            index: [j, j],
            coef: [1.0, 0.0],
            len: 1,
        }
    }
}

/// A disc of the subproblem: its sector, and its columns of Z.
#[derive(Debug, Clone, Copy, Default)]
struct Disc {
    owner: usize,
    /// The sector's first variable.
    index: usize,
    first: usize,
    len: usize,
    radius: f64,
}

/// One solve's state: the constraints' geometry and working set, x, μ.
struct Run<'a> {
    n: usize,
    h: &'a [f64],
    g: &'a [f64],
    cons: &'a [Constraint],
    /// Per constraint: unit inward normals and the edge direction d_k of
    /// each (n_k·d_k = 0; for a cone n_{1−k}·d_k > 0).
    normals: [[[f64; 2]; 2]; MAX_VARS],
    edges: [[[f64; 2]; 2]; MAX_VARS],
    state: [State; MAX_VARS],
    mu: [f64; MAX_VARS],
    /// M(μ)'s diagonal, per variable.
    mdiag: [f64; MAX_VARS],
    /// Per variable: the constraint holding it, or [`NONE`].
    owner: [usize; MAX_VARS],
    x: [f64; MAX_VARS],
    cols: [Column; MAX_VARS],
    k: usize,
    discs: [Disc; MAX_VARS],
    nd: usize,
    evaluations: u32,
    newton: u32,
}

#[inline]
fn dot2(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

#[inline]
fn unit2(a: [f64; 2]) -> [f64; 2] {
    let n = a[0].hypot(a[1]);
    [a[0] / n, a[1] / n]
}

impl ActiveSet {
    /// A workspace for problems of `n` ≤ [`MAX_VARS`] variables.
    pub(crate) fn new(n: usize) -> Self {
        assert!(n <= MAX_VARS, "at most {MAX_VARS} variables");
        Self {
            n,
            hz: vec![0.0; n * n],
            chol: vec![0.0; n * n],
            jac: vec![0.0; n * n],
        }
    }

    /// Minimises ½xᵀHx + gᵀx subject to `cons` (module docs). `h` is n × n
    /// row-major, symmetric positive definite; `x` holds the start (any
    /// point: it is projected onto the linear constraints) and receives the
    /// solution.
    pub(crate) fn solve(
        &mut self,
        h: &[f64],
        g: &[f64],
        cons: &[Constraint],
        x: &mut [f64],
    ) -> Result<Solved, Failure> {
        let n = self.n;
        debug_assert!(h.len() == n * n && g.len() == n && x.len() == n && cons.len() <= n);
        let mut run = Run::new(n, h, g, cons, x);
        run.solve(self)?;
        x.copy_from_slice(&run.x[..n]);
        Ok(Solved {
            factorisations: run.evaluations,
            newton_steps: run.newton,
        })
    }
}

impl<'a> Run<'a> {
    /// The geometry, and the start projected onto the constraints.
    fn new(n: usize, h: &'a [f64], g: &'a [f64], cons: &'a [Constraint], x0: &[f64]) -> Self {
        let mut run = Self {
            n,
            h,
            g,
            cons,
            normals: [[[0.0; 2]; 2]; MAX_VARS],
            edges: [[[0.0; 2]; 2]; MAX_VARS],
            state: [State::Free; MAX_VARS],
            mu: [0.0; MAX_VARS],
            mdiag: [0.0; MAX_VARS],
            owner: [NONE; MAX_VARS],
            x: [0.0; MAX_VARS],
            cols: [Column::default(); MAX_VARS],
            k: 0,
            discs: [Disc::default(); MAX_VARS],
            nd: 0,
            evaluations: 0,
            newton: 0,
        };
        run.x[..n].copy_from_slice(x0);
        for (c, con) in cons.iter().enumerate() {
            match *con {
                Constraint::Interval { index, lo, hi } => {
                    run.owner[index] = c;
                    let v = &mut run.x[index];
                    run.state[c] = if lo >= hi {
                        *v = lo;
                        State::Pinned
                    } else if *v < lo {
                        *v = lo;
                        State::Lower
                    } else if *v > hi {
                        *v = hi;
                        State::Upper
                    } else {
                        State::Free
                    };
                }
                Constraint::Sector {
                    index,
                    radius,
                    wedge,
                } => {
                    run.owner[index] = c;
                    run.owner[index + 1] = c;
                    let v = [run.x[index], run.x[index + 1]];
                    let (mut p, state) = if radius <= 0.0 {
                        ([0.0, 0.0], State::Pinned)
                    } else {
                        run.set_wedge(c, wedge);
                        run.project_cone(c, wedge, v)
                    };
                    // Into the disc: the cone is invariant under scaling.
                    let np = p[0].hypot(p[1]);
                    if np > radius {
                        p = [p[0] * (radius / np), p[1] * (radius / np)];
                    }
                    run.state[c] = state;
                    run.x[index] = p[0];
                    run.x[index + 1] = p[1];
                }
            }
        }
        run
    }

    /// Unit normals and edge directions of constraint c's half-planes.
    fn set_wedge(&mut self, c: usize, wedge: Wedge) {
        match wedge {
            Wedge::Disc => {}
            Wedge::Half(n) => {
                let n = unit2(n);
                self.normals[c][0] = n;
                self.edges[c][0] = [-n[1], n[0]];
            }
            Wedge::Cone(ns) => {
                for k in 0..2 {
                    let n = unit2(ns[k]);
                    let other = unit2(ns[1 - k]);
                    let d = [-n[1], n[0]];
                    // The edge is the ray of n_k·v = 0 inside the other
                    // half-plane.
                    let s = if dot2(other, d) >= 0.0 { 1.0 } else { -1.0 };
                    self.normals[c][k] = n;
                    self.edges[c][k] = [s * d[0], s * d[1]];
                }
            }
        }
    }

    /// The nearest point of sector c's cone (its half-planes only) to v,
    /// and the working state it is in.
    fn project_cone(&self, c: usize, wedge: Wedge, v: [f64; 2]) -> ([f64; 2], State) {
        let [n0, n1] = self.normals[c];
        let [d0, d1] = self.edges[c];
        match wedge {
            Wedge::Disc => (v, State::Free),
            Wedge::Half(_) => {
                if dot2(n0, v) >= 0.0 {
                    (v, State::Free)
                } else {
                    let t = dot2(d0, v);
                    ([t * d0[0], t * d0[1]], State::Edge(0))
                }
            }
            Wedge::Cone(_) => {
                if dot2(n0, v) >= 0.0 && dot2(n1, v) >= 0.0 {
                    return (v, State::Free);
                }
                // Outside: the nearest point is on an edge ray or the apex.
                let mut best = ([0.0, 0.0], State::Origin, dot2(v, v));
                for (k, d) in [d0, d1].into_iter().enumerate() {
                    let t = dot2(d, v);
                    if t > 0.0 {
                        let p = [t * d[0], t * d[1]];
                        let e = (v[0] - p[0]).powi(2) + (v[1] - p[1]).powi(2);
                        if e < best.2 {
                            best = (p, State::Edge(k), e);
                        }
                    }
                }
                (best.0, best.1)
            }
        }
    }

    /// H̃_ij = H_ij + δ_ij M_jj.
    #[inline]
    fn ht(&self, i: usize, j: usize) -> f64 {
        let v = self.h[i * self.n + j];
        if i == j { v + self.mdiag[i] } else { v }
    }

    /// Z from the working set, and the discs on its columns.
    fn build_columns(&mut self) {
        let mut k = 0;
        let mut nd = 0;
        for j in 0..self.n {
            if self.owner[j] == NONE {
                self.cols[k] = Column::unit(j);
                k += 1;
            }
        }
        for (c, con) in self.cons.iter().enumerate() {
            match (*con, self.state[c]) {
                (Constraint::Interval { index, .. }, State::Free) => {
                    self.cols[k] = Column::unit(index);
                    k += 1;
                }
                (Constraint::Sector { index, radius, .. }, State::Free | State::Edge(_)) => {
                    self.discs[nd] = Disc {
                        owner: c,
                        index,
                        first: k,
                        len: 1,
                        radius,
                    };
                    if let State::Edge(e) = self.state[c] {
                        self.cols[k] = Column {
                            index: [index, index + 1],
                            coef: self.edges[c][e],
                            len: 2,
                        };
                        k += 1;
                    } else {
                        self.cols[k] = Column::unit(index);
                        self.cols[k + 1] = Column::unit(index + 1);
                        self.discs[nd].len = 2;
                        k += 2;
                    }
                    nd += 1;
                }
                (Constraint::Sector { index, .. }, _) => {
                    // At the apex or pinned: inside its disc, μ = 0.
                    self.set_mu(c, index, 0.0);
                }
                _ => {}
            }
        }
        self.k = k;
        self.nd = nd;
    }

    /// The subproblem of the working set with its discs (module docs): x̂
    /// into `xs`, μ into `self.mu`.
    fn subproblem(&mut self, ws: &mut ActiveSet, xs: &mut [f64; MAX_VARS]) -> Result<(), Failure> {
        self.build_columns();
        let (n, k, nd) = (self.n, self.k, self.nd);
        // x_F: the working set's fixed values, the free parts zeroed. Its
        // sector parts are 0, so M(μ) x_F = 0 and c does not depend on μ.
        *xs = self.x;
        for col in &self.cols[..k] {
            for a in 0..col.len {
                xs[col.index[a]] = 0.0;
            }
        }
        let mut grad = [0.0; MAX_VARS];
        grad[..n].copy_from_slice(self.g);
        for (j, &xj) in xs[..n].iter().enumerate() {
            if xj != 0.0 {
                for (i, gi) in grad[..n].iter_mut().enumerate() {
                    *gi += self.h[i * n + j] * xj;
                }
            }
        }
        let mut c = [0.0; MAX_VARS];
        for (p, cp) in c[..k].iter_mut().enumerate() {
            let col = self.cols[p];
            *cp = (0..col.len).map(|a| col.coef[a] * grad[col.index[a]]).sum();
        }
        // H_Z = ZᵀHZ (lower triangle), without μ.
        for p in 0..k {
            let cp = self.cols[p];
            for q in 0..=p {
                let cq = self.cols[q];
                let mut s = 0.0;
                for a in 0..cp.len {
                    for b in 0..cq.len {
                        s += cp.coef[a] * cq.coef[b] * self.h[cp.index[a] * n + cq.index[b]];
                    }
                }
                ws.hz[p * k + q] = s;
            }
        }
        let mut mu = [0.0; MAX_VARS];
        for (i, d) in self.discs[..nd].iter().enumerate() {
            mu[i] = self.mu[d.owner];
        }
        let mut y = [0.0; MAX_VARS];
        let mut norm = [0.0; MAX_VARS];
        let (mut dual, mut scale) = self.evaluate(ws, &c, &mu, &mut y, &mut norm)?;
        // The iterate nearest the KKT conditions so far, and the Newton
        // steps since the distance last halved.
        let mut best = (f64::INFINITY, mu, y);
        let mut stall = 0;
        loop {
            // Farthest from the KKT conditions of the discs.
            let mut worst = 0.0f64;
            let mut free = [0usize; MAX_VARS];
            let mut nf = 0;
            for (i, d) in self.discs[..nd].iter().enumerate() {
                let excess = norm[i] / d.radius - 1.0;
                if mu[i] > 0.0 || excess > 0.0 {
                    free[nf] = i;
                    nf += 1;
                    worst = worst.max(if mu[i] > 0.0 { excess.abs() } else { excess });
                }
            }
            if worst <= ARC_TOL {
                break;
            }
            stall = if worst < 0.5 * best.0 { 0 } else { stall + 1 };
            if worst < best.0 {
                best = (worst, mu, y);
            }
            if best.0 <= LOCAL && stall >= STALL {
                // The rounding floor of a badly conditioned H: Newton no
                // longer gains its quadratic factor. Keep the best iterate.
                (_, mu, y) = best;
                break;
            }
            if self.newton >= MAX_NEWTON {
                return Err(Failure::IterationLimit);
            }
            self.newton += 1;
            // G over the free discs; s_i = L⁻¹ w_i in `jac`'s rows.
            for (a, &i) in free[..nf].iter().enumerate() {
                let d = self.discs[i];
                let s = &mut ws.jac[a * k..(a + 1) * k];
                s.fill(0.0);
                s[d.first..d.first + d.len].copy_from_slice(&y[d.first..d.first + d.len]);
                solve_lower(&ws.chol[..k * k], k, s);
            }
            let mut gm = [0.0; MAX_VARS * MAX_VARS / 4];
            for a in 0..nf {
                for b in 0..=a {
                    let (sa, sb) = (&ws.jac[a * k..(a + 1) * k], &ws.jac[b * k..(b + 1) * k]);
                    gm[a * nf + b] = sa.iter().zip(sb).map(|(p, q)| p * q).sum();
                }
            }
            cholesky(&mut gm[..nf * nf], nf)?;
            let gm = &gm[..nf * nf];
            let mut grad_d = [0.0; MAX_VARS];
            let mut step = [0.0; MAX_VARS];
            for (a, &i) in free[..nf].iter().enumerate() {
                let (r, big_r) = (norm[i], self.discs[i].radius);
                grad_d[a] = 0.5 * (r * r - big_r * big_r);
                step[a] = r * r * (r - big_r) / big_r;
            }
            solve_lower(gm, nf, &mut step[..nf]);
            solve_upper(gm, nf, &mut step[..nf]);
            let apply = |trial: &mut [f64; MAX_VARS], dir: &[f64], alpha: f64| {
                for (a, &i) in free[..nf].iter().enumerate() {
                    trial[i] = (mu[i] + alpha * dir[a]).max(0.0);
                }
            };
            // ∇d·(μ' − μ): d's first-order gain.
            let gain = |t: &[f64; MAX_VARS]| -> f64 {
                free[..nf]
                    .iter()
                    .enumerate()
                    .map(|(a, &i)| grad_d[a] * (t[i] - mu[i]))
                    .sum()
            };
            // Armijo on d (N&W Eq. 3.4), unless the gain is below d's
            // rounding, where d cannot judge a step and Newton's is taken.
            let acceptable = |t: &[f64; MAX_VARS], d1: f64| {
                let pred = gain(t);
                pred.abs() <= NOISE * scale || (pred > 0.0 && d1 - dual >= ARMIJO * pred)
            };
            let mut trial = mu;
            apply(&mut trial, &step, 1.0);
            let (mut ty, mut tn) = ([0.0; MAX_VARS], [0.0; MAX_VARS]);
            let (d1, s1) = self.evaluate(ws, &c, &trial, &mut ty, &mut tn)?;
            let mut accepted = (worst <= LOCAL || acceptable(&trial, d1)).then_some((d1, s1));
            if accepted.is_none() {
                // Newton on d, then the projected gradient (scaled by G's
                // diagonal), each halved until d rises enough.
                let mut newton_dir = [0.0; MAX_VARS];
                newton_dir[..nf].copy_from_slice(&grad_d[..nf]);
                solve_lower(gm, nf, &mut newton_dir[..nf]);
                solve_upper(gm, nf, &mut newton_dir[..nf]);
                let mut gradient_dir = [0.0; MAX_VARS];
                for a in 0..nf {
                    let g_aa = gm[a * nf..a * nf + a + 1]
                        .iter()
                        .map(|x| x * x)
                        .sum::<f64>();
                    gradient_dir[a] = grad_d[a] / g_aa;
                }
                'search: for dir in [&newton_dir, &gradient_dir] {
                    let mut alpha = 1.0;
                    for _ in 0..HALVINGS {
                        apply(&mut trial, &dir[..], alpha);
                        let (d1, s1) = self.evaluate(ws, &c, &trial, &mut ty, &mut tn)?;
                        if acceptable(&trial, d1) {
                            accepted = Some((d1, s1));
                            break 'search;
                        }
                        alpha *= 0.5;
                    }
                }
            }
            let Some((d1, s1)) = accepted else {
                return Err(Failure::IterationLimit);
            };
            (dual, scale, mu, y, norm) = (d1, s1, trial, ty, tn);
        }
        for (i, &m) in mu[..nd].iter().enumerate() {
            let d = self.discs[i];
            self.set_mu(d.owner, d.index, m);
        }
        for (p, col) in self.cols[..k].iter().enumerate() {
            for a in 0..col.len {
                xs[col.index[a]] += col.coef[a] * y[p];
            }
        }
        Ok(())
    }

    /// y(μ), ‖y_i‖ per disc, the dual d(μ) (module docs) and the size of
    /// its terms; leaves the
    /// Cholesky factor of H_Z + M_Z(μ) in `ws.chol`.
    fn evaluate(
        &mut self,
        ws: &mut ActiveSet,
        c: &[f64; MAX_VARS],
        mu: &[f64; MAX_VARS],
        y: &mut [f64; MAX_VARS],
        norm: &mut [f64; MAX_VARS],
    ) -> Result<(f64, f64), Failure> {
        if self.evaluations >= MAX_SUBPROBLEMS {
            return Err(Failure::IterationLimit);
        }
        self.evaluations += 1;
        let k = self.k;
        let l = &mut ws.chol[..k * k];
        l.copy_from_slice(&ws.hz[..k * k]);
        let mut penalty = 0.0;
        for (i, d) in self.discs[..self.nd].iter().enumerate() {
            for p in d.first..d.first + d.len {
                l[p * k + p] += mu[i];
            }
            penalty += mu[i] * d.radius * d.radius;
        }
        cholesky(l, k)?;
        for p in 0..k {
            y[p] = -c[p];
        }
        solve_lower(l, k, &mut y[..k]);
        solve_upper(l, k, &mut y[..k]);
        for (i, d) in self.discs[..self.nd].iter().enumerate() {
            let v = &y[d.first..d.first + d.len];
            norm[i] = if d.len == 2 {
                v[0].hypot(v[1])
            } else {
                v[0].abs()
            };
        }
        let cy: f64 = c[..k].iter().zip(&y[..k]).map(|(a, b)| a * b).sum();
        // d, and the size of its terms (what its rounding is relative to).
        Ok((0.5 * cy - 0.5 * penalty, 0.5 * (cy.abs() + penalty)))
    }

    /// The primal active-set method (module docs); leaves the solution in
    /// `self.x`.
    fn solve(&mut self, ws: &mut ActiveSet) -> Result<(), Failure> {
        let n = self.n;
        let mut xs = [0.0; MAX_VARS];
        // The constraint last released and its state before: it may not
        // block the next step at length 0 (anti-cycling, module docs).
        let mut released: Option<(usize, State)> = None;
        loop {
            self.subproblem(ws, &mut xs)?;
            // The step toward x̂ and the first linear constraint it crosses
            // (the discs hold all along it).
            let (mut alpha, mut blocking) = (1.0, None);
            for (c, con) in self.cons.iter().enumerate() {
                let mut consider = |a: f64, s: State| {
                    if a < alpha {
                        alpha = a.max(0.0);
                        blocking = Some((c, s));
                    }
                };
                match (*con, self.state[c]) {
                    (Constraint::Interval { index, lo, hi }, State::Free) => {
                        let (x0, x1) = (self.x[index], xs[index]);
                        if x1 > hi {
                            consider((hi - x0) / (x1 - x0), State::Upper);
                        } else if x1 < lo {
                            consider((lo - x0) / (x1 - x0), State::Lower);
                        }
                    }
                    (Constraint::Sector { index, wedge, .. }, state) => {
                        let v0 = [self.x[index], self.x[index + 1]];
                        let v1 = [xs[index], xs[index + 1]];
                        let planes: &[(usize, State)] = match (wedge, state) {
                            (Wedge::Half(_), State::Free) => &[(0, State::Edge(0))],
                            (Wedge::Cone(_), State::Free) => {
                                &[(0, State::Edge(0)), (1, State::Edge(1))]
                            }
                            (Wedge::Cone(_), State::Edge(0)) => &[(1, State::Origin)],
                            (Wedge::Cone(_), State::Edge(_)) => &[(0, State::Origin)],
                            _ => &[],
                        };
                        for &(p, s) in planes {
                            let nrm = self.normals[c][p];
                            let s1 = dot2(nrm, v1);
                            if s1 < 0.0 {
                                let s0 = dot2(nrm, v0).max(0.0);
                                consider(s0 / (s0 - s1), s);
                            }
                        }
                    }
                    _ => {}
                }
            }
            let Some((c, to)) = blocking else {
                self.x = xs;
                match self.most_negative_multiplier() {
                    None => return Ok(()),
                    Some((c, to)) => {
                        released = Some((c, self.state[c]));
                        self.state[c] = to;
                        continue;
                    }
                }
            };
            if alpha == 0.0
                && let Some((r, before)) = released
                && r == c
                && before == to
            {
                // Released by rounding: back in, and optimal to rounding.
                self.state[c] = before;
                return Ok(());
            }
            for (xj, &sj) in self.x[..n].iter_mut().zip(&xs[..n]) {
                *xj += alpha * (sj - *xj);
            }
            self.state[c] = to;
            released = None;
            self.snap();
        }
    }

    /// Puts every constrained block exactly on its working set (the step
    /// leaves it there up to rounding).
    fn snap(&mut self) {
        for (c, con) in self.cons.iter().enumerate() {
            match (*con, self.state[c]) {
                (Constraint::Interval { index, lo, .. }, State::Lower | State::Pinned) => {
                    self.x[index] = lo;
                }
                (Constraint::Interval { index, hi, .. }, State::Upper) => self.x[index] = hi,
                (Constraint::Sector { index, wedge, .. }, State::Edge(e)) => {
                    let d = self.edges[c][e];
                    let mut t = dot2(d, [self.x[index], self.x[index + 1]]);
                    if let Wedge::Cone(_) = wedge {
                        t = t.max(0.0);
                    }
                    self.x[index] = t * d[0];
                    self.x[index + 1] = t * d[1];
                }
                (Constraint::Sector { index, .. }, State::Origin | State::Pinned) => {
                    self.x[index] = 0.0;
                    self.x[index + 1] = 0.0;
                }
                _ => {}
            }
        }
    }

    /// The working set's most negative multiplier (module docs), as the
    /// constraint and the state releasing it leaves; `None` if all ≥ 0.
    fn most_negative_multiplier(&self) -> Option<(usize, State)> {
        let n = self.n;
        let mut r = [0.0; MAX_VARS];
        for (i, ri) in r[..n].iter_mut().enumerate() {
            *ri = self.g[i] + (0..n).map(|j| self.ht(i, j) * self.x[j]).sum::<f64>();
        }
        let mut worst: Option<(f64, usize, State)> = None;
        let mut consider = |lambda: f64, c: usize, to: State| {
            if lambda < 0.0 && worst.is_none_or(|w| lambda < w.0) {
                worst = Some((lambda, c, to));
            }
        };
        for (c, con) in self.cons.iter().enumerate() {
            match (*con, self.state[c]) {
                (Constraint::Interval { index, .. }, State::Lower) => {
                    consider(r[index], c, State::Free);
                }
                (Constraint::Interval { index, .. }, State::Upper) => {
                    consider(-r[index], c, State::Free);
                }
                (Constraint::Sector { index, .. }, State::Edge(e)) => {
                    let rv = [r[index], r[index + 1]];
                    consider(dot2(self.normals[c][e], rv), c, State::Free);
                }
                (Constraint::Sector { index, .. }, State::Origin) => {
                    // r_v = λ₀ n₀ + λ₁ n₁ (Cramer's rule).
                    let rv = [r[index], r[index + 1]];
                    let [n0, n1] = self.normals[c];
                    let det = n0[0] * n1[1] - n0[1] * n1[0];
                    let l0 = (rv[0] * n1[1] - rv[1] * n1[0]) / det;
                    let l1 = (n0[0] * rv[1] - n0[1] * rv[0]) / det;
                    // Releasing edge k leaves the vector on the other one.
                    consider(l0, c, State::Edge(1));
                    consider(l1, c, State::Edge(0));
                }
                _ => {}
            }
        }
        worst.map(|(_, c, to)| (c, to))
    }

    fn set_mu(&mut self, c: usize, index: usize, mu: f64) {
        self.mu[c] = mu;
        self.mdiag[index] = mu;
        self.mdiag[index + 1] = mu;
    }
}

/// In-place Cholesky factorisation A = L Lᵀ of the lower triangle of a
/// k × k row-major matrix (Golub & Van Loan 2013, Alg. 4.2.2); fails on a
/// pivot that is not positive and finite.
fn cholesky(a: &mut [f64], k: usize) -> Result<(), Failure> {
    for j in 0..k {
        let mut d = a[j * k + j];
        for p in 0..j {
            d -= a[j * k + p] * a[j * k + p];
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(Failure::NotPositiveDefinite);
        }
        let d = d.sqrt();
        a[j * k + j] = d;
        for i in j + 1..k {
            let mut s = a[i * k + j];
            for p in 0..j {
                s -= a[i * k + p] * a[j * k + p];
            }
            a[i * k + j] = s / d;
        }
    }
    Ok(())
}

/// y ← L⁻¹ y (forward substitution).
fn solve_lower(l: &[f64], k: usize, y: &mut [f64]) {
    for i in 0..k {
        let mut s = y[i];
        for p in 0..i {
            s -= l[i * k + p] * y[p];
        }
        y[i] = s / l[i * k + i];
    }
}

/// y ← L⁻ᵀ y (back substitution).
fn solve_upper(l: &[f64], k: usize, y: &mut [f64]) {
    for i in (0..k).rev() {
        let mut s = y[i];
        for p in i + 1..k {
            s -= l[p * k + i] * y[p];
        }
        y[i] = s / l[i * k + i];
    }
}

/// The solver on problems small enough to check by hand or by brute force.
#[cfg(test)]
mod tests {
    use super::*;

    /// min ½‖x − c‖² over the box [0, 1]² is the clamp of c, bit for bit.
    /// (A sign error in a bound multiplier does not show here: the
    /// anti-cycling rule re-adds the bound at once; the random comparison
    /// with Clarabel in the integration tests catches it.)
    #[test]
    fn val_box_projection_is_the_clamp() {
        let h = [1.0, 0.0, 0.0, 1.0];
        let mut ws = ActiveSet::new(2);
        let cons = [
            Constraint::Interval {
                index: 0,
                lo: 0.0,
                hi: 1.0,
            },
            Constraint::Interval {
                index: 1,
                lo: 0.0,
                hi: 1.0,
            },
        ];
        for c in [[2.0, -1.0], [0.5, 3.0], [-4.0, 0.25], [0.3, 0.7]] {
            let g = [-c[0], -c[1]];
            let mut x = [0.5, 0.5];
            ws.solve(&h, &g, &cons, &mut x).unwrap();
            // Bit for bit: a clamp is exact, and so is the solver's answer
            // on a bound (set, not computed) or free (x = c exactly, H = I).
            let want = [c[0].clamp(0.0, 1.0), c[1].clamp(0.0, 1.0)];
            assert_eq!(x.map(f64::to_bits), want.map(f64::to_bits), "{c:?}");
        }
    }

    /// min ½‖v − c‖² over a sector is the sector's nearest point to c,
    /// computed independently by [`super::super::sector::Sector::project`]
    /// (closed form). Points beyond the arc, beyond each edge, behind the
    /// apex and at the corner. Catches a wrong Newton sign or a wrong edge
    /// multiplier (the answer then leaves the arc or the edge).
    #[test]
    fn val_sector_projection_matches_the_closed_form() {
        use super::super::sector::Sector;
        let s = Sector {
            forward: true,
            radius: 10.0,
            full: false,
            mid: 0.4,
            half: 0.3,
        };
        let (slo, clo) = (s.mid - s.half).sin_cos();
        let (shi, chi) = (s.mid + s.half).sin_cos();
        let cons = [Constraint::Sector {
            index: 0,
            radius: 10.0,
            wedge: Wedge::Cone([[-slo, clo], [shi, -chi]]),
        }];
        let h = [1.0, 0.0, 0.0, 1.0];
        let mut ws = ActiveSet::new(2);
        for c in [
            [1.0, 5.0],
            [4.0, -3.0],
            [14.0, 9.0],
            [-2.0, -1.0],
            [3.0, 9.0],
            [30.0, 1.0],
        ] {
            let mut x = [0.0, 0.0];
            ws.solve(&h, &[-c[0], -c[1]], &cons, &mut x).unwrap();
            let p = s.project(c);
            // Both at rounding level of a 10-unit answer.
            assert!(
                (x[0] - p[0]).abs() <= 1e-12 && (x[1] - p[1]).abs() <= 1e-12,
                "{c:?}: {x:?} vs {p:?}"
            );
        }
    }
}
