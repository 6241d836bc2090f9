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
pub mod robustness;
pub mod runs;
pub mod text;
pub mod thresholds;

use std::path::Path;

/// One generated file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportFile {
    /// Path relative to `reports/`.
    pub path: String,
    /// Contents.
    pub bytes: Vec<u8>,
}

/// The whole report, in memory.
#[derive(Debug, Clone)]
pub struct Report {
    /// Files, sorted by path.
    pub files: Vec<ReportFile>,
    /// The metric tables rounded to 3 significant figures (insta snapshot).
    pub snapshot: String,
}

/// Why the report could not be generated (a failing *run* is not an error:
/// it is a finding in the tables).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReportError {
    /// A bundled input (vehicle, layout) could not be read.
    #[error("input: {0}")]
    Input(String),
    /// A figure could not be drawn.
    #[error("figure {name}: {message}")]
    Figure {
        /// Figure file stem.
        name: String,
        /// What failed.
        message: String,
    },
}

/// The command that regenerates the report.
pub const REPORT_COMMAND: &str = "cargo xtask report";

/// Generates every report file from the workspace at `root`. `progress`
/// receives a line per stage.
pub fn generate(root: &Path, progress: &(dyn Fn(&str) + Sync)) -> Result<Report, ReportError> {
    text::build(root, progress)
}

/// Workspace root (the parent of this crate's manifest folder).
pub fn workspace_root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}
