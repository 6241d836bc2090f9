//! Shared helpers for the integration tests.
#![allow(dead_code)]

use hmauv_alloc::{
    ActuatorModel, AsPublished, BoxedAllocator, BoxedGeneralAllocator, Constrained, Exact,
    GeneralCommand, GeneralLayout, GeneralThrusters, NanPolicy, PaperCorrected, PerThruster,
    ThreeThruster, ThrusterLayout, ThrusterSpec,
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

/// The BlueROV2 Heavy's eight thrusters (`vehicles/bluerov2_heavy.toml`).
pub fn bluerov2() -> GeneralLayout {
    let path = hmauv_testkit::paths::vehicle("bluerov2_heavy.toml");
    let params = hmauv_model::VehicleParams::load(&path).expect("the BlueROV2 file loads");
    GeneralLayout::from_vehicle(&params, "bluerov2_heavy.toml").expect("its thrusters load")
}

/// Commands to a general layout from per-thruster slices.
pub fn command(thrust: &[f64], tilt: &[f64]) -> GeneralCommand {
    GeneralCommand {
        thrust_n: PerThruster::from_slice(thrust).unwrap(),
        tilt_rad: PerThruster::from_slice(tilt).unwrap(),
    }
}

/// The general stage on the HM-AUV's three thrusters behind any general
/// allocator.
pub fn general_stage(
    allocator: BoxedGeneralAllocator,
    model: ActuatorModel,
    nan: NanPolicy,
) -> GeneralThrusters {
    GeneralThrusters::new(allocator, three(), model, nan).expect("three thrusters both sides")
}

/// The general stage on the HM-AUV's three thrusters with a three-thruster
/// allocator behind `ThreeThruster`, as the scenarios build it for a
/// three-thruster file.
pub fn three_thruster_stage(
    allocator: BoxedAllocator,
    model: ActuatorModel,
    nan: NanPolicy,
) -> GeneralThrusters {
    general_stage(Box::new(ThreeThruster::new(allocator)), model, nan)
}

/// [`three_thruster_stage`] with `exact` (B⁻¹τ).
pub fn exact_stage(model: ActuatorModel, nan: NanPolicy) -> GeneralThrusters {
    three_thruster_stage(exact(), model, nan)
}

/// `exact` (B⁻¹τ) on the HM-AUV's layout.
pub fn exact() -> BoxedAllocator {
    Box::new(Exact::new(ThrusterLayout::hm_auv()))
}

/// The paper's Eq. 17-20 as published on the HM-AUV's layout.
pub fn as_published() -> BoxedAllocator {
    Box::new(AsPublished::new(ThrusterLayout::hm_auv()).unwrap())
}

/// The paper's Eq. 17-20 corrected, on the HM-AUV's layout.
pub fn paper_corrected() -> BoxedAllocator {
    Box::new(PaperCorrected::new(ThrusterLayout::hm_auv()).unwrap())
}

/// The constrained allocator on the HM-AUV's layout for a 10 ms control
/// period (W = I).
pub fn constrained() -> BoxedAllocator {
    Box::new(Constrained::new(ThrusterLayout::hm_auv(), 0.01).unwrap())
}

/// The demand of period k of the stage sequences: a deterministic spread
/// large enough to saturate the thrusters and to make Eq. 19's radicand
/// negative now and then (so the as-published formulas give NaN).
pub fn demand(k: usize) -> BodyWrench {
    let s = k as f64 * 0.37;
    BodyWrench(Vector6::new(
        60.0 * s.sin(),
        30.0 * (1.3 * s).cos(),
        50.0 * (0.7 * s).sin(),
        4.0 * (2.1 * s).sin(),
        6.0 * (0.9 * s).cos(),
        5.0 * (1.7 * s).sin(),
    ))
}
