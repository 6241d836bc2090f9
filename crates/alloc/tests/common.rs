//! Shared helpers for the integration tests.
#![allow(dead_code)]

use hmauv_alloc::{
    ActuatorModel, BoxedAllocator, Exact, GeneralCommand, GeneralLayout, GeneralThrusters,
    NanPolicy, PerThruster, ThreeThruster, ThrusterLayout, ThrusterSpec,
};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

/// The default layout with every thruster changed by `f`.
pub fn modified(f: impl Fn(usize, &mut ThrusterSpec)) -> ThrusterLayout {
    let mut t = *ThrusterLayout::hm_auv().thrusters();
    for (i, s) in t.iter_mut().enumerate() {
        f(i, s);
    }
    ThrusterLayout::new(t, "<test>").unwrap()
}

/// τ from six numbers.
pub fn wrench(v: [f64; 6]) -> BodyWrench {
    BodyWrench(Vector6::from_column_slice(&v))
}

/// The HM-AUV's three thrusters as a general layout.
pub fn three() -> GeneralLayout {
    GeneralLayout::from_legacy(&ThrusterLayout::hm_auv())
}

/// Commands to a general layout from per-thruster slices.
pub fn command(thrust: &[f64], tilt: &[f64]) -> GeneralCommand {
    GeneralCommand {
        thrust_n: PerThruster::from_slice(thrust).unwrap(),
        tilt_rad: PerThruster::from_slice(tilt).unwrap(),
    }
}

/// The general stage on the HM-AUV's three thrusters with a three-thruster
/// allocator behind `ThreeThruster`, as the scenarios build it for a
/// three-thruster file.
pub fn three_thruster_stage(
    allocator: BoxedAllocator,
    model: ActuatorModel,
    nan: NanPolicy,
) -> GeneralThrusters {
    GeneralThrusters::new(Box::new(ThreeThruster::new(allocator)), three(), model, nan)
        .expect("three thrusters both sides")
}

/// [`three_thruster_stage`] with `exact` (B⁻¹τ).
pub fn exact_stage(model: ActuatorModel, nan: NanPolicy) -> GeneralThrusters {
    three_thruster_stage(Box::new(Exact::new(ThrusterLayout::hm_auv())), model, nan)
}
