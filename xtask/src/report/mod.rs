//! `cargo xtask report`, by layer: [`data`] runs everything once into a
//! typed [`ReportData`]; each section module turns it into its Markdown
//! and CSV (no section starts a simulation); [`figures`] draws the figures
//! with `crate::plots`; [`summary`] writes the first screen; [`assemble`]
//! writes REPORT.md around the sections, whose long tables go to
//! appendices (`reports/appendix/`);
//! [`snapshot`] gives the rounded metric tables of the regression test.

mod ablations;
mod allocation;
mod assemble;
mod claims;
mod conditions;
mod data;
mod errata;
mod faults;
mod figures;
mod fleet;
mod grid;
mod metrics;
mod navigation;
mod nmpc;
mod pairs;
pub mod readme;
mod robustness;
mod sensitivity;
mod snapshot;
mod steps;
mod summary;
mod torpedo;
mod types;
mod vehicle;

use std::path::Path;

pub use data::ReportData;
pub use types::{Appendix, REPORT_COMMAND, Report, ReportError, ReportFile, Section};

/// The file under `reports/` that lists every file the report writes.
pub const MANIFEST: &str = "generated-files.txt";

/// What the report reads of the committed robustness study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyMode {
    /// Read it and spot-check it (the report).
    Load,
    /// Leave it out (the robustness section says so): for a report of
    /// changed inputs, whose study would be stale by construction.
    Omit,
}

/// Runs everything and assembles the files.
pub fn build(root: &Path, progress: &(dyn Fn(&str) + Sync)) -> Result<Report, ReportError> {
    build_with(root, progress, StudyMode::Load)
}

/// [`build`], reading the robustness study as `study` says.
pub fn build_with(
    root: &Path,
    progress: &(dyn Fn(&str) + Sync),
    study: StudyMode,
) -> Result<Report, ReportError> {
    let data = data::collect(root, progress, study)?;
    let mut files = Vec::new();
    progress("figures");
    files.extend(figures::figures(&data)?);
    progress("tables and REPORT.md");
    let claims = claims::section(&data);
    let (grid, grid_appendix) = grid::section(&data);
    let errata = errata::section(&data);
    let ablations = ablations::section(&data);
    let steps = steps::section(&data);
    let allocation = allocation::section(&data);
    let (robustness, attribution, robustness_appendix) = robustness::section(&data);
    let (sensitivity, sensitivity_appendix) = sensitivity::section(&data);
    let (fleet, fleet_appendix) = fleet::section(&data);
    let nmpc = nmpc::section(&data);
    let (knows, knows_appendix) = navigation::section(&data);
    let (faults, faults_appendix) = faults::section(&data);
    let (torpedo, torpedo_appendix) = torpedo::section(&data);
    let moved = |file, title, s: &Section| Appendix {
        file,
        title,
        markdown: s.markdown.clone(),
    };
    let appendices = [
        grid_appendix,
        moved("steps", "Claim 1: per-DOF steps", &steps),
        moved(
            "allocation",
            "Allocation residuals (Eq. 17–20)",
            &allocation,
        ),
        moved("nmpc", "The nonlinear MPC against its targets", &nmpc),
        robustness_appendix,
        sensitivity_appendix,
        fleet_appendix,
        knows_appendix,
        faults_appendix,
        torpedo_appendix,
        figures::gallery(&data),
        vehicle::appendix(&data),
    ];
    let link = |file: &str| {
        appendices
            .iter()
            .find(|a| a.file == file)
            .map(Appendix::path)
            .unwrap_or_default()
    };
    let summary = summary::section(&data);
    let md = assemble::report_md(
        &data,
        &assemble::Parts {
            summary: &summary,
            appendices: &appendices,
            claims: &claims.markdown,
            grid: &grid.markdown,
            errata: &errata.markdown,
            ablations: &ablations.markdown,
            steps: &link("steps"),
            allocation: &link("allocation"),
            robustness: &robustness.markdown,
            sensitivity: &sensitivity.markdown,
            fleet: &fleet.markdown,
            knows: &knows.markdown,
            faults: &faults.markdown,
            torpedo: &torpedo.markdown,
            nmpc: &link("nmpc"),
            gallery: &link("figures"),
            overlay: &figures::overlay_sentence(&data),
        },
    );
    files.push(ReportFile {
        path: "REPORT.md".into(),
        bytes: md.into_bytes(),
    });
    files.extend(appendices.iter().map(Appendix::to_file));
    for (name, s) in [
        ("claims", claims),
        ("grid", grid),
        ("errata", errata),
        ("ablations", ablations),
        ("steps", steps),
        ("allocation", allocation),
        ("robustness", robustness),
        ("attribution", attribution),
        ("sensitivity", sensitivity),
        ("fleet", fleet),
        ("nmpc", nmpc),
        ("knows", knows),
        ("faults", faults),
        ("torpedo", torpedo),
    ] {
        files.push(ReportFile {
            path: format!("{name}.csv"),
            bytes: s.csv.into_bytes(),
        });
    }
    files.sort_by(|a, b| a.path.cmp(&b.path));
    // The list of what it writes, itself included: `cargo xtask report`
    // removes only files that an earlier list named.
    let mut manifest: String = files.iter().map(|f| format!("{}\n", f.path)).collect();
    manifest.push_str(MANIFEST);
    manifest.push('\n');
    files.push(ReportFile {
        path: MANIFEST.into(),
        bytes: manifest.into_bytes(),
    });
    files.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(Report {
        files,
        snapshot: snapshot::snapshot(&data),
        readme_block: readme::block(&data),
    })
}
