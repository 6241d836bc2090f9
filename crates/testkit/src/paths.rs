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
