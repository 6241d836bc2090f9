//! # hmauv-alloc
//!
//! Thrust allocation for any layout of fixed and tilting thrusters — the
//! HM-AUV's three tilting thrusters (paper Eq. 17–20), the BlueROV2
//! Heavy's eight fixed ones, or your own — the actuator dynamics, and the
//! closed loop's thruster stage.
//!
//! The controller asks for τ = [X Y Z K M N]ᵀ (body frame, N and N·m); an
//! [`Allocator`] returns a signed thrust and a tilt per thruster and the
//! wrench they produce, τ = B u with u the thrusters' force components.
//!
//! * **Layouts** ([`Layout`], [`Thruster`], [`Mount`]): geometry and
//!   limits from a vehicle file's `[thrusters]` (the `[[thrusters.thruster]]`
//!   list; the first files' named tables are still read and
//!   [`migrate_named_tables`] rewrites them), B, and what B can produce
//!   ([`Actuation`]: rank and unreachable directions). The paper's
//!   arrangement is a layout value ([`Layout::hm_auv`], [`PaperGeometry`]:
//!   det B in closed form).
//! * **Allocators** behind one trait: [`Exact`] (weighted minimum norm;
//!   B⁻¹τ when B is square), [`Constrained`] (an exact active-set QP within thrust,
//!   tilt-rate and tilt-range limits, equal to `exact` inside them),
//!   [`AsPublished`] (Eq. 17–20 as printed, defects and NaN included; the
//!   defect table is there) and [`PaperCorrected`] (the superposition made
//!   consistent), the last two for the paper's arrangement only.
//! * **The thruster stage** ([`ThrusterStage`]): a [`Demand`] (a wrench, or
//!   commands) in, the applied wrench out — the allocator, the
//!   [`Actuators`] (first-order thrust lag, rate-limited servo, saturation),
//!   the [`NanPolicy`], the held command, and the count of commands beyond
//!   the limits ([`count_beyond`]), and thruster and servo faults
//!   ([`Fault`], [`FaultSet`]: what a failed thruster delivers, and the
//!   layout an allocator told of it allocates on).
//! * **Control surfaces and propellers** ([`Surfaces`], [`Fin`],
//!   [`Propeller`], [`SurfaceStage`]): a torpedo AUV's fins and propeller
//!   from a vehicle file's `[control_surfaces]`, commanded directly (angles
//!   and rpm, [`SurfaceCommand`]), their lift, drag, thrust and torque from
//!   the flow; a fin's force vanishes at rest.
//! * [`residual_stats`]: ‖B u − τ‖/‖τ‖ and NaN rate over the caller's
//!   wrenches (this crate draws no random numbers).
//!
//! Per-thruster values are [`hmauv_model::PerThruster`] (no heap).

mod allocate;
mod layout;
mod stage;
mod stats;
mod surfaces;

pub use allocate::{
    AllocError, AllocStatus, Allocation, Allocator, AsPublished, BindingLimits, BoxedAllocator,
    CloneAllocator, Constrained, Exact, PaperCorrected, PaperSymbols, QpSolver, REGULARISATION,
    relative_residual,
};
pub use layout::{
    Actuation, FixedSpec, Layout, LayoutError, Mount, PaperGeometry, RANK_TOL, Servo, ThrustLimits,
    Thruster, TiltingSpec, migrate_named_tables, thrusters_schema,
};
pub use stage::{
    ActuatorError, ActuatorModel, ActuatorState, Actuators, Command, CommandLimitCounts, Demand,
    Fault, FaultError, FaultKind, FaultSet, LIMIT_SLACK, NanPolicy, ThrusterError, ThrusterStage,
    TiltDirections, count_beyond,
};
pub use stats::{ResidualStats, residual_stats};
pub use surfaces::{
    AdvanceSpeed, Direction, Fin, Propeller, SurfaceCommand, SurfaceError, SurfaceStage,
    SurfaceState, Surfaces, fin_force, open_water, surfaces_schema,
};
