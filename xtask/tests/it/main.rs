//! xtask's integration tests, one binary: the committed report and its
//! inputs, the bundled scenarios' snapshot, the command line, the checkout
//! xtask locates (`workspace`), and the facts
//! README.md and the TOML comments state. Tests named by their evidence:
//! `val_*` against an independent reference, `regress_*` against our own
//! earlier output (the committed report, snapshots).

mod cli;
mod facts;
mod report;
mod report_inputs;
mod scenarios;
mod workspace;
