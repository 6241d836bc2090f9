//! The optimised hot path against the
//! unoptimised one, in two ways:
//!
//! * `val_*`: the same run with the plant evaluated the textbook way
//!   ([`Evaluation::Reference`]: C(ν) and D(ν) formed as matrices, dense
//!   products, sin/cos in every RK4 stage) and the optimised way;
//! * `regress_*`: today's runs against stored output, every 200th control
//!   period at full precision: for the scenarios with ideal actuators, the
//!   output of the code as it was before the optimisation (sin/cos of the
//!   Euler angles in every stage, dense 6×6 products, J(η) of the
//!   controller from sin/cos; `tests/fixtures/pre_optimisation/`); for
//!   those with dynamic actuators, the output of the code at the change of
//!   the actuator timing (the actuators follow the integration steps within
//!   a control period; `tests/fixtures/actuator_timing/`), the last change
//!   meant to move their results. `tests/fixtures/write_fixtures.py` writes
//!   them.
//!
//! **Measure.** Quantities are compared in groups of three (position,
//! attitude, linear and angular velocity, force, moment, commanded force and
//! moment, thrusts, tilts): the largest deviation over the run divided by
//! the group's largest magnitude over the run (π for angles, whose
//! differences are taken modulo 2π). Per-component relative errors would be
//! meaningless for components that stay at rounding level (y on a planar
//! path).
//!
//! **Tolerance.** 1e-12 relative (per group, as measured above), the
//! required bound, or ten times
//! the scenario's own sensitivity to the last bit (capped at 1e-9),
//! whichever is larger; the
//! sensitivity is measured, not assumed, as the deviation of the same run
//! with one parameter (the surge damping X_u) changed by one ulp (2.2e-16
//! relative). Measured at the actuator-timing change: fast vs reference at
//! most 9.3e-13 (the 80 s spiral from rest, tilts), stored vs now at most
//! 2.3e-14 for the pre-optimisation fixtures.
//! Scenarios with the `constrained` allocator are left out: its
//! interior-point solver stops at a tolerance (1e-8), so a last-bit change
//! of its input moves its output by that much, whichever path computed it.

use std::path::Path;

use hmauv_model::{Evaluation, Vehicle};
use hmauv_scenarios::Scenario;
use hmauv_scenarios::timeseries_csv;
use hmauv_scenarios::{Setup, run};

use hmauv_testkit::paths::workspace_root as root;

/// The scenarios compared, with the folder of their fixture (module docs).
const CASES: [(&str, &str); 9] = [
    ("scenarios/spiral.toml", TIMING),
    ("scenarios/spiral_feedforward.toml", TIMING),
    ("scenarios/spiral_quaternion.toml", TIMING),
    ("scenarios/spiral_pi16.toml", TIMING),
    ("scenarios/station_keeping_current.toml", TIMING),
    ("scenarios/helix.toml", TIMING),
    ("scenarios/step_yaw.toml", TIMING),
    ("scenarios/acrobatic_loop.toml", PRE_OPTIMISATION),
    ("bench/python/spiral_check.toml", PRE_OPTIMISATION),
];

/// The cap on the measured part of the tolerance: a run that moves by more
/// than 1e-9 under a one-ulp change of one parameter cannot tell a
/// regression from rounding, so its bound stops loosening there (and such a
/// run fails unless it agrees to 1e-9 anyway).
const SENSITIVITY_CAP: f64 = 1e-9;

/// Output of the code before the hot-path optimisation (ideal actuators).
const PRE_OPTIMISATION: &str = "pre_optimisation";
/// Output of the code at the actuator-timing change (dynamic actuators).
const TIMING: &str = "actuator_timing";

/// The required agreement of the fast path with the reference.
const REL_TOL: f64 = 1e-12;

const GROUPS: [(&str, [&str; 3], bool); 10] = [
    ("position", ["x", "y", "z"], false),
    ("attitude", ["phi", "theta", "psi"], true),
    ("linear velocity", ["u", "v", "w"], false),
    ("angular velocity", ["p", "q", "r"], false),
    ("force", ["tau_x", "tau_y", "tau_z"], false),
    ("moment", ["tau_k", "tau_m", "tau_n"], false),
    (
        "commanded force",
        ["tau_cmd_x", "tau_cmd_y", "tau_cmd_z"],
        false,
    ),
    (
        "commanded moment",
        ["tau_cmd_k", "tau_cmd_m", "tau_cmd_n"],
        false,
    ),
    ("thrust", ["thrust_1", "thrust_2", "thrust_3"], false),
    ("tilt", ["tilt_1", "tilt_2", "tilt_3"], true),
];

/// A time-series CSV as (header, rows).
fn parse(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .filter(|l| !l.is_empty())
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    (header, rows)
}

/// The run's time series, logged at every control period, with the plant
/// evaluated as given and, when `nudge_x_u`, its surge damping X_u changed
/// by one ulp.
fn run_series(
    sc: &Scenario,
    evaluation: Evaluation,
    nudge_x_u: bool,
) -> (Vec<String>, Vec<Vec<f64>>) {
    let setup = Setup::from_scenario(sc).unwrap();
    let nominal = setup.plant().vehicle();
    let mut params = nominal.params().clone();
    if nudge_x_u {
        params.damping.linear[0] *= 1.0 + f64::EPSILON;
    }
    let vehicle = Vehicle::new(params, "<nudged>")
        .unwrap()
        .with_coriolis(nominal.coriolis_model())
        .with_evaluation(evaluation);
    let plant = setup.plant().clone().with_vehicle(vehicle);
    let setup = setup.with_plant(plant).unwrap();
    let mut log = Vec::new();
    run(&setup, Some(&mut log)).unwrap();
    parse(&String::from_utf8(timeseries_csv(&log)).unwrap())
}

/// The worst group deviation (module docs) of `b` from `a`, with its name.
fn worst_group_deviation(header: &[String], a: &[Vec<f64>], b: &[Vec<f64>]) -> (f64, &'static str) {
    assert_eq!(a.len(), b.len(), "row count");
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let mut worst = (0.0_f64, "");
    for (group, names, angular) in GROUPS {
        let idx = names.map(col);
        let scale = if angular {
            core::f64::consts::PI
        } else {
            a.iter()
                .flat_map(|r| idx.iter().map(move |&j| r[j].abs()))
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE)
        };
        let mut dev = 0.0_f64;
        for (ra, rb) in a.iter().zip(b) {
            assert!(
                ra[0].to_bits() == rb[0].to_bits(),
                "time column differs: {} vs {}",
                ra[0],
                rb[0]
            );
            for &j in &idx {
                let mut d = ra[j] - rb[j];
                if angular {
                    d = d.rem_euclid(core::f64::consts::TAU);
                    d = d.min(core::f64::consts::TAU - d);
                }
                dev = dev.max(d.abs());
            }
        }
        if dev / scale > worst.0 {
            worst = (dev / scale, group);
        }
    }
    worst
}

/// Fast against the textbook evaluation of the dynamics, same code
/// otherwise, on every case.
#[test]
fn val_fast_dynamics_match_reference_evaluation() {
    for (file, _) in CASES {
        let sc = Scenario::load(&root().join(file)).unwrap();
        let (h, fast) = run_series(&sc, Evaluation::Fast, false);
        let (_, reference) = run_series(&sc, Evaluation::Reference, false);
        let (_, nudged) = run_series(&sc, Evaluation::Reference, true);
        let sensitivity = worst_group_deviation(&h, &reference, &nudged).0;
        let tol = REL_TOL.max((10.0 * sensitivity).min(SENSITIVITY_CAP));
        let (dev, group) = worst_group_deviation(&h, &reference, &fast);
        eprintln!(
            "{file}: fast vs reference {dev:.2e} ({group}); one-ulp sensitivity {sensitivity:.2e}"
        );
        assert!(
            dev <= tol,
            "{file}: fast vs reference evaluation deviate by {dev:.2e} ({group}) > {tol:.2e}"
        );
    }
}

/// Today's runs against the stored output (module docs).
#[test]
fn regress_matches_stored_output() {
    for (file, folder) in CASES {
        let sc = Scenario::load(&root().join(file)).unwrap();
        let name = Path::new(file).file_stem().unwrap().to_str().unwrap();
        let fixture = root()
            .join("crates/scenarios/tests/fixtures")
            .join(folder)
            .join(format!("{name}.csv"));
        let (h_old, old) = parse(&std::fs::read_to_string(&fixture).unwrap());
        let (h, now) = run_series(&sc, Evaluation::Fast, false);
        let (_, nudged) = run_series(&sc, Evaluation::Fast, true);
        let sensitivity = worst_group_deviation(&h, &now, &nudged).0;
        let tol = REL_TOL.max((10.0 * sensitivity).min(SENSITIVITY_CAP));
        // Most fixtures predate the wrapped angle-error columns, which the
        // log appends after the 37 columns they hold (and which are
        // computed from η and η_d, compared here); a fixture written since
        // holds them too.
        assert_eq!(h_old[..], h[..h_old.len()], "{name}: columns");
        let extra = &h[h_old.len()..];
        assert!(
            extra.is_empty() || extra == ["e_phi", "e_theta", "e_psi"],
            "{name}: columns {extra:?}"
        );
        // The fixture holds every 200th row and the last one.
        let mut picked: Vec<Vec<f64>> = now.iter().step_by(200).cloned().collect();
        picked.push(now.last().unwrap().clone());
        let picked: Vec<Vec<f64>> = picked
            .into_iter()
            .map(|r| r[..h_old.len()].to_vec())
            .collect();
        let (dev, group) = worst_group_deviation(&h_old, &old, &picked);
        eprintln!(
            "{name}: now vs {folder} {dev:.2e} ({group}); one-ulp sensitivity {sensitivity:.2e}"
        );
        assert!(
            dev <= tol,
            "{name}: deviates from the {folder} output by {dev:.2e} ({group}) > {tol:.2e}"
        );
    }
}
