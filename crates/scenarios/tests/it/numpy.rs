//! Cross-implementation check: the numpy reference in
//! `bench/python/` runs the same closed loop (PID, exact allocation, RK4,
//! 80 s; `spiral_check.toml` with ideal actuators and
//! `spiral_check_dynamic.toml` with dynamic ones) and must agree with the
//! Rust `hmauv run` to 1e-9 relative in every CSV column (4e-13 and 1.3e-12
//! measured; see `bench/python/README.md`). Skipped, saying so, when
//! python3 or numpy is missing — unless `HMAUV_REQUIRE_NUMPY=1` (set by
//! `.ci/run`), which turns a skip into a failure.

use std::path::Path;
use std::process::Command;

#[test]
fn val_numpy_reference_agrees() {
    for scenario in ["spiral_check.toml", "spiral_check_dynamic.toml"] {
        cross_check(scenario);
    }
}

/// The skip rule of the numpy checks, under this check's name.
fn skip(why: &str) {
    crate::kit::numpy::skip("numpy cross-check", why);
}

fn cross_check(scenario: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = Command::new("python3")
        .arg(root.join("bench/python/crosscheck.py"))
        .arg(root.join("bench/python").join(scenario))
        .args(["--hmauv", env!("CARGO_BIN_EXE_hmauv"), "--rtol", "1e-9"])
        .current_dir(&root)
        .output();
    let out = match out {
        Ok(o) => o,
        Err(e) => {
            skip(&format!("no python3 ({e})"));
            return;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    if stdout.contains("SKIPPED") {
        skip(stdout.trim());
        return;
    }
    assert!(
        out.status.success(),
        "{scenario}: Rust and numpy disagree:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
