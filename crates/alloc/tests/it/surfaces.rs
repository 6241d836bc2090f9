//! Fins and propellers: the fin's lift and drag by hand and as invariants
//! (zero at rest, lift odd and drag even in the angle, lift linear in it),
//! the open-water law by hand, the stage's first-order response and
//! limits, and the refusals of bad `[control_surfaces]` input.

use hmauv_alloc::{Fin, SurfaceCommand, SurfaceStage, Surfaces, fin_force, open_water};
use hmauv_model::PerThruster;
use nalgebra::Vector6;
use proptest::prelude::*;

/// The REMUS 100's layout as a vehicle file gives it (its numbers).
const REMUS: &str = r#"
water_density_kg_m3 = 1026.0
controls = ["surge", "pitch", "yaw"]

[[fin]]
name = "rudder"
position_m = [-0.8, 0.0, 0.0]
lift_direction = [0.0, -1.0, 0.0]
area_m2 = 0.0133
lift_slope_per_rad = 0.5
drag_coefficient_per_rad2 = 0.5
angle_max_rad = 0.2617993877991494
time_constant_s = 0.1

[[fin]]
name = "stern_planes"
position_m = [-0.8, 0.0, 0.0]
lift_direction = [0.0, 0.0, -1.0]
area_m2 = 0.0133
lift_slope_per_rad = 0.7
drag_coefficient_per_rad2 = 0.7
angle_max_rad = 0.2617993877991494
rate_max_rad_s = 1.0
time_constant_s = 0.1

[[propeller]]
name = "propeller"
position_m = [-0.8, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
diameter_m = 0.14
kt_at_zero_advance = 0.4566
kt_at_max_advance = 0.1798
kq_at_zero_advance = 0.07
kq_at_max_advance = 0.0312
max_advance_ratio = 0.6632
thrust_deduction = 0.1
wake_fraction = 0.056
torque_scale = 0.1
rpm_max = 1525.0
time_constant_s = 1.0
advance_speed = "over_ground"
"#;

fn layout(text: &str) -> Result<Surfaces, String> {
    let table: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
    Surfaces::from_table(&table, "v.toml").map_err(|e| e.to_string())
}

fn remus() -> Surfaces {
    layout(REMUS).expect("the REMUS layout")
}

fn rudder() -> Fin {
    remus().fins()[0].clone()
}

/// The rudder at 2 m/s ahead and 0.1 rad, by hand (Fossen 2021 §8.4.2,
/// PythonVehicleSimulator remus100.py): Y = −½ρU²A C_L δ, X = −½ρU²A C_D δ²,
/// N = x_r Y (the fin at x_r = −0.8 m). Tolerance: a few ulp of the
/// products (1e-12 relative).
#[test]
fn val_rudder_force_by_hand() {
    let nu = Vector6::new(2.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let f = fin_force(&rudder(), 0.1, 1026.0, &nu);
    let q = 0.5 * 1026.0 * 4.0 * 0.0133;
    let (y, x) = (-q * 0.5 * 0.1, -q * 0.5 * 0.01);
    for (got, want) in [(f[0], x), (f[1], y), (f[5], -0.8 * y)] {
        approx::assert_relative_eq!(got, want, max_relative = 1e-12);
    }
    assert_eq!((f[2], f[3], f[4]), (0.0, 0.0, 0.0));
}

/// The open-water law by hand at 1525 rpm and 2.5 m/s (the REMUS 100's
/// cruise): J-term = 0.944 U / D · n / J_max with n = 1525/60 rev/s,
/// T = ρD⁴(K_T0 n² + (K_T,max − K_T0) J-term), Q with D⁵ and K_Q; and the
/// reverse branch, K_T0 n|n| alone. Tolerance 1e-12 relative (rounding).
#[test]
fn val_open_water_law_by_hand() {
    let s = remus();
    let p = &s.propellers()[0];
    let n: f64 = 1525.0 / 60.0;
    let j = (1.0 - 0.056) * 2.5 / 0.14 * n / 0.6632;
    let t = 1026.0 * 0.14f64.powi(4) * (0.4566 * n * n + (0.1798 - 0.4566) * j);
    let q = 1026.0 * 0.14f64.powi(5) * (0.07 * n * n + (0.0312 - 0.07) * j);
    let (tt, qq) = open_water(p, 1525.0, 2.5, 1026.0);
    approx::assert_relative_eq!(tt, t, max_relative = 1e-12);
    approx::assert_relative_eq!(qq, q, max_relative = 1e-12);
    let (tr, _) = open_water(p, -600.0, 2.5, 1026.0);
    let nr: f64 = -10.0;
    approx::assert_relative_eq!(
        tr,
        1026.0 * 0.14f64.powi(4) * 0.4566 * nr * nr.abs(),
        max_relative = 1e-12
    );
}

fn fin_strategy() -> impl Strategy<Value = (Fin, f64, [f64; 6])> {
    (
        0.001..1.0f64,
        0.01..5.0f64,
        0.0..5.0f64,
        -3.0..3.0f64,
        -0.5..0.5f64,
        0.0..std::f64::consts::TAU,
        prop::array::uniform6(-3.0..3.0f64),
    )
        .prop_map(|(area, cl, cd, x, angle, roll, nu)| {
            let mut f = rudder();
            f.area_m2 = area;
            f.lift_slope_per_rad = cl;
            f.drag_coefficient_per_rad2 = cd;
            f.position_m = [x, 0.1 * x, -0.05 * x];
            f.lift_direction = [0.0, roll.cos(), roll.sin()];
            (f, angle, nu)
        })
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// At rest (ν_r = 0) a fin makes no force at any angle, exactly (would
    /// catch a force that does not scale with the dynamic pressure).
    #[test]
    fn prop_fin_force_vanishes_at_rest((fin, angle, _) in fin_strategy()) {
        let f = fin_force(&fin, angle, 1026.0, &Vector6::zeros());
        prop_assert!(f.iter().all(|x| *x == 0.0), "{f:?}");
    }

    /// Symmetric in the angle: ±δ give opposite lift and equal drag, so
    /// F(δ) + F(−δ) is twice the drag and F(δ) − F(−δ) twice the lift
    /// (would catch a drag odd in δ or a lift even in it). Tolerance: the
    /// sums' rounding, 1e-12 of the force's size.
    #[test]
    fn prop_fin_force_symmetric_in_angle((fin, angle, nu) in fin_strategy()) {
        let nu = Vector6::from(nu);
        let a = fin_force(&fin, angle, 1026.0, &nu);
        let b = fin_force(&fin, -angle, 1026.0, &nu);
        let size = a.norm().max(b.norm()).max(f64::MIN_POSITIVE);
        let drag = 0.5 * (a + b);
        // The drag is along −x only (no lift left in the even part).
        let l = nalgebra::Vector3::from(fin.lift_direction);
        let even_lift = drag.fixed_rows::<3>(0).dot(&l);
        prop_assert!(even_lift.abs() <= 1e-12 * size, "{a:?} {b:?}");
        prop_assert!(drag[0] <= 1e-12 * size, "drag pushes forward: {drag:?}");
        let lift = 0.5 * (a - b);
        prop_assert!(lift[0].abs() <= 1e-12 * size, "{lift:?}");
    }

    /// Linear at small angles: the lift at δ and 2δ differs by a factor 2
    /// (the lift law is C_Lδ δ) and the drag by 4 (would catch a saturation
    /// or an angle-of-attack law that is not linear at small angles).
    /// Tolerance 1e-12 relative (rounding).
    #[test]
    fn prop_fin_lift_linear_in_angle((fin, angle, nu) in fin_strategy()) {
        let nu = Vector6::from(nu);
        let small = 0.01 * angle;
        let lift = |d: f64| {
            let f = fin_force(&fin, d, 1026.0, &nu);
            let l = nalgebra::Vector3::from(fin.lift_direction);
            (f.fixed_rows::<3>(0).dot(&l), -f[0])
        };
        let (l1, d1) = lift(small);
        let (l2, d2) = lift(2.0 * small);
        prop_assert!((l2 - 2.0 * l1).abs() <= 1e-12 * l2.abs().max(f64::MIN_POSITIVE));
        prop_assert!((d2 - 4.0 * d1).abs() <= 1e-12 * d2.abs().max(f64::MIN_POSITIVE));
    }
}

/// The stage's first-order response: after one time constant from rest the
/// rudder is at (1 − e⁻¹) of its command (exact steps compose, so ten
/// steps of T/10 give the same to rounding); a command beyond the limit is
/// clipped and counted; the stern planes' rate limit (1 rad/s) holds.
#[test]
fn val_stage_first_order_response_and_limits() {
    let s = remus();
    let mut st = SurfaceStage::new(s.clone());
    let cmd = SurfaceCommand {
        angle_rad: PerThruster::from_slice(&[0.1, 0.2]).unwrap(),
        rpm: PerThruster::from_slice(&[3000.0]).unwrap(),
    };
    st.command(&cmd).unwrap();
    assert_eq!(st.commands_beyond_limits(), 1, "3000 rpm is beyond 1525");
    for _ in 0..10 {
        st.advance(0.01);
    }
    let a = st.state().angle_rad[0];
    approx::assert_relative_eq!(a, 0.1 * (1.0 - (-1.0f64).exp()), max_relative = 1e-12);
    // The stern planes: 1 rad/s for 0.1 s moves them at most 0.1 rad, below
    // the lag's 0.2 (1 − e⁻¹) = 0.126.
    approx::assert_relative_eq!(st.state().angle_rad[1], 0.1, max_relative = 1e-12);
    // The propeller toward the clipped 1525 rpm: T = 1 s, after 0.1 s.
    approx::assert_relative_eq!(
        st.state().rpm[0],
        1525.0 * (1.0 - (-0.1f64).exp()),
        max_relative = 1e-12
    );
    let bad = SurfaceCommand {
        angle_rad: PerThruster::from_slice(&[0.1]).unwrap(),
        rpm: PerThruster::from_slice(&[0.0]).unwrap(),
    };
    assert!(
        st.command(&bad)
            .unwrap_err()
            .to_string()
            .contains("2 fin angle")
    );
    let nan = SurfaceCommand {
        angle_rad: PerThruster::from_slice(&[f64::NAN, 0.0]).unwrap(),
        rpm: PerThruster::from_slice(&[0.0]).unwrap(),
    };
    let e = st.command(&nan).unwrap_err().to_string();
    assert!(e.contains("rudder") && e.contains("angle_rad"), "{e}");
}

/// Each bad value is refused naming the file and the key (one line).
#[test]
fn val_bad_surfaces_name_the_file_and_key() {
    let cases = [
        (
            "area_m2 = 0.0133\nlift_slope_per_rad = 0.5",
            "area_m2 = 0.0\nlift_slope_per_rad = 0.5",
            "fin[0].area_m2",
        ),
        (
            "lift_slope_per_rad = 0.5",
            "lift_slope_per_rad = -0.5",
            "fin[0].lift_slope_per_rad",
        ),
        (
            "kt_at_zero_advance = 0.4566",
            "kt_at_zero_advance = -0.4566",
            "propeller[0].kt_at_zero_advance",
        ),
        (
            "kq_at_max_advance = 0.0312",
            "kq_at_max_advance = -1.0",
            "propeller[0].kq_at_max_advance",
        ),
        ("rpm_max = 1525.0", "rpm_max = 0.0", "propeller[0].rpm_max"),
        (
            "lift_direction = [0.0, -1.0, 0.0]",
            "lift_direction = [1.0, -1.0, 0.0]",
            "fin[0].lift_direction",
        ),
        (
            "lift_direction = [0.0, -1.0, 0.0]",
            "lift_direction = [0.0, 0.0, 0.0]",
            "fin[0].lift_direction",
        ),
        (
            "name = \"stern_planes\"",
            "name = \"rudder\"",
            "control_surfaces.fin",
        ),
        (
            "controls = [\"surge\", \"pitch\", \"yaw\"]",
            "controls = [\"surge\", \"surge\"]",
            "control_surfaces.controls",
        ),
        (
            "controls = [\"surge\", \"pitch\", \"yaw\"]",
            "controls = [\"pitchh\"]",
            "control_surfaces",
        ),
        (
            "time_constant_s = 1.0",
            "time_constant_s = 1.0\nbogus = 1",
            "propeller[0]",
        ),
        (
            "angle_max_rad = 0.2617993877991494\ntime_constant_s = 0.1\n\n[[fin]]",
            "angle_max_rad = 2.0\ntime_constant_s = 0.1\n\n[[fin]]",
            "fin[0].angle_max_rad",
        ),
    ];
    for (from, to, key) in cases {
        assert!(REMUS.contains(from), "{from}");
        let text = REMUS.replacen(from, to, 1);
        let e = layout(&text).expect_err(to);
        assert!(
            e.starts_with("v.toml") && e.contains(key) && !e.contains('\n'),
            "{to}: {e}"
        );
    }
}
