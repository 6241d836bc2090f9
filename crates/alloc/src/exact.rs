//! `exact`: u = B⁻¹ τ, then the polar form.

use hmauv_model::BodyWrench;

use crate::allocation::{
    AllocError, AllocStatus, Allocation, Allocator, BindingLimits, check_inputs,
};
use crate::layout::ThrusterLayout;

/// u = B⁻¹ τ with B⁻¹ precomputed (LU), then f_i = ‖(f_ia, f_ib)‖ ≥ 0 and
/// α_i = atan2(f_ib, f_ia). Reproduces τ to rounding (B u = τ with relative
/// error ≲ cond₂(B)·ε), ignores every limit and the current tilt.
///
/// Hot path: two 6×6 matrix–vector products (B⁻¹τ, then B u), three square
/// roots, three `atan2`;
/// no heap allocation. `produced` is B u from the Cartesian u (the polar
/// form rebuilds the same u to within an ulp).
#[derive(Debug, Clone)]
pub struct Exact {
    layout: ThrusterLayout,
}

impl Exact {
    /// For a validated layout (B non-singular by construction).
    pub fn new(layout: ThrusterLayout) -> Self {
        Self { layout }
    }

    /// The allocation for τ without going through the trait (no `&mut`).
    #[inline]
    pub fn solve(&self, tau: &BodyWrench) -> Allocation {
        let m = self.layout.matrix();
        let components = m.solve(tau);
        let (thrust_n, tilt_rad) = components.to_polar();
        Allocation {
            thrust_n,
            tilt_rad,
            components,
            produced: m.wrench(&components),
            binding: [BindingLimits::default(); 3],
            status: AllocStatus::Unconstrained,
        }
    }
}

impl Allocator for Exact {
    fn name(&self) -> &'static str {
        "exact"
    }
    fn layout(&self) -> &ThrusterLayout {
        &self.layout
    }
    #[inline]
    fn allocate(
        &mut self,
        tau: &BodyWrench,
        current_tilt_rad: &[f64; 3],
    ) -> Result<Allocation, AllocError> {
        check_inputs(tau, current_tilt_rad)?;
        Ok(self.solve(tau))
    }
}
