//! The `hmauv` binary as the command-line tests run it: from the workspace
//! root, waited for or in the background.

use std::process::{Child, Command, Output, Stdio};

use hmauv_testkit::paths::workspace_root;

/// Runs `hmauv ARGS...` from the workspace root and waits for it.
pub fn hmauv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(args)
        .current_dir(workspace_root())
        .output()
        .unwrap()
}

/// Starts `hmauv ARGS...` from the workspace root in the background, its
/// standard output dropped and its standard error kept for the message.
pub fn spawn_hmauv(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(args)
        .current_dir(workspace_root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}
