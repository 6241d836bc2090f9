//! The command line: `help` lists the tasks, an unknown task exits 2.

use std::process::Command;

fn xtask(arg: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg(arg)
        .output()
        .expect("xtask runs")
}

#[test]
fn val_help_lists_report() {
    let out = xtask("help");
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("report"), "help output: {text}");
}

#[test]
fn val_unknown_task_exits_2() {
    let out = xtask("no-such-task");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unknown task `no-such-task`"), "stderr: {err}");
}
