//! Many runs: Monte Carlo sweeps (the draws, sharding, the merge), their
//! statistics, and the comparison of finished runs.

pub(crate) mod compare;
pub(crate) mod draw;
pub(crate) mod merge;
pub(crate) mod run_log;
pub(crate) mod stats;
pub(crate) mod sweep;
