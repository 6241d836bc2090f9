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
//! * `dof`: the six degrees of freedom by name ([`Dof`]) and [`PerDof`].
//! * `frames`: NED/body frames, frame-tagged vectors, R(Θ), T(Θ), J(η).
//!   **The paper swaps the J₁/J₂ labels**; see the table there.
//! * `jacobian`: J(η) = diag(R(Θ), T(Θ)) and its uses.
//! * `attitude`: unit quaternions, q̇ = ½ q ⊗ (0, ω).
//! * `input`: reading and parsing input files (TOML) and range-checking
//!   named fields; errors name the file and the field. Generic: every
//!   crate's input files go through it.
//! * `params`: vehicle TOML files and their validation.
//! * `hydro`: Lamb's k-factors, Eq. 11 drag, the spheroid default vehicle.
//! * `mass`, `coriolis`, `damping`, `restoring`: the terms of Eq. 7.
//! * `hull`: a streamlined hull's lift, cross-flow drag and speed-dependent
//!   damping (`[hull]`, the REMUS 100's terms; Fossen 2021 §6.7, §8.4.2).
//! * `structured`: 6×6 products specialised to diagonal matrices.
//! * `vehicle`: a validated vehicle with M⁻¹ precomputed; ν̇.
//! * `dynamics`: the Euler-angle and quaternion ODE systems.
//! * `integrate`: Euler, RK4, Dormand–Prince 5(4).
//! * `per_thruster`: one value per thruster (or force component) without
//!   heap allocation, for the allocators and controllers of any layout.
//!
//! This crate knows nothing of thruster geometry, control, scenarios or plotting.

mod attitude;
mod coriolis;
mod damping;
mod dof;
mod dynamics;
mod frames;
mod hull;
mod hydro;
mod input;
mod integrate;
mod jacobian;
mod mass;
mod params;
mod per_thruster;
mod restoring;
mod sig;
mod structured;
mod vehicle;

pub use attitude::AttitudeQuat;
pub use coriolis::{
    c_a_as_published_eq10, c_rb_as_published_eq10, coriolis_matrix, coriolis_times,
};
pub use damping::DampingCoefficients;
pub use dof::{Dof, PerDof};
pub use dynamics::{
    DynamicsError, EulerDynamics, EulerState, EulerStateVector, QuatDynamics, QuatState,
    QuatStateVector,
};
pub use frames::{
    Body, BodyVelocity, BodyWrench, EulerSingularity, EulerTrig, EulerZyx, Ned,
    NedGeneralizedForce, NedPose, NedPoseAccel, NedPoseRate, PITCH_SINGULARITY_MARGIN_RAD,
    Rotation, SERIES_MAX_RAD, SHIFT_MAX_RAD, Vec3, body_rate_from_euler_rate,
    euler_rate_from_body_rate, matvec6, rotation_from_trig, rotation_ned_from_body, sin_cos_series,
    skew, t_from_trig, t_inv_from_trig, wrap_angle,
};
pub use hull::{
    AddedMassCoriolis, BodyLift, CrossFlow, HullSpec, MAX_CROSS_FLOW_STRIPS, body_lift_drag,
    cross_flow_drag,
};
pub use hydro::{
    LambFactors, SpheroidSpec, from_spheroid, lamb_factors, quadratic_drag_coefficient,
};
pub use input::{
    Field, Files, InputError, MAX_INPUT_BYTES, MAX_INPUT_BYTES_VAR, Num, max_input_bytes, num,
    parse_toml, parse_value, read_bytes, read_text, read_toml,
};
pub use integrate::{
    AdaptiveError, DormandPrince45, FixedStep, OdeSystem, rk4_step_classical, step_time,
};
pub use jacobian::Jacobian;
pub use mass::{m_a, m_rb};
pub use params::{
    AddedMass, Damping, Hydrostatics, Inertia, ParamError, RigidBody, VehicleInfo, VehicleParams,
};
pub use per_thruster::{FixedVec, MAX_COMPONENTS, MAX_THRUSTERS, PerComponent, PerThruster};
pub use restoring::Hydrostatic;
pub use sig::{Sig, sig6};
pub use structured::Matrix6Product;
pub use vehicle::{CoriolisModel, CurrentSample, Evaluation, Vehicle, current_in_body};
