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

pub mod bench;
pub mod checks;
pub mod format;
pub mod plots;
pub mod report;
pub mod robustness;
pub mod runs;
pub mod thresholds;

use std::path::Path;

pub use report::{REPORT_COMMAND, Report, ReportError, ReportFile};

/// Generates every report file from the workspace at `root`. `progress`
/// receives a line per stage.
pub fn generate(root: &Path, progress: &(dyn Fn(&str) + Sync)) -> Result<Report, ReportError> {
    report::build(root, progress)
}

/// Workspace root (the parent of this crate's manifest folder).
pub fn workspace_root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}
