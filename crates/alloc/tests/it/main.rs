//! hmauv-alloc's integration tests, one binary. Modules by topic; tests
//! named by their evidence: `val_*` against an independent reference (a
//! hand calculation, another implementation), `regress_*` against our own
//! earlier output, `prop_*` for invariants.

mod common;

mod actuators;
mod bluerov2_steps;
mod command_check;
mod constrained;
mod constrained_qp;
mod exact;
mod faults;
mod layout;
mod no_heap;
mod paper_allocators;
mod paper_geometry;
mod residual_stats;
mod stage;
mod stage_pinned;
mod surfaces;
mod thruster_checks;

/// Counts heap allocations per thread, for `no_heap`.
#[global_allocator]
static GLOBAL: hmauv_testkit::alloc_count::Counting = hmauv_testkit::alloc_count::Counting;
