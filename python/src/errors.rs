//! The exception hierarchy: every error of the workspace becomes one of
//! these, with the message the CLI prints (one line naming the file and the
//! field, or the time and the state).
//!
//! ```text
//! HmauvError(Exception)
//! ├── InputError        a file refused: I/O, TOML, a field out of range (ScenarioError, ParamError, …)
//! ├── SetupError        parts that do not fit (SetupError, PerturbError)
//! ├── AllocationError   an allocator refused its input or cannot be built (AllocError)
//! └── RunError          a run stopped early: divergence, singularity, thruster stage (RunError)
//! ```

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    hmauv,
    HmauvError,
    PyException,
    "Base class of every error raised by hmauv."
);
create_exception!(
    hmauv,
    InputError,
    HmauvError,
    "A vehicle, scenario, sweep or gains file was refused (cannot be read, bad TOML, a field out of range). The message is the CLI's one line naming the file and the field."
);
create_exception!(
    hmauv,
    SetupError,
    HmauvError,
    "Parts of a set-up that do not fit together (plant and autopilot thrusters, a perturbation that makes the plant unphysical)."
);
create_exception!(
    hmauv,
    AllocationError,
    HmauvError,
    "An allocator refused its input (a non-finite wrench or tilt) or cannot be built for the vehicle's thrusters."
);
create_exception!(
    hmauv,
    RunError,
    HmauvError,
    "A closed-loop run stopped early: divergence, Euler singularity, or the thruster stage refused a period. The message names the file (for a scenario), the time and the state."
);

/// Adds the exception types to the module.
pub(crate) fn register(py: Python<'_>, m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("HmauvError", py.get_type::<HmauvError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("SetupError", py.get_type::<SetupError>())?;
    m.add("AllocationError", py.get_type::<AllocationError>())?;
    m.add("RunError", py.get_type::<RunError>())?;
    Ok(())
}

/// An [`InputError`] with `e`'s message.
pub(crate) fn input(e: impl std::fmt::Display) -> PyErr {
    InputError::new_err(e.to_string())
}

/// A [`SetupError`] with `e`'s message.
pub(crate) fn setup(e: impl std::fmt::Display) -> PyErr {
    SetupError::new_err(e.to_string())
}

/// An [`AllocationError`] with `e`'s message.
pub(crate) fn allocation(e: impl std::fmt::Display) -> PyErr {
    AllocationError::new_err(e.to_string())
}

/// A [`RunError`] with `e`'s message.
pub(crate) fn run(e: impl std::fmt::Display) -> PyErr {
    RunError::new_err(e.to_string())
}

/// A `ValueError` (bad array shapes, unknown names).
pub(crate) fn value(msg: impl Into<String>) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(msg.into())
}

/// A `ValueError` with `e`'s message.
pub(crate) fn value_of(e: impl std::fmt::Display) -> PyErr {
    value(e.to_string())
}
