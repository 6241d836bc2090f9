//! One thruster's checks by hand: what `Thruster::admits` lets through at
//! each edge of its limits, the limits a thruster can be given, and the
//! numbers `PaperGeometry::singularity_reason` names. Each case sits on
//! one edge, so that a flipped comparison or a changed formula fails it.

use crate::common::{hm_auv_specs, modified};
use hmauv_alloc::PaperGeometry;

/// A servo with range [−1, 1] rad and 2 rad/s: over 0.1 s it reaches
/// ±0.2 rad of where it is. Thrust within [−40, 40] N. Catches a thrust
/// bound dropped or joined by "or", the reach ω·dt computed another way,
/// and each range bound dropped or joined by "or".
#[test]
fn val_admits_each_edge_of_a_ranged_servo() {
    let l = modified(|_, s| {
        s.tilt_range_rad = Some([-1.0, 1.0]);
        s.tilt_rate_max_rad_s = 2.0;
    });
    let t = &l.thrusters()[0];
    let tol = 1e-9;
    let admits = |from, thrust, tilt| t.admits(from, 0.1, thrust, tilt, tol);
    assert!(admits(0.0, 40.0, 0.2), "the full thrust and the full reach");
    assert!(admits(0.0, -40.0, -0.2), "the full reverse thrust");
    assert!(!admits(0.0, 40.5, 0.0), "beyond the forward limit");
    assert!(!admits(0.0, -40.5, 0.0), "beyond the reverse limit");
    assert!(!admits(0.0, 0.0, 0.25), "beyond the reach of one period");
    assert!(!admits(0.0, 0.0, -0.25), "beyond the reach the other way");
    assert!(!admits(1.0, 0.0, 1.1), "within reach but above the range");
    assert!(!admits(-1.0, 0.0, -1.1), "within reach but below the range");
    assert!(admits(1.0, 0.0, 1.0), "at the upper bound");
}

/// A continuous servo reaches the short way round, and every tilt once
/// ω·dt ≥ π. Catches the ω·dt ≥ π test turned round.
#[test]
fn val_admits_a_continuous_servo_the_short_way() {
    let l = modified(|_, s| s.tilt_rate_max_rad_s = 2.0);
    let t = &l.thrusters()[0];
    let tol = 1e-9;
    assert!(t.admits(3.0, 0.1, 0.0, -3.1, tol), "across ±π: 0.18 rad");
    assert!(!t.admits(0.0, 0.1, 0.0, 0.5, tol), "0.5 rad in 0.1 s");
    assert!(t.admits(0.0, 2.0, 0.0, 3.0, tol), "ω·dt = 4 rad ≥ π");
}

/// A failed thruster has limits (0, 0); limits must be finite with
/// max ≥ 0 ≥ min. The reverse reach is the reverse limit's size. Catches
/// either check joined by "or" and the reverse reach's sign dropped.
#[test]
fn val_thrust_limits_and_reach() {
    let l = modified(|_, s| s.limits.thrust_min_n = -30.0);
    let t = &l.thrusters()[0];
    assert_eq!(t.reach_n(true).to_bits(), 40.0_f64.to_bits());
    assert_eq!(t.reach_n(false).to_bits(), 30.0_f64.to_bits());
    assert!(t.with_thrust_limits(0.0, 0.0).is_some());
    assert!(t.with_thrust_limits(f64::NAN, 0.0).is_none());
    assert!(t.with_thrust_limits(10.0, f64::INFINITY).is_none());
    assert!(t.with_thrust_limits(-1.0, -2.0).is_none());
    assert!(t.with_thrust_limits(2.0, 1.0).is_none());
}

/// The singular geometry's message names y₁ − y₂ and
/// Δ = x₁(y₃ − y₂) + x₂(y₁ − y₃) + x₃(y₂ − y₁), worked by hand for
/// r₁ = (0.1, 0.15), r₂ = (0.2, −0.15), r₃ = (−0.45, 0.05):
/// y₁ − y₂ = 0.3, Δ = 0.1·0.2 + 0.2·0.1 − 0.45·(−0.3) = 0.175. Catches
/// any operator of the formula changed.
#[test]
fn val_singularity_reason_names_its_numbers() {
    let g = PaperGeometry {
        position_m: [[0.1, 0.15, 0.0], [0.2, -0.15, 0.0], [-0.45, 0.05, 0.0]],
    };
    let msg = g.singularity_reason();
    assert!(msg.contains("y1 - y2 = 3.000000e-1 m"), "{msg}");
    assert!(msg.contains("= 1.750000e-1 m²"), "{msg}");
}

/// A servo's range needs finite bounds with lo < hi. Catches the finite
/// check joined by "or" and lo = hi let through.
#[test]
fn val_servo_range_needs_finite_ordered_bounds() {
    let [(name, spec), ..] = hm_auv_specs();
    let with = |range| {
        let mut s = spec;
        s.tilt_range_rad = Some(range);
        hmauv_alloc::Thruster::tilting(name, &s, "<test>", "thrusters.right")
    };
    assert!(with([-1.0, 1.0]).is_ok());
    assert!(with([1.0, 1.0]).is_err(), "an empty range");
    // An infinite bound is named as such, not only as a span ≥ 2π.
    for range in [[f64::NEG_INFINITY, 1.0], [-1.0, f64::INFINITY]] {
        let e = with(range).expect_err("an infinite bound").to_string();
        assert!(e.contains("bounds must be finite"), "{e}");
    }
}

/// The vehicle file's `[thrusters]` schema describes the list of entries
/// (the key a TOML-aware editor completes). Catches an empty schema.
#[test]
fn val_thrusters_schema_describes_the_list() {
    let mut generator = schemars::SchemaGenerator::default();
    let schema = hmauv_alloc::thrusters_schema(&mut generator);
    // The table is a reference into the generator's definitions.
    let text = schema.as_value().to_string();
    assert!(text.contains("ThrusterList"), "{text}");
    let list = generator
        .definitions()
        .get("ThrusterList")
        .expect("defined")
        .to_string();
    assert!(list.contains("\"thruster\""), "{list}");
}
