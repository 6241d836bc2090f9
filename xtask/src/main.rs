//! Workspace automation: `cargo xtask <task>`.
//!
//! The report (`cargo xtask report`) arrives with issue 5; until then this
//! binary lists what exists and fails on anything else.

use std::process::ExitCode;

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        None | Some("help") | Some("--help") => {
            println!("usage: cargo xtask <task>\n\ntasks: (none yet; `report` lands with issue 5)");
            ExitCode::SUCCESS
        }
        Some(other) => {
            eprintln!("xtask: unknown task `{other}` (run `cargo xtask help`)");
            ExitCode::from(2)
        }
    }
}
