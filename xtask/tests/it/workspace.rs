//! Which checkout xtask works on: the workspace found from the current
//! folder, refused when the binary was built from another one.

use std::path::{Path, PathBuf};

use xtask::{WorkspaceError, locate_workspace};

/// A fresh folder under the system's temporary folder.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-ws-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

/// A fake checkout at `root`: a `[workspace]` manifest, `xtask/Cargo.toml`,
/// and a member `crates/inner` that holds an `xtask/Cargo.toml` of its own
/// but no `[workspace]` table (a decoy the walk must pass over).
fn fake_checkout(root: &Path) {
    write(
        &root.join("Cargo.toml"),
        "[workspace]\nmembers = [\"xtask\", \"crates/inner\"]\n",
    );
    write(
        &root.join("xtask/Cargo.toml"),
        "[package]\nname = \"xtask\"\n",
    );
    write(
        &root.join("crates/inner/Cargo.toml"),
        "[package]\nname = \"inner\"\nworkspace = \"../..\"\n",
    );
    write(
        &root.join("crates/inner/xtask/Cargo.toml"),
        "[package]\nname = \"inner-xtask\"\n",
    );
    std::fs::create_dir_all(root.join("crates/inner/src/deep")).unwrap();
}

/// From a folder deep inside the checkout the walk stops at the folder
/// with the `[workspace]` table and `xtask/Cargo.toml`, not at the member
/// that has only the latter. Catches a walk that stops at the first
/// `xtask/Cargo.toml` (or the first Cargo.toml), or does not walk up.
#[test]
fn val_locates_the_workspace_from_a_subfolder() {
    let root = scratch("locate");
    fake_checkout(&root);
    let found = locate_workspace(&root, &root.join("crates/inner/src/deep")).unwrap();
    assert_eq!(found, root.canonicalize().unwrap());
    // From the root itself, and through `..` in the start.
    assert_eq!(locate_workspace(&root, &root).unwrap(), found);
    let dotted = root.join("crates/inner/src/../../..");
    assert_eq!(locate_workspace(&root, &dotted).unwrap(), found);
    let _ = std::fs::remove_dir_all(&root);
}

/// A binary built from checkout A run inside checkout B is refused in one
/// line naming both; so is one whose checkout is gone. Catches the stale
/// binary of a shared target folder running on the other clone's files
/// (returning the compiled-in path, or the found one, unchecked).
#[test]
fn val_refuses_a_binary_built_from_another_checkout() {
    let scratch = scratch("stale");
    let (a, b) = (scratch.join("a"), scratch.join("b"));
    fake_checkout(&a);
    fake_checkout(&b);
    let e = locate_workspace(&a, &b.join("crates/inner")).unwrap_err();
    assert!(matches!(e, WorkspaceError::Stale { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "{msg}");
    for p in [&a, &b] {
        let p = p.canonicalize().unwrap();
        assert!(
            msg.contains(&p.display().to_string()),
            "{msg} lacks {}",
            p.display()
        );
    }
    assert!(
        msg.contains("built from") && msg.contains("cargo clean"),
        "{msg}"
    );
    // The building checkout removed since.
    let gone = scratch.join("gone");
    let msg = locate_workspace(&gone, &b).unwrap_err().to_string();
    assert!(
        msg.contains(&gone.display().to_string()) && msg.contains("no longer there"),
        "{msg}"
    );
    let _ = std::fs::remove_dir_all(&scratch);
}

/// The same folder reached through a link is the same checkout.
/// Catches a comparison of the paths as written instead of canonicalized.
#[cfg(unix)]
#[test]
fn val_the_same_checkout_through_a_link_is_accepted() {
    let scratch = scratch("link");
    let root = scratch.join("real");
    fake_checkout(&root);
    let link = scratch.join("link");
    std::os::unix::fs::symlink(&root, &link).unwrap();
    assert_eq!(
        locate_workspace(&link, &root.join("xtask")).unwrap(),
        root.canonicalize().unwrap()
    );
    assert_eq!(
        locate_workspace(&root, &link.join("crates")).unwrap(),
        root.canonicalize().unwrap()
    );
    let _ = std::fs::remove_dir_all(&scratch);
}

/// Outside any workspace, and with a checkout whose manifest is not TOML:
/// one-line errors naming the start folder, and the manifest.
/// Catches a silent fallback to the compiled-in path.
#[test]
fn val_no_workspace_or_a_bad_manifest_is_a_clear_error() {
    let lone = scratch("none");
    let e = locate_workspace(&lone, &lone).unwrap_err();
    assert!(matches!(e, WorkspaceError::NotFound { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains(&lone.canonicalize().unwrap().display().to_string()) && !msg.contains('\n'),
        "{msg}"
    );
    let bad = scratch("bad");
    fake_checkout(&bad);
    write(&bad.join("Cargo.toml"), "[workspace\nmembers = 1\n");
    let e = locate_workspace(&bad, &bad.join("crates")).unwrap_err();
    assert!(matches!(e, WorkspaceError::Manifest { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains("Cargo.toml") && !msg.contains('\n'), "{msg}");
    let _ = std::fs::remove_dir_all(&lone);
    let _ = std::fs::remove_dir_all(&bad);
}

/// The tests themselves run in this checkout (cargo starts them in
/// xtask/): `workspace_root` finds it and it is the one they were built
/// from. Catches a `workspace_root` that does not start from the current
/// folder or returns another folder than the checkout's root (every
/// report test reads its files from there).
#[test]
fn val_workspace_root_is_this_checkout() {
    let root = xtask::workspace_root().unwrap();
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    assert_eq!(root, built.canonicalize().unwrap());
    assert!(root.join("xtask/Cargo.toml").is_file());
}
