//! Scenarios, sweeps and whole runs: what the CLI's `hmauv run` and `hmauv
//! sweep` do, returned in memory instead of written to files.

use hmauv_scenarios::SweepError;
use hmauv_scenarios::{LogRow, Setup};
use hmauv_scenarios::{Summary, csv_header_with};
use numpy::PyArrayDyn;
use pyo3::prelude::*;

use crate::errors;
use crate::model::to_array;

/// A validated scenario file (`scenarios/spiral.toml`): vehicle,
/// trajectory, controller, allocation, actuators, current and simulation
/// settings. Load with `Scenario.load(path)`; a refused file raises
/// `InputError` with the CLI's message.
#[pyclass(frozen, module = "hmauv._hmauv")]
#[derive(Clone)]
pub(crate) struct Scenario {
    pub(crate) inner: hmauv_scenarios::Scenario,
}

fn snake<T: serde::Serialize>(x: &T) -> String {
    serde_json::to_value(x)
        .ok()
        .and_then(|v| v.as_str().map(str::to_owned))
        .unwrap_or_default()
}

#[pymethods]
impl Scenario {
    /// Reads and validates a scenario file (the vehicle and gains files it
    /// names are read when it is set up: by `run`, or by the environment).
    #[staticmethod]
    fn load(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = crate::path_arg(path)?;
        let inner = hmauv_scenarios::Scenario::load(&path).map_err(errors::input)?;
        Ok(Self { inner })
    }

    /// `[scenario] name`.
    #[getter]
    fn name(&self) -> String {
        self.inner.spec.scenario.name.clone()
    }

    /// `[scenario] description`.
    #[getter]
    fn description(&self) -> String {
        self.inner.spec.scenario.description.clone()
    }

    /// The file, as given.
    #[getter]
    fn file(&self) -> String {
        self.inner.file.clone()
    }

    /// The vehicle file's path.
    #[getter]
    fn vehicle_file(&self) -> String {
        self.inner.vehicle_path().display().to_string()
    }

    /// Simulated time, s.
    #[getter]
    fn duration_s(&self) -> f64 {
        self.inner.spec.scenario.duration_s
    }

    /// Integration step h, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.inner.spec.simulation.dt_s
    }

    /// Control period T_c, s (a whole multiple of h).
    #[getter]
    fn control_period_s(&self) -> f64 {
        self.inner.spec.simulation.control_period_s
    }

    /// `euler` or `quaternion`.
    #[getter]
    fn attitude(&self) -> String {
        snake(&self.inner.spec.simulation.attitude)
    }

    /// The controller's name (`pid`, `sliding_mode`, …).
    #[getter]
    fn controller(&self) -> &'static str {
        self.inner.spec.controller.name()
    }

    /// The allocator (`exact`, `constrained`, …, `none`).
    #[getter]
    fn allocator(&self) -> String {
        snake(&self.inner.spec.allocation.allocator)
    }

    /// The actuators (`ideal`, `dynamic`).
    #[getter]
    fn actuators(&self) -> String {
        snake(&self.inner.spec.allocation.actuators)
    }

    /// The same scenario with another simulated time and/or control period
    /// (checked as the file's settings are: a control period must be a
    /// whole multiple of `dt_s`). Raises `ValueError` naming the argument
    /// and its value when either is refused (they, not the file, are at
    /// fault), `InputError` for anything else the file's checks refuse.
    #[pyo3(signature = (*, duration_s=None, control_period_s=None))]
    fn with_settings(
        &self,
        duration_s: Option<f64>,
        control_period_s: Option<f64>,
    ) -> PyResult<Self> {
        for (name, value) in [
            ("duration_s", duration_s),
            ("control_period_s", control_period_s),
        ] {
            if let Some(x) = value.filter(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(errors::value(format!(
                    "{name} must be finite and > 0 s, got {x:?}"
                )));
            }
        }
        let mut inner = self.inner.clone();
        if let Some(d) = duration_s {
            // The file's own check, with the value as given (`{:?}`: short
            // for extreme values, where the file's message prints every
            // digit of the float).
            let sim = &inner.spec.simulation;
            let steps = d / sim.dt_s;
            if steps > sim.max_integration_steps {
                return Err(errors::value(format!(
                    "duration_s = {d:?} s is {steps:.3e} integration steps at {}'s simulation.dt_s = {:?} s, above its simulation.max_integration_steps = {:.3e}",
                    inner.file, sim.dt_s, sim.max_integration_steps
                )));
            }
            inner.spec.scenario.set_duration(d);
        }
        if let Some(c) = control_period_s {
            inner.spec.simulation.control_period_s = c;
        }
        // A period longer than the run gives no whole period to step (and
        // one of 1e300 s an endless one): the file's checks do not relate
        // the two, so the arguments that set either are checked here.
        let (d, c) = (
            inner.spec.scenario.duration_s,
            inner.spec.simulation.control_period_s,
        );
        if c > d {
            match (duration_s, control_period_s) {
                (_, Some(c)) => {
                    return Err(errors::value(format!(
                        "control_period_s = {c:?} s is longer than the run's duration, {d:?} s"
                    )));
                }
                (Some(d), None) => {
                    return Err(errors::value(format!(
                        "duration_s = {d:?} s is shorter than one control period, {}'s simulation.control_period_s = {c:?} s",
                        inner.file
                    )));
                }
                // Neither argument given: the file's own settings, not
                // theirs to judge.
                (None, None) => {}
            }
        }
        inner.validate().map_err(|e| {
            // A refused field the arguments set is the arguments' fault:
            // name the argument first, then the file's check.
            let argument = match &e {
                hmauv_scenarios::ScenarioError::Input(hmauv_model::InputError::Invalid {
                    field,
                    ..
                }) => match field.as_str() {
                    "scenario.duration_s" | "scenario.transient_s" => {
                        duration_s.map(|d| ("duration_s", d))
                    }
                    "simulation.control_period_s" => {
                        control_period_s.map(|c| ("control_period_s", c))
                    }
                    _ => None,
                },
                _ => None,
            };
            match argument {
                Some((name, x)) => errors::value(format!("{name} = {x:?} refused: {e}")),
                None => errors::input(e),
            }
        })?;
        Ok(Self { inner })
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?}, file={:?})", self.name(), self.inner.file)
    }
}

/// One log row in the order of `CSV_HEADER` (the CLI's `timeseries.csv`).
fn row_values(r: &LogRow) -> impl Iterator<Item = f64> + '_ {
    std::iter::once(r.t_s)
        .chain(r.eta.0.iter().copied())
        .chain(r.nu.0.iter().copied())
        .chain(r.eta_d.0.iter().copied())
        .chain(r.tau_applied.0.iter().copied())
        .chain(r.actuators.thrust_n.iter().copied())
        .chain(r.actuators.tilt_rad.iter().copied())
        .chain(r.tau_cmd.0.iter().copied())
        .chain(r.angle_errors())
        .chain(r.estimate.iter().flat_map(|e| {
            e.eta
                .0
                .iter()
                .chain(e.nu.0.iter())
                .chain(e.sigma.iter())
                .copied()
        }))
}

/// Runs a scenario as `hmauv run` does (GIL released). Returns the time
/// series as one array of shape (columns, rows), row c being the column
/// named `header[c]`, the header (`CSV_HEADER` for three thrusters or none
/// on the truth; `output::csv_header_with`: m thrusters, and on the
/// estimate its 18 columns after), and `summary.json`'s text. Raises
/// `InputError` (files) or `RunError` (the run stopped; the CLI's message).
#[pyfunction]
pub(crate) fn run_scenario<'py>(
    py: Python<'py>,
    scenario: &Scenario,
) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Vec<String>, String)> {
    let sc = &scenario.inner;
    let out = py.detach(|| {
        let setup = Setup::from_scenario(sc).map_err(errors::input)?;
        let mut log = Vec::new();
        let result = hmauv_scenarios::run(&setup, Some(&mut log))
            .map_err(|e| errors::run(format!("{}: {e}", sc.file)))?;
        // The CLI's header: three thrusters' columns without thrusters.
        let thrusters = setup.plant().layout().map_or(3, hmauv_alloc::Layout::len);
        let header = csv_header_with(thrusters, setup.navigation().is_some());
        let cols = header.len();
        let rows = log.len();
        let mut data = vec![0.0; cols * rows];
        for (i, r) in log.iter().enumerate() {
            for (c, v) in row_values(r).enumerate() {
                data[c * rows + i] = v;
            }
        }
        let summary = Summary::new(sc, &result).with_authority(setup.reference_authority());
        Ok::<_, PyErr>((data, header, rows, summary.to_json()))
    });
    let (data, header, rows, summary) = out?;
    Ok((
        to_array(py, data, &[header.len()], &[rows])?,
        header,
        summary,
    ))
}

/// Runs a scenario (GIL released) and draws its figures as `hmauv plot`
/// does: returns a dict from file name (`trajectory.png`, `rotation.svg`,
/// `roll.gif`, …) to its bytes. `frame_step_s` is the simulated time
/// between the animation's frames (> 0, at most 1000 frames). Raises
/// `InputError`, `RunError`, or `ValueError` for a bad frame step.
#[pyfunction]
#[pyo3(signature = (scenario, frame_step_s=0.4))]
pub(crate) fn scenario_figures(
    py: Python<'_>,
    scenario: &Scenario,
    frame_step_s: f64,
) -> PyResult<Vec<(String, std::borrow::Cow<'static, [u8]>)>> {
    let sc = &scenario.inner;
    let files = py.detach(|| {
        let setup = Setup::from_scenario(sc).map_err(errors::input)?;
        let mut log = Vec::new();
        hmauv_scenarios::run(&setup, Some(&mut log))
            .map_err(|e| errors::run(format!("{}: {e}", sc.file)))?;
        let settings = hmauv_scenarios::FigureSettings {
            frame_step_s,
            ..Default::default()
        };
        hmauv_scenarios::run_figures(&setup, &log, &sc.spec.scenario.name, &settings)
            .map_err(|e| errors::value(format!("{}: {e}", sc.file)))
    })?;
    Ok(files
        .into_iter()
        .map(|f| (f.name, std::borrow::Cow::Owned(f.bytes)))
        .collect())
}

/// A validated sweep file (`sweeps/spiral_1000.toml`): a base scenario, the
/// number of runs, the seed and the uncertainty ranges. Load with
/// `Sweep.load(path)`; raises `InputError`.
#[pyclass(frozen, module = "hmauv._hmauv")]
pub(crate) struct Sweep {
    pub(crate) inner: hmauv_scenarios::Sweep,
}

#[pymethods]
impl Sweep {
    /// Reads and validates a sweep file and its base scenario.
    #[staticmethod]
    fn load(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = crate::path_arg(path)?;
        let inner = hmauv_scenarios::Sweep::load(&path).map_err(errors::input)?;
        Ok(Self { inner })
    }

    /// `[sweep] name`.
    #[getter]
    fn name(&self) -> String {
        self.inner.spec().sweep.name.clone()
    }

    /// The sweep file.
    #[getter]
    fn file(&self) -> String {
        self.inner.file().to_owned()
    }

    /// Runs in the whole sweep.
    #[getter]
    fn runs(&self) -> usize {
        self.inner.spec().sweep.runs
    }

    /// The seed (run i depends only on (seed, i)).
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.spec().sweep.seed
    }

    /// The base scenario.
    #[getter]
    fn scenario(&self) -> Scenario {
        Scenario {
            inner: self.inner.scenario().clone(),
        }
    }

    fn __repr__(&self) -> String {
        format!("Sweep({:?}, file={:?})", self.name(), self.inner.file())
    }
}

/// Runs a sweep, or shard (i, n) of it, as `hmauv sweep [--shard i/n]`
/// does (the same draws, the same runs ⌊i·N/n⌋..⌊(i+1)·N/n⌋, in parallel,
/// GIL released). Returns the text of the CLI's `runs.csv` (of
/// `runs-IIII-of-NNNN.csv`: the header only in shard 0), `summary.json`'s
/// text and the wall time, s.
#[pyfunction]
#[pyo3(signature = (sweep, shard=None))]
pub(crate) fn run_sweep(
    py: Python<'_>,
    sweep: &Sweep,
    shard: Option<(usize, usize)>,
) -> PyResult<(String, String, f64)> {
    let s = &sweep.inner;
    let (i, n) = shard.unwrap_or((0, 1));
    if n == 0 || i >= n {
        return Err(errors::value(
            SweepError::Shard {
                shard: i,
                shards: n,
            }
            .to_string(),
        ));
    }
    py.detach(|| {
        let total = s.spec().sweep.runs;
        let started = std::time::Instant::now();
        let rows =
            hmauv_scenarios::run_indices(s, hmauv_scenarios::shard_range(total, i, n), &|| {})
                .map_err(errors::input)?;
        let elapsed = started.elapsed().as_secs_f64();
        let judge = s.judge();
        let csv = String::from_utf8(hmauv_scenarios::rows_csv(
            &rows,
            &s.columns(),
            &judge,
            i == 0,
        ))
        .map_err(|e| errors::value(e.to_string()))?;
        let mut summary = hmauv_scenarios::summarize(&s.spec().sweep.name, &rows, &judge);
        let overrides = &s.scenario().overrides;
        summary.overrides = (!overrides.is_empty()).then(|| overrides.command_text());
        let json = serde_json::to_string_pretty(&summary).map_err(errors::value_of)?;
        Ok((csv, json, elapsed))
    })
}
