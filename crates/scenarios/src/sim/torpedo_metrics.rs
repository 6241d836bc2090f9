//! The metrics of a vehicle steered by fins and a propeller, on the true
//! state: the DOFs its autopilot controls and those it does not, the depth
//! and heading errors, along legs the cross-track error and the progress,
//! and each fin's activity.
//!
//! What the errors are measured against is the mission, not the
//! autopilot's internal references: with ILOS, the leg nearest the vehicle
//! ([`Legs::nearest`]: its depth, its course, the cross-track error to
//! it); otherwise the reference's z_d and ψ_d.

use hmauv_alloc::Surfaces;
use hmauv_control::{Legs, Reference};
use hmauv_model::{NedPose, wrap_angle};

/// One fin's activity over the run (every control period).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FinActivity {
    /// The fin.
    pub name: String,
    /// RMS of its angle, rad.
    pub angle_rms_rad: f64,
    /// Largest |angle|, rad.
    pub angle_max_abs_rad: f64,
    /// Mean |δ̇| between control instants, rad/s.
    pub rate_mean_abs_rad_s: f64,
    /// The share of control periods at its angle limit (|δ| ≥ 0.999 δ_max).
    pub saturated_share: f64,
}

/// The cross-track error settled on one leg.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LegSettling {
    /// The leg (from waypoint `leg` to `leg + 1`).
    pub leg: usize,
    /// The largest |y_e| over the leg's third quarter (the samples nearest
    /// it with along-track distance in [L/2, 3L/4]: after the turn onto it
    /// has settled, before the turn off it begins), m; NaN when the vehicle
    /// never flew that stretch.
    pub settled_cross_track_max_m: f64,
}

/// Path following along legs.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PathMetrics {
    /// RMS of the cross-track error after the transient, m.
    pub cross_track_rms_m: f64,
    /// Largest |cross-track error| after the transient, m.
    pub cross_track_max_m: f64,
    /// The distance along the legs reached at the end, m.
    pub progress_m: f64,
    /// The legs' total horizontal length, m.
    pub path_length_m: f64,
    /// The largest of the legs' settled cross-track errors, m (NaN when a
    /// leg's third quarter was not flown).
    pub settled_cross_track_max_m: f64,
    /// Each leg's settled cross-track error ([`LegSettling`]).
    pub legs: Vec<LegSettling>,
}

/// The metrics of a run steered by fins (module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TorpedoMetrics {
    /// The directions the layout steers (`control_surfaces.controls`).
    pub controlled: Vec<&'static str>,
    /// The directions it does not: no error in them is a failure of the
    /// autopilot.
    pub uncontrolled: Vec<&'static str>,
    /// RMS of z − z_ref after the transient, m.
    pub depth_error_rms_m: f64,
    /// Largest |z − z_ref| after the transient, m.
    pub depth_error_max_m: f64,
    /// RMS of ssa(ψ − ψ_ref) after the transient, rad (along legs, ψ_ref is
    /// the leg's course: in a cross current the crab angle shows here).
    pub heading_error_rms_rad: f64,
    /// Largest |ssa(ψ − ψ_ref)| after the transient, rad.
    pub heading_error_max_rad: f64,
    /// Along legs (ILOS).
    pub path: Option<PathMetrics>,
    /// Each fin, in the layout's order.
    pub fins: Vec<FinActivity>,
    /// Fin and propeller commands beyond an angle or rpm limit, each
    /// clipped (one per actuator and control period).
    pub commands_clipped: u64,
}

/// Sums toward [`TorpedoMetrics`], one push per control instant.
#[derive(Debug, Clone)]
pub(crate) struct TorpedoAccumulator {
    surfaces: Surfaces,
    legs: Option<Legs>,
    transient_s: f64,
    period_s: f64,
    n_after: u64,
    depth_sq: f64,
    depth_max: f64,
    heading_sq: f64,
    heading_max: f64,
    cross_sq: f64,
    cross_max: f64,
    progress_m: f64,
    settled: Vec<f64>,
    n: u64,
    angle_sq: Vec<f64>,
    angle_max: Vec<f64>,
    rate_sum: Vec<f64>,
    saturated: Vec<u64>,
    /// The fins' angles at the last push (valid once `n` > 0); kept in
    /// place, so a push allocates nothing.
    last_angle: Vec<f64>,
}

impl TorpedoAccumulator {
    pub(crate) fn new(
        surfaces: &Surfaces,
        legs: Option<Legs>,
        transient_s: f64,
        period_s: f64,
    ) -> Self {
        let f = surfaces.fins().len();
        Self {
            surfaces: surfaces.clone(),
            settled: vec![f64::NAN; legs.as_ref().map_or(0, Legs::len)],
            legs,
            transient_s,
            period_s,
            n_after: 0,
            depth_sq: 0.0,
            depth_max: 0.0,
            heading_sq: 0.0,
            heading_max: 0.0,
            cross_sq: 0.0,
            cross_max: 0.0,
            progress_m: 0.0,
            n: 0,
            angle_sq: vec![0.0; f],
            angle_max: vec![0.0; f],
            rate_sum: vec![0.0; f],
            saturated: vec![0; f],
            last_angle: vec![0.0; f],
        }
    }

    /// One control instant: the truth η, the reference, the fins' angles.
    pub(crate) fn push(&mut self, t_s: f64, reference: &Reference, eta: &NedPose, fins: &[f64]) {
        let e = &eta.0;
        let (z_ref, psi_ref) = match &self.legs {
            Some(legs) => {
                let p = legs.nearest(e[0], e[1]);
                self.progress_m = legs.progress_m(&p);
                let length = legs.length_m(p.leg);
                if p.along_m >= 0.5 * length && p.along_m <= 0.75 * length {
                    let s = &mut self.settled[p.leg];
                    *s = if s.is_nan() {
                        p.cross_m.abs()
                    } else {
                        s.max(p.cross_m.abs())
                    };
                }
                if t_s >= self.transient_s {
                    self.cross_sq += p.cross_m * p.cross_m;
                    self.cross_max = self.cross_max.max(p.cross_m.abs());
                }
                (legs.depth_m(p.leg), legs.course_rad(p.leg))
            }
            None => (reference.eta_d.0[2], reference.eta_d.0[5]),
        };
        if t_s >= self.transient_s {
            let dz = e[2] - z_ref;
            let dpsi = wrap_angle(e[5] - psi_ref);
            self.depth_sq += dz * dz;
            self.depth_max = self.depth_max.max(dz.abs());
            self.heading_sq += dpsi * dpsi;
            self.heading_max = self.heading_max.max(dpsi.abs());
            self.n_after += 1;
        }
        for (k, (&a, fin)) in fins.iter().zip(self.surfaces.fins()).enumerate() {
            self.angle_sq[k] += a * a;
            self.angle_max[k] = self.angle_max[k].max(a.abs());
            if a.abs() >= 0.999 * fin.angle_max_rad {
                self.saturated[k] += 1;
            }
            if self.n > 0 {
                self.rate_sum[k] += (a - self.last_angle[k]).abs() / self.period_s;
            }
            self.last_angle[k] = a;
        }
        self.n += 1;
    }

    pub(crate) fn finish(self, commands_clipped: u64) -> TorpedoMetrics {
        let rms = |sq: f64, n: u64| {
            if n > 0 {
                (sq / n as f64).sqrt()
            } else {
                f64::NAN
            }
        };
        let after = |x: f64| if self.n_after > 0 { x } else { f64::NAN };
        let n = self.n.max(1) as f64;
        let fins = self
            .surfaces
            .fins()
            .iter()
            .enumerate()
            .map(|(k, f)| FinActivity {
                name: f.name.clone(),
                angle_rms_rad: rms(self.angle_sq[k], self.n),
                angle_max_abs_rad: self.angle_max[k],
                rate_mean_abs_rad_s: if self.n > 1 {
                    self.rate_sum[k] / (self.n - 1) as f64
                } else {
                    f64::NAN
                },
                saturated_share: self.saturated[k] as f64 / n,
            })
            .collect();
        let path = self.legs.as_ref().map(|legs| PathMetrics {
            cross_track_rms_m: rms(self.cross_sq, self.n_after),
            cross_track_max_m: after(self.cross_max),
            progress_m: self.progress_m,
            path_length_m: (0..legs.len()).map(|k| legs.length_m(k)).sum(),
            settled_cross_track_max_m: if self.settled.iter().any(|x| x.is_nan()) {
                f64::NAN
            } else {
                self.settled.iter().fold(0.0, |a: f64, &b| a.max(b))
            },
            legs: self
                .settled
                .iter()
                .enumerate()
                .map(|(leg, &m)| LegSettling {
                    leg,
                    settled_cross_track_max_m: m,
                })
                .collect(),
        });
        TorpedoMetrics {
            controlled: self.surfaces.controls().iter().map(|d| d.name()).collect(),
            uncontrolled: self
                .surfaces
                .uncontrolled()
                .iter()
                .map(|d| d.name())
                .collect(),
            depth_error_rms_m: rms(self.depth_sq, self.n_after),
            depth_error_max_m: after(self.depth_max),
            heading_error_rms_rad: rms(self.heading_sq, self.n_after),
            heading_error_max_rad: after(self.heading_max),
            path,
            fins,
            commands_clipped,
        }
    }
}
