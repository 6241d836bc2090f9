//! Shared helpers of the alloc tests.

use hmauv_alloc::{
    ActuatorModel, AsPublished, BoxedAllocator, Command, Constrained, Exact, Layout, NanPolicy,
    PaperCorrected, ThrustLimits, Thruster, ThrusterStage, TiltingSpec,
};
use hmauv_model::{BodyWrench, PerThruster};
use nalgebra::Vector6;

/// The tilting thrusters of the default HM-AUV ([`Layout::hm_auv`]) as
/// specs: right, left, tail.
pub fn hm_auv_specs() -> [(&'static str, TiltingSpec); 3] {
    let limits = ThrustLimits {
        thrust_max_n: 40.0,
        thrust_min_n: -40.0,
        thrust_time_constant_s: 0.1,
    };
    let spec = |position_m, tilt_axis, zero_direction| TiltingSpec {
        position_m,
        tilt_axis,
        zero_direction,
        tilt_range_rad: None,
        tilt_rate_max_rad_s: core::f64::consts::TAU,
        limits,
    };
    let side = ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]);
    [
        ("right", spec([0.10, 0.15, 0.0], side.0, side.1)),
        ("left", spec([0.10, -0.15, 0.0], side.0, side.1)),
        (
            "tail",
            spec([-0.45, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ),
    ]
}

/// The default layout with every thruster changed by `f`.
pub fn modified(f: impl Fn(usize, &mut TiltingSpec)) -> Layout {
    let thrusters = hm_auv_specs()
        .into_iter()
        .enumerate()
        .map(|(i, (name, mut s))| {
            f(i, &mut s);
            Thruster::tilting(name, &s, "<test>", &format!("thrusters.{name}")).unwrap()
        })
        .collect();
    Layout::new(thrusters, "<test>").unwrap()
}

/// τ from six numbers.
pub fn wrench(v: [f64; 6]) -> BodyWrench {
    BodyWrench(Vector6::from_column_slice(&v))
}

/// The BlueROV2 Heavy's eight thrusters (`vehicles/bluerov2_heavy.toml`).
pub fn bluerov2() -> Layout {
    let path = hmauv_testkit::paths::vehicle("bluerov2_heavy.toml");
    let params = hmauv_model::VehicleParams::load(&path).expect("the BlueROV2 file loads");
    Layout::from_vehicle(&params, "bluerov2_heavy.toml").expect("its thrusters load")
}

/// Commands from per-thruster slices.
pub fn command(thrust: &[f64], tilt: &[f64]) -> Command {
    Command {
        thrust_n: PerThruster::from_slice(thrust).unwrap(),
        tilt_rad: PerThruster::from_slice(tilt).unwrap(),
    }
}

/// The stage on the HM-AUV's three thrusters behind `allocator`.
pub fn stage(allocator: BoxedAllocator, model: ActuatorModel, nan: NanPolicy) -> ThrusterStage {
    ThrusterStage::new(allocator, Layout::hm_auv(), model, nan).expect("three thrusters both sides")
}

/// [`stage`] with `exact` (B⁻¹τ).
pub fn exact_stage(model: ActuatorModel, nan: NanPolicy) -> ThrusterStage {
    stage(exact(), model, nan)
}

/// `exact` (B⁻¹τ) on the HM-AUV's layout.
pub fn exact() -> BoxedAllocator {
    Box::new(Exact::new(Layout::hm_auv()).unwrap())
}

/// The paper's Eq. 17-20 as published on the HM-AUV's layout.
pub fn as_published() -> BoxedAllocator {
    Box::new(AsPublished::new(&Layout::hm_auv()).unwrap())
}

/// The paper's Eq. 17-20 corrected, on the HM-AUV's layout.
pub fn paper_corrected() -> BoxedAllocator {
    Box::new(PaperCorrected::new(&Layout::hm_auv()).unwrap())
}

/// The constrained allocator on the HM-AUV's layout for a 10 ms control
/// period (W = I).
pub fn constrained() -> BoxedAllocator {
    Box::new(Constrained::new(Layout::hm_auv(), 0.01).unwrap())
}

/// The tilts of the HM-AUV's three thrusters, for `allocate`.
pub const ZERO_TILTS: [f64; 3] = [0.0; 3];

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

/// The three named tables of the first vehicle files, as they were in
/// `vehicles/hm_auv.toml`.
pub const NAMED_TABLES: &str = r#"
[thrusters.right]
position_m = [0.1, 0.15, 0.0]
tilt_axis = "y"
thrust_max_n = 40.0
thrust_min_n = -40.0
tilt_rate_max_rad_s = 6.283185307179586
thrust_time_constant_s = 0.1

[thrusters.left]
position_m = [0.1, -0.15, 0.0]
tilt_axis = "y"
thrust_max_n = 40.0
thrust_min_n = -40.0
tilt_rate_max_rad_s = 6.283185307179586
thrust_time_constant_s = 0.1

[thrusters.tail]
position_m = [-0.45, 0.0, 0.0]
tilt_axis = "x"
thrust_max_n = 40.0
thrust_min_n = -40.0
tilt_rate_max_rad_s = 6.283185307179586
thrust_time_constant_s = 0.1
"#;
