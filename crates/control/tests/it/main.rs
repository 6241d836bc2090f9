//! hmauv-control's integration tests, one binary. Modules by topic; tests
//! named by their evidence: `val_*` against an independent reference (a
//! hand calculation, a textbook result, another implementation),
//! `regress_*` against our own earlier output, `prop_*` for invariants.
//!
//! `ideal_loop` flies each controller against the model's own dynamics with
//! ideal actuators (the commanded wrench applied as it is): the controllers'
//! convergence and tracking in isolation, not the workspace's closed loop
//! (`hmauv_scenarios::ClosedLoop`, tested there).

mod common;

mod ideal_loop;
mod nmpc;
mod nmpc_pinned;
mod no_heap;
mod observer;
mod sliding_bound;

/// Counts heap allocations per thread, for `no_heap` and `observer`.
#[global_allocator]
static GLOBAL: hmauv_testkit::alloc_count::Counting = hmauv_testkit::alloc_count::Counting;
