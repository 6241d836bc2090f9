//! A run's result folder, replaced as a whole: it always holds one
//! complete run (or nothing), never files of two runs.
//!
//! [`ResultFolder::begin`] takes a lock beside the folder
//! (`PARENT/.NAME.lock`, an advisory `flock`), so a second writer into the
//! same folder is refused at once; it removes what a killed writer left
//! (the staging folders `PARENT/.NAME.tmp-HOST-PID`) and stages the new
//! files in a fresh one. [`ResultFolder::commit`] swaps the staging folder
//! with the result folder in one step (`renameat2(RENAME_EXCHANGE)`), then
//! removes the earlier result's files. Until then the earlier result stays
//! as it was, whatever happens to the run (an error, a full disk, a signal,
//! SIGKILL).
//!
//! Only a folder the workspace could have written is replaced: an existing
//! `--out` must be a real folder (not a link, a file or a device) holding
//! nothing but the files of a result (`names`) and temporaries. Anything
//! else is refused before the run starts, so a user's own files are never
//! moved or removed.

use std::fs::File;
use std::path::{Path, PathBuf};

/// Why a result folder could not be written.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// Something other than a folder is at the path.
    #[error("{}: {what}; nothing written", path.display())]
    NotAFolder {
        /// The result folder.
        path: PathBuf,
        /// What is there instead, not a folder.
        what: String,
    },
    /// The folder holds a file a result does not.
    #[error(
        "{path}: holds `{entry}`, which is not a file of a result ({expected}); \
         give a new or empty folder (nothing was changed)"
    )]
    Foreign {
        /// The result folder.
        path: PathBuf,
        /// The first entry that is not a result's.
        entry: String,
        /// The files of a result, for the message.
        expected: String,
    },
    /// Another process writes into the same folder.
    #[error(
        "{path}: another hmauv process is writing a result here (it holds {lock}); \
         wait for it to end or give another folder"
    )]
    Locked {
        /// The result folder.
        path: PathBuf,
        /// The lock file.
        lock: PathBuf,
    },
    /// A file-system call failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path it failed on.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

fn io_at(path: &Path) -> impl FnOnce(std::io::Error) -> FolderError + '_ {
    move |source| FolderError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A result being written: the lock held, the staging folder open.
#[derive(Debug)]
pub struct ResultFolder {
    out: PathBuf,
    staging: PathBuf,
    names: &'static [&'static str],
    lock: Lock,
    committed: bool,
}

impl ResultFolder {
    /// Checks `out` (module docs), takes its lock, removes stale staging
    /// folders and creates a new one. `names` are the files a result holds.
    pub fn begin(out: &Path, names: &'static [&'static str]) -> Result<Self, FolderError> {
        let out = out.to_path_buf();
        check_result_folder(&out, names)?;
        let file_name = out
            .file_name()
            .ok_or_else(|| FolderError::NotAFolder {
                path: out.clone(),
                what:
                    "names no folder of its own (`.`, `..` or a root): give the folder by its name"
                        .into(),
            })?
            .to_string_lossy()
            .into_owned();
        let parent = parent_of(&out);
        std::fs::create_dir_all(&parent).map_err(io_at(&parent))?;
        let lock = Lock::take(&parent.join(format!(".{file_name}.lock")), &out)?;
        let stem = format!(".{file_name}");
        if let Ok(entries) = std::fs::read_dir(&parent) {
            for e in entries.flatten() {
                let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
                // Under the lock no other writer is staging here: every
                // staging folder of this result is a killed writer's.
                let staged = e
                    .file_name()
                    .to_string_lossy()
                    .starts_with(&format!("{stem}.tmp-"));
                if is_dir && staged {
                    remove_result_files(&e.path(), names);
                }
            }
        }
        if out.is_dir() {
            for n in names {
                super::file::remove_stale_temporaries(&out, n);
            }
        }
        let staging = parent.join(super::file::temporary_name(&stem));
        std::fs::create_dir(&staging).map_err(io_at(&staging))?;
        Ok(Self {
            out,
            staging,
            names,
            lock,
            committed: false,
        })
    }

    /// Where the result's file `name` (one of `names`) is staged.
    pub fn path(&self, name: &str) -> PathBuf {
        debug_assert!(self.names.contains(&name), "{name} is not a result file");
        self.staging.join(name)
    }

    /// The result folder.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Puts the staged files in place of the earlier result in one step
    /// and removes the earlier result's files (module docs).
    pub fn commit(mut self) -> Result<(), FolderError> {
        for n in self.names {
            let p = self.staging.join(n);
            if p.exists() {
                File::open(&p)
                    .and_then(|f| f.sync_all())
                    .map_err(io_at(&p))?;
            }
        }
        // What is there now must still be a result folder (or nothing).
        check_result_folder(&self.out, self.names)?;
        if self.out.is_dir() {
            exchange(&self.staging, &self.out).map_err(io_at(&self.out))?;
            // The staging name now holds the earlier result.
            remove_result_files(&self.staging, self.names);
        } else {
            std::fs::rename(&self.staging, &self.out).map_err(io_at(&self.out))?;
        }
        self.committed = true;
        let parent = parent_of(&self.out);
        File::open(&parent)
            .and_then(|d| d.sync_all())
            .map_err(io_at(&parent))?;
        self.lock.release();
        Ok(())
    }
}

impl Drop for ResultFolder {
    fn drop(&mut self) {
        if !self.committed {
            remove_result_files(&self.staging, self.names);
        }
        self.lock.release();
    }
}

/// The folder holding `path` (`.` for a bare name).
fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// `Ok` when `out` is absent, or a real folder holding only result files
/// (`names`) and their temporaries.
fn check_result_folder(out: &Path, names: &[&str]) -> Result<(), FolderError> {
    let meta = match std::fs::symlink_metadata(out) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(io_at(out)(e)),
        Ok(m) => m,
    };
    if !meta.is_dir() {
        let mut what = super::file::not_a_file(out, &meta.file_type())
            .unwrap_or_else(|| "is a regular file".into());
        if meta.file_type().is_symlink() {
            // Replacing the folder would replace the link, not its target.
            what.push_str(
                ", which is not followed: a result folder is replaced as a whole, \
                 so give its own path",
            );
        } else {
            what.push_str(", not a folder");
        }
        return Err(FolderError::NotAFolder {
            path: out.to_path_buf(),
            what,
        });
    }
    let mut entries: Vec<String> = std::fs::read_dir(out)
        .map_err(io_at(out))?
        .map(|e| e.map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect::<Result<_, _>>()
        .map_err(io_at(out))?;
    entries.sort();
    let foreign = entries.into_iter().find(|e| {
        let is_result_file = names.contains(&e.as_str())
            && std::fs::symlink_metadata(out.join(e)).is_ok_and(|m| m.is_file());
        let is_temporary = names
            .iter()
            .any(|n| e.strip_prefix(n).is_some_and(|r| r.starts_with(".tmp-")));
        !(is_result_file || is_temporary)
    });
    match foreign {
        None => Ok(()),
        Some(entry) => Err(FolderError::Foreign {
            path: out.to_path_buf(),
            entry,
            expected: names.join(", "),
        }),
    }
}

/// Removes the result files (and their temporaries) in `dir`, then `dir`
/// if that left it empty; anything else stays.
fn remove_result_files(dir: &Path, names: &[&str]) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let ours = names
            .iter()
            .any(|n| name == *n || name.strip_prefix(n).is_some_and(|r| r.starts_with(".tmp-")));
        if ours && e.file_type().is_ok_and(|t| t.is_file() || t.is_symlink()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
    let _ = std::fs::remove_dir(dir);
}

/// Swaps two folders in one step: `renameat2(RENAME_EXCHANGE)` (Linux
/// 3.15+; glibc). Where it is missing (another Unix, or a file system
/// without it) the swap is two renames through a third name, so a reader
/// may briefly find the result folder absent, but never mixed.
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        use nix::fcntl::{AT_FDCWD, RenameFlags, renameat2};
        match renameat2(AT_FDCWD, a, AT_FDCWD, b, RenameFlags::RENAME_EXCHANGE) {
            Ok(()) => return Ok(()),
            Err(nix::errno::Errno::EINVAL | nix::errno::Errno::ENOSYS) => {}
            Err(e) => return Err(e.into()),
        }
    }
    let aside = a.with_file_name(format!(
        "{}.old",
        a.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    ));
    std::fs::rename(b, &aside)?;
    if let Err(e) = std::fs::rename(a, b) {
        let _ = std::fs::rename(&aside, b);
        return Err(e);
    }
    std::fs::rename(&aside, a)
}

/// The advisory lock of one result folder: a lock file beside it, held with
/// `flock` and removed when released.
#[derive(Debug)]
struct Lock {
    file: Option<File>,
    path: PathBuf,
}

impl Lock {
    /// Takes the lock at `path` for the folder `out`, or says who holds it.
    fn take(path: &Path, out: &Path) -> Result<Self, FolderError> {
        use std::os::unix::fs::{MetadataExt as _, OpenOptionsExt as _};
        // A holder removes the file as it releases it; a file locked after
        // its removal locks nothing, so the lock is taken again on the file
        // now at the path (a few tries: each one means another writer came
        // and went).
        for _ in 0..8 {
            let file = std::fs::OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(false)
                .custom_flags(nix::libc::O_NOFOLLOW | nix::libc::O_CLOEXEC)
                .open(path)
                .map_err(io_at(path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    return Err(FolderError::Locked {
                        path: out.to_path_buf(),
                        lock: path.to_path_buf(),
                    });
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(io_at(path)(e)),
            }
            let held = file.metadata().map_err(io_at(path))?;
            let same = std::fs::symlink_metadata(path)
                .is_ok_and(|m| m.dev() == held.dev() && m.ino() == held.ino());
            if same {
                return Ok(Self {
                    file: Some(file),
                    path: path.to_path_buf(),
                });
            }
        }
        Err(FolderError::Locked {
            path: out.to_path_buf(),
            lock: path.to_path_buf(),
        })
    }

    /// Removes the lock file and releases the lock (once).
    fn release(&mut self) {
        if let Some(file) = self.file.take() {
            let _ = std::fs::remove_file(&self.path);
            drop(file);
        }
    }
}

/// Creates the folder `path` (and its parents) if it is missing, for
/// outputs written as files inside it (a sweep, a merge, figures, a
/// comparison, schemas). A link to a folder is followed (the files go into
/// its target, and no link is replaced); anything else at the path (a
/// file, a device, a dangling link, a loop) is refused naming what it is.
pub fn ensure_folder(path: &Path) -> Result<(), FolderError> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => {
            let meta = std::fs::symlink_metadata(path).map_err(io_at(path))?;
            let what = if meta.file_type().is_symlink() {
                let to = std::fs::read_link(path)
                    .map(|t| t.display().to_string())
                    .unwrap_or_default();
                format!("is a symbolic link (to {to}) to something that is not a folder")
            } else {
                let what = super::file::not_a_file(path, &meta.file_type())
                    .unwrap_or_else(|| "is a regular file".into());
                format!("{what}, not a folder")
            };
            Err(FolderError::NotAFolder {
                path: path.to_path_buf(),
                what,
            })
        }
        Err(e) => match std::fs::symlink_metadata(path) {
            Ok(meta) => Err(FolderError::NotAFolder {
                path: path.to_path_buf(),
                what: super::file::not_a_file(path, &meta.file_type())
                    .map_or_else(|| e.to_string(), |what| format!("{what}, not a folder")),
            }),
            Err(_) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::create_dir_all(path).map_err(io_at(path))
            }
            Err(_) => Err(io_at(path)(e)),
        },
    }
}
