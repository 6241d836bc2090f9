//! hmauv-scenarios' integration tests, one binary. Modules by topic; tests
//! named by their evidence: `val_*` against an independent reference (a
//! hand calculation, a textbook result, another implementation, the numpy
//! references), `regress_*` against our own earlier output (committed
//! fixtures), `prop_*` for invariants.

mod kit;

mod angles;
mod any_layout;
mod any_layout_sweep;
mod bluerov2;
mod cli;
mod compare;
mod criteria;
mod current;
mod example;
mod fast_path;
mod faults;
mod hardening;
mod memory;
mod merge;
mod navigation;
mod nmpc;
mod no_alloc;
mod numpy;
mod observer_loop;
mod paths;
mod reference;
mod resume;
mod rigid_body_sweep;
mod runner;
mod setup;
mod spheroid;
mod step_with;
mod study_tools;
mod sweep;
mod sweep_draws;
mod torpedo;
mod trajectories;
mod units_guard;
mod writes;

/// Counts heap allocations per thread, for `no_alloc`.
#[global_allocator]
static GLOBAL: hmauv_testkit::alloc_count::Counting = hmauv_testkit::alloc_count::Counting;
