//! `exact`: the weighted minimum-norm solution.
//!
//! With thrust weights W_u = diag(w_j) (> 0, the weight of thruster i on
//! both of its components) and wrench weights W_τ = diag(v_k) (> 0),
//!
//! ```text
//! u = W_u^{-1/2} (W_τ^{1/2} B W_u^{-1/2})⁺ W_τ^{1/2} τ
//! ```
//!
//! minimises ‖W_τ^{1/2}(B u − τ)‖ and, among the minimisers, ‖W_u^{1/2} u‖
//! (the weighted pseudo-inverse; Fossen 2021 §11.2.2, Eq. 11.24 for full
//! row rank, where it is u = W_u⁻¹Bᵀ(B W_u⁻¹ Bᵀ)⁻¹τ and the wrench weights
//! drop out). When B is square and invertible (m = 6, e.g. the paper's
//! three tilting thrusters) every weighting gives B⁻¹τ, computed with B⁻¹
//! from an LU factorisation with partial pivoting and the fixed-size 6×6
//! kernels. Singular values at or below [`crate::RANK_TOL`]·σ_max are
//! treated as zero.
//!
//! A layout with rank B < 6 cannot produce every wrench:
//! [`Exact::new`] refuses it ([`AllocError::Underactuated`] names
//! the directions); [`Exact::least_squares`] accepts it and returns
//! the least-squares wrench, whose error B u − τ lies in those directions
//! only (W_τ = I).
//!
//! A failed thruster (both thrust limits zero, [`Layout::is_failed`]) is
//! the one limit `exact` respects: its columns of B are taken as zero, so
//! it is never commanded and the others cover what they can
//! ([`Layout::working_actuation`]).

use hmauv_model::{BodyWrench, PerComponent, PerThruster};
use nalgebra::{DMatrix, Matrix6};

use super::{
    AllocError, AllocStatus, Allocation, Allocator, BoxedAllocator, polar_into, require_full_rank,
    wrench_of,
};
use crate::layout::{Layout, RANK_TOL};

/// The weighted minimum-norm allocator (module docs): `exact` for any
/// layout. Ignores limits and the current tilt; allocation-free.
#[derive(Debug, Clone)]
pub struct Exact {
    layout: Layout,
    thrust_weights: PerThruster<f64>,
    wrench_weights: [f64; 6],
    /// m×6: u = P τ (general m).
    p: DMatrix<f64>,
    /// B and B⁻¹ when B is square and invertible (then u = B⁻¹τ with the
    /// fixed-size kernels).
    square: Option<(Matrix6<f64>, Matrix6<f64>)>,
}

impl Exact {
    /// With unit weights; refuses an under-actuated layout.
    pub fn new(layout: Layout) -> Result<Self, AllocError> {
        let n = layout.len();
        Self::with_weights(layout, &vec![1.0; n], [1.0; 6])
    }

    /// With thrust weights (one per thruster) and wrench weights (X Y Z K
    /// M N), each finite and > 0; refuses an under-actuated layout.
    pub fn with_weights(
        layout: Layout,
        thrust_weights: &[f64],
        wrench_weights: [f64; 6],
    ) -> Result<Self, AllocError> {
        require_full_rank(&layout, "exact")?;
        Self::least_squares(layout, thrust_weights, wrench_weights)
    }

    /// Any rank: the least-squares wrench, minimum-norm thrust (module
    /// docs); the error lies in [`crate::Actuation::unreachable`]'s
    /// directions when the wrench weights are equal.
    pub fn least_squares(
        layout: Layout,
        thrust_weights: &[f64],
        wrench_weights: [f64; 6],
    ) -> Result<Self, AllocError> {
        if thrust_weights.len() != layout.len() {
            return Err(AllocError::WeightCount {
                allocator: "exact",
                expected: layout.len(),
                got: thrust_weights.len(),
            });
        }
        for &value in thrust_weights.iter().chain(&wrench_weights) {
            if !(value.is_finite() && value > 0.0) {
                return Err(AllocError::BadParameter {
                    allocator: "exact",
                    name: "weights",
                    value,
                });
            }
        }
        let m = layout.components();
        // A failed thruster (both limits zero) is not used: its columns
        // are zero in the B inverted here, so B is square and invertible
        // only without one.
        let square = layout
            .b6()
            .filter(|_| layout.actuation().is_full() && !layout.has_failed())
            .and_then(|b| b.lu().try_inverse().map(|inv| (b, inv)));
        // Per-component weights: thruster i's weight on each of its components.
        let mut wu = vec![0.0; m];
        for i in 0..layout.len() {
            let o = layout.offset(i);
            for w in &mut wu[o..o + layout.thrusters()[i].mount().components()] {
                *w = thrust_weights[i];
            }
        }
        let b = layout.working_b();
        let scaled = DMatrix::from_fn(6, m, |k, j| {
            wrench_weights[k].sqrt() * b[(k, j)] / wu[j].sqrt()
        });
        let svd = scaled.svd(true, true);
        let smax = svd.singular_values.max();
        let pinv = svd
            .pseudo_inverse(RANK_TOL * smax)
            .expect("U and Vᵀ were computed");
        let p = DMatrix::from_fn(m, 6, |j, k| {
            pinv[(j, k)] * wrench_weights[k].sqrt() / wu[j].sqrt()
        });
        Ok(Self {
            thrust_weights: PerThruster::from_slice(thrust_weights).expect("layout size"),
            layout,
            wrench_weights,
            p,
            square,
        })
    }

    /// The thrust weights, one per thruster.
    pub fn thrust_weights(&self) -> &[f64] {
        &self.thrust_weights
    }

    /// The wrench weights (X Y Z K M N).
    pub fn wrench_weights(&self) -> &[f64; 6] {
        &self.wrench_weights
    }

    /// u for τ (module docs), allocation-free.
    #[inline]
    pub fn components(&self, tau: &BodyWrench) -> PerComponent {
        let mut u = PerComponent::filled(self.layout.components()).expect("layout size");
        self.components_into(tau, &mut u);
        u
    }

    /// [`Exact::components`] into `u` in place.
    #[inline]
    fn components_into(&self, tau: &BodyWrench, u: &mut PerComponent) {
        let m = self.layout.components();
        u.refill(m).expect("layout size");
        if let Some((_, inv)) = &self.square {
            u.copy_from_slice((inv * tau.0).as_slice());
            return;
        }
        for k in 0..6 {
            for (j, uj) in u.iter_mut().enumerate() {
                *uj += self.p[(j, k)] * tau.0[k];
            }
        }
    }

    /// The allocation for τ without going through the trait.
    #[inline]
    pub fn solve(&self, tau: &BodyWrench) -> Allocation {
        let mut out = Allocation::zeros(&self.layout);
        self.solve_into(tau, &mut out);
        out
    }

    /// [`Exact::solve`] into `out` in place.
    #[inline]
    fn solve_into(&self, tau: &BodyWrench, out: &mut Allocation) {
        self.components_into(tau, &mut out.components);
        polar_into(
            &self.layout,
            &out.components,
            &mut out.thrust_n,
            &mut out.tilt_rad,
        );
        out.produced = wrench_of(
            &self.layout,
            self.square.as_ref().map(|s| &s.0),
            &out.components,
        );
        out.binding.refill(self.layout.len()).expect("layout size");
        out.status = AllocStatus::Unconstrained;
    }
}

impl Allocator for Exact {
    fn name(&self) -> &'static str {
        "exact"
    }
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn allocate_finite(&mut self, tau: &BodyWrench, _tilt: &[f64]) -> Allocation {
        self.solve(tau)
    }
    fn reconfigured(&self, layout: Layout) -> Result<BoxedAllocator, AllocError> {
        if !layout.same_geometry(&self.layout) {
            return Err(AllocError::OtherGeometry { allocator: "exact" });
        }
        Ok(Box::new(Self::least_squares(
            layout,
            &self.thrust_weights,
            self.wrench_weights,
        )?))
    }
    fn allocate_finite_into(&mut self, tau: &BodyWrench, _tilt: &[f64], out: &mut Allocation) {
        self.solve_into(tau, out);
    }
}
