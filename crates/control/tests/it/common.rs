//! Shared fixtures of the NMPC tests: the HM-AUV's B, the default vehicle,
//! a moving reference and a plan inside the box.

use hmauv_alloc::ActuatorState;
use hmauv_control::{Reference, ReferencePreview};
use hmauv_model::PerThruster;
use hmauv_model::{NedPose, NedPoseAccel, NedPoseRate, Vehicle};
use nalgebra::{DMatrix, Vector3, Vector6};

/// B of the default layout, written out from the geometry (right and left
/// at (0.10, ±0.15, 0) tilting about y: force in x–z; tail at (−0.45, 0, 0)
/// tilting about x: force in y–z), column = [ê; r × ê] (Fossen 2021,
/// Eq. 11.3).
pub fn hm_auv_b() -> DMatrix<f64> {
    let thrusters = [
        (Vector3::new(0.10, 0.15, 0.0), Vector3::x(), Vector3::z()),
        (Vector3::new(0.10, -0.15, 0.0), Vector3::x(), Vector3::z()),
        (Vector3::new(-0.45, 0.0, 0.0), Vector3::y(), Vector3::z()),
    ];
    let mut b = DMatrix::zeros(6, 6);
    for (i, (r, ea, eb)) in thrusters.iter().enumerate() {
        for (k, e) in [ea, eb].iter().enumerate() {
            let m = r.cross(e);
            for j in 0..3 {
                b[(j, 2 * i + k)] = e[j];
                b[(j + 3, 2 * i + k)] = m[j];
            }
        }
    }
    b
}

/// The bundled default vehicle (`vehicles/hm_auv.toml`).
pub fn vehicle() -> Vehicle {
    Vehicle::load(&hmauv_testkit::paths::vehicle("hm_auv.toml")).expect("vehicle")
}

/// A moving reference: constant rates from a pose.
pub struct Ramp;

impl ReferencePreview for Ramp {
    fn reference_at(&self, t: f64) -> Reference {
        let v = [0.3, -0.1, 0.2, 0.4, -0.2, 0.25];
        let p0 = [0.1, -0.2, 0.3, 0.2, -0.3, 1.0];
        Reference {
            eta_d: NedPose(Vector6::from_fn(|i, _| p0[i] + v[i] * t)),
            eta_d_dot: NedPoseRate(Vector6::from_column_slice(&v)),
            eta_d_ddot: NedPoseAccel(Vector6::zeros()),
        }
    }
}

/// A plan of `n` variables strictly inside the box, varied over the stages.
pub fn interior_plan(n: usize) -> Vec<f64> {
    (0..n)
        .map(|j| 0.6 * ((j as f64) * 0.37 + 0.2).sin())
        .collect()
}

/// The thrusters' state from per-thruster slices.
pub fn state(thrust_n: &[f64], tilt_rad: &[f64]) -> ActuatorState {
    ActuatorState {
        thrust_n: PerThruster::from_slice(thrust_n).expect("at most MAX_THRUSTERS"),
        tilt_rad: PerThruster::from_slice(tilt_rad).expect("at most MAX_THRUSTERS"),
    }
}
