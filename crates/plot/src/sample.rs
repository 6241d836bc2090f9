//! What a figure reads of a run: one [`Sample`] per logged step, and the
//! actuator tracks in one convention for every allocator.

use hmauv_alloc::{ActuatorState, Layout};
use hmauv_model::NedPose;
use std::f64::consts::PI;

/// One logged step of a run, as the figures read it (the simulation's log
/// row implements it).
pub trait Sample {
    /// t, s.
    fn t_s(&self) -> f64;
    /// η: NED position, m, and continuous zyx Euler angles, rad.
    fn eta(&self) -> &NedPose;
    /// η_d, the same units.
    fn eta_d(&self) -> &NedPose;
    /// Thrust, N, and tilt, rad, of each thruster in the layout's order.
    fn actuators(&self) -> &ActuatorState;
    /// Whether this step's allocation failed (NaN) and the thrusters kept
    /// the last command; a run without that rule never holds.
    fn allocation_held(&self) -> bool {
        false
    }
}

/// Every `stride`-th sample (the figures need no 100 Hz detail).
pub(crate) fn decimate<S>(log: &[S], stride: usize) -> impl Iterator<Item = &S> {
    log.iter().step_by(stride.max(1))
}

/// One thruster's thrust and tilt over a run, in the figures' convention.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorTrack {
    /// t, s, of each sample.
    pub t_s: Vec<f64>,
    /// Signed thrust, N.
    pub thrust_n: Vec<f64>,
    /// Tilt, rad, continuous in time (0 for a fixed thruster).
    pub tilt_rad: Vec<f64>,
}

/// Each thruster's track with signed thrust and a continuous tilt, whatever
/// the allocator's convention. A tilting thruster's force f (cos α ê_a +
/// sin α ê_b) is the same as (−f) at α + π, so the exact allocation (f ≥ 0,
/// α anywhere on the circle, Eq. 19–20) and the NMPC (signed f) describe
/// one state in two ways. The track takes, at each sample, the
/// representative α + kπ nearest the previous sample's (the first: nearest
/// 0) and the thrust (−1)^k f. A servo turns continuously, so its
/// track shows no false jump; an allocator's α that jumps by π where the
/// asked force passes through zero shows as the thrust changing sign.
pub fn actuator_tracks<S: Sample>(log: &[S], layout: &Layout) -> Vec<ActuatorTrack> {
    layout
        .thrusters()
        .iter()
        .enumerate()
        .map(|(i, th)| {
            let mut track = ActuatorTrack {
                t_s: Vec::with_capacity(log.len()),
                thrust_n: Vec::with_capacity(log.len()),
                tilt_rad: Vec::with_capacity(log.len()),
            };
            let mut previous = 0.0;
            for s in log {
                let a = s.actuators();
                let (f, alpha) = (
                    a.thrust_n.get(i).copied().unwrap_or(f64::NAN),
                    a.tilt_rad.get(i).copied().unwrap_or(f64::NAN),
                );
                let (f, alpha) = if th.is_tilting() && alpha.is_finite() {
                    let k = ((previous - alpha) / PI).round();
                    let sign = if (k as i64).rem_euclid(2) == 0 {
                        1.0
                    } else {
                        -1.0
                    };
                    (sign * f, alpha + k * PI)
                } else {
                    (f, alpha)
                };
                if alpha.is_finite() {
                    previous = alpha;
                }
                track.t_s.push(s.t_s());
                track.thrust_n.push(f);
                track.tilt_rad.push(alpha);
            }
            track
        })
        .collect()
}

/// The tilt rate of a track, rad/s, by backward differences (the first
/// sample's: 0), at the track's times.
pub fn tilt_rate_rad_s(track: &ActuatorTrack) -> Vec<f64> {
    (0..track.t_s.len())
        .map(|k| {
            if k == 0 {
                return 0.0;
            }
            let dt = track.t_s[k] - track.t_s[k - 1];
            if dt > 0.0 {
                (track.tilt_rad[k] - track.tilt_rad[k - 1]) / dt
            } else {
                f64::NAN
            }
        })
        .collect()
}
