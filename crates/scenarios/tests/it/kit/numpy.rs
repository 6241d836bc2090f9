//! The numpy checks' skip rule: a check that cannot run (no python3, no
//! numpy) prints that it skipped, unless `HMAUV_REQUIRE_NUMPY=1` (set by
//! `.ci/run`), which makes it a failure.

/// Where a numpy check named `check` cannot run: a failure when it is
/// required, else a printed skip.
pub fn skip(check: &str, why: &str) {
    let required = std::env::var("HMAUV_REQUIRE_NUMPY").is_ok_and(|v| v == "1");
    assert!(
        !required,
        "HMAUV_REQUIRE_NUMPY=1 but the {check} cannot run: {why}"
    );
    println!("SKIPPED: {check}: {why}");
}
