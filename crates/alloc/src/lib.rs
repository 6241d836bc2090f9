//! # hmauv-alloc
//!
//! Thrust allocation for the HM-AUV's three tilting thrusters (paper
//! Eq. 17–20) and for thruster layouts of any size, the actuator dynamics,
//! and the closed loop's thruster stage.
//!
//! The right (1) and left (2) hull thrusters tilt about body y (force in the
//! x–z plane); the tail thruster (3) tilts about body x (force in the y–z
//! plane). The controller asks for τ = [X Y Z K M N]ᵀ; an [`Allocator`]
//! returns three thrusts, three tilts and the wrench they produce.
//!
//! * [`layout`]: geometry and limits from the vehicle file's `[thrusters]`
//!   table ([`ThrusterLayout::from_vehicle`]), validated.
//! * [`matrix`]: the 6×6 configuration matrix B (τ = B u,
//!   u = [f₁ₓ f₁_z f₂ₓ f₂_z f₃_y f₃_z]ᵀ), cond₂(B), and when B is singular:
//!   det B = (y₁ − y₂)·Δ, Δ = twice the area of the thrusters' x–y triangle.
//! * Allocators behind one trait:
//!   [`AsPublished`] (Eq. 17–20 as printed, defects and NaN included; defect
//!   table there), [`PaperCorrected`] (the superposition made consistent),
//!   [`Exact`] (u = B⁻¹τ), [`Constrained`] (Clarabel SOCP within thrust and
//!   tilt-rate limits, equal to `Exact` inside them).
//! * [`actuator`]: the three thrusters' commands in thruster order
//!   ([`ActuatorCommand`]) and the actuators' errors ([`ActuatorError`]).
//! * [`thrusters`]: what the thruster stage is configured with and
//!   reports ([`ActuatorModel`], [`NanPolicy`], the three-thruster
//!   [`Demand`], [`ThrusterError`]).
//! * [`stats`]: residual statistics ‖B u − τ‖/‖τ‖ and NaN rate over the
//!   caller's wrenches (this crate draws no random numbers).
//!
//! Layouts of any size (any number of fixed and tilting thrusters, e.g.
//! the BlueROV2 Heavy's eight; the three thrusters above are one,
//! [`GeneralLayout::from_legacy`]):
//!
//! * [`mount`]: one thruster ([`ThrusterDef`]: fixed or tilting, its
//!   limits) and the `[[thrusters.thruster]]` entry format.
//! * [`general`]: [`GeneralLayout`] with the 6×m B and [`Actuation`]
//!   (rank B, the wrench directions it cannot produce).
//! * [`general_alloc`]: the [`GeneralAllocator`] trait, [`WeightedPinv`]
//!   (`exact`: weighted minimum-norm, B⁻¹ when B is square) and
//!   [`ThreeThruster`] (the three-thruster allocators, the paper's among
//!   them, refusing other layouts).
//! * [`general_constrained`]: [`GeneralConstrained`] (`constrained` for
//!   any layout).
//! * [`general_actuator`]: the actuator dynamics ([`GeneralActuators`]):
//!   first-order thrust lag, rate-limited servo with angle wrapping,
//!   saturation; wrench from the states.
//! * [`general_thrusters`]: the closed loop's thruster stage
//!   ([`GeneralThrusters`]) — a wrench or thruster commands in, the
//!   applied wrench out (allocator, actuators, NaN policy, held command).
//! * [`fixed_vec`]: per-thruster values without heap allocation.

pub mod actuator;
pub mod allocation;
pub mod command_check;
pub mod constrained;
pub mod corrected;
pub mod exact;
pub mod fixed_vec;
pub mod general;
pub mod general_actuator;
pub mod general_alloc;
pub mod general_constrained;
pub mod general_thrusters;
pub mod layout;
pub mod matrix;
pub mod mount;
pub mod published;
pub mod spec;
pub mod stats;
pub mod thrusters;

pub use actuator::{ActuatorCommand, ActuatorError};
pub use allocation::{
    AllocError, AllocStatus, Allocation, Allocator, BindingLimits, BoxedAllocator, CloneAllocator,
    relative_residual,
};
pub use command_check::{CommandLimitCounts, LIMIT_SLACK, count_beyond};
pub use constrained::{Constrained, TiltReach, within_limits};
pub use corrected::PaperCorrected;
pub use exact::Exact;
pub use fixed_vec::{FixedVec, MAX_COMPONENTS, MAX_THRUSTERS, PerComponent, PerThruster};
pub use general::{Actuation, GeneralLayout, GeneralLayoutError, RANK_TOL};
pub use general_actuator::{
    GeneralActuatorState, GeneralActuators, GeneralCommand, GeneralTiltDirections,
};
pub use general_alloc::{
    BoxedGeneralAllocator, CloneGeneralAllocator, GeneralAllocation, GeneralAllocator,
    ThreeThruster, WeightedPinv,
};
pub use general_constrained::{GeneralConstrained, general_within_limits};
pub use general_thrusters::{GeneralDemand, GeneralThrusters};
pub use layout::{LayoutError, THRUSTER_NAMES, ThrusterLayout, ThrusterSpec, TiltAxis};
pub use matrix::{ConfigMatrix, ThrustComponents};
pub use mount::{Mount, ThrustLimits, ThrusterDef};
pub use published::{AsPublished, PaperSymbols};
pub use stats::{ResidualStats, residual_stats};
pub use thrusters::{ActuatorModel, Demand, NanPolicy, ThrusterError};
