//! Runs a set-up from t = 0 to its duration by driving
//! [`ClosedLoop::step`](crate::sim::closed_loop::ClosedLoop::step), with or
//! without the time-series log.

use crate::config::AttitudeMode;
use crate::sim::closed_loop::{ClosedLoop, EulerLoop, QuatLoop};
use crate::sim::record::{LogRow, RunError, RunResult};
use crate::sim::setup::Setup;
use crate::sim::state_rep::StateRep;

/// Runs the set-up from t = 0 to its duration. `log` receives one row per
/// control period when given.
pub fn run(setup: &Setup, log: Option<&mut Vec<LogRow>>) -> Result<RunResult, RunError> {
    match setup.simulation().attitude {
        AttitudeMode::Euler => run_loop(EulerLoop::new(setup)?, log),
        AttitudeMode::Quaternion => run_loop(QuatLoop::new(setup)?, log),
    }
}

/// Why a streamed run stopped.
#[derive(Debug, thiserror::Error)]
pub enum StreamError<E: std::error::Error + 'static> {
    /// The run itself stopped.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The row sink refused a row (a write error, an interruption).
    #[error(transparent)]
    Sink(E),
}

/// Runs the set-up from t = 0 to its duration, handing each control
/// period's row to `sink` as it is made; nothing is kept, so memory does
/// not grow with the duration.
pub fn run_streaming<E: std::error::Error + 'static>(
    setup: &Setup,
    sink: &mut dyn FnMut(&LogRow) -> Result<(), E>,
) -> Result<RunResult, StreamError<E>> {
    match setup.simulation().attitude {
        AttitudeMode::Euler => stream_loop(EulerLoop::new(setup)?, sink),
        AttitudeMode::Quaternion => stream_loop(QuatLoop::new(setup)?, sink),
    }
}

fn stream_loop<const N: usize, R: StateRep<N>, E: std::error::Error + 'static>(
    mut cl: ClosedLoop<'_, N, R>,
    sink: &mut dyn FnMut(&LogRow) -> Result<(), E>,
) -> Result<RunResult, StreamError<E>> {
    while !cl.is_done() {
        let row = cl.step()?;
        sink(&row).map_err(StreamError::Sink)?;
    }
    Ok(cl.finish())
}

/// Rows reserved up front for a logged run at most: beyond this the log
/// grows as it fills, so an absurd duration cannot make one allocation
/// fail before the run starts.
const MAX_RESERVED_ROWS: usize = 1 << 20;

fn run_loop<const N: usize, R: StateRep<N>>(
    mut cl: ClosedLoop<'_, N, R>,
    log: Option<&mut Vec<LogRow>>,
) -> Result<RunResult, RunError> {
    match log {
        Some(log) => {
            // One row per control period: no reallocation while running
            // (up to a bound, see MAX_RESERVED_ROWS).
            let rows = usize::try_from(cl.control_steps()).unwrap_or(usize::MAX);
            log.reserve(rows.min(MAX_RESERVED_ROWS));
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
