//! One harness for closed-loop tests: a scenario, an expectation with its
//! reason, and the run's result held to it.

use hmauv_scenarios::{RunResult, Scenario, run};

use super::load;

/// Bounds a run must meet. Every bound is optional; `why` says where the
/// numbers come from (a hand computation, the paper, a stated margin) and is
/// printed with any failure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Expectation {
    /// Largest translational RMS after the transient, m.
    pub max_translational_rms_m: Option<f64>,
    /// Largest rotational NRMSE (by range) after the transient.
    pub max_rotational_nrmse: Option<f64>,
    /// Largest RMS attitude-error angle after the transient, rad.
    pub max_attitude_angle_rms_rad: Option<f64>,
    /// Largest |e| of any DOF after the transient (m for x, y, z; rad for
    /// φ, θ, ψ).
    pub max_abs_error: Option<f64>,
    /// Where the bounds come from.
    pub why: &'static str,
}

impl Expectation {
    /// Only that the run completes.
    pub const fn completes(why: &'static str) -> Self {
        Self {
            max_translational_rms_m: None,
            max_rotational_nrmse: None,
            max_attitude_angle_rms_rad: None,
            max_abs_error: None,
            why,
        }
    }
}

/// Runs `scenario` and checks `expect`; returns the result for further
/// checks. Panics with the scenario file, the metric, its value, the bound
/// and the reason when a bound is missed or the run fails.
pub fn check_run(scenario: &Scenario, expect: &Expectation) -> RunResult {
    let setup = load::setup(scenario);
    let r = run(&setup, None).unwrap_or_else(|e| {
        panic!(
            "{}: run failed: {e} (expected: {})",
            scenario.file, expect.why
        )
    });
    let m = &r.metrics;
    for (name, value, bound) in [
        (
            "translational RMS (m)",
            m.translational_rms_max_m(),
            expect.max_translational_rms_m,
        ),
        (
            "rotational NRMSE",
            m.rotational_nrmse_range_max(),
            expect.max_rotational_nrmse,
        ),
        (
            "attitude-angle RMS (rad)",
            m.attitude_angle_after_transient.rms,
            expect.max_attitude_angle_rms_rad,
        ),
        (
            "largest |e| of any DOF",
            // A NaN in any DOF makes the maximum NaN (and the check fail).
            m.after_transient
                .iter()
                .map(|d| d.max_abs)
                .fold(0.0, |a: f64, x| {
                    if a.is_nan() || x.is_nan() {
                        f64::NAN
                    } else {
                        a.max(x)
                    }
                }),
            expect.max_abs_error,
        ),
    ] {
        if let Some(b) = bound {
            // `value <= b` is false for NaN: a NaN metric fails.
            assert!(
                value <= b,
                "{}: {name} = {value:e} exceeds {b:e} ({})",
                scenario.file,
                expect.why
            );
        }
    }
    r
}
