//! # hmauv-python
//!
//! The extension module `hmauv._hmauv` (PyO3, built by maturin:
//! `pip install ./python`). It exposes the workspace's own code, never a
//! copy of it:
//!
//! * `model`: `Vehicle` — M, M⁻¹, C(ν), D(ν), g(η) and ν̇ (paper Eq. 7–14,
//!   21) on numpy arrays with a leading batch axis.
//! * `alloc`: `Allocator` — the four allocators (Eq. 17–20 as published,
//!   corrected, exact, constrained) on arrays of wrenches.
//! * `run`: `Scenario`, `Sweep`, `run_scenario` (the CLI's `hmauv run`:
//!   the same columns, bit for bit) and `run_sweep` (the CLI's `hmauv
//!   sweep`: the same seeding and sharding, through
//!   `hmauv_scenarios::sweep`'s public API).
//! * `env`: `Sim` and `BatchSim`, the cores of the Gymnasium
//!   environments: `hmauv_scenarios::ClosedLoop::step_with`, one control
//!   period with the agent's demand.
//!
//! Errors become the exceptions of `errors` with the one-line message the
//! CLI prints. Long calls release the GIL (`Python::detach`).

use pyo3::prelude::*;

mod alloc;
mod env;
mod errors;
mod model;
mod run;
mod toml_value;

/// The folder of the workspace this module was built from (its
/// `scenarios/`, `vehicles/`, `sweeps/`), as the `hmauv list` command finds
/// the bundled scenarios. The compiled-in path is all an installed wheel
/// knows of its checkout, which may have moved or gone since: `hmauv`'s
/// `data_path` says so when a file is missing there, and `HMAUV_HOME`
/// names another folder.
fn workspace_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A path argument as Python's `os` functions take one: `str`, `bytes` or
/// an `os.PathLike` of either (through `os.fsencode`: on Unix the bytes
/// are the path, not decoded). Anything else raises `os`'s own
/// `TypeError` ("expected str, bytes or os.PathLike object, not int"), the
/// message the Python wrappers' `os.fspath` gives too, so that every path
/// argument accepts, and names as accepted, the same types.
pub(crate) fn path_arg(obj: &Bound<'_, PyAny>) -> PyResult<std::path::PathBuf> {
    let os = obj.py().import("os")?;
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let encoded = os.call_method1("fsencode", (obj,))?;
        let bytes: std::borrow::Cow<'_, [u8]> = encoded.extract()?;
        Ok(std::path::PathBuf::from(std::ffi::OsStr::from_bytes(
            &bytes,
        )))
    }
    #[cfg(not(unix))]
    {
        let text: String = os.call_method1("fsdecode", (obj,))?.extract()?;
        Ok(std::path::PathBuf::from(text))
    }
}

/// The extension module.
#[pymodule]
fn _hmauv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    errors::register(py, m)?;
    m.add_class::<model::Vehicle>()?;
    m.add_class::<alloc::Allocator>()?;
    m.add_class::<run::Scenario>()?;
    m.add_class::<run::Sweep>()?;
    m.add_class::<env::Sim>()?;
    m.add_class::<env::BatchSim>()?;
    m.add_function(wrap_pyfunction!(run::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(run::run_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(run::scenario_figures, m)?)?;
    m.add_function(wrap_pyfunction!(toml_value::dict_to_toml, m)?)?;
    m.add("CSV_HEADER", hmauv_scenarios::CSV_HEADER.to_vec())?;
    m.add(
        "ESTIMATE_COLUMNS",
        hmauv_scenarios::ESTIMATE_COLUMNS.to_vec(),
    )?;
    m.add(
        "WORKSPACE_DIR",
        workspace_dir()
            .canonicalize()
            .unwrap_or_else(|_| workspace_dir())
            .display()
            .to_string(),
    )?;
    m.add("OBS_DIM", env::OBS_DIM)?;
    m.add("ACT_DIM", env::ACT_DIM)?;
    m.add("OBS_BOUND", env::OBS_BOUND)?;
    m.add("MAX_NUM_ENVS", env::MAX_ENVS)?;
    Ok(())
}
