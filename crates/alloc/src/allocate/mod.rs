//! The allocator trait, its result, and the allocators: wrench in,
//! per-thruster thrust and tilt out, on any [`Layout`].
//!
//! * [`Exact`] (`exact`): the weighted minimum-norm solution, B⁻¹τ when B
//!   is square; ignores limits.
//! * [`Constrained`] (`constrained`): the attainable wrench closest to τ
//!   within the thrust, tilt-rate and tilt-range limits of one control
//!   period (a second-order-cone program); equal to `exact` inside them.
//! * [`AsPublished`] (`as_published`, paper Eq. 17–20 as printed, defects
//!   and NaN included) and [`PaperCorrected`] (`paper_corrected`, the
//!   superposition made consistent): the paper's arrangement only
//!   ([`crate::PaperGeometry`]); they refuse any other layout.

mod active_set;
mod constrained;
mod corrected;
mod exact;
mod published;
mod sector;

use hmauv_model::{BodyWrench, PerComponent, PerThruster};

use crate::layout::Layout;
pub(crate) use crate::layout::{components_of, polar, polar_into, wrench_of};

pub use constrained::{Constrained, QpSolver, REGULARISATION};
pub use corrected::PaperCorrected;
pub use exact::Exact;
pub use published::{AsPublished, PaperSymbols};

/// How an [`Allocation`] was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AllocStatus {
    /// A closed-form allocator that ignores limits (as published, corrected,
    /// exact); the result is finite.
    Unconstrained,
    /// The as-published formulas gave NaN (a negative radicand in Eq. 19, or
    /// 0/0 in Eq. 20). Counted, not hidden: `thrust_n`, `tilt_rad` and
    /// `produced` carry the NaN.
    NotANumber,
    /// [`Constrained`]: the exact solution is within every limit, so it is
    /// returned and no QP is solved.
    ExactWithinLimits,
    /// [`Constrained`]: τ is not attainable within one control period; the
    /// QP gave the closest attainable wrench.
    Optimized,
    /// [`Constrained`]: the QP solver failed (should not happen); the exact
    /// solution projected thruster by thruster onto the limits is returned
    /// instead. Still within every limit.
    SolverFallback,
}

/// Which limits are active for one thruster in an [`Allocation`] (only
/// [`Constrained`] sets any).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BindingLimits {
    /// |thrust| at `thrust_max_n` (forward) or `thrust_min_n` (reverse).
    pub thrust: bool,
    /// The tilt moved the full `tilt_rate_max_rad_s · dt` this period.
    pub tilt_rate: bool,
    /// The tilt sits at an end of `tilt_range_rad`.
    pub tilt_range: bool,
}

impl BindingLimits {
    /// Whether any limit binds.
    #[inline]
    pub fn any(&self) -> bool {
        self.thrust || self.tilt_rate || self.tilt_range
    }
}

/// An allocator's answer: per-thruster commands and the wrench they
/// produce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation {
    /// Signed thrust command per thruster, N (layout order). The
    /// closed-form allocators return f ≥ 0 for a tilting thruster;
    /// [`Constrained`] may return f < 0 (reverse thrust) to save servo
    /// motion.
    pub thrust_n: PerThruster<f64>,
    /// Tilt command per thruster, rad (0 for a fixed thruster).
    pub tilt_rad: PerThruster<f64>,
    /// u: the force components, B's column order (f for a fixed thruster,
    /// (f cos α, f sin α) for a tilting one).
    pub components: PerComponent,
    /// τ_produced = B u: the wrench these commands produce at steady state.
    pub produced: BodyWrench,
    /// Which limits bound, per thruster.
    pub binding: PerThruster<BindingLimits>,
    /// How the result was obtained.
    pub status: AllocStatus,
}

impl Allocation {
    /// An allocation for `layout` to be written into by
    /// [`Allocator::allocate_into`]: zero thrusts, tilts and components,
    /// no binding limit, status [`AllocStatus::Unconstrained`].
    pub fn zeros(layout: &Layout) -> Self {
        Self {
            thrust_n: PerThruster::filled(layout.len()).expect("layout size"),
            tilt_rad: PerThruster::filled(layout.len()).expect("layout size"),
            components: PerComponent::filled(layout.components()).expect("layout size"),
            produced: BodyWrench::zeros(),
            binding: PerThruster::filled(layout.len()).expect("layout size"),
            status: AllocStatus::Unconstrained,
        }
    }

    /// Whether any output is NaN (only the as-published formulas do this).
    pub fn is_nan(&self) -> bool {
        self.status == AllocStatus::NotANumber
    }
}

/// Wrench in, per-thruster commands out, on a [`Layout`].
///
/// `current_tilt_rad` holds one angle per thruster (layout order; a fixed
/// thruster's entry is ignored), as the servos stand now. The closed-form
/// allocators ignore it; [`Constrained`] uses it for the tilt-rate limit
/// and to choose between the equivalent commands (f, α) and (−f, α + π).
///
/// The trait is object safe, and a boxed allocator clones (every
/// `Clone + Send + Sync` allocator gets [`CloneAllocator`] for free), so one
/// nominal design can serve many runs.
pub trait Allocator: CloneAllocator {
    /// Short identifier (`exact`, `constrained`, `as_published`,
    /// `paper_corrected`).
    fn name(&self) -> &'static str;

    /// The layout the allocator was built for.
    fn layout(&self) -> &Layout;

    /// Allocates τ. Refuses a non-finite τ or tilt, or a tilt list of the
    /// wrong length, with [`AllocError`]; a NaN that the as-published
    /// formulas themselves produce is returned as
    /// [`AllocStatus::NotANumber`] instead.
    fn allocate(
        &mut self,
        tau: &BodyWrench,
        current_tilt_rad: &[f64],
    ) -> Result<Allocation, AllocError> {
        check_inputs(tau, current_tilt_rad, self.layout().len())?;
        Ok(self.allocate_finite(tau, current_tilt_rad))
    }

    /// The allocation of τ from inputs [`Allocator::allocate`] has checked
    /// (finite, one tilt per thruster): what each allocator implements.
    fn allocate_finite(&mut self, tau: &BodyWrench, current_tilt_rad: &[f64]) -> Allocation;

    /// [`Allocator::allocate`] written into `out` (whatever it held
    /// before), for a caller that allocates every control period and keeps
    /// one [`Allocation`]: the same values, bit for bit, without moving a
    /// whole allocation (about 600 bytes) out of the call. On error `out`
    /// is left as it was.
    fn allocate_into(
        &mut self,
        tau: &BodyWrench,
        current_tilt_rad: &[f64],
        out: &mut Allocation,
    ) -> Result<(), AllocError> {
        check_inputs(tau, current_tilt_rad, self.layout().len())?;
        self.allocate_finite_into(tau, current_tilt_rad, out);
        Ok(())
    }

    /// The same allocator, its settings kept, on `layout`: the geometry it
    /// was built for with other limits (an autopilot told of a fault:
    /// [`crate::FaultSet::allocator_layout`]). Any rank: where the layout
    /// no longer produces every direction, the least-squares variant. The
    /// paper's allocators cannot ([`AllocError::NotReconfigurable`]).
    fn reconfigured(&self, layout: Layout) -> Result<BoxedAllocator, AllocError> {
        let _ = layout;
        Err(AllocError::NotReconfigurable {
            allocator: self.name(),
        })
    }

    /// [`Allocator::allocate_finite`] into `out`; an allocator overrides it
    /// where it can write in place (the default moves the result in).
    fn allocate_finite_into(
        &mut self,
        tau: &BodyWrench,
        current_tilt_rad: &[f64],
        out: &mut Allocation,
    ) {
        *out = self.allocate_finite(tau, current_tilt_rad);
    }
}

/// An allocator chosen at run time, shareable between the threads of a
/// sweep.
pub type BoxedAllocator = Box<dyn Allocator + Send + Sync>;

/// Cloning behind a box: implemented for every `Allocator + Clone + Send +
/// Sync`.
pub trait CloneAllocator {
    /// A boxed copy.
    fn clone_box(&self) -> BoxedAllocator;
}

impl<T: Allocator + Clone + Send + Sync + 'static> CloneAllocator for T {
    fn clone_box(&self) -> BoxedAllocator {
        Box::new(self.clone())
    }
}

impl Clone for BoxedAllocator {
    fn clone(&self) -> Self {
        self.as_ref().clone_box()
    }
}

impl std::fmt::Debug for dyn Allocator + Send + Sync {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Allocator({})", self.name())
    }
}

/// Bad input to an allocator, or an allocator that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AllocError {
    /// A component of τ is NaN or infinite.
    #[error("wrench component {index} (X Y Z K M N order) is not finite: {value}")]
    NonFiniteWrench {
        /// 0..6 in X, Y, Z, K, M, N order.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A current tilt angle is NaN or infinite.
    #[error("current tilt of thruster {thruster} is not finite: {value}")]
    NonFiniteTilt {
        /// Layout order.
        thruster: usize,
        /// The value.
        value: f64,
    },
    /// The paper's allocators (Eq. 17–20 and their correction) exist only
    /// for its three tilting thrusters.
    #[error(
        "{allocator} needs the paper's three thrusters (right and left tilting about body y, tail about body x), got a layout of {layout}"
    )]
    NotPaperLayout {
        /// Allocator name.
        allocator: &'static str,
        /// What the layout is (`8 thrusters (8 fixed)`).
        layout: String,
    },
    /// The layout cannot produce every wrench direction.
    #[error("{allocator}: under-actuated layout: {explanation}")]
    Underactuated {
        /// Allocator name.
        allocator: &'static str,
        /// rank B and the directions it cannot produce
        /// ([`Layout::explain_rank`]; one line).
        explanation: String,
    },
    /// A tilt list of the wrong length.
    #[error("expected one current tilt per thruster ({expected}), got {got}")]
    TiltCount {
        /// Thrusters of the layout.
        expected: usize,
        /// Tilts given.
        got: usize,
    },
    /// A weight list of the wrong length.
    #[error("{allocator}: expected one weight per thruster ({expected}), got {got}")]
    WeightCount {
        /// Allocator name.
        allocator: &'static str,
        /// Thrusters of the layout.
        expected: usize,
        /// Weights given.
        got: usize,
    },
    /// The allocator cannot be rebuilt on another layout
    /// ([`Allocator::reconfigured`]).
    #[error(
        "{allocator} cannot take a thruster out (it exists for the paper's three thrusters only); use allocation.allocator = \"constrained\" or \"exact\""
    )]
    NotReconfigurable {
        /// Allocator name.
        allocator: &'static str,
    },
    /// The layout given to [`Allocator::reconfigured`] has another
    /// geometry than the allocator's.
    #[error("{allocator}: a reconfigured layout must keep the thrusters' geometry")]
    OtherGeometry {
        /// Allocator name.
        allocator: &'static str,
    },
    /// A moment arm or other parameter is zero, negative or not finite.
    #[error("{allocator}: {name} must be finite and positive, got {value}")]
    BadParameter {
        /// Allocator name.
        allocator: &'static str,
        /// Parameter, e.g. `w_m` or `dt_s`.
        name: &'static str,
        /// The value.
        value: f64,
    },
}

/// Refuses an under-actuated layout for `allocator`.
fn require_full_rank(layout: &Layout, allocator: &'static str) -> Result<(), AllocError> {
    if layout.actuation().is_full() {
        Ok(())
    } else {
        Err(AllocError::Underactuated {
            allocator,
            explanation: layout.explain_rank(),
        })
    }
}

/// Checks τ and the tilts: finite, one tilt per thruster.
fn check_inputs(
    tau: &BodyWrench,
    current_tilt_rad: &[f64],
    thrusters: usize,
) -> Result<(), AllocError> {
    if current_tilt_rad.len() != thrusters {
        return Err(AllocError::TiltCount {
            expected: thrusters,
            got: current_tilt_rad.len(),
        });
    }
    for (index, &value) in tau.0.iter().enumerate() {
        if !value.is_finite() {
            return Err(AllocError::NonFiniteWrench { index, value });
        }
    }
    for (thruster, &value) in current_tilt_rad.iter().enumerate() {
        if !value.is_finite() {
            return Err(AllocError::NonFiniteTilt { thruster, value });
        }
    }
    Ok(())
}

/// Relative residual ‖B u − τ‖₂ / ‖τ‖₂ of an allocation (unweighted
/// Euclidean norm of the 6-vector, N and N·m mixed; NaN stays NaN; 0 when
/// τ = 0 and the produced wrench is 0).
pub fn relative_residual(tau: &BodyWrench, alloc: &Allocation) -> f64 {
    let err = (alloc.produced.0 - tau.0).norm();
    let n = tau.0.norm();
    if n > 0.0 {
        err / n
    } else if err == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}
