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
//! **A constant desired signal is never skipped.** Its range (or, for a
//! signal that is identically zero, its RMS) is no scale to normalise by;
//! the DOF is then normalised by its fixed scale [`fixed_scale`] instead
//! (1 m for a position, 1 rad for an angle, π for the attitude angle), and
//! [`DofMetrics::nrmse_range_by`] / [`DofMetrics::nrmse_rms_by`] say which
//! normaliser each value used. So every DOF a pass check names has a number,
//! and a level survey's roll error counts against the 5 %.
//!
//! The same are kept for the samples with t ≥ `transient_s` (the window
//! after the initial transient; the scenario states it). A window without
//! samples has NaN metrics (a zero would read as perfect tracking).

use core::f64::consts::PI;

use hmauv_control::Reference;
use hmauv_model::wrap_angle;
use hmauv_model::{AttitudeQuat, Dof, EulerZyx, NedPose, PerDof};
use serde::{Deserialize, Serialize};

/// The fixed scale of a position DOF whose desired signal is constant, m:
/// 1 m, so that its NRMSE is its RMS error in metres (5 % = 5 cm, a
/// twentieth of the default vehicle's 1 m length).
pub const POSITION_SCALE_M: f64 = 1.0;

/// The fixed scale of an Euler angle whose desired signal is constant, rad:
/// 1 rad, so that its NRMSE is its RMS error in radians (5 % = 2.9°).
pub const ANGLE_SCALE_RAD: f64 = 1.0;

/// The fixed scale of the attitude angle 2·acos|q_d·q| (whose "desired
/// signal" is always 0), rad: π, its largest possible value (5 % = 9°).
pub const ATTITUDE_ANGLE_SCALE_RAD: f64 = PI;

/// A signal scale below this fraction of the fixed scale counts as
/// constant: the rounding of a reference that is meant to be constant
/// (1e-9 m or rad) must not become the normaliser.
pub const CONSTANT_FRACTION: f64 = 1e-9;

/// The fixed scale of a DOF: [`POSITION_SCALE_M`] for x, y, z,
/// [`ANGLE_SCALE_RAD`] for φ, θ, ψ.
pub fn fixed_scale(d: Dof) -> f64 {
    if d.is_rotational() {
        ANGLE_SCALE_RAD
    } else {
        POSITION_SCALE_M
    }
}

/// What an NRMSE was divided by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normaliser {
    /// The desired signal's own scale (its range for NRMSE_range, its RMS
    /// for NRMSE_rms).
    #[default]
    Signal,
    /// The DOF's fixed scale (`fixed_scale`): the desired signal is
    /// constant (its scale is below `CONSTANT_FRACTION` of the fixed one).
    FixedScale,
}

/// `rms / signal_scale`, or `rms / fixed` when the signal's scale is below
/// `CONSTANT_FRACTION` of the fixed one; with the normaliser used.
fn normalise(rms: f64, signal_scale: f64, fixed: f64) -> (f64, Normaliser) {
    if signal_scale > CONSTANT_FRACTION * fixed {
        (rms / signal_scale, Normaliser::Signal)
    } else {
        (rms / fixed, Normaliser::FixedScale)
    }
}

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

    /// The metrics; `fixed` is the DOF's fixed scale (module docs).
    fn finish(&self, dt_s: f64, fixed: f64) -> DofMetrics {
        if self.n == 0 {
            return DofMetrics::EMPTY;
        }
        let n = self.n as f64;
        let rms = (self.sum_e2 / n).sqrt();
        let range = self.d_max - self.d_min;
        let d_rms = (self.sum_d2 / n).sqrt();
        let (nrmse_range, nrmse_range_by) = normalise(rms, range, fixed);
        let (nrmse_rms, nrmse_rms_by) = normalise(rms, d_rms, fixed);
        DofMetrics {
            rms,
            max_abs: self.max_abs_e,
            nrmse_range,
            nrmse_rms,
            ise: self.sum_e2 * dt_s,
            samples: self.n,
            nrmse_range_by,
            nrmse_rms_by,
        }
    }
}

/// One DOF's metrics (m or rad; NRMSE dimensionless; ISE m²·s or rad²·s).
/// When the desired signal is constant, NRMSE is by the DOF's fixed scale
/// (module docs) and `nrmse_*_by` says so; every field is NaN for a window
/// without samples.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DofMetrics {
    /// Root-mean-square error.
    pub rms: f64,
    /// Largest |e|.
    pub max_abs: f64,
    /// RMS / range of η_d (or / the fixed scale, see `nrmse_range_by`).
    pub nrmse_range: f64,
    /// RMS / RMS of η_d (or / the fixed scale, see `nrmse_rms_by`).
    pub nrmse_rms: f64,
    /// Σ e² Δt.
    pub ise: f64,
    /// Number of samples.
    pub samples: u64,
    /// What `nrmse_range` was divided by.
    pub nrmse_range_by: Normaliser,
    /// What `nrmse_rms` was divided by.
    pub nrmse_rms_by: Normaliser,
}

impl DofMetrics {
    /// The metrics of a window without samples: NaN (a zero would read as
    /// perfect tracking).
    fn empty() -> DofMetrics {
        Self::EMPTY
    }

    /// No samples: every statistic NaN.
    pub const EMPTY: DofMetrics = DofMetrics {
        rms: f64::NAN,
        max_abs: f64::NAN,
        nrmse_range: f64::NAN,
        nrmse_rms: f64::NAN,
        ise: f64::NAN,
        samples: 0,
        nrmse_range_by: Normaliser::Signal,
        nrmse_rms_by: Normaliser::Signal,
    };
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
    /// θ = ±90° where the per-angle errors are not. Its NRMSE fields are by
    /// `ATTITUDE_ANGLE_SCALE_RAD` (its desired value is always 0).
    pub attitude_angle: DofMetrics,
    /// The same, t ≥ `transient_s`.
    pub attitude_angle_after_transient: DofMetrics,
    /// The position error as one distance ‖p_d − p‖, m, t ≥ `transient_s`
    /// (its NRMSE fields by the 1 m scale).
    #[serde(default = "DofMetrics::empty")]
    pub position_error_after_transient: DofMetrics,
    /// The cross-track error, m, t ≥ `transient_s`: the part of the
    /// position error e = p_d − p across the reference's direction of
    /// motion t̂ = ṗ_d/‖ṗ_d‖, ‖e − (e·t̂) t̂‖ (Fossen 2021, §12.4's
    /// path-tangential frame), at the instants the reference moves faster
    /// than [`CROSS_TRACK_MIN_SPEED_M_S`]; every field NaN (not measured)
    /// when it never does, as for station keeping.
    #[serde(default = "DofMetrics::empty")]
    pub cross_track_after_transient: DofMetrics,
    /// Settling time, s: the earliest sample time from which the position
    /// error stays within [`SETTLE_POSITION_M`] and the attitude angle
    /// within [`SETTLE_ANGLE_RAD`] to the end of the run; NaN when the run
    /// ends outside them (it never settled).
    #[serde(default = "nan")]
    pub settling_time_s: f64,
}

fn nan() -> f64 {
    f64::NAN
}

/// The reference speed below which the cross-track error is not taken: a
/// reference at rest has no direction of motion (1 mm/s, far below any
/// mission's speed and far above the rounding of a held pose's ṗ_d).
pub const CROSS_TRACK_MIN_SPEED_M_S: f64 = 1e-3;

/// The position band of [`Metrics::settling_time_s`], m (5 cm: a tenth of
/// the smallest vehicle's length, the BlueROV2's 0.46 m, rounded down).
pub const SETTLE_POSITION_M: f64 = 0.05;

/// The attitude band of [`Metrics::settling_time_s`], rad (0.05 rad ≈ 2.9°,
/// the paper's 5 % of a 1 rad attitude scale).
pub const SETTLE_ANGLE_RAD: f64 = 0.05;

impl Metrics {
    /// The largest NRMSE_range over the three rotational DOFs, after the
    /// transient: the number compared with the paper's 5 %. Every DOF
    /// counts (a constant desired signal is normalised by its fixed scale);
    /// NaN if any is NaN, so that no DOF drops out of a pass check.
    pub fn rotational_nrmse_range_max(&self) -> f64 {
        rotational_nrmse_range_max(&self.after_transient)
    }
    /// The largest RMS over the three translational DOFs after the
    /// transient, m (the paper claims zero).
    pub fn translational_rms_max_m(&self) -> f64 {
        translational_rms_max_m(&self.after_transient)
    }
}

/// The largest NRMSE_range over φ, θ, ψ of a window's metrics; NaN if any
/// of the three is NaN (an empty window): a DOF is never left out.
pub fn rotational_nrmse_range_max(w: &PerDof<DofMetrics>) -> f64 {
    max_over(Dof::ROTATIONAL.iter().map(|&d| w[d].nrmse_range))
}

/// The largest RMS over x, y, z of a window's metrics, m; NaN if any is.
pub fn translational_rms_max_m(w: &PerDof<DofMetrics>) -> f64 {
    max_over(Dof::TRANSLATIONAL.iter().map(|&d| w[d].rms))
}

/// The largest value, NaN if any value is NaN or there is none (unlike
/// `f64::max`, which drops a NaN and so would drop a DOF from a check).
pub fn max_over(values: impl IntoIterator<Item = f64>) -> f64 {
    let mut it = values.into_iter();
    let Some(first) = it.next() else {
        return f64::NAN;
    };
    it.fold(first, |m, v| {
        if m.is_nan() || v.is_nan() {
            f64::NAN
        } else {
            m.max(v)
        }
    })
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
    position_after: Acc,
    cross_track_after: Acc,
    settle: Settle,
}

/// When the errors last left the settling bands ([`Metrics::settling_time_s`]).
#[derive(Debug, Clone, Copy, Default)]
struct Settle {
    /// The first sample's time (the run's start: settled from it when never outside).
    first_s: Option<f64>,
    /// The last sample outside the bands, and whether the latest sample is.
    last_outside_s: Option<f64>,
    outside_now: bool,
    /// The sample after the last one outside.
    settled_from_s: Option<f64>,
}

impl Settle {
    fn push(&mut self, t_s: f64, inside: bool) {
        self.first_s.get_or_insert(t_s);
        if self.outside_now && inside {
            self.settled_from_s = Some(t_s);
        }
        if !inside {
            self.last_outside_s = Some(t_s);
        }
        self.outside_now = !inside;
    }

    fn finish(&self) -> f64 {
        match (self.first_s, self.last_outside_s, self.outside_now) {
            (None, ..) | (_, _, true) => f64::NAN,
            (Some(first), None, false) => first,
            (Some(_), Some(_), false) => self.settled_from_s.unwrap_or(f64::NAN),
        }
    }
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
            position_after: Acc::default(),
            cross_track_after: Acc::default(),
            settle: Settle::default(),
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

    /// Adds the sample at time t: the reference (η_d, and η̇_d for the
    /// cross-track error), the actual η, and the attitude error angle (rad,
    /// see [`attitude_error_angle`]).
    #[inline]
    pub fn push(&mut self, t_s: f64, reference: &Reference, eta: &NedPose, angle_rad: f64) {
        let eta_d = &reference.eta_d;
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
        // Squared lengths, one square root per metric pushed: this runs
        // every control period.
        let e_p = nalgebra::Vector3::new(e[Dof::X], e[Dof::Y], e[Dof::Z]);
        let d2 = e_p.norm_squared();
        self.settle.push(
            t_s,
            d2 <= SETTLE_POSITION_M * SETTLE_POSITION_M && angle_rad <= SETTLE_ANGLE_RAD,
        );
        if after {
            self.angle_after.push(angle_rad, 0.0);
            self.position_after.push(d2.sqrt(), 0.0);
            let v = &reference.eta_d_dot.0;
            let v_p = nalgebra::Vector3::new(v[0], v[1], v[2]);
            let v2 = v_p.norm_squared();
            if v2 > CROSS_TRACK_MIN_SPEED_M_S * CROSS_TRACK_MIN_SPEED_M_S {
                // ‖e − (e·t̂)t̂‖² = ‖e‖² − (e·v)²/‖v‖², held at ≥ 0 against
                // rounding when e is along the motion.
                let along = e_p.dot(&v_p);
                let across2 = (d2 - along * along / v2).max(0.0);
                self.cross_track_after.push(across2.sqrt(), 0.0);
            }
        }
    }

    /// The metrics so far.
    pub fn finish(&self) -> Metrics {
        Metrics {
            transient_s: self.transient_s,
            whole: PerDof(
                Dof::ALL.map(|d| self.whole[d.index()].finish(self.dt_s, fixed_scale(d))),
            ),
            after_transient: PerDof(
                Dof::ALL.map(|d| self.after[d.index()].finish(self.dt_s, fixed_scale(d))),
            ),
            attitude_angle: self.angle.finish(self.dt_s, ATTITUDE_ANGLE_SCALE_RAD),
            attitude_angle_after_transient: self
                .angle_after
                .finish(self.dt_s, ATTITUDE_ANGLE_SCALE_RAD),
            position_error_after_transient: self.position_after.finish(self.dt_s, POSITION_SCALE_M),
            cross_track_after_transient: self.cross_track_after.finish(self.dt_s, POSITION_SCALE_M),
            settling_time_s: self.settle.finish(),
        }
    }
}

/// The rotation angle between the desired attitude (zyx Euler η_d) and the
/// actual one (a unit quaternion): 2·acos|q_d · q| ∈ [0, π] (the geodesic
/// distance on SO(3); |·| because q and −q are the same attitude).
#[inline]
pub fn attitude_error_angle(desired: &EulerZyx, actual: &AttitudeQuat) -> f64 {
    angle_between(&AttitudeQuat::from_euler(desired), actual)
}

/// The rotation angle between two attitudes, 2·acos|q_a · q_b| ∈ [0, π]
/// (the geodesic distance on SO(3)).
#[inline]
pub(crate) fn angle_between(a: &AttitudeQuat, b: &AttitudeQuat) -> f64 {
    let d = a
        .quaternion()
        .coords
        .dot(&b.quaternion().coords)
        .abs()
        .min(1.0);
    2.0 * d.acos()
}

#[cfg(test)]
// Exact comparisons where the value is exact by construction (a zero error,
// a maximum that is one of its inputs).
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;
    use nalgebra::Vector6;

    fn pose(p: [f64; 6]) -> NedPose {
        NedPose(Vector6::from_column_slice(&p))
    }

    /// A constant roll reference with a roll error of 0.3 rad and a varying
    /// yaw reference with a small error: against a hand computation, roll
    /// is normalised by 1 rad (NRMSE 0.3, declared `fixed_scale`), yaw by
    /// its range, and the rotational maximum is roll's — the DOF is
    /// counted, not skipped as a NaN would be by `f64::max`.
    #[test]
    fn val_constant_reference_uses_fixed_scale() {
        let mut acc = MetricsAccumulator::new(1.0, 0.0);
        for k in 0..4 {
            let psi_d = f64::from(k);
            let eta_d = pose([0.0, 0.0, 0.0, 0.0, 0.0, psi_d]);
            let eta = pose([0.0, 0.0, 0.0, -0.3, 0.0, psi_d - 0.01]);
            acc.push(f64::from(k), &Reference::hold(eta_d), &eta, 0.0);
        }
        let w = acc.finish().after_transient;
        approx::assert_relative_eq!(w[Dof::Roll].rms, 0.3, max_relative = 1e-12);
        approx::assert_relative_eq!(
            w[Dof::Roll].nrmse_range,
            0.3 / ANGLE_SCALE_RAD,
            max_relative = 1e-12
        );
        assert_eq!(w[Dof::Roll].nrmse_range_by, Normaliser::FixedScale);
        assert_eq!(w[Dof::Roll].nrmse_rms_by, Normaliser::FixedScale);
        // ψ_d spans 3 rad.
        approx::assert_relative_eq!(w[Dof::Yaw].nrmse_range, 0.01 / 3.0, max_relative = 1e-9);
        assert_eq!(w[Dof::Yaw].nrmse_range_by, Normaliser::Signal);
        // x's reference is constant and its error zero: 0, not NaN.
        assert_eq!(w[Dof::X].nrmse_range, 0.0);
        approx::assert_relative_eq!(rotational_nrmse_range_max(&w), 0.3, max_relative = 1e-12);
        // The attitude angle (always 0 desired) is by π.
        let a = acc.finish().attitude_angle;
        assert_eq!(a.nrmse_range_by, Normaliser::FixedScale);
    }

    /// `max_over` keeps a NaN (a DOF without a number fails a check rather
    /// than dropping out of it), and is NaN for no values.
    #[test]
    fn val_max_over_propagates_nan() {
        assert_eq!(max_over([0.1, 0.3, 0.2]), 0.3);
        assert!(max_over([0.1, f64::NAN, 0.2]).is_nan());
        assert!(max_over([f64::NAN, 0.1]).is_nan());
        assert!(max_over([]).is_nan());
        // f64::max would have dropped it:
        assert_eq!([0.1, f64::NAN].into_iter().fold(f64::NAN, f64::max), 0.1);
    }

    /// A window without samples is NaN in every field (so its checks fail),
    /// not zeros (which would pass as perfect tracking).
    #[test]
    fn val_empty_window_is_nan() {
        let mut acc = MetricsAccumulator::new(0.1, 5.0);
        acc.push(0.0, &Reference::hold(pose([0.0; 6])), &pose([1.0; 6]), 0.0);
        let w = acc.finish().after_transient;
        assert!(
            w.iter()
                .all(|m| m.samples == 0 && m.rms.is_nan() && m.nrmse_range.is_nan())
        );
        assert!(rotational_nrmse_range_max(&w).is_nan());
        assert!(translational_rms_max_m(&w).is_nan());
    }

    /// A reference that moves by rounding only (1e-12 rad) is treated as
    /// constant: its rounding does not become the normaliser.
    #[test]
    fn val_rounding_range_counts_as_constant() {
        let mut acc = MetricsAccumulator::new(1.0, 0.0);
        for k in 0..3 {
            let d = 1e-12 * f64::from(k);
            acc.push(
                f64::from(k),
                &Reference::hold(pose([0.0, 0.0, 0.0, d, 0.0, 0.0])),
                &pose([0.0, 0.0, 0.0, 0.1, 0.0, 0.0]),
                0.0,
            );
        }
        let w = acc.finish().whole;
        assert_eq!(w[Dof::Roll].nrmse_range_by, Normaliser::FixedScale);
        approx::assert_relative_eq!(w[Dof::Roll].nrmse_range, 0.1, max_relative = 1e-9);
    }

    /// The cross-track error is the part of the position error across the
    /// reference's motion (a 3-4-5 triangle: 0.3 m along a reference moving
    /// along x, 0.4 m across it), the position error its length, and a
    /// reference at rest has no cross-track sample. Would catch the
    /// along-track part kept, or the velocity's angular rows taken.
    #[test]
    fn val_cross_track_is_the_error_across_the_motion() {
        let mut acc = MetricsAccumulator::new(1.0, 0.0);
        for k in 0..3 {
            let t = f64::from(k);
            let mut r = Reference::hold(pose([t, 0.0, 0.0, 0.0, 0.0, 0.0]));
            r.eta_d_dot.0 = Vector6::from_column_slice(&[1.0, 0.0, 0.0, 0.0, 0.0, 5.0]);
            acc.push(t, &r, &pose([t - 0.3, 0.0, 0.4, 0.0, 0.0, 0.0]), 0.0);
        }
        let m = acc.finish();
        approx::assert_relative_eq!(m.cross_track_after_transient.rms, 0.4, max_relative = 1e-12);
        approx::assert_relative_eq!(
            m.position_error_after_transient.max_abs,
            0.5,
            max_relative = 1e-12
        );
        let mut still = MetricsAccumulator::new(1.0, 0.0);
        still.push(0.0, &Reference::hold(pose([0.0; 6])), &pose([0.1; 6]), 0.0);
        let m = still.finish();
        assert_eq!(m.cross_track_after_transient.samples, 0);
        assert!(m.cross_track_after_transient.rms.is_nan());
    }

    /// Settling time: the sample after the last one outside the bands; the
    /// first sample when never outside; NaN when the run ends outside.
    /// Would catch the first entry into the band taken for settling (a
    /// later excursion ignored).
    #[test]
    fn val_settling_time_is_after_the_last_excursion() {
        let run = |errors_m: &[f64], angle_rad: f64| {
            let mut acc = MetricsAccumulator::new(1.0, 0.0);
            for (k, &e) in errors_m.iter().enumerate() {
                let t = k as f64;
                acc.push(
                    t,
                    &Reference::hold(pose([0.0; 6])),
                    &pose([e, 0.0, 0.0, 0.0, 0.0, 0.0]),
                    angle_rad,
                );
            }
            acc.finish().settling_time_s
        };
        assert_eq!(run(&[0.5, 0.01, 0.2, 0.01, 0.0], 0.0), 3.0);
        assert_eq!(run(&[0.0, 0.01, 0.0], 0.0), 0.0);
        assert!(run(&[0.0, 0.01, 0.2], 0.0).is_nan());
        assert!(run(&[0.0, 0.0], 2.0 * SETTLE_ANGLE_RAD).is_nan());
    }
}
