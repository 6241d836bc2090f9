//! The report describes its inputs, not the ones it was first written for.
//! Generated from a copy of the workspace's inputs
//! * with the vehicle's thrust limits raised from 40 N to 52 N, no sentence
//!   may still speak of 40 N, and the new limit must appear where the text
//!   states it (the sensitivity's nominal limit, the allocation statistics'
//!   wrench box);
//! * with the spiral's ω changed from π/10 to π/12 in every scenario that
//!   flies π/10, no sentence may still give the scenarios' ω as π/10 (the
//!   verdict grid's two readings of the paper, π/16 and π/10, are the
//!   paper's, not the scenarios', and stay), and π/12 must appear where
//!   the text describes a run.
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

/// The report's Markdown pages (REPORT.md and its appendices), generated
/// from a copy of the workspace's inputs changed by `change` (which gets
/// the copy's root), concatenated.
fn report_of_changed_inputs(tag: &str, change: impl FnOnce(&Path)) -> String {
    let root = workspace_root().expect("the workspace");
    let tmp = std::env::temp_dir().join(format!("hmauv-report-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    for dir in ["vehicles", "scenarios", "gains", "sweeps"] {
        copy_dir(&root.join(dir), &tmp.join(dir));
    }
    change(&tmp);
    let report =
        generate_with(&tmp, &|_| {}, StudyMode::Omit).expect("report of the changed inputs");
    let _ = std::fs::remove_dir_all(&tmp);
    let pages: Vec<&xtask::report::ReportFile> = report
        .files
        .iter()
        .filter(|f| f.path.ends_with(".md"))
        .collect();
    assert!(pages.len() > 1, "REPORT.md and its appendices");
    pages
        .iter()
        .map(|f| String::from_utf8(f.bytes.clone()).unwrap())
        .collect()
}

/// The committed report's Markdown pages, concatenated.
fn committed_pages() -> String {
    let dir = workspace_root().expect("the workspace").join("reports");
    let mut text = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    for e in std::fs::read_dir(dir.join("appendix")).unwrap() {
        text += &std::fs::read_to_string(e.unwrap().path()).unwrap();
    }
    text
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
    // The committed report speaks of the committed limit: the check below
    // can fail.
    assert!(
        mentions(&committed_pages(), "40") > 0,
        "the committed report names 40 N"
    );
    let md = report_of_changed_inputs("thrust", |tmp| {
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
    });
    let stale: Vec<&str> = md.lines().filter(|l| mentions(l, "40") > 0).collect();
    assert!(
        stale.is_empty(),
        "lines still naming 40 N:\n{}",
        stale.join("\n")
    );
    assert!(mentions(&md, "52") >= 2, "the new limit is stated");
}

/// The phrases in which the report names the paper's own readings of
/// Eq. 22's ω (the verdict grid's levels and the garbled equation as
/// printed): π/10 stays in these whatever the scenarios fly.
const PAPER_READINGS: [&str; 5] = [
    "\"ω = π/16 π/10\"",
    "ω ∈ {π/16, π/10}",
    "ω = π/10, at rest",
    "ω = π/10, on the trajectory",
    "ω = π/10, smooth entry",
];

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs the report's closed loops: use cargo test -p xtask --release"
)]
fn val_report_follows_a_changed_spiral_omega() {
    const PI_10: &str = "omega_rad_s = 0.3141592653589793";
    // π/12, as the files write their ω (the shortest f64 that round-trips).
    const PI_12: &str = "omega_rad_s = 0.2617993877991494";
    assert_eq!(
        PI_12
            .rsplit(' ')
            .next()
            .unwrap()
            .parse::<f64>()
            .unwrap()
            .to_bits(),
        (std::f64::consts::PI / 12.0).to_bits()
    );
    let runs_of = |text: &str| {
        PAPER_READINGS
            .iter()
            .fold(text.to_owned(), |t, p| t.replace(p, ""))
            .lines()
            .filter(|l| l.contains("π/10"))
            .count()
    };
    // The committed report gives the scenarios' ω as π/10 outside the
    // paper's readings: the check below can fail.
    assert!(
        runs_of(&committed_pages()) > 0,
        "the committed report describes runs at π/10"
    );
    let mut changed_files = 0;
    let md = report_of_changed_inputs("omega", |tmp| {
        for e in std::fs::read_dir(tmp.join("scenarios")).unwrap() {
            let path = e.unwrap().path();
            if path.extension().is_some_and(|x| x == "toml") {
                let text = std::fs::read_to_string(&path).unwrap();
                if text.contains(PI_10) {
                    let changed = text.replace(PI_10, PI_12).replace("# pi/10", "# pi/12");
                    std::fs::write(&path, changed).unwrap();
                    changed_files += 1;
                }
            }
        }
    });
    assert!(
        changed_files >= 10,
        "the spiral scenarios fly π/10 ({changed_files} files)"
    );
    let stripped = PAPER_READINGS
        .iter()
        .fold(md.clone(), |t, p| t.replace(p, ""));
    let stale: Vec<&str> = stripped.lines().filter(|l| l.contains("π/10")).collect();
    assert!(
        stale.is_empty(),
        "lines still giving the scenarios' ω as π/10:\n{}",
        stale.join("\n")
    );
    assert!(
        md.lines().filter(|l| l.contains("ω = π/12")).count() >= 5,
        "the new ω is stated where runs are described"
    );
}
