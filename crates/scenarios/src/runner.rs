//! Runs a set-up from t = 0 to its duration by driving
//! [`ClosedLoop::step`](crate::closed_loop::ClosedLoop::step), with or
//! without the time-series log.

use crate::closed_loop::{ClosedLoop, EulerLoop, QuatLoop, StateRep};
use crate::config::AttitudeMode;
use crate::record::{LogRow, RunError, RunResult};
use crate::setup::Setup;

/// Runs the set-up from t = 0 to its duration. `log` receives one row per
/// control period when given.
pub fn run(setup: &Setup, log: Option<&mut Vec<LogRow>>) -> Result<RunResult, RunError> {
    match setup.simulation().attitude {
        AttitudeMode::Euler => run_loop(EulerLoop::new(setup)?, log),
        AttitudeMode::Quaternion => run_loop(QuatLoop::new(setup)?, log),
    }
}

fn run_loop<const N: usize, R: StateRep<N>>(
    mut cl: ClosedLoop<'_, N, R>,
    log: Option<&mut Vec<LogRow>>,
) -> Result<RunResult, RunError> {
    match log {
        Some(log) => {
            // One row per control period: no reallocation while running.
            log.reserve(usize::try_from(cl.control_steps()).unwrap_or(0));
            while !cl.is_done() {
                log.push(cl.step()?);
            }
        }
        // A loop of its own: the rows are dropped as soon as they are made,
        // and never moved into a log.
        None => {
            while !cl.is_done() {
                cl.step()?;
            }
        }
    }
    Ok(cl.finish())
}
