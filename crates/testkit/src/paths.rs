//! Where the workspace's bundled files are, independent of the crate a test
//! runs in.

use std::path::{Path, PathBuf};

/// The workspace root (the folder of the top-level `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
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
