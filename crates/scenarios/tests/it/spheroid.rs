//! `hmauv vehicle spheroid`: the committed default vehicle is the command's
//! output byte for byte, every value of it is bit-identical to the file as
//! it was typed before the generator existed, and another hull scales as
//! the formulas say.

use std::path::PathBuf;
use std::process::Command;

use hmauv_model::{Vehicle, VehicleParams};
use hmauv_testkit::paths::workspace_root as root;

/// The description of the default vehicle (its `[vehicle]` table).
const DEFAULT_DESCRIPTION: &str = "HM-AUV default: 1.0 m x 0.2 m prolate spheroid, neutrally buoyant in sea water; geometry-derived (Table 2 of the paper is empty)";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmauv-spheroid-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn spheroid(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(["vehicle", "spheroid"])
        .args(args)
        .current_dir(root())
        .output()
        .unwrap()
}

fn default_file(out: &PathBuf) -> String {
    let o = spheroid(&[
        "--length-m",
        "1.0",
        "--diameter-m",
        "0.2",
        "--name",
        "hm_auv",
        "--description",
        DEFAULT_DESCRIPTION,
        "--schema",
        "../docs/schema/vehicle.schema.json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out).unwrap()
}

/// `vehicles/hm_auv.toml` is exactly what the command writes (the command
/// line is in its header).
#[test]
fn regress_default_vehicle_is_the_generators_output() {
    let text = default_file(&tmp("hm_auv.toml"));
    let committed = std::fs::read_to_string(root().join("vehicles/hm_auv.toml")).unwrap();
    assert!(
        text == committed,
        "vehicles/hm_auv.toml differs from the generator's output"
    );
}

/// Every value, recursively, floats compared by their bits.
fn same_values(a: &toml::Value, b: &toml::Value, path: &str) {
    use toml::Value as V;
    match (a, b) {
        (V::Float(x), V::Float(y)) => assert_eq!(x.to_bits(), y.to_bits(), "{path}: {x} vs {y}"),
        (V::Table(x), V::Table(y)) => {
            let (kx, ky): (Vec<_>, Vec<_>) = (x.keys().collect(), y.keys().collect());
            assert_eq!(kx, ky, "{path}: keys");
            for (k, v) in x {
                same_values(v, &y[k], &format!("{path}.{k}"));
            }
        }
        (V::Array(x), V::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{path}: length");
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                same_values(p, q, &format!("{path}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{path}"),
    }
}

/// The generated default holds the numbers of the file as it was before
/// (kept in tests/fixtures/hm_auv_before_generator.toml), bit for bit,
/// thrusters included: every result of the workspace depends on them.
#[test]
fn val_generated_default_has_the_earlier_values() {
    let before: toml::Value = toml::from_str(
        &std::fs::read_to_string(
            root().join("crates/scenarios/tests/fixtures/hm_auv_before_generator.toml"),
        )
        .unwrap(),
    )
    .unwrap();
    let now_text = default_file(&tmp("hm_auv_values.toml"));
    let mut now: toml::Value = toml::from_str(&now_text).unwrap();
    // The thrusters were the named tables then and are the list now: the
    // same thrusters (their values, and B, bit for bit).
    let layout = |v: &toml::Value| {
        hmauv_alloc::Layout::from_table(v["thrusters"].as_table().unwrap(), "t").unwrap()
    };
    let (a, b) = (layout(&before), layout(&now));
    assert_eq!(a.thrusters(), b.thrusters());
    let bits = |l: &hmauv_alloc::Layout| l.b().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a), bits(&b));
    let mut before = before;
    for v in [&mut before, &mut now] {
        v.as_table_mut().unwrap().remove("thrusters");
    }
    same_values(&before, &now, "");
}

/// A 2.0 m × 0.3 m hull in fresh water against the formulas by hand:
/// m = ρ (4/3)π a b² (a = 1.0, b = 0.15), I_x = (2/5) m b², thrust
/// 40 N · s_L s_D² (ρ/1025) with s_L = 2, s_D = 1.5, side thrusters at
/// x = 0.2 m, y = ±0.225 m, tail at x = −0.9 m; the file loads as a
/// vehicle.
#[test]
fn val_scaled_hull_follows_the_formulas() {
    let out = tmp("big.toml");
    let o = spheroid(&[
        "--length-m",
        "2.0",
        "--diameter-m",
        "0.3",
        "--density-kg-m3",
        "1000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = VehicleParams::load(&out).unwrap();
    let (a, b, rho) = (1.0, 0.15, 1000.0);
    let m = rho * 4.0 / 3.0 * std::f64::consts::PI * a * b * b;
    approx::assert_relative_eq!(p.rigid_body.mass_kg, m, max_relative = 1e-14);
    approx::assert_relative_eq!(
        p.rigid_body.inertia_kg_m2.ixx,
        0.4 * m * b * b,
        max_relative = 1e-14
    );
    let t: toml::Value = toml::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let th = &t["thrusters"];
    let f = 40.0 * 2.0 * 1.5 * 1.5 * (1000.0 / 1025.0);
    let entry = |n: usize| &th["thruster"][n];
    assert_eq!(entry(0)["name"].as_str(), Some("right"));
    approx::assert_relative_eq!(
        entry(0)["thrust_max_n"].as_float().unwrap(),
        f,
        max_relative = 1e-14
    );
    let pos = |n: usize, i: usize| entry(n)["position_m"][i].as_float().unwrap();
    approx::assert_relative_eq!(pos(0, 0), 0.2, max_relative = 1e-14);
    approx::assert_relative_eq!(pos(1, 1), -0.225, max_relative = 1e-14);
    approx::assert_relative_eq!(pos(2, 0), -0.9, max_relative = 1e-14);
    Vehicle::new(p, "big.toml").unwrap();
}

/// A hull that is not a prolate spheroid, or a non-positive size, is one
/// line naming the option, and no file is written.
#[test]
fn val_bad_hull_is_a_clear_error() {
    for (args, needle) in [
        (
            ["--length-m", "0.2", "--diameter-m", "0.2"],
            "--length-m (0.2) must exceed --diameter-m (0.2)",
        ),
        (
            ["--length-m", "1.0", "--diameter-m", "-0.2"],
            "--diameter-m: must be a positive finite number",
        ),
    ] {
        let out = tmp("bad.toml");
        let o = spheroid(&[
            args[0],
            args[1],
            args[2],
            args[3],
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(!o.status.success());
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{err}");
        assert!(!out.exists());
    }
}
