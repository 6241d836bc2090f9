//! Vehicle files: the default against hand computation, and every error
//! path naming its file and field.

use approx::assert_relative_eq;
use hmauv_model::{ParamError, Vehicle, VehicleParams};
use hmauv_model::{SpheroidSpec, from_spheroid, lamb_factors, quadratic_drag_coefficient};
use std::path::Path;

fn default_file() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../vehicles/hm_auv.toml")
}

/// Lamb's k-factors at L/D = 5 against the values tabulated for that
/// aspect ratio (Lamb 1932 §373; Imlay 1961: k₁ ≈ 0.059, k₂ ≈ 0.894,
/// k′ ≈ 0.70), to the digits given.
#[test]
fn val_lamb_factors_at_aspect_ratio_five() {
    let k = lamb_factors(0.5, 0.1).unwrap();
    assert_relative_eq!(k.k1, 0.059, epsilon = 5e-4);
    assert_relative_eq!(k.k2, 0.894, epsilon = 5e-4);
    assert_relative_eq!(k.k_prime, 0.700, epsilon = 5e-3);
    assert!(lamb_factors(0.1, 0.1).is_none());
    assert!(lamb_factors(0.1, 0.0).is_none());
}

/// `from_spheroid` against values computed by hand from the formulas:
/// V = 4/3·π·0.5·0.1² = 0.0209440 m³, m = 1025 V = 21.4675 kg,
/// I_x = 0.4·m·0.01 = 0.0858702, I_y = 0.2·m·0.26 = 1.11631,
/// X_u|u| = −½·1025·π·0.01·0.2 = −3.22013.
#[test]
fn val_spheroid_hand_computed() {
    let p = from_spheroid(&SpheroidSpec::hm_auv()).unwrap();
    assert_relative_eq!(p.rigid_body.mass_kg, 21.4675, epsilon = 1e-4);
    assert_relative_eq!(p.rigid_body.inertia_kg_m2.ixx, 0.0858702, epsilon = 1e-6);
    assert_relative_eq!(p.rigid_body.inertia_kg_m2.iyy, 1.11631, epsilon = 1e-5);
    assert_relative_eq!(p.rigid_body.inertia_kg_m2.izz, 1.11631, epsilon = 1e-5);
    assert_relative_eq!(p.damping.quadratic[0], -3.22013, epsilon = 1e-5);
    assert_relative_eq!(quadratic_drag_coefficient(1025.0, 0.5, 1.0), -256.25);
    assert_relative_eq!(
        p.added_mass.derivatives[0][0],
        -0.0591212 * 21.4675,
        epsilon = 1e-4
    );
    assert_relative_eq!(p.weight_n(), p.buoyancy_n());
}

/// The committed default file is exactly `from_spheroid(hm_auv())` (the
/// numbers in it are not typed by hand), plus its thruster section.
#[test]
fn regress_default_file_equals_spheroid_constructor() {
    let file = VehicleParams::load(&default_file()).unwrap();
    let built = from_spheroid(&SpheroidSpec::hm_auv()).unwrap();
    assert_eq!(file.rigid_body, built.rigid_body);
    assert_eq!(file.added_mass, built.added_mass);
    assert_eq!(file.damping, built.damping);
    assert_eq!(file.hydrostatics, built.hydrostatics);
    assert!(file.thrusters.is_some());
    Vehicle::new(file, "hm_auv.toml").unwrap();
}

fn with(edit: impl Fn(&mut toml::Table)) -> Result<VehicleParams, ParamError> {
    let text = std::fs::read_to_string(default_file()).unwrap();
    let mut t: toml::Table = toml::from_str(&text).unwrap();
    edit(&mut t);
    VehicleParams::from_toml_str(&toml::to_string(&t).unwrap(), "test.toml")
}

fn table<'a>(t: &'a mut toml::Table, k: &str) -> &'a mut toml::Table {
    t.get_mut(k).unwrap().as_table_mut().unwrap()
}

fn expect_err(r: Result<VehicleParams, ParamError>, needles: &[&str]) {
    let msg = r.expect_err("must be refused").to_string();
    assert!(msg.starts_with("test.toml: "), "no file in: {msg}");
    for n in needles {
        assert!(msg.contains(n), "`{n}` not in: {msg}");
    }
    assert!(!msg.contains('\n'), "not one line: {msg}");
}

#[test]
fn val_bad_input_names_file_and_field() {
    expect_err(
        with(|t| {
            table(t, "rigid_body").insert("mass_kg".into(), (-1.0).into());
        }),
        &["rigid_body.mass_kg", "positive"],
    );
    expect_err(
        with(|t| {
            table(t, "rigid_body").insert("mass_kg".into(), f64::NAN.into());
        }),
        &["rigid_body.mass_kg", "finite"],
    );
    expect_err(
        with(|t| {
            table(t, "rigid_body").insert("mass_kgs".into(), 1.0.into());
        }),
        &["mass_kgs"],
    );
    // Implausible masses and inertias for the stated mass.
    expect_err(
        with(|t| {
            table(t, "rigid_body").insert("mass_kg".into(), 1e-300.into());
        }),
        &["rigid_body.mass_kg", "plausible"],
    );
    expect_err(
        with(|t| {
            let rb = table(t, "rigid_body");
            let inr = rb.get_mut("inertia_kg_m2").unwrap().as_table_mut().unwrap();
            for k in ["ixx", "iyy", "izz"] {
                inr.insert(k.into(), 1e-12.into());
            }
        }),
        &["rigid_body.inertia_kg_m2", "radius of gyration"],
    );
    expect_err(
        with(|t| {
            table(t, "rigid_body").remove("mass_kg");
        }),
        &["mass_kg"],
    );
    expect_err(
        with(|t| {
            t.insert("colour".into(), "red".into());
        }),
        &["colour"],
    );
    expect_err(
        with(|t| {
            let i = table(table(t, "rigid_body"), "inertia_kg_m2");
            i.insert("ixx".into(), 3.0.into());
        }),
        &["rigid_body.inertia_kg_m2", "triangle"],
    );
    expect_err(
        with(|t| {
            let i = table(table(t, "rigid_body"), "inertia_kg_m2");
            i.insert("iyy".into(), 0.0.into());
        }),
        &["rigid_body.inertia_kg_m2.iyy"],
    );
    expect_err(
        with(|t| {
            let d = table(t, "damping");
            d.insert(
                "linear".into(),
                toml::Value::try_from([-1.0, 2.0, -1.0, -1.0, -1.0, -1.0]).unwrap(),
            );
        }),
        &["damping.linear[1]", "≤ 0"],
    );
    expect_err(
        with(|t| {
            let a = table(t, "added_mass");
            let mut d = [[0.0; 6]; 6];
            d[0][0] = 1000.0; // M_A(0,0) = −1000 kg: M no longer positive-definite
            a.insert("derivatives".into(), toml::Value::try_from(d).unwrap());
        }),
        &["added_mass.derivatives", "positive-definite"],
    );
    expect_err(
        with(|t| {
            let a = table(t, "added_mass");
            let mut d = [[0.0; 6]; 6];
            d[0][1] = -1.0;
            a.insert("derivatives".into(), toml::Value::try_from(d).unwrap());
        }),
        &["added_mass.derivatives[0][1]", "symmetric"],
    );
    let io = VehicleParams::load(Path::new("/nonexistent/v.toml"))
        .unwrap_err()
        .to_string();
    assert!(io.starts_with("/nonexistent/v.toml: cannot read"), "{io}");
    let syntax = VehicleParams::from_toml_str("[vehicle\nname=1", "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(syntax.starts_with("bad.toml: "), "{syntax}");
}

/// Serialising and re-reading gives the same parameters.
#[test]
fn regress_toml_round_trip() {
    let p = VehicleParams::load(&default_file()).unwrap();
    let again = VehicleParams::from_toml_str(&p.to_toml_string(), "<round-trip>").unwrap();
    assert_eq!(p, again);
}

/// W = m g with the file's g, or the crate's standard gravity (9.81 m/s²)
/// when the file states none. A default of 0, ±1,
/// or W = m + g or m / g fails it.
#[test]
fn val_weight_is_mass_times_gravity() {
    let with_file_g = with(|t| {
        table(t, "hydrostatics").insert("gravity_m_s2".into(), toml::Value::Float(9.7));
    })
    .unwrap();
    assert_eq!(
        with_file_g.weight_n().to_bits(),
        (with_file_g.rigid_body.mass_kg * 9.7).to_bits()
    );
    let default_g = with(|t| {
        table(t, "hydrostatics").remove("gravity_m_s2");
    })
    .unwrap();
    // The crate's stated standard gravity (params.rs), 9.81 m/s².
    let g = 9.81_f64;
    assert_eq!(default_g.hydrostatics.gravity_m_s2.to_bits(), g.to_bits());
    assert_eq!(
        default_g.weight_n().to_bits(),
        (default_g.rigid_body.mass_kg * g).to_bits()
    );
}

/// `inertia_kg_m2` with principal moments (ixx, iyy, izz) and mass m.
fn with_inertia(m: f64, i: [f64; 3]) -> Result<VehicleParams, ParamError> {
    with(|t| {
        let rb = table(t, "rigid_body");
        rb.insert("mass_kg".into(), toml::Value::Float(m));
        let inr = rb.get_mut("inertia_kg_m2").unwrap().as_table_mut().unwrap();
        for (k, v) in ["ixx", "iyy", "izz"].iter().zip(i) {
            inr.insert((*k).into(), toml::Value::Float(v));
        }
    })
}

/// The inertia checks at their edges. A zero principal moment is refused
/// as not positive-definite (a `>=` there lets it through to another
/// message); a flat plate's λ₁ + λ₂ = λ₃ is physical and accepted (a
/// tolerance of λ₃ / (1 − ε) or λ₃ (1 + ε) refuses it); a radius of
/// gyration √(λ/m) = 1 m at m = 10⁴ kg is accepted (√(λ m) or √(λ mod m)
/// leaves the plausible range).
#[test]
fn val_inertia_checks_at_their_edges() {
    let singular = with(|t| {
        let rb = table(t, "rigid_body");
        let inr = rb.get_mut("inertia_kg_m2").unwrap().as_table_mut().unwrap();
        for (k, v) in [("ixx", 1.0), ("iyy", 1.0), ("izz", 2.0), ("ixy", 1.0)] {
            inr.insert(k.into(), toml::Value::Float(v));
        }
    });
    expect_err(singular, &["not positive-definite"]);
    with_inertia(20.0, [0.5, 0.75, 1.25]).expect("a flat plate: λ₁ + λ₂ = λ₃");
    with_inertia(1e4, [1e4, 1e4, 1e4]).expect("√(λ/m) = 1 m");
    expect_err(
        with_inertia(1e4, [1e4, 1e4, 2.5e4]),
        &["triangle inequality"],
    );
}

/// Added mass symmetric to 1e-9 of its largest entry is accepted, at any
/// scale: a relative asymmetry of 5e-10 with entries of 100 kg (a check
/// that divided by the scale would demand 1e-11 kg) passes, and one of
/// 1e-6 fails.
#[test]
fn val_added_mass_symmetry_is_relative() {
    let asym = |eps: f64| {
        with(move |t| {
            let d = table(t, "added_mass").get_mut("derivatives").unwrap();
            let rows = d.as_array_mut().unwrap();
            let set = |rows: &mut Vec<toml::Value>, i: usize, j: usize, v: f64| {
                rows[i].as_array_mut().unwrap()[j] = toml::Value::Float(v);
            };
            set(rows, 1, 1, -100.0);
            set(rows, 2, 2, -100.0);
            set(rows, 1, 2, -1.0);
            set(rows, 2, 1, -1.0 - eps * 100.0);
        })
    };
    asym(5e-10).expect("within 1e-9 of the largest entry");
    expect_err(asym(1e-6), &["symmetric"]);
}

/// `VehicleParams::mass_matrix` is M = M_RB + M_A, the matrix the vehicle
/// integrates with (M − … or M_RB · M_A fails).
#[test]
fn val_params_mass_matrix_is_the_vehicles() {
    let p = with(|_| {}).unwrap();
    let v = Vehicle::new(p.clone(), "test.toml").unwrap();
    assert_eq!(&p.mass_matrix(), v.mass_matrix());
    assert!(
        p.mass_matrix()[(1, 1)] > p.rigid_body.mass_kg,
        "added mass adds"
    );
}

/// The vehicle file's `[thrusters]` is an opaque object to this crate's
/// schema (its own schema comes from the allocation crate); an empty
/// schema would accept a number there.
#[test]
fn val_thrusters_schema_is_an_object() {
    let schema = schemars::schema_for!(VehicleParams);
    let v = schema.as_value();
    assert_eq!(v["properties"]["thrusters"]["type"], "object", "{v:#}");
}
