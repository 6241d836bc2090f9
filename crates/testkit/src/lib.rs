//! # hmauv-testkit
//!
//! What the workspace's tests share, so that each test states its evidence
//! and not its plumbing:
//!
//! * [`paths`]: the workspace root and the bundled input folders.
//! * [`alloc_count`]: a counting global allocator that counts `alloc`,
//!   `alloc_zeroed` and `realloc` of the measuring thread only.
//! * [`proptest_config`]: the one proptest configuration (fixed seed,
//!   overridable with `PROPTEST_RNG_SEED`, no failure files).
//!
//! It depends on no crate of the workspace, so the tests of every crate can
//! use it without building the crates above them; the scenario loaders and
//! the run-checking harness are the scenario tests' own (`kit`).
//!
//! Test names say their evidence: `val_*` against an independent reference
//! (a hand computation, a textbook formula, another implementation),
//! `regress_*` against the workspace's own earlier output (committed
//! fixtures, the report, snapshots), `prop_*` for invariants over generated
//! inputs.

pub mod alloc_count;
pub mod paths;

/// Proptest settings: `cases` cases from a fixed seed, so CI runs exactly
/// the cases a developer ran (a random seed once drew a rare solver stall
/// that no later run could reproduce); no failure files are written (the
/// failing input is printed). Set `PROPTEST_RNG_SEED` (a decimal u64) to
/// explore others.
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    let seed = match std::env::var("PROPTEST_RNG_SEED") {
        Ok(s) => s
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("PROPTEST_RNG_SEED = {s:?}: expected a decimal u64")),
        Err(_) => 0x4855_4d41_5556,
    };
    proptest::test_runner::Config {
        cases,
        failure_persistence: None,
        rng_seed: proptest::test_runner::RngSeed::Fixed(seed),
        ..proptest::test_runner::Config::default()
    }
}
