//! The sensitivity runs of the report: the spiral's errors against the PID
//! bandwidth, the thrust limit and the servos' tilt-rate limit (the Monte
//! Carlo sweeps are the `study` module's).
//!
//! Every number comes from a run; a failed run is counted (and shown) as
//! failed, never dropped. Runs are independent and collected in a fixed
//! order, so the output is deterministic.

use std::path::Path;

use hmauv_scenarios::{ControllerSpec, GainsSpec};
use hmauv_scenarios::{
    PerturbError, PlantPerturbation, RunError, Scenario, ScenarioError, Setup, SetupError,
    ThrusterScales,
};
use rayon::prelude::*;

use crate::thresholds::CLAIM_THRESHOLD;

/// Which parameter a sensitivity point varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensKind {
    /// Pole-placement ω_n of the PID, rad/s.
    Bandwidth,
    /// Thrust-limit multiplier of every thruster (1: the vehicle file's).
    ThrustLimit,
    /// Tilt-rate-limit multiplier of every servo (1: the vehicle file's).
    TiltRateLimit,
}

impl SensKind {
    /// CSV key.
    pub fn key(self) -> &'static str {
        match self {
            SensKind::Bandwidth => "pid_omega_n_rad_s",
            SensKind::ThrustLimit => "thrust_limit_scale",
            SensKind::TiltRateLimit => "tilt_rate_limit_scale",
        }
    }
}

/// One sensitivity run.
#[derive(Debug, Clone)]
pub struct SensPoint {
    /// What is varied.
    pub kind: SensKind,
    /// Its value.
    pub x: f64,
    /// (rotational NRMSE by range, translational RMS m) after the
    /// transient, or why the run failed.
    pub outcome: Result<(f64, f64), SensError>,
}

/// Why a sensitivity run gave no numbers (a finding in the table).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensError {
    /// The base scenario could not be loaded.
    #[error(transparent)]
    Load(ScenarioError),
    /// The base scenario's controller has no bandwidth to vary.
    #[error("{file}: controller is not a PID")]
    NotPid {
        /// The base scenario.
        file: &'static str,
    },
    /// The changed scenario could not be set up.
    #[error("set-up: {0}")]
    SetUp(#[source] ScenarioError),
    /// The base scenario has no thrusters whose limits could be scaled.
    #[error("{file}: no thrusters")]
    NoThrusters {
        /// The base scenario.
        file: &'static str,
    },
    /// The scaled plant is invalid.
    #[error("set-up: {0}")]
    Perturb(#[source] PerturbError),
    /// The scaled plant does not fit the autopilot.
    #[error("set-up: {0}")]
    Replace(#[source] SetupError),
    /// The run stopped early.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// Damping ratio of the bandwidth sensitivity's pole placement.
pub const SENS_ZETA: f64 = 1.0;
/// Integral pole at −ω_n/α of the bandwidth sensitivity: α.
pub const SENS_INTEGRAL_RATIO: f64 = 5.0;

/// PID bandwidths of the sensitivity, ω_n in rad/s (baseline 2).
pub const BANDWIDTHS: [f64; 10] = [1.1, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0];
/// Thrust-limit multipliers (1 = the vehicle file's limits).
pub const THRUST_SCALES: [f64; 9] = [0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0, 1.25, 1.5];
/// Tilt-rate-limit multipliers (1 = the vehicle file's servo rate): from a
/// quarter of it to eight times, where the servos no longer bind.
pub const TILT_RATE_SCALES: [f64; 8] = [0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 4.0, 8.0];

/// The base of the sensitivity runs: the baseline spiral.
pub const SENS_BASE: &str = crate::runs::SPIRAL;

fn sens_run(root: &Path, kind: SensKind, x: f64) -> Result<(f64, f64), SensError> {
    let mut sc = Scenario::load(&root.join(SENS_BASE)).map_err(SensError::Load)?;
    if kind == SensKind::Bandwidth {
        match &mut sc.spec.controller {
            ControllerSpec::Pid { gains, .. } => {
                *gains = GainsSpec::PolePlacement {
                    omega_n_rad_s: x,
                    zeta: SENS_ZETA,
                    integral_ratio: SENS_INTEGRAL_RATIO,
                }
            }
            _ => return Err(SensError::NotPid { file: SENS_BASE }),
        }
    }
    // `from_scenario` checks the changed scenario first.
    let mut setup = Setup::from_scenario(&sc).map_err(SensError::SetUp)?;
    let scaled = match kind {
        SensKind::Bandwidth => None,
        SensKind::ThrustLimit => Some(PlantPerturbation::thrust_limits(x)),
        SensKind::TiltRateLimit => Some(PlantPerturbation {
            tilt_rate_scale: ThrusterScales::uniform(x),
            ..PlantPerturbation::NONE
        }),
    };
    if let Some(perturbation) = scaled {
        // The plant's actuators saturate at the scaled limits; the
        // allocator keeps the nominal layout, as in the sweeps.
        if setup.plant().layout().is_none() {
            return Err(SensError::NoThrusters { file: SENS_BASE });
        }
        let plant = setup
            .plant()
            .perturbed(&perturbation)
            .map_err(SensError::Perturb)?;
        setup = setup.with_plant(plant).map_err(SensError::Replace)?;
    }
    let r = hmauv_scenarios::run(&setup, None)?;
    Ok((
        r.metrics.rotational_nrmse_range_max(),
        r.metrics.translational_rms_max_m(),
    ))
}

/// Runs the sensitivity points (in parallel; fixed order).
pub fn sensitivity(root: &Path) -> Vec<SensPoint> {
    let pts: Vec<(SensKind, f64)> = BANDWIDTHS
        .iter()
        .map(|&x| (SensKind::Bandwidth, x))
        .chain(THRUST_SCALES.iter().map(|&x| (SensKind::ThrustLimit, x)))
        .chain(
            TILT_RATE_SCALES
                .iter()
                .map(|&x| (SensKind::TiltRateLimit, x)),
        )
        .collect();
    pts.par_iter()
        .map(|&(kind, x)| SensPoint {
            kind,
            x,
            outcome: sens_run(root, kind, x),
        })
        .collect()
}

/// Where the claim changes along a sensitivity axis: for each pair of
/// neighbouring points on opposite sides of the threshold (a failed run
/// counts as not holding), (x₀, x₁, x*) with x* the linear interpolation of
/// the rotational NRMSE to the threshold (None when one side failed).
pub fn crossings(points: &[SensPoint], kind: SensKind) -> Vec<(f64, f64, Option<f64>, bool)> {
    let p: Vec<&SensPoint> = points.iter().filter(|p| p.kind == kind).collect();
    let holds = |p: &SensPoint| p.outcome.as_ref().is_ok_and(|v| v.0 < CLAIM_THRESHOLD);
    let mut out = Vec::new();
    for w in p.windows(2) {
        let (a, b) = (w[0], w[1]);
        if holds(a) != holds(b) {
            // One side below the threshold, the other not: va.0 ≠ vb.0.
            let x = match (&a.outcome, &b.outcome) {
                (Ok(va), Ok(vb)) => {
                    Some(a.x + (CLAIM_THRESHOLD - va.0) * (b.x - a.x) / (vb.0 - va.0))
                }
                _ => None,
            };
            // true: holds above the crossing.
            out.push((a.x, b.x, x, holds(b)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: f64, rot: Option<f64>) -> SensPoint {
        SensPoint {
            kind: SensKind::Bandwidth,
            x,
            outcome: rot
                .map(|r| (r, 0.0))
                .ok_or(SensError::NoThrusters { file: "test" }),
        }
    }

    /// Hand values: 0.06 at x = 2 and 0.04 at x = 3 cross 0.05 at x = 2.5
    /// (holds above); 0.04 then a failed run is a crossing without an
    /// interpolated value (holds below).
    #[test]
    fn val_crossings_hand() {
        let p = [
            pt(1.0, Some(0.08)),
            pt(2.0, Some(0.06)),
            pt(3.0, Some(0.04)),
            pt(4.0, None),
        ];
        let c = crossings(&p, SensKind::Bandwidth);
        assert_eq!(c.len(), 2);
        approx::assert_relative_eq!(c[0].2.unwrap(), 2.5, max_relative = 1e-12);
        assert!(c[0].3);
        approx::assert_relative_eq!(c[1].0, 3.0);
        approx::assert_relative_eq!(c[1].1, 4.0);
        assert!(c[1].2.is_none() && !c[1].3);
        assert!(crossings(&p, SensKind::ThrustLimit).is_empty());
    }
}
