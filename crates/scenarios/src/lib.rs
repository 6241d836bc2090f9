//! # hmauv-scenarios
//!
//! The paper's closed loop (Fig. 3) end to end, and what runs it:
//!
//! * [`trajectory`]: η_d(t), η̇_d, η̈_d analytically — the logarithmic spiral
//!   of paper Eq. 22, station keeping, a helix, steps, an acrobatic loop,
//!   and [`path`]: waypoints and CSV tables joined by quintic Hermite
//!   segments; chains of any of them.
//! * [`current`]: constant and Gauss–Markov ocean currents (NED).
//! * [`config`]: scenario TOML files.
//! * [`plant`]: the vehicle, its thrusters and the current as they are;
//!   [`Plant::perturbed`] is the one way to change them.
//! * [`autopilot`]: the controller and allocator, designed on the nominal
//!   model.
//! * [`setup`]: plant + autopilot + trajectory + settings, from a scenario.
//! * [`closed_loop`]: [`ClosedLoop::step`], one zero-order-hold control
//!   period with divergence checks; [`record`]: its log row, result, error.
//! * [`runner`]: [`run`], a whole run, logged or not.
//! * [`metrics`]: per-DOF RMS, max, NRMSE, ISE.
//! * [`output`]: `timeseries.csv` and `summary.json`, written atomically.
//! * [`stats`]: Wilson intervals of pass rates, Spearman rank correlations.
//! * [`draw`]: what a sweep draws per run, and each drawn parameter by name.
//! * [`sweep`]: seeded Monte Carlo sweeps, sharding, CSV and summaries.
//! * [`merge`]: a sharded sweep's shards checked and put back together.
//! * [`compare`]: runs side by side (`hmauv compare`).
//! * [`tune`]: Nelder–Mead PID tuning on a scenario's normalised ISE.
//! * [`spheroid`], [`vehicle_file`]: a complete vehicle file from hull
//!   geometry (`hmauv vehicle spheroid`).

pub mod authority;
pub mod autopilot;
pub mod closed_loop;
pub mod compare;
pub mod config;
pub mod current;
pub mod draw;
pub mod error;
pub mod merge;
pub mod metrics;
pub mod outcome;
pub mod output;
pub mod path;
pub mod plant;
pub mod record;
pub mod runner;
pub mod setup;
pub mod spheroid;
pub mod stats;
pub mod sweep;
pub mod trajectory;
pub mod tune;
pub mod vehicle_file;

pub use autopilot::{Autopilot, ControllerBox};
pub use closed_loop::{ClosedLoop, EulerLoop, QuatLoop};
pub use config::{Scenario, ScenarioError};
pub use metrics::{DofMetrics, Metrics};
pub use outcome::RunOutcome;
pub use plant::{PerturbError, Plant, PlantPerturbation, ThrusterScales};
pub use record::{LogRow, RunError, RunResult};
pub use runner::run;
pub use setup::{Setup, SetupError};
pub use trajectory::{Trajectory, TrajectorySpec};
