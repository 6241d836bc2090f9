//! The `[thrusters]` table: the shipped file, and every error path.

use std::path::Path;

use approx::assert_relative_eq;
use hmauv_alloc::{LayoutError, ThrusterLayout};
use hmauv_model::VehicleParams;
use hmauv_model::input::InputError;

const GOOD: &str = r#"
[thrusters.right]
position_m = [0.10, 0.15, 0.0]
tilt_axis = "y"
thrust_max_n = 40.0
thrust_min_n = -40.0
tilt_rate_max_rad_s = 6.283185307179586
thrust_time_constant_s = 0.1

[thrusters.left]
position_m = [0.10, -0.15, 0.0]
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

fn load(text: &str) -> Result<ThrusterLayout, LayoutError> {
    ThrusterLayout::from_toml_str(text, "t.toml")
}

fn invalid_field(e: LayoutError) -> String {
    match e {
        LayoutError::Input(InputError::Invalid { field, file, .. }) => {
            assert_eq!(file, "t.toml");
            field
        }
        other => panic!("unexpected error {other:?}"),
    }
}

#[test]
fn val_shipped_vehicle_file_is_the_default() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/hm_auv.toml");
    let params = VehicleParams::load(&path).unwrap();
    let l = ThrusterLayout::from_vehicle(&params, "hm_auv.toml").unwrap();
    // Whole-struct equality: the parsed decimal literals must give the very
    // same f64 values as the in-code default (both parse the same literals).
    assert_eq!(l, ThrusterLayout::hm_auv());
    assert_eq!(load(GOOD).unwrap(), ThrusterLayout::hm_auv());
    // And the table round-trips.
    let back = ThrusterLayout::from_table(&l.to_table(), "rt").unwrap();
    assert_eq!(back, l);
}

#[test]
fn val_negative_forward_limit_names_field() {
    let t = GOOD.replacen("thrust_max_n = 40.0", "thrust_max_n = -40.0", 1);
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("-40"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.right.thrust_max_n");
}

#[test]
fn val_positive_reverse_limit_refused() {
    let t = GOOD.replace(
        "thrust_min_n = -40.0\ntilt_rate_max_rad_s = 6.283185307179586\nthrust_time_constant_s = 0.1\n\n[thrusters.tail]",
        "thrust_min_n = 5.0\ntilt_rate_max_rad_s = 6.283185307179586\nthrust_time_constant_s = 0.1\n\n[thrusters.tail]",
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.left.thrust_min_n"
    );
}

#[test]
fn val_nan_refused() {
    let t = GOOD.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = nan",
        1,
    );
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("NaN"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.right.thrust_time_constant_s");
    let t = GOOD.replacen(
        "position_m = [-0.45, 0.0, 0.0]",
        "position_m = [-0.45, nan, 0.0]",
        1,
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.tail.position_m[1]"
    );
    let t = GOOD.replacen(
        "tilt_rate_max_rad_s = 6.283185307179586",
        "tilt_rate_max_rad_s = nan",
        1,
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.right.tilt_rate_max_rad_s"
    );
}

#[test]
fn val_unknown_field_and_thruster_named() {
    let t = GOOD.replacen(
        "tilt_axis = \"x\"",
        "tilt_axis = \"x\"\nthrust_mx_n = 3.0",
        1,
    );
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("thrust_mx_n"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.tail.thrust_mx_n");
    let t = format!("{GOOD}\n[thrusters.middle]\nposition_m = [0.0, 0.0, 0.0]\n");
    assert_eq!(invalid_field(load(&t).unwrap_err()), "thrusters.middle");
}

#[test]
fn val_missing_and_mistyped() {
    let t = GOOD.replacen(
        "thrust_time_constant_s = 0.1\n\n[thrusters.left]",
        "\n[thrusters.left]",
        1,
    );
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("thrust_time_constant_s"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.right");
    let t = GOOD.replacen("tilt_axis = \"y\"", "tilt_axis = \"w\"", 1);
    assert_eq!(invalid_field(load(&t).unwrap_err()), "thrusters.right");
    assert!(matches!(
        load("[vehicle]\nname = \"x\"\n"),
        Err(LayoutError::Missing { .. })
    ));
}

#[test]
fn val_tilt_range_checked() {
    let t = GOOD.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = 0.1\ntilt_range_rad = [1.0, -1.0]",
        1,
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.right.tilt_range_rad"
    );
    let t = GOOD.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = 0.1\ntilt_range_rad = [-4.0, 4.0]",
        1,
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.right.tilt_range_rad"
    );
    let t = GOOD.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = 0.1\ntilt_range_rad = [-2.0, 2.0]",
        1,
    );
    let l = load(&t).unwrap();
    let [lo, hi] = l.thrusters()[0].tilt_range_rad.unwrap();
    assert_relative_eq!(lo, -2.0);
    assert_relative_eq!(hi, 2.0);
}
