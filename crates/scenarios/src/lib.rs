//! # hmauv-scenarios
//!
//! The paper's closed loop (Fig. 3) end to end, and what runs it:
//!
//! * [`trajectory`]: η_d(t), η̇_d, η̈_d analytically — the logarithmic spiral
//!   of paper Eq. 22, station keeping, a helix, steps, an acrobatic loop.
//! * [`current`]: constant and Gauss–Markov ocean currents (NED).
//! * [`config`]: scenario TOML files.
//! * [`runner`]: the zero-order-hold loop with divergence checks.
//! * [`metrics`]: per-DOF RMS, max, NRMSE, ISE.
//! * [`output`]: `timeseries.csv` and `summary.json`, written atomically.
//! * [`sweep`]: seeded Monte Carlo sweeps, sharding, CSV and summaries.
//! * [`tune`]: Nelder–Mead PID tuning on a scenario's normalised ISE.

pub mod config;
pub mod current;
pub mod metrics;
pub mod output;
pub mod runner;
pub mod sweep;
pub mod trajectory;
pub mod tune;

pub use config::{Scenario, ScenarioError};
pub use metrics::{DofMetrics, Metrics};
pub use runner::{LogRow, RunError, RunResult, Setup, run};
pub use trajectory::{Trajectory, TrajectorySpec};
