//! Regression of the generated report: the metric tables against the
//! committed insta snapshot, and the committed `reports/` against what the
//! code produces now. Generating the report runs every closed-loop
//! configuration once (shared by the tests of this file): ~5 s in release,
//! ~4.5 min unoptimised, so in debug builds these tests are ignored with a
//! reason (the workspace runs integration tests with `--release`; in debug
//! `cargo test -p xtask -- --ignored` runs them). Debug and release give
//! the same bytes (checked once by hand).

use std::sync::OnceLock;

use xtask::report::Report;
use xtask::{generate, workspace_root};

fn report() -> &'static Report {
    static R: OnceLock<Report> = OnceLock::new();
    R.get_or_init(|| {
        generate(&workspace_root().expect("the workspace"), &|_| {}).expect("report generation")
    })
}

/// The metric tables (3 significant figures) against
/// `tests/it/snapshots/it__report__metric_tables.snap`: any change in the
/// model, allocation, controllers or scenarios shows up as a snapshot diff.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs 25 closed loops: ~4.5 min unoptimised; use cargo test -p xtask --release"
)]
fn regress_metric_tables() {
    insta::assert_snapshot!("metric_tables", report().snapshot);
}

/// Every generated file must equal the committed one byte for byte (the
/// generation is deterministic); a stale or missing file fails with the
/// command that fixes it.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs 25 closed loops: ~4.5 min unoptimised; use cargo test -p xtask --release"
)]
fn regress_committed_report_is_current() {
    let dir = workspace_root().expect("the workspace").join("reports");
    let mut stale = Vec::new();
    for f in &report().files {
        let path = dir.join(&f.path);
        match std::fs::read(&path) {
            Ok(bytes) if bytes == f.bytes => {}
            Ok(_) => stale.push(format!("  differs: reports/{}", f.path)),
            Err(_) => stale.push(format!("  missing: reports/{}", f.path)),
        }
    }
    // README.md's results block is generated from the same data.
    let readme =
        std::fs::read_to_string(workspace_root().expect("the workspace").join("README.md"))
            .unwrap();
    match xtask::report::readme::replace_block(&readme, &report().readme_block) {
        Some(new) if new == readme => {}
        Some(_) => stale.push("  differs: README.md's results block".to_owned()),
        None => stale.push("  missing: README.md's results block".to_owned()),
    }
    assert!(
        stale.is_empty(),
        "the committed reports/ no longer match what the code produces:\n{}\nrun `{}` and commit reports/ and README.md",
        stale.join("\n"),
        xtask::report::REPORT_COMMAND
    );
}

/// The report holds every section it must have, and no figure is empty.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs 25 closed loops: ~4.5 min unoptimised; use cargo test -p xtask --release"
)]
fn val_report_has_all_sections() {
    let r = report();
    let md = r
        .files
        .iter()
        .find(|f| f.path == "REPORT.md")
        .expect("REPORT.md");
    let md = String::from_utf8(md.bytes.clone()).expect("UTF-8");
    for needle in [
        "## 1. Claims",
        "## 2. Errata",
        "## 3. Ablations",
        "## 4. Robustness and sensitivity",
        "## 5. Figures",
        "## 6. Two vehicles on the spiral",
        "cargo xtask report",
    ] {
        assert!(md.contains(needle), "REPORT.md lacks {needle:?}");
    }
    // Five claims, one row each.
    for n in 1..=5 {
        assert!(md.contains(&format!("\n| {n} | ")), "claim row {n} missing");
    }
    for f in r.files.iter().filter(|f| f.path.ends_with(".png")) {
        assert!(f.bytes.starts_with(b"\x89PNG"), "{} is not a PNG", f.path);
        assert!(
            f.bytes.len() > 10_000,
            "{} looks empty ({} bytes)",
            f.path,
            f.bytes.len()
        );
    }
    for f in r.files.iter().filter(|f| f.path.ends_with(".svg")) {
        let s = std::str::from_utf8(&f.bytes).expect("SVG is UTF-8");
        assert!(
            s.contains("<svg") && s.contains("<text"),
            "{} has no text",
            f.path
        );
    }
}
