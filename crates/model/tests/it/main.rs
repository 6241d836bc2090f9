//! hmauv-model's integration tests, one binary. Modules by topic; tests
//! named by their evidence: `val_*` against an independent reference (a
//! hand calculation, a textbook result, another implementation), `prop_*`
//! for invariants.

mod common;

mod by_hand;
mod energy;
mod fast_path;
mod frames;
mod hull;
mod integrators;
mod mass_coriolis;
mod params;
mod per_thruster;
