//! Cross-implementation check: the numpy reference in
//! `bench/python/` runs the same closed loop (`spiral_check.toml`: PID,
//! exact allocation, ideal actuators, RK4, 80 s) and must agree with the
//! Rust `hmauv run` to 1e-9 relative in every CSV column (4e-13 measured;
//! see `bench/python/README.md`). Skipped, saying so, when python3 or numpy is missing.

use std::path::Path;
use std::process::Command;

#[test]
fn val_numpy_reference_agrees() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new("python3")
        .arg(root.join("bench/python/crosscheck.py"))
        .args(["--hmauv", env!("CARGO_BIN_EXE_hmauv"), "--rtol", "1e-9"])
        .current_dir(&root)
        .output();
    let out = match out {
        Ok(o) => o,
        Err(e) => {
            println!("SKIPPED: numpy cross-check: no python3 ({e})");
            return;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    if stdout.contains("SKIPPED") {
        return;
    }
    assert!(
        out.status.success(),
        "Rust and numpy disagree:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
