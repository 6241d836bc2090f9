//! The errors of loading and building a run: every variant names the file
//! (and the field, where there is one) and keeps its source error.

use hmauv_model::InputError;

/// A scenario could not be loaded or built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The scenario or sweep file could not be read or parsed, or a value
    /// is out of range ([`InputError::Invalid`] names the field).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The vehicle file was refused.
    #[error("{0}")]
    Vehicle(#[from] hmauv_model::ParamError),
    /// The vehicle's `[thrusters]` table was refused.
    #[error("{0}")]
    Layout(#[from] hmauv_alloc::LayoutError),
    /// Explicit gains or a gains file were refused.
    #[error("{0}")]
    Gains(#[from] hmauv_control::GainsError),
    /// The pole-placement design failed.
    #[error("{file}: {source}")]
    Design {
        /// The scenario file.
        file: String,
        /// Why.
        source: hmauv_control::DesignError,
    },
    /// The controller refused its configuration.
    #[error("{file}: {source}")]
    Controller {
        /// The scenario file.
        file: String,
        /// Why.
        source: hmauv_control::GainsError,
    },
    /// The NMPC refused its settings or the vehicle's thrusters.
    #[error("{file}: {source}")]
    Nmpc {
        /// The scenario file.
        file: String,
        /// Why.
        source: hmauv_control::NmpcError,
    },
    /// The disturbance observer refused its settings.
    #[error("{file}: {source}")]
    Observer {
        /// The scenario file.
        file: String,
        /// Why.
        source: hmauv_control::ObserverError,
    },
    /// The allocator `allocation.allocator` names could not be built for
    /// the vehicle's thrusters (a layout it does not handle, a singular B).
    #[error("{file}: allocation.allocator: {source}")]
    Allocator {
        /// The scenario file.
        file: String,
        /// Why.
        source: hmauv_alloc::AllocError,
    },
    /// The plant and the autopilot do not fit together.
    #[error("{file}: {source}")]
    Setup {
        /// The scenario file.
        file: String,
        /// Why.
        source: SetupError,
    },
    /// Tuning failed.
    #[error("{file}: tuning: {source}")]
    Tuning {
        /// The scenario file.
        file: String,
        /// Why.
        source: hmauv_control::NelderMeadError,
    },
    /// Every tuning run failed (diverged, or hit a limit): there are no
    /// gains to write.
    #[error(
        "{file}: tuning: none of the {runs} runs finished (each diverged or hit a limit), \
         so there are no tuned gains; start from gains that fly the scenario"
    )]
    NoFiniteTuning {
        /// The scenario file.
        file: String,
        /// Closed-loop runs made (the starting gains' included).
        runs: usize,
    },
}

/// A set-up that cannot run: a plant and an autopilot that do not fit
/// together, or settings out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// A run setting (duration, window, steps, bounds) or the trajectory is
    /// out of range.
    #[error("{0}")]
    Settings(#[from] hmauv_model::InputError),
    /// The plant has thrusters but the autopilot has no allocator, or the
    /// reverse.
    #[error(
        "the plant {plant} thrusters but the autopilot {autopilot} an allocator \
         (allocation.allocator = \"none\" needs a vehicle driven by its wrench directly)"
    )]
    ThrustersMismatch {
        /// "has" or "has no".
        plant: &'static str,
        /// "has" or "has no".
        autopilot: &'static str,
    },
    /// Fins and propellers with an allocator, or a torpedo autopilot
    /// without them (or the reverse).
    #[error(
        "the plant {plant} fins and propellers but the autopilot {autopilot} (a vehicle with \
         [control_surfaces] is flown by controller.kind = \"torpedo\" without an allocator)"
    )]
    SurfacesMismatch {
        /// "has" or "has no".
        plant: &'static str,
        /// What the autopilot is.
        autopilot: &'static str,
    },
    /// The allocator was designed for thrusters in other places or tilting
    /// about other axes than the plant's.
    #[error("the allocator's thruster geometry (positions, tilt axes) differs from the plant's")]
    GeometryMismatch,
    /// A fault on a vehicle without thrusters, or one its thrusters cannot
    /// suffer.
    #[error("fault {index}: {why}")]
    Fault {
        /// The fault's index in the set-up's list.
        index: usize,
        /// Why it is refused.
        why: String,
    },
}
