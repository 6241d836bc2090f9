//! What the scenario tests share, so that each test states its evidence
//! and not its plumbing:
//!
//! * [`cli`]: the `hmauv` binary, waited for or in the background.
//! * [`load`]: loaders for the bundled vehicle and scenario files.
//! * [`numpy`]: the numpy checks' skip rule (`HMAUV_REQUIRE_NUMPY`).
//! * [`harness`]: run a scenario and hold its result to an
//!   [`harness::Expectation`] (the test states the bound and why).
//! * [`sweep`]: an uncertainty with every spread drawn, a fresh folder for
//!   a test's files, a sweep file from its parts, and the check that a
//!   sweep's shards merge to its unsharded run.

pub mod cli;
pub mod harness;
pub mod load;
pub mod numpy;
pub mod sweep;
