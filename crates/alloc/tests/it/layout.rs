//! Layouts of any size: the BlueROV2 Heavy's file, B against a hand
//! construction, the three-thruster files through the general path, rank
//! and unreachable directions, and the refusals of bad entries.

#![allow(clippy::needless_range_loop)] // index loops over the 6 DOF and the thrusters read best

use crate::common;
use approx::assert_relative_eq;
use hmauv_alloc::{
    Allocator, AsPublished, Constrained, Exact, Layout, LayoutError, PaperCorrected,
};
use hmauv_model::InputError;
use hmauv_model::{BodyWrench, Vehicle, VehicleParams};
use hmauv_testkit::paths;
use nalgebra::Vector6;
use std::path::Path;

/// The eight thrusters of the file: positions and directions from
/// vehicles/bluerov2_heavy.toml's geometry comment (r_i, d̂_i), then the
/// columns [d̂; r × d̂] written out by hand.
#[test]
fn val_bluerov2_b_by_hand() {
    let g = common::bluerov2();
    assert_eq!(g.len(), 8);
    assert_eq!(g.components(), 8);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let (xh, yh, zh) = (0.156, 0.111, 0.085);
    let (xv, yv) = (0.12, 0.218);
    // Horizontal thruster at (x, y, z) along (dx, dy, 0):
    // r × d = (−z dy, z dx, x dy − y dx).
    let h = |x: f64, y: f64, dx: f64, dy: f64| [dx, dy, 0.0, -zh * dy, zh * dx, x * dy - y * dx];
    // Vertical thruster at (x, y, 0) along (0, 0, −1): r × d = (−y, x, 0).
    let v = |x: f64, y: f64| [0.0, 0.0, -1.0, -y, x, 0.0];
    let cols = [
        h(xh, yh, s, -s),
        h(xh, -yh, s, s),
        h(-xh, yh, -s, -s),
        h(-xh, -yh, -s, s),
        v(xv, yv),
        v(xv, -yv),
        v(-xv, yv),
        v(-xv, -yv),
    ];
    for (j, col) in cols.iter().enumerate() {
        for k in 0..6 {
            let got = g.b()[(k, j)];
            assert!(
                (got - col[k]).abs() <= 1e-15,
                "B[{k}, {j}] = {got}, by hand {}",
                col[k]
            );
        }
    }
    // The yaw arm of a horizontal thruster: (x + y)/√2 = 0.1888 m, as in the
    // published configuration matrices (e.g. 0.1888 in OsloMet's tau_k).
    assert!((g.b()[(5, 1)] - (xh + yh) * s).abs() < 1e-15);
    assert!((0.1888 - (xh + yh) * s).abs() < 1e-4);
    assert!(g.actuation().is_full(), "{}", g.actuation());
    assert!(g.actuation().unreachable().is_empty());
}

/// The whole file is a valid vehicle: M positive-definite, physical inertia,
/// dissipative damping.
#[test]
fn val_bluerov2_vehicle_file_is_valid() {
    let v = Vehicle::load(&paths::vehicle("bluerov2_heavy.toml")).expect("valid vehicle");
    let m = v.mass_matrix();
    // M = M_RB + M_A, diagonal: m + 6.36 etc. (hand).
    for (k, want) in [19.86, 20.62, 32.18, 0.449, 0.365, 0.592]
        .iter()
        .enumerate()
    {
        assert!(
            (m[(k, k)] - want).abs() < 1e-12,
            "M[{k},{k}] = {}",
            m[(k, k)]
        );
    }
    let p = v.params();
    assert!((p.buoyancy_n() - 1000.0 * 9.82 * 0.0134).abs() < 1e-9);
}

/// The HM-AUV's file gives the paper's arrangement: the default layout bit
/// for bit (B included), its thrusters named right, left, tail.
#[test]
fn val_hm_auv_file_is_the_paper_arrangement() {
    let params = VehicleParams::load(&paths::vehicle("hm_auv.toml")).unwrap();
    let g = Layout::from_vehicle(&params, "hm_auv.toml").unwrap();
    assert_eq!(g.thrusters(), Layout::hm_auv().thrusters());
    let (b6, want) = (g.b6().expect("m = 6"), Layout::hm_auv().b6().unwrap());
    for k in 0..6 {
        for j in 0..6 {
            assert_eq!(b6[(k, j)].to_bits(), want[(k, j)].to_bits(), "B[{k},{j}]");
        }
    }
    assert!(g.actuation().is_full());
    assert!(g.paper_geometry().is_some());
    assert_eq!(
        g.thrusters().iter().map(|t| t.name()).collect::<Vec<_>>(),
        ["right", "left", "tail"]
    );
}

/// The four horizontal thrusters alone (all at z = 0.085 m) give X, Y, N
/// and only the couplings K = −z Y, M = z X: rank 3; the directions no
/// thrust produces are Z, (0, z, 0, 1, 0, 0)/‖·‖ and (−z, 0, 0, 0, 1, 0)/‖·‖
/// (hand: wᵀ[d; r × d] = 0 for every horizontal column).
#[test]
fn val_underactuated_layout_names_what_it_cannot_produce() {
    let text = std::fs::read_to_string(paths::vehicle("bluerov2_heavy.toml")).unwrap();
    // Keep the first four [[thrusters.thruster]] entries.
    let cut: Vec<&str> = text.split("[[thrusters.thruster]]").collect();
    let four = format!(
        "{}{}",
        cut[0],
        cut[1..5]
            .iter()
            .map(|e| format!("[[thrusters.thruster]]{e}"))
            .collect::<String>()
    );
    let g = Layout::from_toml_str(&four, "four.toml").unwrap();
    let a = g.actuation();
    assert_eq!(a.rank(), 3, "{a}");
    let z = 0.085_f64;
    let n = (1.0 + z * z).sqrt();
    let expected = [
        [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, z / n, 0.0, 1.0 / n, 0.0, 0.0],
        [-z / n, 0.0, 0.0, 0.0, 1.0 / n, 0.0],
    ];
    // Each computed direction lies in the span of the expected ones
    // (orthonormal): its projection has norm 1 to rounding.
    assert_eq!(a.unreachable().len(), 3);
    for d in a.unreachable() {
        let proj: f64 = expected
            .iter()
            .map(|e| e.iter().zip(d).map(|(x, y)| x * y).sum::<f64>().powi(2))
            .sum();
        assert!(
            (proj - 1.0).abs() < 1e-12,
            "{d:?} outside the expected null space"
        );
    }
    let msg = a.to_string();
    assert!(msg.starts_with("rank B = 3 of 6; cannot produce"), "{msg}");
    assert!(msg.contains("(Z)"), "{msg}");
    let e = Exact::new(g.clone()).unwrap_err().to_string();
    assert!(
        e.starts_with("exact: under-actuated layout: rank B = 3 of 6"),
        "{e}"
    );
    let e = g.require_full_rank("four.toml").unwrap_err().to_string();
    assert!(
        e.starts_with("four.toml: thrusters: under-actuated layout: rank B = 3"),
        "{e}"
    );
    assert!(!e.contains('\n'));
    let e = Constrained::new(g.clone(), 0.01).unwrap_err().to_string();
    assert!(
        e.starts_with("constrained: under-actuated layout: rank B = 3 of 6"),
        "{e}"
    );
    // Accepted on request: a pure-Z demand (unreachable) produces nothing,
    // a pure-N demand (reachable, within the limits) is produced.
    let mut c = Constrained::least_squares(g.clone(), 0.01, [1.0; 6]).unwrap();
    let z = BodyWrench(Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0));
    assert!(c.allocate(&z, &[0.0; 4]).unwrap().produced.0.norm() < 1e-9);
    let n = BodyWrench(Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0));
    assert!((c.allocate(&n, &[0.0; 4]).unwrap().produced.0 - n.0).norm() < 1e-6);
    // The full file with its four vertical thrusters failed has the same
    // working actuation as the horizontal four alone.
    let mut rov = common::bluerov2();
    assert_eq!(rov.working_actuation(), *rov.actuation());
    for i in 4..8 {
        rov = rov.with_thrust_limits(i, 0.0, 0.0).unwrap();
    }
    assert!(rov.actuation().is_full(), "B itself is unchanged");
    let w = rov.working_actuation();
    assert_eq!(w.rank(), 3);
    for (d, e) in w.unreachable().iter().zip(a.unreachable()) {
        for k in 0..6 {
            assert!((d[k] - e[k]).abs() < 1e-12, "{w} vs {a}");
        }
    }
}

#[test]
fn val_paper_allocators_refuse_other_layouts() {
    let g = common::bluerov2();
    for (name, r) in [
        ("as_published", AsPublished::new(&g).map(|_| ())),
        ("paper_corrected", PaperCorrected::new(&g).map(|_| ())),
    ] {
        let e = r.unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "{name} needs the paper's three thrusters (right and left tilting about body y, \
                 tail about body x), got a layout of 8 thrusters (8 fixed)"
            )
        );
    }
    let hm = Layout::hm_auv();
    assert!(AsPublished::new(&hm).is_ok());
    assert!(PaperCorrected::new(&hm).is_ok());
}

/// Bad entries: one line, naming the file and the field.
#[test]
fn val_bad_entries_are_refused_naming_the_field() {
    let entry = |body: &str| format!("[[thrusters.thruster]]\nname = \"a\"\n{body}\n");
    let fixed = "kind = \"fixed\"\nposition_m = [0.0, 0.0, 0.0]\ndirection = [1.0, 0.0, 0.0]\n\
                 thrust_max_n = 1.0\nthrust_min_n = -1.0\nthrust_time_constant_s = 0.0";
    let tilting = |axis: &str, zero: &str| {
        format!(
            "kind = \"tilting\"\nposition_m = [0.0, 0.0, 0.0]\ntilt_axis = {axis}\n\
             zero_direction = {zero}\ntilt_rate_max_rad_s = 1.0\nthrust_max_n = 1.0\n\
             thrust_min_n = -1.0\nthrust_time_constant_s = 0.0"
        )
    };
    let cases: Vec<(String, &str)> = vec![
        (
            entry(&fixed.replace("kind = \"fixed\"\n", "")),
            "f.toml: thrusters.thruster[0].kind: missing",
        ),
        (
            entry(&fixed.replace("\"fixed\"", "\"swivel\"")),
            "f.toml: thrusters.thruster[0].kind: unknown kind `swivel`",
        ),
        (
            entry(&format!("{fixed}\nthrust_mx_n = 2.0")),
            "f.toml: thrusters.thruster[0].thrust_mx_n: unknown field",
        ),
        (
            entry(&fixed.replace("[1.0, 0.0, 0.0]", "[0.0, 0.0, 0.0]")),
            "f.toml: thrusters.thruster[0].direction: must be a non-zero vector",
        ),
        (
            entry(&fixed.replace("thrust_max_n = 1.0", "thrust_max_n = -1.0")),
            "f.toml: thrusters.thruster[0].thrust_max_n:",
        ),
        (
            entry(&tilting("[0.0, 1.0, 0.0]", "[0.0, 1.0, 1.0]")),
            "f.toml: thrusters.thruster[0].zero_direction: must be perpendicular to tilt_axis",
        ),
        (
            format!("{}{}", entry(fixed), entry(fixed)),
            "f.toml: thrusters.thruster[1].name: `a` is also the name of thrusters.thruster[0]",
        ),
        (
            format!(
                "{}[thrusters.right]\nposition_m = [0.0, 0.0, 0.0]\n",
                entry(fixed)
            ),
            "f.toml: thrusters.right: a [[thrusters.thruster]] list cannot be mixed",
        ),
        (
            (0..17)
                .map(|i| entry(fixed).replace("name = \"a\"", &format!("name = \"t{i}\"")))
                .collect(),
            "f.toml: thrusters.thruster: 17 thrusters, at most 16 are supported",
        ),
        (
            "[thrusters]\nthruster = []\n".to_owned(),
            "f.toml: thrusters.thruster: needs at least one thruster",
        ),
    ];
    for (text, want) in cases {
        let e: LayoutError = Layout::from_toml_str(&text, "f.toml").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with(want),
            "got  {msg}\nwant {want}…\nfor\n{text}"
        );
        assert!(!msg.contains('\n'), "{msg}");
    }
}

/// A tilting entry equal to the paper's side thruster (tilt about −y from x
/// toward z) gives the same B column pair as the default's right thruster.
#[test]
fn val_tilting_entry_matches_the_paper_convention() {
    let text = "[[thrusters.thruster]]\nname = \"s\"\nkind = \"tilting\"\n\
                position_m = [0.10, 0.15, 0.0]\ntilt_axis = [0.0, -1.0, 0.0]\n\
                zero_direction = [1.0, 0.0, 0.0]\ntilt_rate_max_rad_s = 6.283185307179586\n\
                thrust_max_n = 40.0\nthrust_min_n = -40.0\nthrust_time_constant_s = 0.1\n";
    let g = Layout::from_toml_str(text, "t.toml").unwrap();
    let paper = Layout::hm_auv();
    for k in 0..6 {
        for j in 0..2 {
            assert!((g.b()[(k, j)] - paper.b()[(k, j)]).abs() < 1e-15);
        }
    }
    assert_eq!(g.actuation().rank(), 2);
}

/// `with_dynamics` replaces a thruster's time constant and, when it tilts,
/// its servo rate, and nothing else: on the three thrusters read through
/// the general path (all tilting) and on the BlueROV2 (all fixed: the rate
/// is not read), B and every other thruster keep their bits; values a
/// vehicle file would refuse are refused.
// Exact comparisons on purpose: the values are copied, never computed.
#[allow(clippy::float_cmp)]
#[test]
fn val_with_dynamics_changes_only_the_dynamics() {
    let three = Layout::hm_auv();
    let changed = three.with_dynamics(1, 0.25, 3.0).unwrap();
    assert!(changed.b() == three.b(), "B changed");
    for (i, (a, b)) in changed
        .thrusters()
        .iter()
        .zip(three.thrusters())
        .enumerate()
    {
        assert_eq!(a.position_m(), b.position_m());
        assert_eq!(
            (a.thrust_max_n(), a.thrust_min_n()),
            (b.thrust_max_n(), b.thrust_min_n())
        );
        let rate = |m: &hmauv_alloc::Mount| match *m {
            hmauv_alloc::Mount::Tilting {
                tilt_rate_max_rad_s,
                ..
            } => tilt_rate_max_rad_s,
            hmauv_alloc::Mount::Fixed { .. } => f64::NAN,
        };
        if i == 1 {
            assert_eq!(a.thrust_time_constant_s(), 0.25);
            assert_eq!(rate(a.mount()), 3.0);
        } else {
            assert_eq!(a, b);
        }
    }
    let rov = common::bluerov2();
    let fixed = rov.with_dynamics(7, 0.05, f64::NAN).unwrap();
    assert_eq!(fixed.thrusters()[7].thrust_time_constant_s(), 0.05);
    assert_eq!(fixed.thrusters()[7].mount(), rov.thrusters()[7].mount());
    assert!(fixed.b() == rov.b(), "B changed");
    assert!(
        three.with_dynamics(0, -0.1, 1.0).is_none(),
        "negative time constant"
    );
    assert!(
        three.with_dynamics(0, f64::INFINITY, 1.0).is_none(),
        "infinite time constant"
    );
    assert!(
        three.with_dynamics(0, 0.1, 0.0).is_none(),
        "zero servo rate"
    );
    assert!(
        three.with_dynamics(0, 0.1, f64::NAN).is_none(),
        "NaN servo rate"
    );
    assert!(three.with_dynamics(3, 0.1, 1.0).is_none(), "no thruster 3");
    assert!(
        three.with_dynamics(0, 0.1, f64::INFINITY).is_some(),
        "an ideal servo"
    );
}

fn load(text: &str) -> Result<Layout, LayoutError> {
    Layout::from_toml_str(text, "t.toml")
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
    let l = Layout::from_vehicle(&params, "hm_auv.toml").unwrap();
    // Thruster-by-thruster equality: the parsed decimal literals must give
    // the very same f64 values as the in-code default (both parse the same
    // literals), in either file form.
    assert_eq!(l.thrusters(), Layout::hm_auv().thrusters());
    assert_eq!(
        load(common::NAMED_TABLES).unwrap().thrusters(),
        Layout::hm_auv().thrusters()
    );
}

#[test]
fn val_negative_forward_limit_names_field() {
    let t = common::NAMED_TABLES.replacen("thrust_max_n = 40.0", "thrust_max_n = -40.0", 1);
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("-40"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.right.thrust_max_n");
}

#[test]
fn val_positive_reverse_limit_refused() {
    let t = common::NAMED_TABLES.replace(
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
    let t = common::NAMED_TABLES.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = nan",
        1,
    );
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("NaN"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.right.thrust_time_constant_s");
    let t = common::NAMED_TABLES.replacen(
        "position_m = [-0.45, 0.0, 0.0]",
        "position_m = [-0.45, nan, 0.0]",
        1,
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.tail.position_m[1]"
    );
    let t = common::NAMED_TABLES.replacen(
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
    let t = common::NAMED_TABLES.replacen(
        "tilt_axis = \"x\"",
        "tilt_axis = \"x\"\nthrust_mx_n = 3.0",
        1,
    );
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("thrust_mx_n"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.tail.thrust_mx_n");
    let t = format!(
        "{}\n[thrusters.middle]\nposition_m = [0.0, 0.0, 0.0]\n",
        common::NAMED_TABLES
    );
    assert_eq!(invalid_field(load(&t).unwrap_err()), "thrusters.middle");
}

#[test]
fn val_missing_and_mistyped() {
    let t = common::NAMED_TABLES.replacen(
        "thrust_time_constant_s = 0.1\n\n[thrusters.left]",
        "\n[thrusters.left]",
        1,
    );
    let e = load(&t).unwrap_err();
    assert!(e.to_string().contains("thrust_time_constant_s"), "{e}");
    assert_eq!(invalid_field(e), "thrusters.right");
    let t = common::NAMED_TABLES.replacen("tilt_axis = \"y\"", "tilt_axis = \"w\"", 1);
    assert_eq!(invalid_field(load(&t).unwrap_err()), "thrusters.right");
    assert!(matches!(
        load("[vehicle]\nname = \"x\"\n"),
        Err(LayoutError::Missing { .. })
    ));
}

#[test]
fn val_tilt_range_checked() {
    let t = common::NAMED_TABLES.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = 0.1\ntilt_range_rad = [1.0, -1.0]",
        1,
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.right.tilt_range_rad"
    );
    let t = common::NAMED_TABLES.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = 0.1\ntilt_range_rad = [-4.0, 4.0]",
        1,
    );
    assert_eq!(
        invalid_field(load(&t).unwrap_err()),
        "thrusters.right.tilt_range_rad"
    );
    let t = common::NAMED_TABLES.replacen(
        "thrust_time_constant_s = 0.1",
        "thrust_time_constant_s = 0.1\ntilt_range_rad = [-2.0, 2.0]",
        1,
    );
    let l = load(&t).unwrap();
    let [lo, hi] = l.thrusters()[0].servo().unwrap().tilt_range_rad.unwrap();
    assert_relative_eq!(lo, -2.0);
    assert_relative_eq!(hi, 2.0);
}

/// `migrate_named_tables` rewrites the named tables as the list, keeps
/// every other line (comments and other tables included) and writes the
/// three in the paper's order wherever they stood, and gives the same
/// thrusters bit for bit; a list, inline tables or a broken file are
/// refused in one line. Mapping `"y"` to another axis's pair makes the
/// rewrite's own check refuse it, and this test fail.
#[test]
fn val_migrate_named_tables_keeps_everything_else() {
    let text = format!(
        "# a vehicle\n[vehicle]\nname = \"v\" # kept\n{}\n[damping]\nlinear = 1\n",
        common::NAMED_TABLES
    );
    let out = hmauv_alloc::migrate_named_tables(&text, "v.toml").unwrap();
    assert!(
        out.starts_with("# a vehicle\n[vehicle]\nname = \"v\" # kept\n"),
        "{out}"
    );
    assert!(out.ends_with("[damping]\nlinear = 1\n"), "{out}");
    assert!(!out.contains("[thrusters.right]"), "{out}");
    assert_eq!(out.matches("[[thrusters.thruster]]").count(), 3);
    let before = Layout::from_toml_str(&text, "v.toml").unwrap();
    let after = Layout::from_toml_str(&out, "v.toml").unwrap();
    assert!(before.uses_named_tables() && !after.uses_named_tables());
    assert_eq!(after.thrusters(), before.thrusters());
    assert_eq!(after.thrusters(), Layout::hm_auv().thrusters());

    // Out of order in the file: written right, left, tail.
    let tail_first = common::NAMED_TABLES
        .split("\n[")
        .filter(|s| !s.trim().is_empty())
        .map(|s| format!("[{}", s.trim_start_matches('[')))
        .collect::<Vec<_>>();
    let shuffled = format!("{}\n{}\n{}", tail_first[2], tail_first[0], tail_first[1]);
    let out = hmauv_alloc::migrate_named_tables(&shuffled, "s.toml").unwrap();
    let names: Vec<String> = Layout::from_toml_str(&out, "s.toml")
        .unwrap()
        .thrusters()
        .iter()
        .map(|t| t.name().to_owned())
        .collect();
    assert_eq!(names, ["right", "left", "tail"]);

    // Already a list; inline tables.
    let e = hmauv_alloc::migrate_named_tables(&out, "s.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "s.toml: thrusters: cannot migrate: the thrusters are already a [[thrusters.thruster]] list"
    );
    let inline = "[thrusters]\nright = { position_m = [0.1, 0.15, 0.0], tilt_axis = \"y\", \
                  thrust_max_n = 40.0, thrust_min_n = -40.0, tilt_rate_max_rad_s = 6.0, \
                  thrust_time_constant_s = 0.1 }\n"
        .to_owned()
        + &common::NAMED_TABLES.replace(
            &common::NAMED_TABLES[..common::NAMED_TABLES.find("[thrusters.left]").unwrap()],
            "\n",
        );
    let e = hmauv_alloc::migrate_named_tables(&inline, "i.toml")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("i.toml: thrusters: cannot migrate: "), "{e}");
    assert!(!e.contains('\n'), "one line: {e}");
}

/// A mixed layout of one fixed and three tilting thrusters (the HM-AUV's
/// three, the fixed one not reversible), from the list form.
fn mixed() -> Layout {
    let hm = std::fs::read_to_string(paths::vehicle("hm_auv.toml")).unwrap();
    let list = &hm[hm.find("\n[[thrusters.thruster]]").unwrap()..];
    let text = format!(
        "{list}\n[[thrusters.thruster]]\nname = \"aux\"\nkind = \"fixed\"\n\
         position_m = [-0.3, 0.0, 0.05]\ndirection = [1.0, 0.0, 0.0]\nthrust_max_n = 20.0\n\
         thrust_min_n = 0.0\nthrust_time_constant_s = 0.05\n"
    );
    Layout::from_toml_str(&text, "mixed.toml").unwrap()
}

/// What a layout says of itself, by hand: its summary line counts each
/// kind, its fields are named as the file names them (the list's index,
/// the named tables' name), it is never empty, and a thruster that cannot
/// reverse has not failed (only one whose limits are both zero has).
/// Catches a miscounted kind, a wrong field path, and a failed-thruster
/// test that takes "cannot reverse" for "cannot push".
#[test]
fn val_layout_describes_itself() {
    let m = mixed();
    assert_eq!(m.summary(), "4 thrusters (1 fixed, 3 tilting)");
    assert!(!m.is_empty());
    assert_eq!(m.len(), 4);
    assert_eq!(
        m.offset(3),
        6,
        "after three tilting thrusters' six components"
    );
    assert_eq!(
        m.field(3, "thrust_max_n"),
        "thrusters.thruster[3].thrust_max_n"
    );
    let named = Layout::from_toml_str(common::NAMED_TABLES, "n.toml").unwrap();
    assert_eq!(
        named.field(2, "tilt_range_rad"),
        "thrusters.tail.tilt_range_rad"
    );
    assert_eq!(named.summary(), "3 thrusters (3 tilting)");
    let one = Layout::new(vec![m.thrusters()[3].clone()], "one.toml").unwrap();
    assert_eq!(one.summary(), "1 thruster (1 fixed)");
    // The fixed thruster cannot reverse but works: the same rank.
    assert_eq!(m.working_actuation(), *m.actuation());
    // Failed (both limits zero): its column counts for nothing, which
    // changes B's singular values but not its rank here.
    let failed = m.with_thrust_limits(3, 0.0, 0.0).unwrap();
    assert_ne!(failed.working_actuation(), *m.actuation());
    assert_eq!(failed.working_actuation().rank(), 6);
}

/// `same_geometry`: the same thrusters in the same places pushing the same
/// ways, bit for bit; limits and dynamics may differ. Catches a comparison
/// that ignores positions, directions or the number of thrusters.
#[test]
fn val_same_geometry_compares_places_and_directions_only() {
    let hm = Layout::hm_auv();
    assert!(hm.same_geometry(&hm));
    let slower = hm
        .with_dynamics(1, 0.5, 1.0)
        .unwrap()
        .with_thrust_limits(2, 10.0, -5.0)
        .unwrap();
    assert!(hm.same_geometry(&slower) && slower.same_geometry(&hm));
    let moved = common::modified(|i, s| {
        if i == 2 {
            s.position_m[0] = -0.46;
        }
    });
    assert!(!hm.same_geometry(&moved));
    let turned = common::modified(|i, s| {
        if i == 2 {
            s.tilt_axis = [0.0, 0.0, 1.0];
            s.zero_direction = [1.0, 0.0, 0.0];
        }
    });
    assert!(!hm.same_geometry(&turned));
    assert!(!hm.same_geometry(&mixed()) && !mixed().same_geometry(&hm));
}

/// The relative residual by hand: ‖B u − τ‖/‖τ‖; 0 when τ and the produced
/// wrench are both zero, ∞ when only τ is. And a boxed allocator prints its
/// name.
#[test]
fn val_relative_residual_by_hand() {
    let mut ex = Exact::new(Layout::hm_auv()).unwrap();
    let zero = common::wrench([0.0; 6]);
    let mut a = ex.allocate(&zero, &common::ZERO_TILTS).unwrap();
    assert_eq!(
        hmauv_alloc::relative_residual(&zero, &a).to_bits(),
        0.0f64.to_bits()
    );
    a.produced = common::wrench([3.0, 0.0, 4.0, 0.0, 0.0, 0.0]);
    assert!(hmauv_alloc::relative_residual(&zero, &a).is_infinite(), "∞");
    let tau = common::wrench([0.0, 0.0, 2.0, 0.0, 0.0, 0.0]);
    // ‖(3, 0, 2, 0, 0, 0)‖ / 2 = √13 / 2.
    // Bit for bit: one subtraction, one norm and one division on exact
    // values.
    assert_eq!(
        hmauv_alloc::relative_residual(&tau, &a).to_bits(),
        (13.0f64.sqrt() / 2.0).to_bits()
    );
    let boxed: hmauv_alloc::BoxedAllocator = Box::new(ex);
    assert_eq!(format!("{boxed:?}"), "Allocator(exact)");
}
