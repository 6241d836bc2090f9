//! The BlueROV2 Heavy's bundled scenarios (`scenarios/bluerov2_*.toml`)
//! flown to completion with each wrench controller: on the spiral the
//! bundled files of the PID, PID + feedforward and sliding mode
//! (`bluerov2_spiral{,_feedforward,_sliding_mode}.toml`); in station keeping
//! the file's PID and the other two with the settings of
//! `spiral_feedforward.toml` and `spiral_sliding_mode.toml`. Each is held to
//! bounds twice the RMS errors measured when the files were written (the
//! numbers are in the files' comments), so that a change that makes the
//! BlueROV2 fly worse is seen.

use crate::kit::harness::{Expectation, check_run};
use hmauv_scenarios::Scenario;
use hmauv_testkit::paths;

const FEEDFORWARD: &str = r#"[controller]
kind = "pid_feedforward"
derivative = "tracking"
anti_windup = "authority"
gains = { source = "pole_placement", omega_n_rad_s = 2.0, zeta = 1.0, integral_ratio = 5.0 }
"#;

const SLIDING_MODE: &str = r#"[controller]
kind = "sliding_mode"
lambda_rad_s = 2.0
uncertainty_accel = 0.2
boundary_layer = 0.1
switching_bound = { cg_cb_offset_m = 0.005, coefficient_rel = 0.1, margin = 1.25 }
"#;

/// The bundled file with its `[controller]` table replaced by `controller`
/// (`None`: as it is).
fn with_controller(file: &str, controller: Option<&str>) -> Scenario {
    let path = paths::scenario(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let text = match controller {
        None => text,
        Some(c) => {
            let start = text.find("[controller]").expect("a [controller] table");
            let end = start
                + text[start..]
                    .find("\n[allocation]")
                    .expect("then [allocation]");
            format!("{}{c}{}", &text[..start], &text[end..])
        }
    };
    Scenario::from_toml_str(&text, file, &paths::workspace_root().join("scenarios"))
        .unwrap_or_else(|e| panic!("{file}: {e}"))
}

fn bounds(trans_m: f64, rot: f64, why: &'static str) -> Expectation {
    Expectation {
        max_translational_rms_m: Some(trans_m),
        max_rotational_nrmse: Some(rot),
        ..Expectation::completes(why)
    }
}

#[test]
fn regress_bluerov2_spiral_with_each_wrench_controller() {
    for (file, expect) in [
        (
            "bluerov2_spiral.toml",
            bounds(
                0.17,
                0.39,
                "measured 0.0866 m and 0.194 (pitch), twice that",
            ),
        ),
        (
            "bluerov2_spiral_feedforward.toml",
            bounds(0.0046, 0.0054, "measured 0.0023 m and 0.0027, twice that"),
        ),
        (
            "bluerov2_spiral_sliding_mode.toml",
            bounds(0.0022, 2.0e-4, "measured 0.0011 m and 1.0e-4, twice that"),
        ),
    ] {
        let r = check_run(&with_controller(file, None), &expect);
        assert_eq!(r.control_steps, 8000, "{file}");
        assert_eq!(r.alloc_nan_periods, 0, "{file}");
    }
}

#[test]
fn regress_bluerov2_station_keeping_with_each_wrench_controller() {
    let file = "bluerov2_station_keeping_current.toml";
    for (name, controller, expect) in [
        (
            "pid",
            None,
            bounds(3.8e-4, 8.2e-5, "measured 1.88e-4 m and 4.11e-5, twice that"),
        ),
        (
            "pid_feedforward",
            Some(FEEDFORWARD),
            bounds(5.2e-6, 1.1e-6, "measured 2.57e-6 m and 5.34e-7, twice that"),
        ),
        (
            "sliding_mode",
            Some(SLIDING_MODE),
            // No integral: the boundary layer leaves a steady offset
            // against the current's drag.
            bounds(0.06, 6.0e-4, "measured 0.0299 m and 2.96e-4, twice that"),
        ),
    ] {
        let r = check_run(&with_controller(file, controller), &expect);
        assert_eq!(r.control_steps, 6000, "{name}");
        assert_eq!(r.alloc_nan_periods, 0, "{name}");
    }
}
