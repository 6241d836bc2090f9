//! Every bundled scenario's summary metrics at 3 significant figures, as an
//! insta snapshot: a change of any bundled run's result shows up as a short
//! diff to review (`cargo insta review`, see README). A run that fails is
//! recorded with its error, so a scenario that starts or stops failing is a
//! diff too.

use std::fmt::Write as _;

use hmauv_model::Dof;
use hmauv_scenarios::{Scenario, Setup, run};
use xtask::snap;

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "runs every bundled scenario: use cargo test -p xtask --release"
)]
fn regress_bundled_scenarios() {
    let files = hmauv_testkit::paths::bundled_scenarios();
    assert!(files.len() >= 10, "the bundled scenarios are found");
    let mut s = String::from(
        "scenario: rot_nrmse_range_max trans_rms_max_m | rms after transient x y z phi theta psi\n",
    );
    for f in &files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let outcome = Scenario::load(f)
            .map_err(|e| e.to_string())
            .and_then(|sc| Setup::from_scenario(&sc).map_err(|e| e.to_string()))
            .and_then(|setup| run(&setup, None).map_err(|e| e.to_string()));
        match outcome {
            Ok(r) => {
                let m = &r.metrics;
                let rms: Vec<String> = Dof::ALL
                    .iter()
                    .map(|&d| snap(m.after_transient[d].rms, 3))
                    .collect();
                let _ = writeln!(
                    s,
                    "{name}: {} {} | {}",
                    snap(m.rotational_nrmse_range_max(), 3),
                    snap(m.translational_rms_max_m(), 3),
                    rms.join(" ")
                );
            }
            Err(e) => {
                // Only the message's first clause: times in it may move in
                // the last digit.
                let _ = writeln!(s, "{name}: failed: {}", e.split(':').next().unwrap_or(""));
            }
        }
    }
    insta::assert_snapshot!("bundled_scenarios", s);
}
