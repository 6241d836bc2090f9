//! Which checkout xtask works on.
//!
//! The folder is found at run time, from where `cargo xtask` is run, never
//! taken from the path compiled into the binary alone: two clones that share
//! a target folder share the xtask binary too (cargo can judge the build of
//! one clone fresh for the other), and that binary's compiled-in path
//! names the first clone. Running there against the other clone's files
//! would report on the wrong checkout, so a binary built elsewhere is
//! refused instead.

use std::path::{Path, PathBuf};

/// Why the workspace could not be located, or may not be used.
#[derive(Debug, thiserror::Error)]
pub enum WorkspaceError {
    /// The current folder cannot be read.
    #[error("cannot read the current folder: {0}")]
    CurrentDir(#[source] std::io::Error),
    /// No folder from the start up holds the workspace.
    #[error(
        "no workspace in {} or any folder above it (looked for a Cargo.toml with a [workspace] table beside xtask/Cargo.toml): run cargo xtask inside the checkout",
        start.display()
    )]
    NotFound {
        /// Where the search started.
        start: PathBuf,
    },
    /// A candidate's Cargo.toml cannot be read or is not TOML.
    #[error("{}: {message}", path.display())]
    Manifest {
        /// The Cargo.toml.
        path: PathBuf,
        /// Why (one line).
        message: String,
    },
    /// The binary was built from another checkout than the one it runs in.
    #[error(
        "this xtask was built from the checkout at {}{}, but runs in the checkout at {}: it is a stale build from another clone sharing the target folder; rebuild it here (`cargo clean --profile xtask -p xtask`, then `cargo xtask` again) or give each clone its own CARGO_TARGET_DIR",
        built.display(),
        if *built_exists { "" } else { " (no longer there)" },
        found.display()
    )]
    Stale {
        /// The workspace compiled into the binary.
        built: PathBuf,
        /// Whether that folder still exists.
        built_exists: bool,
        /// The workspace found from the current folder.
        found: PathBuf,
    },
}

/// Whether `dir` is a workspace root with xtask: `dir/xtask/Cargo.toml`
/// exists and `dir/Cargo.toml` has a `[workspace]` table.
fn is_root(dir: &Path) -> Result<bool, WorkspaceError> {
    let manifest = dir.join("Cargo.toml");
    if !dir.join("xtask").join("Cargo.toml").is_file() || !manifest.is_file() {
        return Ok(false);
    }
    let bad = |message: String| WorkspaceError::Manifest {
        path: manifest.clone(),
        message,
    };
    let text = std::fs::read_to_string(&manifest).map_err(|e| bad(format!("cannot read: {e}")))?;
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| bad(e.message().replace('\n', " ")))?;
    Ok(table.get("workspace").is_some_and(toml::Value::is_table))
}

/// The workspace to work on: the first folder from `start` up that
/// [`is_root`], which must be `built` (the workspace the binary was built
/// from; compared canonicalized, so a link to the same folder passes).
/// Returns the found folder, canonicalized.
pub fn locate_workspace(built: &Path, start: &Path) -> Result<PathBuf, WorkspaceError> {
    // Canonical first, so that `..` and links walk the real parents.
    let start = start.canonicalize().unwrap_or_else(|_| start.to_path_buf());
    let mut found = None;
    for dir in start.ancestors() {
        if is_root(dir)? {
            found = Some(dir.to_path_buf());
            break;
        }
    }
    let found = found.ok_or_else(|| WorkspaceError::NotFound {
        start: start.clone(),
    })?;
    match built.canonicalize() {
        Ok(b) if b == found => Ok(found),
        Ok(b) => Err(WorkspaceError::Stale {
            built: b,
            built_exists: true,
            found,
        }),
        Err(_) => Err(WorkspaceError::Stale {
            built: built.to_path_buf(),
            built_exists: false,
            found,
        }),
    }
}
