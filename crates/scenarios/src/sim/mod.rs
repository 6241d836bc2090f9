//! One run: the plant, the autopilot built on the nominal model, the
//! closed loop that flies them, and what a run records and measures.

pub(crate) mod authority;
pub(crate) mod autopilot;
pub(crate) mod build;
pub(crate) mod closed_loop;
pub(crate) mod faults;
pub(crate) mod metrics;
pub(crate) mod monitor;
pub(crate) mod navigation;
pub(crate) mod outcome;
pub(crate) mod plant;
pub(crate) mod record;
pub(crate) mod runner;
pub(crate) mod schedule;
pub(crate) mod setup;
pub(crate) mod state_rep;
pub(crate) mod torpedo_metrics;
