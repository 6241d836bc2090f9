//! Where the workspace's bundled files are, independent of the crate a test
//! runs in.

use std::path::{Path, PathBuf};

/// The workspace root: the nearest folder at or above the tested package
/// whose `Cargo.toml` has a `[workspace]` table.
///
/// The package is the one cargo names to the test process at run time
/// (`CARGO_MANIFEST_DIR`), not the path compiled into this crate: with a
/// target folder shared by two checkouts, cargo may reuse this crate built
/// in the other one, whose compiled-in path then points at the other
/// checkout's files (or at a folder that is gone).
pub fn workspace_root() -> PathBuf {
    let package = std::env::var_os("CARGO_MANIFEST_DIR")
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")), PathBuf::from);
    package
        .ancestors()
        .find(|d| is_workspace_root(d))
        .unwrap_or_else(|| panic!("no workspace Cargo.toml at or above {}", package.display()))
        .to_path_buf()
}

/// Whether `dir/Cargo.toml` has a `[workspace]` table.
fn is_workspace_root(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("Cargo.toml"))
        .is_ok_and(|t| t.lines().any(|l| l.trim() == "[workspace]"))
}

/// A bundled scenario file, e.g. `scenario("spiral.toml")`.
pub fn scenario(name: &str) -> PathBuf {
    workspace_root().join("scenarios").join(name)
}

/// A bundled vehicle file, e.g. `vehicle("hm_auv.toml")`.
pub fn vehicle(name: &str) -> PathBuf {
    workspace_root().join("vehicles").join(name)
}

/// A bundled sweep file.
pub fn sweep(name: &str) -> PathBuf {
    workspace_root().join("sweeps").join(name)
}

/// Every bundled scenario file (`scenarios/*.toml`, not its subfolders),
/// sorted by name.
pub fn bundled_scenarios() -> Vec<PathBuf> {
    let dir = workspace_root().join("scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.expect("a readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}
