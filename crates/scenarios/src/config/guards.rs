//! The units and frames guards of a scenario: a reference above the
//! surface is refused unless the file allows it, and an angle beyond a
//! turn is warned about as looking like degrees.

use hmauv_model::Field;

use crate::config::{Scenario, ScenarioError};
use crate::trajectory::TrajectorySpec;

/// Reference samples of the surface check (at most; fewer when the run has
/// fewer control periods): 10⁴ evaluations, well under a millisecond, so a
/// sweep checks each run's scenario at no cost.
const SURFACE_SAMPLES: usize = 10_000;

/// How far above the surface a reference may pass before it is refused, m:
/// the rounding of a reference that starts at z = 0 (the spiral's), not a
/// depth.
const SURFACE_TOLERANCE_M: f64 = 1e-9;

impl Scenario {
    /// Refuses a reference that rises above the surface (z < 0) unless
    /// `simulation.allow_surface`: the vehicle starts at the reference's
    /// first pose, so this also refuses a start above the water.
    pub(super) fn check_surface(&self, t: &TrajectorySpec) -> Result<(), ScenarioError> {
        if self.spec.simulation.allow_surface {
            return Ok(());
        }
        let sim = &self.spec.simulation;
        let duration_s = self.spec.scenario.duration_s;
        let periods = (duration_s / sim.control_period_s).ceil();
        let samples = if periods.is_finite() && periods < SURFACE_SAMPLES as f64 {
            periods as usize
        } else {
            SURFACE_SAMPLES
        };
        let (z, at) = t.highest_point(duration_s, samples);
        Field::new(&self.file, "trajectory").require(z.is_nan() || z >= -SURFACE_TOLERANCE_M, || {
            format!(
                "the reference rises above the surface, to z = {} m at t = {} s (NED: z is depth, \
                 positive down; z = -10 is 10 m above the water); give depths as positive z, or set \
                 simulation.allow_surface = true if the reference is meant to leave the water",
                hmauv_model::sig6(&z),
                hmauv_model::sig6(&at)
            )
        })?;
        Ok(())
    }

    /// Warnings about units, one line each: an angle key or table column
    /// beyond 2π in magnitude looks like degrees. They do not stop a run
    /// (an angle of several turns may be meant); `hmauv run` prints them.
    pub fn unit_warnings(&self) -> Vec<String> {
        self.spec
            .trajectory
            .as_ref()
            .map(TrajectorySpec::angles_beyond_a_turn)
            .unwrap_or_default()
            .into_iter()
            .map(|(field, m)| {
                format!(
                    "{}: {field}: an angle of {} rad, beyond 2π: looks like degrees (angles are in radians; {} rad is {}°)",
                    self.file,
                    hmauv_model::sig6(&m),
                    hmauv_model::sig6(&m),
                    hmauv_model::sig6(&m.to_degrees())
                )
            })
            .collect()
    }
}
