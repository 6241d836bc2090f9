//! # xtask: `cargo xtask report`
//!
//! Generates `reports/` — `REPORT.md`, figures (PNG and SVG) and CSV tables
//! — from runs of the workspace's model, allocation, control and scenario
//! crates: the paper's claims tested, its errata measured, and the
//! ablations of the Eq. 22 spiral. Every number in the report is produced
//! by the run; nothing is typed by hand.
//!
//! [`generate`] builds every file in memory (deterministically: runs are
//! independent and collected in a fixed order, numbers have a fixed
//! format, there are no timestamps); the binary writes them atomically, and
//! the regression test compares them with the committed `reports/`.
//!
//! ## Code map
//!
//! (The links below reach this crate's private modules: xtask is the
//! workspace's own tooling and documents its structure for its developers.)
//!
//! Layers, each importing only from the layers above it:
//!
//! * `format` — number and table formatting (`sig`, `pct`, `snap`, CSV
//!   quoting, …); imports nothing from the crate. [`thresholds`] — the
//!   claim bounds (5 %, 1 cm), each defined once.
//! * Simulation: [`runs`] (the closed-loop spiral ablations and per-DOF
//!   steps), [`checks`] (open-loop checks of the errata: energy drift, J
//!   labels, allocation residuals, B's rank), [`fleet`] (the HM-AUV and
//!   the BlueROV2 on the spiral under each controller), [`sensitivity`]
//!   (the one-at-a-time sensitivity runs), [`study`] (the Monte Carlo
//!   robustness study). Only these and `report::data` start simulations.
//! * [`plots`] — the report's own charts on `hmauv_plot`: `bars`
//!   (ablations), `study` (the sweeps' forest plot and box plots),
//!   `tornado` (one parameter at a time), `sensitivity`.
//! * [`report`] — `data` collects every run and check into a typed
//!   `ReportData`; one module per section turns it into Markdown and CSV
//!   (`claims`, `errata`, `ablations`, `steps`, `allocation`,
//!   `robustness`, `sensitivity`, `vehicle`, `fleet`), helped by `metrics` (numbers
//!   derived from a run, the t ≥ 20 s window) and `conditions` (a run's
//!   one-line conditions); `figures` draws the figures, `assemble` writes
//!   REPORT.md, `snapshot` the regression snapshot, `types` holds the
//!   output and error types.
//! * `bench` — `cargo xtask bench`; [`cli`] — the command line's tasks
//!   and arguments (clap); `workspace` — which checkout to work on
//!   ([`workspace_root`]); the binary (`main.rs`) parses the command line,
//!   locates the workspace, dispatches and writes the files.

#![allow(rustdoc::private_intra_doc_links)]

mod attribution;
pub mod bench;
mod checks;
pub mod cli;
mod faults;
mod fleet;
mod format;
mod grid;
mod navigation;
mod plots;
pub mod report;
mod runs;
mod sensitivity;
pub mod study;
#[cfg(test)]
mod test_rows;
mod thresholds;
mod torpedo;
mod workspace;

use std::path::Path;

pub use format::snap;
use report::{Report, ReportError};
pub use workspace::{WorkspaceError, locate_workspace};

/// Generates every report file from the workspace at `root`. `progress`
/// receives a line per stage.
pub fn generate(root: &Path, progress: &(dyn Fn(&str) + Sync)) -> Result<Report, ReportError> {
    report::build(root, progress)
}

/// [`generate`], reading the committed robustness study as `study` says.
pub fn generate_with(
    root: &Path,
    progress: &(dyn Fn(&str) + Sync),
    study: report::StudyMode,
) -> Result<Report, ReportError> {
    report::build_with(root, progress, study)
}

/// The workspace to work on: found from the current folder
/// ([`locate_workspace`]), and refused unless it is the one this binary
/// was built from (a stale build from another clone would run on that
/// clone's files). The one place the compiled-in path is read.
pub fn workspace_root() -> Result<std::path::PathBuf, WorkspaceError> {
    let built = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let start = std::env::current_dir().map_err(WorkspaceError::CurrentDir)?;
    locate_workspace(&built, &start)
}
