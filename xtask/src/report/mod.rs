//! `cargo xtask report`, by layer: [`data`] runs everything once into a
//! typed [`ReportData`]; each section module turns it into its Markdown
//! and CSV (no section starts a simulation); [`figures`] draws the figures
//! with `crate::plots`; [`assemble`] writes REPORT.md around the sections;
//! [`snapshot`] gives the rounded metric tables of the regression test.

pub mod ablations;
pub mod allocation;
pub mod assemble;
pub mod claims;
pub mod conditions;
pub mod data;
pub mod errata;
pub mod figures;
pub mod metrics;
pub mod robustness;
pub mod sensitivity;
pub mod snapshot;
pub mod steps;
pub mod vehicle;

use std::path::Path;

pub use data::ReportData;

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

/// Runs everything and assembles the files.
pub fn build(root: &Path, progress: &(dyn Fn(&str) + Sync)) -> Result<Report, ReportError> {
    let data = data::collect(root, progress)?;
    let mut files = Vec::new();
    progress("figures");
    files.extend(figures::figures(&data)?);
    progress("tables and REPORT.md");
    let claims = claims::section(&data);
    let errata = errata::section(&data);
    let ablations = ablations::section(&data);
    let steps = steps::section(&data);
    let allocation = allocation::section(&data);
    let robustness = robustness::section(&data);
    let sensitivity = sensitivity::section(&data);
    let md = assemble::report_md(
        &data,
        &assemble::Parts {
            claims: &claims.markdown,
            errata: &errata.markdown,
            ablations: &ablations.markdown,
            steps: &steps.markdown,
            allocation: &allocation.markdown,
            robustness: &robustness.markdown,
            sensitivity: &sensitivity.markdown,
        },
    );
    files.push(ReportFile {
        path: "REPORT.md".into(),
        bytes: md.into_bytes(),
    });
    for (name, s) in [
        ("claims", claims),
        ("errata", errata),
        ("ablations", ablations),
        ("steps", steps),
        ("allocation", allocation),
        ("robustness", robustness),
        ("sensitivity", sensitivity),
    ] {
        files.push(ReportFile {
            path: format!("{name}.csv"),
            bytes: s.csv.into_bytes(),
        });
    }
    files.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(Report {
        files,
        snapshot: snapshot::snapshot(&data),
    })
}
