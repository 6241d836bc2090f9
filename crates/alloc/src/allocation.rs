//! The allocator trait and its result type.

use hmauv_model::BodyWrench;

use crate::layout::ThrusterLayout;
use crate::matrix::ThrustComponents;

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
    /// [`crate::Constrained`]: the exact solution B⁻¹τ is within every
    /// limit, so it is returned and no QP is solved.
    ExactWithinLimits,
    /// [`crate::Constrained`]: τ is not attainable within one control
    /// period; the QP gave the closest attainable wrench.
    Optimized,
    /// [`crate::Constrained`]: the QP solver failed (should not happen); the
    /// exact solution projected thruster by thruster onto the limits is
    /// returned instead. Still within every limit.
    SolverFallback,
}

/// Which limits are active for one thruster in an [`Allocation`] (only
/// [`crate::Constrained`] sets any).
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

/// An allocator's answer: actuator commands and the wrench they produce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation {
    /// Signed thrust command per thruster (right, left, tail), N. The
    /// closed-form allocators return f ≥ 0; [`crate::Constrained`] may
    /// return f < 0 (reverse thrust) to save servo motion.
    pub thrust_n: [f64; 3],
    /// Tilt command per thruster, rad (convention in [`crate::layout`]).
    pub tilt_rad: [f64; 3],
    /// u = (f cos α, f sin α) per thruster, the Cartesian form of the
    /// commands.
    pub components: ThrustComponents,
    /// τ_produced = B u: the wrench these commands produce at steady state.
    pub produced: BodyWrench,
    /// Which limits bound, per thruster.
    pub binding: [BindingLimits; 3],
    /// How the result was obtained.
    pub status: AllocStatus,
}

impl Allocation {
    /// Whether any output is NaN (only [`crate::AsPublished`] can do this).
    pub fn is_nan(&self) -> bool {
        self.status == AllocStatus::NotANumber
    }
}

/// Wrench in, thrusts + tilts + produced wrench out.
///
/// `current_tilt_rad` is the servos' present angle (what the actuators
/// report, or the previous command). The closed-form allocators ignore it;
/// [`crate::Constrained`] uses it for the tilt-rate limit and to choose
/// between the equivalent commands (f, α) and (−f, α + π).
///
/// The trait is object safe: `&mut dyn Allocator` works, and a boxed
/// allocator clones (every `Clone + Send + Sync` allocator gets [`CloneAllocator`]
/// for free), so one nominal design can serve many runs.
pub trait Allocator: CloneAllocator {
    /// Short identifier (`as_published`, `paper_corrected`, `exact`,
    /// `constrained`).
    fn name(&self) -> &'static str;

    /// The layout the allocator was built for.
    fn layout(&self) -> &ThrusterLayout;

    /// Allocates τ. Refuses a non-finite τ or tilt with
    /// [`AllocError`]; a NaN that the as-published formulas themselves
    /// produce is returned as [`AllocStatus::NotANumber`] instead.
    fn allocate(
        &mut self,
        tau: &BodyWrench,
        current_tilt_rad: &[f64; 3],
    ) -> Result<Allocation, AllocError>;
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
        /// 0 = right, 1 = left, 2 = tail.
        thruster: usize,
        /// The value.
        value: f64,
    },
    /// The formulas of the paper assume sides tilting about y, tail about x.
    #[error(
        "{allocator} needs the paper's arrangement (right and left about body y, tail about body x), got {axes:?}"
    )]
    NotPaperArrangement {
        /// Allocator name.
        allocator: &'static str,
        /// The layout's tilt axes.
        axes: [crate::layout::TiltAxis; 3],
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
    #[error("{allocator}: under-actuated layout: {actuation}")]
    Underactuated {
        /// Allocator name.
        allocator: &'static str,
        /// rank B and the directions it cannot produce (one line).
        actuation: String,
    },
    /// A general allocator was given a tilt list of the wrong length.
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

/// Checks τ and the tilts for NaN/∞ (cheap: nine comparisons).
#[inline]
pub fn check_inputs(tau: &BodyWrench, current_tilt_rad: &[f64; 3]) -> Result<(), AllocError> {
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
