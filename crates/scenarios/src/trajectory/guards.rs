//! What the units and frames guards read of a trajectory: the angles a
//! user typed beyond a turn, and the reference's highest point.

use core::f64::consts::TAU;

use crate::trajectory::path::Knots;
use crate::trajectory::{Trajectory, TrajectorySpec};

impl TrajectorySpec {
    /// The angles given as keys or table columns whose magnitude exceeds
    /// 2π (field, largest |angle| in rad): written in degrees, most likely.
    /// Only what the user typed counts (waypoint and station-keeping
    /// attitudes, a step of an angle, a table's φ, θ, ψ), never an angle a
    /// trajectory computes (the spiral's ψ = r_ψ t grows past 2π by design).
    pub fn angles_beyond_a_turn(&self) -> Vec<(String, f64)> {
        let turn = TAU;
        let mut found = Vec::new();
        match self {
            TrajectorySpec::StationKeeping(s) => {
                let m = s.pose[3..].iter().fold(0.0_f64, |m, a| m.max(a.abs()));
                if m > turn {
                    found.push(("trajectory.pose".to_owned(), m));
                }
            }
            TrajectorySpec::Step(s) if s.dof >= 3 && s.amplitude.abs() > turn => {
                found.push(("trajectory.amplitude".to_owned(), s.amplitude.abs()));
            }
            TrajectorySpec::Waypoints(w) => {
                for (i, p) in w.waypoints.iter().enumerate() {
                    let m = p
                        .attitude_rad
                        .map_or(0.0, |a| a.iter().fold(0.0_f64, |m, x| m.max(x.abs())));
                    if m > turn {
                        found.push((format!("trajectory.waypoints[{i}].attitude_rad"), m));
                    }
                }
            }
            TrajectorySpec::Csv(c) => {
                let m = c.knots().map_or(0.0, Knots::angle_max_abs_rad);
                if m > turn {
                    found.push((format!("{} (columns phi, theta, psi)", c.file), m));
                }
            }
            TrajectorySpec::Chain(c) => {
                for (k, seg) in c.segments.iter().enumerate() {
                    found.extend(seg.angles_beyond_a_turn().into_iter().map(|(f, m)| {
                        (
                            f.replacen("trajectory", &format!("trajectory.segments[{k}]"), 1),
                            m,
                        )
                    }));
                }
            }
            _ => {}
        }
        found
    }

    /// The highest point of the reference over `[0, duration_s]`: the
    /// smallest z (NED: z < 0 is above the surface) and its time, sampled
    /// at `samples` + 1 evenly spaced instants, the ends included.
    pub fn highest_point(&self, duration_s: f64, samples: usize) -> (f64, f64) {
        let n = samples.max(1);
        (0..=n)
            .map(|k| {
                let t = duration_s * k as f64 / n as f64;
                (self.reference(t).eta_d[hmauv_model::Dof::Z], t)
            })
            .fold(
                (f64::INFINITY, 0.0),
                |best, p| if p.0 < best.0 { p } else { best },
            )
    }
}
