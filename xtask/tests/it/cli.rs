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

fn xtask_args(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(args)
        .output()
        .expect("xtask runs")
}

#[test]
fn val_help_lists_sweep_and_bench() {
    let out = xtask("help");
    let text = String::from_utf8_lossy(&out.stdout);
    for task in ["sweep", "bench", "--shard i/n", "--out DIR"] {
        assert!(text.contains(task), "help lacks {task}: {text}");
    }
}

/// A malformed shard is refused before any run, with the value named.
#[test]
fn val_sweep_bad_shard_is_a_clear_error() {
    for (shard, msg) in [
        ("3/2", "need 0 <= i < n"),
        ("x/2", "i is not a number"),
        ("1", "expected i/n"),
    ] {
        let out = xtask_args(&["sweep", "--shard", shard]);
        assert_eq!(out.status.code(), Some(1), "shard {shard}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(msg) && err.contains(shard),
            "shard {shard}: {err}"
        );
    }
}

/// A sweep file that does not exist: an error naming it, exit 1.
#[test]
fn val_sweep_missing_file_is_a_clear_error() {
    let out = xtask_args(&["sweep", "no/such/sweep.toml", "--out", "target/none"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no/such/sweep.toml"), "stderr: {err}");
}
