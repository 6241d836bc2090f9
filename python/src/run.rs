//! Scenarios, sweeps and whole runs: what the CLI's `hmauv run` and `hmauv
//! sweep` do, returned in memory instead of written to files.

use hmauv_scenarios::SweepError;
use hmauv_scenarios::{LogRow, Setup};
use hmauv_scenarios::{Summary, csv_header_with};
use numpy::PyArrayDyn;
use pyo3::prelude::*;

use crate::errors;
use crate::model::to_array;
use hmauv_model::Files;
use std::path::{Path, PathBuf};

/// `rel` in `base` (`rel` itself in the default, empty `base`).
fn held_path(base: &Path, rel: &str) -> PathBuf {
    base.join(rel)
}

/// `d[table]["name"]`, the name a built file is given (`<name>.toml`).
fn table_name(d: &Bound<'_, PyAny>, table: &str) -> PyResult<String> {
    d.get_item(table)
        .and_then(|t| t.get_item("name"))
        .and_then(|n| n.extract::<String>())
        .map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "the dict needs {table}.name (a str): the file it stands for is named after it"
            ))
        })
}

/// A relative path with no `..`: where a held file is written by `save`.
fn relative_inside(p: &Path, what: &str) -> PyResult<()> {
    use std::path::Component;
    let inside = p
        .components()
        .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
    if p.as_os_str().is_empty() || !inside {
        return Err(errors::value(format!(
            "{what} {:?}: a file held in memory needs a relative path without '..' (it is saved at that path in the folder given to save)",
            p.display().to_string()
        )));
    }
    Ok(())
}

/// The `files` argument: relative path → text (str) or `hmauv.Vehicle`.
fn hold_files(held: &mut Files, base: &Path, files: &Bound<'_, PyAny>) -> PyResult<()> {
    let Ok(files) = files.cast::<pyo3::types::PyDict>() else {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "files must be a dict of relative path to text (str) or hmauv.Vehicle, got {}",
            files.get_type().name()?
        )));
    };
    for (k, v) in files.iter() {
        let rel = crate::path_arg(&k)?;
        relative_inside(&rel, "files key")?;
        let text = if let Ok(v) = v.cast::<crate::model::Vehicle>() {
            v.get().text.clone()
        } else if let Ok(t) = v.extract::<String>() {
            t
        } else {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "files[{:?}]: a file's text (str) or a hmauv.Vehicle, got {}",
                rel.display().to_string(),
                v.get_type().name()?
            )));
        };
        held.insert(&base.join(&rel), text);
    }
    Ok(())
}

/// The dict's TOML text, each `hmauv.Vehicle` in it held in `held` as
/// `<vehicle name>.toml` and replaced by that path.
fn dict_text_holding_vehicles(
    d: &Bound<'_, PyAny>,
    base: &Path,
    held: &mut Files,
) -> PyResult<String> {
    let mut hold = |obj: &Bound<'_, PyAny>, key: &str| -> PyResult<Option<String>> {
        let Ok(v) = obj.cast::<crate::model::Vehicle>() else {
            return Ok(None);
        };
        let v = v.get();
        let name = v.held_name();
        let path = base.join(&name);
        match held.get(&path) {
            Some(t) if t != v.text => {
                return Err(errors::value(format!(
                    "{key}: another file is held as {name:?} (two vehicles named {:?}?)",
                    v.inner.params().vehicle.name
                )));
            }
            _ => held.insert(&path, v.text.clone()),
        }
        Ok(Some(name))
    };
    crate::toml_value::dict_text(d, &mut hold)
}

/// The last component of a file's path (`scenarios/spiral.toml` →
/// `spiral.toml`).
fn file_name(file: &str) -> PyResult<PathBuf> {
    Path::new(file)
        .file_name()
        .map(PathBuf::from)
        .ok_or_else(|| errors::value(format!("{file:?} names no file")))
}

/// Where `save` writes each held file: its path relative to `base`, in `dir`.
fn held_outputs(files: &Files, base: &Path, dir: &Path) -> PyResult<Vec<(PathBuf, String)>> {
    use std::path::Component;
    let base: PathBuf = base
        .components()
        .filter(|c| !matches!(c, Component::CurDir))
        .collect();
    files
        .iter()
        .map(|(p, t)| {
            let rel = p.strip_prefix(&base).map_err(|_| {
                errors::value(format!(
                    "{}: held outside the scenario's folder {}, cannot be saved beside it",
                    p.display(),
                    base.display()
                ))
            })?;
            relative_inside(rel, "held file")?;
            Ok((dir.join(rel), t.to_owned()))
        })
        .collect()
}

/// Writes each (path, text), folders made; nothing is written when a path
/// exists (unless `overwrite`) or two texts would go to one path.
fn write_all(out: &[(PathBuf, String)], overwrite: bool) -> PyResult<()> {
    let mut seen = std::collections::BTreeSet::new();
    for (p, _) in out {
        if !seen.insert(p) {
            return Err(errors::value(format!(
                "{}: two files would be saved at this path (a held file named as the scenario or sweep file?)",
                p.display()
            )));
        }
        if !overwrite && std::fs::symlink_metadata(p).is_ok() {
            return Err(pyo3::exceptions::PyFileExistsError::new_err(format!(
                "{}: exists (pass overwrite=True to replace it)",
                p.display()
            )));
        }
    }
    for (p, text) in out {
        let io = |e: std::io::Error| {
            pyo3::exceptions::PyOSError::new_err(format!("{}: {e}", p.display()))
        };
        if let Some(parent) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            if parent.exists() && !parent.is_dir() {
                return Err(pyo3::exceptions::PyNotADirectoryError::new_err(format!(
                    "{}: not a folder (save(dir) writes the files into a folder)",
                    parent.display()
                )));
            }
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        // Atomically, and only over a regular file: a link is not followed,
        // a fifo or a device is refused (the command line's rule).
        hmauv_scenarios::write_atomic(p, text.as_bytes()).map_err(io)?;
    }
    Ok(())
}

/// The error of `to_toml` or `save` on a scenario `with_settings` changed.
fn changed(file: &str) -> PyErr {
    errors::value(format!(
        "{file}: changed by with_settings, so no file's text says what it is; build it with from_dict (or edit the file) instead"
    ))
}

/// A validated scenario file (`scenarios/spiral.toml`): vehicle,
/// trajectory, controller, allocation, actuators, current and simulation
/// settings. Load with `Scenario.load(path)`; a refused file raises
/// `InputError` with the CLI's message.
#[pyclass(frozen, module = "hmauv._hmauv")]
#[derive(Clone)]
pub(crate) struct Scenario {
    pub(crate) inner: hmauv_scenarios::Scenario,
    /// The scenario file's text: as read, or as `from_dict` wrote it;
    /// `None` once `with_settings` changed it (no file says so).
    pub(crate) text: Option<String>,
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
        let (text, _) = hmauv_model::read_text(&path).map_err(errors::input)?;
        Ok(Self {
            inner,
            text: Some(text),
        })
    }

    /// A scenario built in memory from a dict of the scenario file's tables
    /// (`scenario`, `trajectory`, `controller`, `allocation`, `simulation`,
    /// …: the keys and units of `scenarios/*.toml`; a trajectory's
    /// waypoints inline). `d["scenario"]["vehicle"]` (and `model_vehicle`)
    /// is a path relative to `base_dir`, or a `hmauv.Vehicle`, then held
    /// in memory as `<vehicle name>.toml`. `files` maps more relative paths
    /// (gains files, trajectory tables, vehicles) to their text (a str) or
    /// to a `Vehicle`; a path neither held nor given is read from the disk,
    /// relative to `base_dir` (default: the working folder, as for a file
    /// given by a bare name).
    ///
    /// The dict becomes TOML text (`to_toml()`), checked by the same code
    /// as a file named `<scenario name>.toml` in `base_dir`: a refused
    /// value raises `InputError` with the file's one-line message naming
    /// the key; a value with no TOML form raises `TypeError` naming its key
    /// path; a bad `files` entry raises `TypeError` or `ValueError`.
    #[staticmethod]
    #[pyo3(signature = (d, files=None, base_dir=None))]
    fn from_dict(
        d: &Bound<'_, PyAny>,
        files: Option<&Bound<'_, PyAny>>,
        base_dir: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let base = match base_dir {
            Some(b) => crate::path_arg(b)?,
            // As the CLI's folder of a bare file name: paths resolve against the
            // working folder and read as given (`hm_auv.toml`, not `./hm_auv.toml`).
            None => PathBuf::new(),
        };
        let mut held = Files::disk();
        if let Some(f) = files {
            hold_files(&mut held, &base, f)?;
        }
        let text = dict_text_holding_vehicles(d, &base, &mut held)?;
        let file = held_path(&base, &format!("{}.toml", table_name(d, "scenario")?));
        let inner = hmauv_scenarios::Scenario::from_toml_str_in(
            &text,
            &file.display().to_string(),
            &base,
            &held,
        )
        .map_err(errors::input)?;
        Ok(Self {
            inner,
            text: Some(text),
        })
    }

    /// The scenario file's TOML text. Raises `ValueError` for a scenario
    /// changed by `with_settings` (no text says what it now is).
    fn to_toml(&self) -> PyResult<String> {
        self.text.clone().ok_or_else(|| changed(&self.inner.file))
    }

    /// The files held in memory (vehicles, gains, tables), by path as
    /// given (relative to `base_dir`), and their texts.
    #[getter]
    fn held_files(&self) -> Vec<(String, String)> {
        self.inner
            .files
            .iter()
            .map(|(p, t)| (p.display().to_string(), t.to_owned()))
            .collect()
    }

    /// The folder its relative paths resolve against.
    #[getter]
    fn base_dir(&self) -> String {
        match self.inner.base_dir.display().to_string() {
            d if d.is_empty() => ".".into(),
            d => d,
        }
    }

    /// Writes the scenario file (`<its file name>` in `dir`) and every file
    /// it holds in memory (at its path relative to `base_dir`, folders
    /// made), so that `hmauv run DIR/<name>.toml` runs it. Paths it names
    /// that are not held are written as given: a relative one then resolves
    /// against `dir`. Refuses (`FileExistsError`, nothing written) to
    /// replace an existing file unless `overwrite=True`; returns the
    /// scenario file's path.
    #[pyo3(signature = (dir, overwrite=false))]
    fn save(&self, dir: &Bound<'_, PyAny>, overwrite: bool) -> PyResult<String> {
        let dir = crate::path_arg(dir)?;
        let text = self.to_toml()?;
        let main = dir.join(file_name(&self.inner.file)?);
        let mut out = vec![(main.clone(), text)];
        out.extend(held_outputs(&self.inner.files, &self.inner.base_dir, &dir)?);
        write_all(&out, overwrite)?;
        Ok(main.display().to_string())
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
        Ok(Self { inner, text: None })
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
    /// The sweep file's text (as read, or as `from_dict` wrote it).
    pub(crate) text: String,
}

#[pymethods]
impl Sweep {
    /// Reads and validates a sweep file and its base scenario.
    #[staticmethod]
    fn load(path: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = crate::path_arg(path)?;
        let inner = hmauv_scenarios::Sweep::load(&path).map_err(errors::input)?;
        let (text, _) = hmauv_model::read_text(&path).map_err(errors::input)?;
        Ok(Self { inner, text })
    }

    /// A sweep built in memory from a dict of the sweep file's tables
    /// (`sweep`, `uncertainty`, `criteria`, …: the keys of
    /// `sweeps/*.toml`). Its base scenario is `scenario`: a
    /// `hmauv.Scenario` (held in memory as `<scenario name>.toml` with the
    /// files it holds; the sweep's paths then resolve against the
    /// scenario's `base_dir`), or a path relative to `base_dir` (default
    /// the working folder); or, when `scenario` is None, the dict's `sweep.scenario`.
    /// `files` as for `Scenario.from_dict`. Checked by the same code as a
    /// file named `<sweep name>.toml`; raises `InputError` with the file's
    /// one-line message, `TypeError` for a value with no TOML form,
    /// `ValueError` for a scenario changed by `with_settings`.
    #[staticmethod]
    #[pyo3(signature = (d, scenario=None, files=None, base_dir=None))]
    fn from_dict(
        py: Python<'_>,
        d: &Bound<'_, PyAny>,
        scenario: Option<&Bound<'_, PyAny>>,
        files: Option<&Bound<'_, PyAny>>,
        base_dir: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        use pyo3::types::{PyDict, PyDictMethods};
        let mut base = match base_dir {
            Some(b) => crate::path_arg(b)?,
            // As the CLI's folder of a bare file name: paths resolve against the
            // working folder and read as given (`hm_auv.toml`, not `./hm_auv.toml`).
            None => PathBuf::new(),
        };
        let mut held = Files::disk();
        let Ok(d) = d.cast::<PyDict>() else {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "Sweep.from_dict: d must be a dict of the sweep file's tables, got {}",
                d.get_type().name()?
            )));
        };
        // Copies: the caller's dicts are not changed.
        let d = d.copy()?;
        let table = PyDict::new(py);
        if let Some(t) = d.get_item("sweep")?
            && let Ok(t) = t.cast::<PyDict>()
        {
            table.update(t.as_mapping())?;
        }
        match scenario {
            None => {}
            Some(sc) => {
                let relative = if let Ok(sc) = sc.cast::<Scenario>() {
                    let sc = sc.get();
                    if base_dir.is_some() && base != sc.inner.base_dir {
                        return Err(errors::value(format!(
                            "base_dir = {:?}: a sweep of a Scenario resolves its paths against the scenario's base_dir, {:?}",
                            base.display().to_string(),
                            sc.inner.base_dir.display().to_string()
                        )));
                    }
                    base = sc.inner.base_dir.clone();
                    held = sc.inner.files.clone();
                    let name = format!("{}.toml", sc.inner.spec.scenario.name);
                    held.insert(&held_path(&base, &name), sc.to_toml()?);
                    name
                } else {
                    crate::path_arg(sc)?.display().to_string()
                };
                table.set_item("scenario", relative)?;
                d.set_item("sweep", table)?;
            }
        }
        if let Some(f) = files {
            hold_files(&mut held, &base, f)?;
        }
        let text = dict_text_holding_vehicles(d.as_any(), &base, &mut held)?;
        let file = held_path(&base, &format!("{}.toml", table_name(d.as_any(), "sweep")?));
        let inner = hmauv_scenarios::Sweep::from_toml_str_in(
            &text,
            &file.display().to_string(),
            &base,
            &held,
            &hmauv_scenarios::Overrides::default(),
        )
        .map_err(errors::input)?;
        Ok(Self { inner, text })
    }

    /// The sweep file's TOML text.
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    /// Writes the sweep file (`<its file name>` in `dir`) and every file its
    /// scenario holds in memory (the scenario file itself when it was given
    /// as a `Scenario`), so that `hmauv sweep DIR/<name>.toml` runs it
    /// (`Scenario.save` on the paths not held). Refuses
    /// (`FileExistsError`, nothing written) to replace an existing file
    /// unless `overwrite=True`; returns the sweep file's path.
    #[pyo3(signature = (dir, overwrite=false))]
    fn save(&self, dir: &Bound<'_, PyAny>, overwrite: bool) -> PyResult<String> {
        let dir = crate::path_arg(dir)?;
        let main = dir.join(file_name(self.inner.file())?);
        let mut out = vec![(main.clone(), self.text.clone())];
        let sc = self.inner.scenario();
        out.extend(held_outputs(&sc.files, &sc.base_dir, &dir)?);
        write_all(&out, overwrite)?;
        Ok(main.display().to_string())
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
        let sc = self.inner.scenario();
        // Its text, when the sweep holds it (a sweep built from a
        // `Scenario`); otherwise as read from its file.
        let text = sc
            .files
            .get(std::path::Path::new(&sc.file))
            .map(str::to_owned)
            .or_else(|| {
                hmauv_model::read_text(std::path::Path::new(&sc.file))
                    .ok()
                    .map(|t| t.0)
            });
        Scenario {
            inner: sc.clone(),
            text,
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
