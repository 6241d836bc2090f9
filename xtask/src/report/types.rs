//! What the report produces, and how it fails: the generated files, the
//! sections' Markdown and CSV, and [`ReportError`].

/// The command that regenerates the report.
pub const REPORT_COMMAND: &str = "cargo xtask report";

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
    /// README.md's results block ([`crate::report::readme`]), its marker
    /// lines included.
    pub readme_block: String,
}

/// Why the report could not be generated (a failing *run* is not an error:
/// it is a finding in the tables).
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The vehicle file could not be read.
    #[error("input: {path}: {source}")]
    ReadVehicle {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The vehicle's parameters are invalid.
    #[error("input: {0}")]
    Vehicle(#[from] hmauv_model::ParamError),
    /// The vehicle's thruster layout is invalid.
    #[error("input: {0}")]
    Layout(#[from] hmauv_alloc::LayoutError),
    /// An open-loop check (energy drift, allocation residuals) failed.
    #[error("input: {0}")]
    Check(#[from] crate::checks::CheckError),
    /// The committed robustness study could not be read or is out of date.
    #[error("robustness study: {0}")]
    Study(#[from] crate::study::StudyError),
    /// A vehicle of the two-vehicle comparison could not be flown.
    #[error("two vehicles on the spiral: {0}")]
    Fleet(#[from] crate::fleet::FleetError),
    /// The baseline run has no spiral to check the J labels on.
    #[error("input: baseline scenario has no trajectory")]
    NoBaselineTrajectory,
    /// A figure could not be drawn.
    #[error("figure {name}: {source}")]
    Figure {
        /// Figure file stem.
        name: String,
        /// What failed.
        #[source]
        source: crate::plots::PlotError,
    },
}

/// A section's Markdown (placed into REPORT.md) and its CSV table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Section {
    /// Markdown.
    pub markdown: String,
    /// CSV, header first.
    pub csv: String,
}
