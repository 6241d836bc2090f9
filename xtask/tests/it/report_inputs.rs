//! The report describes its inputs, not the ones it was first written for:
//! generated from a copy of the workspace's inputs with the vehicle's
//! thrust limits raised from 40 N to 52 N, no sentence may still speak of
//! 40 N, and the new limit must appear where the text states it (the
//! sensitivity's nominal limit, the allocation statistics' wrench box).
//!
//! The robustness study is left out: it was run on the committed vehicle,
//! so with another vehicle it is stale by construction (the report refuses
//! a stale study; `StudyMode::Omit` says so in its place).

use std::path::Path;

use xtask::report::StudyMode;
use xtask::{generate_with, workspace_root};

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// Mentions of a force of `n` newtons ("40 N", "±40 N", "40.0 N").
fn mentions(text: &str, n: &str) -> usize {
    [format!("{n} N"), format!("{n}.0 N")]
        .iter()
        .map(|p| text.matches(p.as_str()).count())
        .sum()
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs the report's closed loops: use cargo test -p xtask --release"
)]
fn val_report_follows_a_changed_thrust_limit() {
    let root = workspace_root();
    // The committed report speaks of the committed limit: the check below
    // can fail.
    let committed: String = ["REPORT.md", "appendix/sensitivity.md"]
        .iter()
        .map(|p| std::fs::read_to_string(root.join("reports").join(p)).unwrap())
        .collect();
    assert!(
        mentions(&committed, "40") > 0,
        "the committed report names 40 N"
    );

    let tmp = std::env::temp_dir().join(format!("hmauv-report-inputs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    for dir in ["vehicles", "scenarios", "gains", "sweeps"] {
        copy_dir(&root.join(dir), &tmp.join(dir));
    }
    let vehicle = tmp.join("vehicles/hm_auv.toml");
    let text = std::fs::read_to_string(&vehicle).unwrap();
    let changed = text
        .replace("thrust_max_n = 40.0", "thrust_max_n = 52.0")
        .replace("thrust_min_n = -40.0", "thrust_min_n = -52.0")
        // The file's own comments (its generator's), reproduced in the
        // report's appendix.
        .replace("thrust limits +-40 N scaled", "thrust limits +-52 N scaled")
        .replace("= 1.0: +-40.0 N;", "= 1.0: +-52.0 N;");
    assert_ne!(
        text, changed,
        "the vehicle file sets its thrust limits as expected"
    );
    std::fs::write(&vehicle, changed).unwrap();

    let report =
        generate_with(&tmp, &|_| {}, StudyMode::Omit).expect("report of the changed inputs");
    let _ = std::fs::remove_dir_all(&tmp);
    // Every Markdown page: REPORT.md and its appendices.
    let pages: Vec<&xtask::report::ReportFile> = report
        .files
        .iter()
        .filter(|f| f.path.ends_with(".md"))
        .collect();
    assert!(pages.len() > 1, "REPORT.md and its appendices");
    let md: String = pages
        .iter()
        .map(|f| String::from_utf8(f.bytes.clone()).unwrap())
        .collect();
    let stale: Vec<&str> = md.lines().filter(|l| mentions(l, "40") > 0).collect();
    assert!(
        stale.is_empty(),
        "lines still naming 40 N:\n{}",
        stale.join("\n")
    );
    assert!(mentions(&md, "52") >= 2, "the new limit is stated");
}
