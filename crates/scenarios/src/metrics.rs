//! Tracking-error metrics per DOF, accumulated online (no log needed).
//!
//! For each DOF i with error e_i = η_d,i − η_i (angles wrapped to (−π, π]),
//! sampled at the control instants t_k:
//!
//! * RMS = √(mean e²), max |e|;
//! * NRMSE_range = RMS / (max η_d − min η_d) — the range of the desired
//!   signal (unwrapped), the metric this workspace uses for the paper's
//!   "rotational error below 5 %";
//! * NRMSE_rms = RMS / √(mean η_d²);
//! * ISE = Σ e² Δt (integrated squared error, rectangle rule at the control
//!   rate).
//!
//! The same are kept for the samples with t ≥ `transient_s` (the window
//! after the initial transient; the scenario states it).

use hmauv_model::frames::wrap_angle;
use hmauv_model::{AttitudeQuat, Dof, EulerZyx, NedPose, PerDof};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, Default)]
struct Acc {
    n: u64,
    sum_e2: f64,
    max_abs_e: f64,
    sum_d2: f64,
    d_min: f64,
    d_max: f64,
}

impl Acc {
    fn push(&mut self, e: f64, d: f64) {
        if self.n == 0 {
            self.d_min = d;
            self.d_max = d;
        }
        self.n += 1;
        self.sum_e2 += e * e;
        self.max_abs_e = self.max_abs_e.max(e.abs());
        self.sum_d2 += d * d;
        self.d_min = self.d_min.min(d);
        self.d_max = self.d_max.max(d);
    }

    fn finish(&self, dt_s: f64) -> DofMetrics {
        if self.n == 0 {
            return DofMetrics::default();
        }
        let n = self.n as f64;
        let rms = (self.sum_e2 / n).sqrt();
        let range = self.d_max - self.d_min;
        let d_rms = (self.sum_d2 / n).sqrt();
        DofMetrics {
            rms,
            max_abs: self.max_abs_e,
            nrmse_range: if range > 0.0 { rms / range } else { f64::NAN },
            nrmse_rms: if d_rms > 0.0 { rms / d_rms } else { f64::NAN },
            ise: self.sum_e2 * dt_s,
            samples: self.n,
        }
    }
}

/// One DOF's metrics (m or rad; NRMSE dimensionless; ISE m²·s or rad²·s).
/// NRMSE is NaN when the desired signal is constant (no scale to
/// normalise by).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DofMetrics {
    /// Root-mean-square error.
    pub rms: f64,
    /// Largest |e|.
    pub max_abs: f64,
    /// RMS / range of η_d.
    pub nrmse_range: f64,
    /// RMS / RMS of η_d.
    pub nrmse_rms: f64,
    /// Σ e² Δt.
    pub ise: f64,
    /// Number of samples.
    pub samples: u64,
}

/// All six DOFs, over the whole run and after the transient.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Start of the after-transient window, s.
    pub transient_s: f64,
    /// Per DOF (x, y, z, φ, θ, ψ), whole run.
    pub whole: PerDof<DofMetrics>,
    /// Per DOF, t ≥ `transient_s`.
    pub after_transient: PerDof<DofMetrics>,
    /// The attitude error as one angle, 2·acos|q_d·q| (rad), whole run:
    /// independent of the Euler representation, so meaningful through
    /// θ = ±90° where the per-angle errors are not. NRMSE fields are NaN.
    pub attitude_angle: DofMetrics,
    /// The same, t ≥ `transient_s`.
    pub attitude_angle_after_transient: DofMetrics,
}

impl Metrics {
    /// The largest NRMSE_range over the three rotational DOFs, after the
    /// transient: the number compared with the paper's 5 %. DOFs with a
    /// constant desired signal (NaN) are skipped; NaN if all are.
    pub fn rotational_nrmse_range_max(&self) -> f64 {
        rotational_nrmse_range_max(&self.after_transient)
    }
    /// The largest RMS over the three translational DOFs after the
    /// transient, m (the paper claims zero).
    pub fn translational_rms_max_m(&self) -> f64 {
        translational_rms_max_m(&self.after_transient)
    }
}

/// The largest NRMSE_range over φ, θ, ψ of a window's metrics (a DOF whose
/// NRMSE is NaN, i.e. whose desired signal is constant, is skipped; NaN if
/// all are).
pub fn rotational_nrmse_range_max(w: &PerDof<DofMetrics>) -> f64 {
    Dof::ROTATIONAL
        .iter()
        .map(|&d| w[d].nrmse_range)
        .fold(f64::NAN, f64::max)
}

/// The largest RMS over x, y, z of a window's metrics, m.
pub fn translational_rms_max_m(w: &PerDof<DofMetrics>) -> f64 {
    Dof::TRANSLATIONAL
        .iter()
        .map(|&d| w[d].rms)
        .fold(f64::NAN, f64::max)
}

/// Online accumulator of [`Metrics`].
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    transient_s: f64,
    dt_s: f64,
    whole: [Acc; 6],
    after: [Acc; 6],
    angle: Acc,
    angle_after: Acc,
}

impl MetricsAccumulator {
    /// Samples every `dt_s` seconds; the window starts at `transient_s`.
    pub fn new(dt_s: f64, transient_s: f64) -> Self {
        Self {
            transient_s,
            dt_s,
            whole: [Acc::default(); 6],
            after: [Acc::default(); 6],
            angle: Acc::default(),
            angle_after: Acc::default(),
        }
    }

    /// The error e = η_d − η with angles wrapped to (−π, π].
    #[inline]
    pub fn pose_error(eta_d: &NedPose, eta: &NedPose) -> PerDof<f64> {
        PerDof(Dof::ALL.map(|d| {
            let e = eta_d[d] - eta[d];
            if d.is_rotational() { wrap_angle(e) } else { e }
        }))
    }

    /// Adds the sample at time t: desired and actual η, and the attitude
    /// error angle (rad, see [`attitude_error_angle`]).
    #[inline]
    pub fn push(&mut self, t_s: f64, eta_d: &NedPose, eta: &NedPose, angle_rad: f64) {
        let e = Self::pose_error(eta_d, eta);
        let after = t_s >= self.transient_s;
        for d in Dof::ALL {
            let i = d.index();
            self.whole[i].push(e[d], eta_d[d]);
            if after {
                self.after[i].push(e[d], eta_d[d]);
            }
        }
        self.angle.push(angle_rad, 0.0);
        if after {
            self.angle_after.push(angle_rad, 0.0);
        }
    }

    /// The metrics so far.
    pub fn finish(&self) -> Metrics {
        Metrics {
            transient_s: self.transient_s,
            whole: PerDof(self.whole.map(|a| a.finish(self.dt_s))),
            after_transient: PerDof(self.after.map(|a| a.finish(self.dt_s))),
            attitude_angle: self.angle.finish(self.dt_s),
            attitude_angle_after_transient: self.angle_after.finish(self.dt_s),
        }
    }
}

/// The rotation angle between the desired attitude (zyx Euler η_d) and the
/// actual one (a unit quaternion): 2·acos|q_d · q| ∈ [0, π] (the geodesic
/// distance on SO(3); |·| because q and −q are the same attitude).
#[inline]
pub fn attitude_error_angle(desired: &EulerZyx, actual: &AttitudeQuat) -> f64 {
    let qd = AttitudeQuat::from_euler(desired);
    let d = qd
        .quaternion()
        .coords
        .dot(&actual.quaternion().coords)
        .abs()
        .min(1.0);
    2.0 * d.acos()
}
