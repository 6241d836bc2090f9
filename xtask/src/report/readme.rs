//! The block of README.md that states results: rewritten by `cargo xtask
//! report` from the report's data, so that no number about a result in
//! README.md is typed by hand. `regress_committed_report_is_current`
//! fails when README.md's block is not what the code produces.

use std::fmt::Write as _;

use hmauv_model::Dof;
use hmauv_scenarios::max_over;

use super::data::ReportData;
use crate::format::{pct, sig};
use crate::study::{CONDITIONS, CONTROLLERS};

/// The line that opens the block in README.md.
pub const BEGIN: &str = "<!-- results: begin. `cargo xtask report` writes this block from the report's data; do not edit -->";
/// The line that closes it.
pub const END: &str = "<!-- results: end -->";

/// The block's text, between [`BEGIN`] and [`END`] (both lines included).
pub fn block(d: &ReportData) -> String {
    let mut md = format!("{BEGIN}\n");
    let runs: usize = d.study.iter().map(|c| c.summary.runs).sum();
    let all_conditions = CONTROLLERS.iter().filter(|c| c.only.is_none()).count();
    let _ = writeln!(
        md,
        "- The robustness study (`cargo xtask robustness`, `reports/robustness/`): {} Monte Carlo sweeps of `sweeps/`, {runs} runs in all: {all_conditions} controllers under each of {} conditions, and {} under one.",
        d.study.len(),
        CONDITIONS.len(),
        CONTROLLERS.len() - all_conditions,
    );
    if let Some(r) = d.res("controller_nmpc") {
        let _ = writeln!(
            md,
            "- The NMPC on the spiral from rest (`scenarios/spiral_nmpc.toml`): after the {} s transient, rotational NRMSE (range) {} and translational RMS {} m at most; {} commands beyond a limit in {} control periods.",
            sig(r.metrics.transient_s, 3),
            pct(r.metrics.rotational_nrmse_range_max()),
            sig(r.metrics.translational_rms_max_m(), 3),
            r.commands_beyond_limits.total(),
            r.control_steps,
        );
    }
    if let Some(f) = d
        .fleet
        .iter()
        .find(|f| f.scenario == "bluerov2_spiral_nmpc.toml")
    {
        let _ = writeln!(
            md,
            "- The NMPC on the BlueROV2 Heavy's spiral (`scenarios/bluerov2_spiral_nmpc.toml`): RMS after the transient at most {} m in position and {} rad in attitude; {} commands beyond a limit.",
            sig(max_over(Dof::TRANSLATIONAL.map(|k| f.rms[k.index()])), 3),
            sig(max_over(Dof::ROTATIONAL.map(|k| f.rms[k.index()])), 3),
            f.result.commands_beyond_limits.total(),
        );
    }
    md.push_str(END);
    md.push('\n');
    md
}

/// `readme` with its block replaced by `block`; `None` when `readme` does
/// not hold exactly one [`BEGIN`] line followed by an [`END`] line.
pub fn replace_block(readme: &str, block: &str) -> Option<String> {
    let start = readme.find(BEGIN)?;
    if readme[start + BEGIN.len()..].contains(BEGIN) {
        return None;
    }
    let end = start + readme[start..].find(END)? + END.len();
    let end = if readme[end..].starts_with('\n') {
        end + 1
    } else {
        end
    };
    Some(format!("{}{block}{}", &readme[..start], &readme[end..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The block is replaced between its lines, the rest kept byte for
    /// byte; a README without the lines, or with two blocks, is refused.
    #[test]
    fn val_replace_block() {
        let readme = format!("a\n{BEGIN}\nold\n{END}\nb\n");
        let new = format!("{BEGIN}\nnew\n{END}\n");
        assert_eq!(
            replace_block(&readme, &new).unwrap(),
            format!("a\n{BEGIN}\nnew\n{END}\nb\n")
        );
        assert_eq!(replace_block("a\nb\n", &new), None);
        assert_eq!(replace_block(&format!("{readme}{readme}"), &new), None);
    }
}
