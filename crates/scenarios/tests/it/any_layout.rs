//! The closed loop on a layout other than the paper's three thrusters: the
//! BlueROV2 Heavy's eight fixed thrusters (`vehicles/bluerov2_heavy.toml`).
//!
//! Evidence: the wrench the log says was applied is recomputed here from
//! the logged thrusts and the file's positions and directions (τ = Σ f_i
//! [d̂_i; r_i × d̂_i], Fossen 2021 Eq. 11.3, written out independently of
//! the allocator crate's B); the CSV has one thrust and one tilt column
//! per thruster; the refusals name the file and the field.

// Exact comparisons on purpose: the CSV's shortest round-trip floats parse
// back to the logged bits, a fixed thruster's tilt is exactly 0, and a
// halved limit is one multiplication.
#![allow(clippy::float_cmp)]

use hmauv_scenarios::{CSV_HEADER, csv_header, timeseries_csv};
use hmauv_scenarios::{LogRow, Scenario, ScenarioError, Setup, run};
use hmauv_testkit::paths;

/// A short BlueROV2 scenario: 20 s of station keeping in a current, with
/// `controller` and `allocator`, ideal actuators (the logged thrusts are
/// then the ones applied over the period).
fn scenario(controller: &str, allocator: &str, actuators: &str) -> Result<Scenario, ScenarioError> {
    let text = format!(
        r#"
[scenario]
name = "bluerov2_layout_check"
description = "BlueROV2 Heavy, 20 s of station keeping in a current"
vehicle = "../vehicles/bluerov2_heavy.toml"
duration_s = 20.0
transient_s = 5.0

[trajectory]
kind = "station_keeping"
pose = [0.0, 0.0, 5.0, 0.0, 0.0, 0.3]

[simulation]
integrator = "rk4"
dt_s = 0.001
control_period_s = 0.01

{controller}

[allocation]
allocator = "{allocator}"
actuators = "{actuators}"

[current]
kind = "constant"
velocity_ned_m_s = [0.2, -0.1, 0.0]
"#
    );
    Scenario::from_toml_str(
        &text,
        "bluerov2_layout_check.toml",
        &paths::workspace_root().join("scenarios"),
    )
}

const PID: &str = r#"[controller]
kind = "pid"
anti_windup = "authority"
gains = { source = "pole_placement", omega_n_rad_s = 1.5, zeta = 1.0, integral_ratio = 5.0 }"#;

/// The BlueROV2's eight thrusters as the file gives them: position and
/// (unnormalised) direction.
fn bluerov2_thrusters() -> Vec<([f64; 3], [f64; 3])> {
    let text = std::fs::read_to_string(paths::vehicle("bluerov2_heavy.toml")).unwrap();
    let doc: toml::Table = toml::from_str(&text).unwrap();
    let list = doc["thrusters"]["thruster"].as_array().unwrap();
    let vec3 = |v: &toml::Value| -> [f64; 3] {
        let a = v.as_array().unwrap();
        std::array::from_fn(|i| a[i].as_float().unwrap())
    };
    list.iter()
        .map(|t| (vec3(&t["position_m"]), vec3(&t["direction"])))
        .collect()
}

/// The largest gap between the wrench `row` says was applied and τ = Σ f_i
/// [d̂_i; r_i × d̂_i] (Fossen 2021 Eq. 11.3) of its logged thrusts on
/// `thrusters` (position, unnormalised direction), relative to the applied
/// wrench's largest component (at least 1).
fn applied_wrench_gap(row: &LogRow, thrusters: &[([f64; 3], [f64; 3])]) -> f64 {
    let mut tau = [0.0; 6];
    for (i, (r, d)) in thrusters.iter().enumerate() {
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let d = d.map(|x| x / n);
        let f = row.actuators.thrust_n[i];
        let m = [
            r[1] * d[2] - r[2] * d[1],
            r[2] * d[0] - r[0] * d[2],
            r[0] * d[1] - r[1] * d[0],
        ];
        for k in 0..3 {
            tau[k] += f * d[k];
            tau[k + 3] += f * m[k];
        }
    }
    let scale = row.tau_applied.0.amax().max(1.0);
    tau.iter()
        .zip(row.tau_applied.0.iter())
        .map(|(t, applied)| (t - applied).abs() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn val_three_thruster_header_is_unchanged() {
    let three: Vec<String> = CSV_HEADER.iter().map(|c| (*c).to_owned()).collect();
    assert_eq!(csv_header(3), three);
    let eight = csv_header(8);
    assert_eq!(eight.len(), CSV_HEADER.len() + 10);
    assert_eq!(eight[25], "thrust_1");
    assert_eq!(eight[32], "thrust_8");
    assert_eq!(eight[33], "tilt_1");
    assert_eq!(eight[40], "tilt_8");
    assert_eq!(eight[41], "tau_cmd_x");
}

/// With ideal actuators the wrench applied over a period is B f of the
/// logged thrusts; recomputed here from the file's geometry it agrees to
/// rounding (1e-9 relative to the largest wrench component: B has entries
/// of order 1 and eight terms are summed, so rounding is ~1e-15 of it).
#[test]
fn val_bluerov2_applied_wrench_is_the_logged_thrusts() {
    let sc = scenario(PID, "exact", "ideal").expect("scenario");
    let setup = Setup::from_scenario(&sc).expect("set-up");
    let mut log = Vec::new();
    let result = run(&setup, Some(&mut log)).expect("run");
    assert_eq!(result.control_steps, 2000);
    let thrusters = bluerov2_thrusters();
    assert_eq!(thrusters.len(), 8);
    let mut largest = 0.0_f64;
    for row in &log {
        assert_eq!(row.actuators.thrust_n.len(), 8);
        assert_eq!(row.actuators.tilt_rad.len(), 8);
        for (i, tilt) in row.actuators.tilt_rad.iter().enumerate() {
            assert_eq!(*tilt, 0.0, "a fixed thruster's tilt (thruster {i})");
        }
        largest = largest.max(applied_wrench_gap(row, &thrusters));
    }
    assert!(largest < 1e-9, "applied wrench vs B f: {largest:e}");
    // It holds the pose against the current once the integral has taken
    // the drag (poles at 1.5 rad/s, integral ratio 5: 20 s are six of the
    // integral's time constants, 5/1.5 s, so ~e^-6 of the start remains).
    let eta = result.final_eta.0;
    assert!((eta[2] - 5.0).abs() < 0.01, "depth {}", eta[2]);
    assert!(eta[0].abs() < 0.01 && eta[1].abs() < 0.01, "{eta:?}");
    assert!((eta[5] - 0.3).abs() < 0.01, "heading {}", eta[5]);
}

#[test]
fn val_bluerov2_csv_logs_every_thruster() {
    let sc = scenario(PID, "constrained", "dynamic").expect("scenario");
    let setup = Setup::from_scenario(&sc).expect("set-up");
    let mut log = Vec::new();
    run(&setup, Some(&mut log)).expect("run");
    let text = String::from_utf8(timeseries_csv(&log)).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, csv_header(8));
    let mut rows = 0;
    for line in lines {
        let values: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(values.len(), header.len());
        for (j, v) in values[25..33].iter().enumerate() {
            assert_eq!(*v, log[rows].actuators.thrust_n[j]);
            // Within the T200's limits (the file's thrust_max_n, thrust_min_n).
            assert!(
                (-40.207265..=50.013915).contains(v),
                "thrust_{} = {v}",
                j + 1
            );
        }
        rows += 1;
    }
    assert_eq!(rows, log.len());
}

/// The NMPC plans the BlueROV2's eight fixed thrusters: every thruster's
/// command reaches the plant (ideal actuators: the logged thrusts are the
/// commands), within the file's limits, tilts exactly 0, and the wrench
/// applied is B f of the logged thrusts recomputed from the file's geometry
/// (as `val_bluerov2_applied_wrench_is_the_logged_thrusts`, same 1e-9).
/// Without an observer the NMPC does not know the current, so it holds the
/// pose with an offset (no integral action): measured at 20 s 8.9 mm in x,
/// 4.6 mm in y, 4.3 mm in depth and 15.5 mrad in heading; the bounds (2 cm,
/// 1 cm, 0.03 rad) are about twice that: the pose is held, not drifting.
#[test]
fn val_nmpc_plans_the_bluerov2_thrusters() {
    let nmpc = r#"[controller]
kind = "nmpc"
horizon_s = 1.0
stage_s = 0.1
substeps = 2
eta_weight = [4000.0, 4000.0, 4000.0, 400.0, 400.0, 400.0]
nu_weight = [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]
thrust_rate_weight = 0.01
tilt_rate_weight = 0.01
terminal_factor = 1.0
max_iterations = 60
tolerance = 1e-5
lbfgs_memory = 20"#;
    let sc = scenario(nmpc, "exact", "ideal").expect("the file itself is valid");
    let setup = Setup::from_scenario(&sc).expect("the NMPC plans any layout");
    let layout = setup.plant().layout().expect("thrusters").clone();
    assert_eq!(layout.len(), 8);
    let mut log = Vec::new();
    let result = run(&setup, Some(&mut log)).expect("run");
    assert_eq!(result.control_steps, 2000);
    assert_eq!(result.solver.expect("solver statistics").solves, 2000);
    let thrusters = bluerov2_thrusters();
    let mut largest = 0.0_f64;
    let mut moved = [false; 8];
    for row in &log {
        assert_eq!(row.actuators.thrust_n.len(), 8);
        for (i, t) in layout.thrusters().iter().enumerate() {
            let f = row.actuators.thrust_n[i];
            assert!(
                f >= t.thrust_min_n() && f <= t.thrust_max_n(),
                "t = {}: thrust_{} = {f}",
                row.t_s,
                i + 1
            );
            assert_eq!(row.actuators.tilt_rad[i], 0.0, "a fixed thruster's tilt");
            moved[i] |= f != 0.0;
        }
        largest = largest.max(applied_wrench_gap(row, &thrusters));
    }
    assert!(largest < 1e-9, "applied wrench vs B f: {largest:e}");
    assert_eq!(moved, [true; 8], "every thruster is commanded");
    let eta = result.final_eta.0;
    assert!((eta[2] - 5.0).abs() < 0.01, "depth {}", eta[2]);
    assert!(eta[0].abs() < 0.02 && eta[1].abs() < 0.02, "{eta:?}");
    assert!((eta[5] - 0.3).abs() < 0.03, "heading {}", eta[5]);
}

#[test]
fn val_paper_allocators_refuse_other_layouts_naming_the_file_and_field() {
    for allocator in ["as_published", "paper_corrected"] {
        let sc = scenario(PID, allocator, "dynamic").expect("the file itself is valid");
        let msg = Setup::from_scenario(&sc).unwrap_err().to_string();
        assert!(!msg.contains('\n'), "{msg}");
        assert!(
            msg.starts_with("bluerov2_layout_check.toml: allocation.allocator: "),
            "{msg}"
        );
        assert!(msg.contains(allocator), "{msg}");
        assert!(msg.contains("8 thrusters"), "{msg}");
    }
}

/// A per-thruster list for three thrusters is refused on eight; a uniform
/// thrust-limit change applies to all of them.
#[test]
fn val_perturbing_other_layouts() {
    let sc = scenario(PID, "exact", "dynamic").expect("scenario");
    let setup = Setup::from_scenario(&sc).expect("set-up");
    let plant = setup.plant();
    let mut p = hmauv_scenarios::PlantPerturbation::thrust_limits(0.5);
    let halved = plant.perturbed(&p).expect("uniform");
    for (a, b) in halved
        .layout()
        .unwrap()
        .thrusters()
        .iter()
        .zip(plant.layout().unwrap().thrusters())
    {
        assert_eq!(a.thrust_max_n(), 0.5 * b.thrust_max_n());
        assert_eq!(a.thrust_min_n(), 0.5 * b.thrust_min_n());
    }
    p.thrust_limit_scale = hmauv_scenarios::ThrusterScales::from_slice(&[1.0, 0.5, 1.0]).unwrap();
    let msg = plant.perturbed(&p).unwrap_err().to_string();
    assert!(
        msg.contains("thrust_limit_scale") && msg.contains("8"),
        "{msg}"
    );
    p = hmauv_scenarios::PlantPerturbation::NONE;
    p.time_constant_scale = hmauv_scenarios::ThrusterScales::from_slice(&[2.0; 3]).unwrap();
    let msg = plant.perturbed(&p).unwrap_err().to_string();
    assert!(msg.contains("time_constant_scale"), "{msg}");
}
