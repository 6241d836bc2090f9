//! # hmauv-model
//!
//! The 6-DOF model of the HM-AUV paper (*Advancing the Control for a Highly
//! Maneuverable Autonomous Underwater Vehicle*), Eq. 1–14 and 21, written
//! against Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
//! Control*, 2nd ed. (2021):
//!
//! ```text
//! η̇ = J(η) ν                                   (Eq. 5–6)
//! M ν̇ + C(ν) ν + D(ν) ν + g(η) = τ             (Eq. 7, 14)
//! ```
//!
//! * [`dof`]: the six degrees of freedom by name ([`Dof`]) and [`PerDof`].
//! * [`frames`]: NED/body frames, frame-tagged vectors, R(Θ), T(Θ), J(η).
//!   **The paper swaps the J₁/J₂ labels**; see the table there.
//! * [`jacobian`]: J(η) = diag(R(Θ), T(Θ)) and its uses.
//! * [`attitude`]: unit quaternions, q̇ = ½ q ⊗ (0, ω).
//! * [`input`]: reading and parsing input files (TOML) and range-checking
//!   named fields; errors name the file and the field. Generic: every
//!   crate's input files go through it.
//! * [`params`]: vehicle TOML files and their validation.
//! * [`hydro`]: Lamb's k-factors, Eq. 11 drag, the spheroid default vehicle.
//! * [`mass`], [`coriolis`], [`damping`], [`restoring`]: the terms of Eq. 7.
//! * [`structured`]: 6×6 products specialised to diagonal matrices.
//! * [`vehicle`]: a validated vehicle with M⁻¹ precomputed; ν̇.
//! * [`dynamics`]: the Euler-angle and quaternion ODE systems.
//! * [`integrate`]: Euler, RK4, Dormand–Prince 5(4).
//! * [`per_thruster`]: one value per thruster (or force component) without
//!   heap allocation, for the allocators and controllers of any layout.
//!
//! This crate knows nothing of thruster geometry, control, scenarios or plotting.

pub mod attitude;
pub mod coriolis;
pub mod damping;
pub mod dof;
pub mod dynamics;
pub mod frames;
pub mod hydro;
pub mod input;
pub mod integrate;
pub mod jacobian;
pub mod mass;
pub mod params;
pub mod per_thruster;
pub mod restoring;
pub mod structured;
pub mod vehicle;

pub use attitude::AttitudeQuat;
pub use dof::{Dof, PerDof};
pub use dynamics::{EulerDynamics, EulerState, QuatDynamics, QuatState};
pub use frames::{
    Body, BodyVelocity, BodyWrench, EulerZyx, Ned, NedGeneralizedForce, NedPose, NedPoseAccel,
    NedPoseRate, Rotation, Vec3,
};
pub use input::{Field, InputError};
pub use integrate::OdeSystem;
pub use integrate::{DormandPrince45, FixedStep};
pub use jacobian::Jacobian;
pub use params::{ParamError, VehicleParams};
pub use per_thruster::{FixedVec, MAX_COMPONENTS, MAX_THRUSTERS, PerComponent, PerThruster};
pub use vehicle::{CoriolisModel, CurrentSample, Evaluation, Vehicle};
