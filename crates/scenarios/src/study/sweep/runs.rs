//! One sweep's runs: a draw applied to the nominal set-up
//! ([`run_draw`]), and runs by index in parallel, in index order.

use rayon::prelude::*;

use super::Sweep;
use crate::config::ScenarioError;
use crate::sim::plant::PerturbError;
use crate::sim::record::{RunError, RunResult};
use crate::sim::runner::run;
use crate::sim::setup::{Setup, SetupError};
use crate::study::draw::{Draw, draw};

/// Why one sweep run gave no result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepRunError {
    /// The drawn plant is not physical.
    #[error("{0}")]
    Perturb(#[from] PerturbError),
    /// The perturbed plant does not fit the autopilot.
    #[error("{0}")]
    Setup(#[from] SetupError),
    /// The run stopped early.
    #[error("{0}")]
    Run(#[from] RunError),
}

/// One run of a sweep: the nominal set-up with draw `d` applied to its
/// plant and, in an estimated-state set-up, to its sensors (run `d.run`'s
/// streams of the navigation seed, the drawn noise and bias factors).
pub fn run_draw(nominal: &Setup, d: &Draw) -> Result<RunResult, SweepRunError> {
    let plant = nominal.plant().perturbed(&d.plant)?;
    let navigation = nominal.navigation().map(|n| {
        n.for_sweep_run(
            n.spec().seed,
            d.run as u64,
            d.sensor_noise_scale,
            d.sensor_bias_scale,
        )
    });
    let setup = nominal
        .clone()
        .with_plant(plant)?
        .with_navigation(navigation)?;
    Ok(run(&setup, None)?)
}

/// The nominal set-up with the draw's fault (a sweep's `[fault]`) added
/// to the base scenario's own; the nominal itself without one.
pub fn with_drawn_fault<'a>(
    nominal: &'a Setup,
    sweep: &Sweep,
    d: &Draw,
) -> Result<std::borrow::Cow<'a, Setup>, SetupError> {
    let (Some(f), Some(fd)) = (sweep.fault.as_ref(), d.fault.as_ref()) else {
        return Ok(std::borrow::Cow::Borrowed(nominal));
    };
    let mut faults = nominal.faults().to_vec();
    faults.extend(f.scheduled(fd));
    Ok(std::borrow::Cow::Owned(
        nominal.clone().with_faults(faults)?,
    ))
}

/// One run's outcome.
#[derive(Debug, Clone)]
pub struct SweepRow {
    /// The parameters drawn.
    pub draw: Draw,
    /// The result, or why the run failed.
    pub outcome: Result<RunResult, SweepRunError>,
}

/// Runs `runs` (indices into the sweep) in parallel, in index order.
/// `progress` is called once per finished run (from worker threads).
pub fn run_indices(
    sweep: &Sweep,
    runs: std::ops::Range<usize>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<SweepRow>, ScenarioError> {
    Ok(run_indices_until(sweep, runs, progress, &|| false)?.expect("never stopped"))
}

/// [`run_indices`], stopping early when `stop` returns true (checked before
/// each run starts, from worker threads): then `None`, and the runs done
/// are dropped (a sweep's rows are written whole or not at all).
pub fn run_indices_until(
    sweep: &Sweep,
    runs: std::ops::Range<usize>,
    progress: &(dyn Fn() + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Option<Vec<SweepRow>>, ScenarioError> {
    let runs: Vec<usize> = runs.collect();
    run_each(
        sweep,
        &runs,
        &|row| {
            progress();
            row
        },
        stop,
    )
}

/// Runs `runs` (indices into the sweep) in parallel and gives each
/// finished row to `each` (from worker threads); its results in the order
/// of `runs`, or `None` when `stop` returned true before a run started.
pub(super) fn run_each<T: Send>(
    sweep: &Sweep,
    runs: &[usize],
    each: &(dyn Fn(SweepRow) -> T + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) -> Result<Option<Vec<T>>, ScenarioError> {
    // The files are read once; every run perturbs a copy of the nominal
    // plant.
    let nominal = Setup::from_scenario(&sweep.scenario)?;
    let u = sweep.spec.uncertainty;
    let seed = sweep.spec.sweep.seed;
    let thrusters = sweep.thrusters;
    Ok(runs
        .par_iter()
        .map(|&i| {
            if stop() {
                return None;
            }
            let mut d = draw(&u, seed, i, thrusters);
            d.fault = sweep.fault.as_ref().map(|f| f.draw(seed, i));
            let outcome = with_drawn_fault(&nominal, sweep, &d)
                .map_err(SweepRunError::from)
                .and_then(|setup| run_draw(&setup, &d));
            Some(each(SweepRow { draw: d, outcome }))
        })
        .collect())
}
