//! One output file, written atomically and only where a file may be
//! replaced.
//!
//! Every file the workspace writes goes through [`AtomicFile`]: a temporary
//! file beside the target, renamed over it once complete, so a reader sees
//! the old file or the whole new one. The target must be absent or a
//! regular file: a device, a fifo, a socket or a folder at the path is
//! refused (a rename would replace the node itself — `/dev/null` would
//! become a text file), and so is a symbolic link, which is never followed
//! (the rename would replace the link and never update its target; the
//! message names the target to give instead). [`write_replacing`] also
//! refuses to replace a regular file that this command did not write.
//!
//! The temporary file is `NAME.tmp-HOST-PID`. One left by a process that
//! was killed (SIGKILL, a power cut) is removed by the next write of the
//! same file on the same host once that process is gone; one of a process
//! that still runs, or of another host (a folder shared by cluster nodes),
//! is left alone.

use std::io::Write;
use std::path::{Path, PathBuf};

/// What a file already at the target must be for a write to replace it.
#[derive(Debug, Clone, Copy)]
pub enum Ours {
    /// Any regular file: the caller owns the path (a file inside a folder
    /// the workspace writes, or a replacement the user asked for, as
    /// `--in-place`).
    AnyFile,
    /// A regular file that `test` recognises, from its first
    /// `OURS_HEAD_BYTES` as text, as written by the command `by`.
    WrittenBy {
        /// The command that writes such files, for the message.
        by: &'static str,
        /// Whether the file's head is one of its files.
        test: fn(&str) -> bool,
    },
}

/// How much of an existing file [`Ours::WrittenBy`] reads to recognise it.
pub const OURS_HEAD_BYTES: u64 = 64 * 1024;

/// Writes `bytes` to `path` atomically ([`AtomicFile`]), replacing a regular
/// file there; anything else at `path` is refused (module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_replacing(path, bytes, Ours::AnyFile)
}

/// Writes `bytes` to `path` atomically, replacing a file there only when
/// `ours` allows it; refused otherwise with a message saying why (the
/// caller adds the path).
pub fn write_replacing(path: &Path, bytes: &[u8], ours: Ours) -> std::io::Result<()> {
    check_replaceable(path, ours)?;
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// `Ok` when `path` is absent or a regular file `ours` allows replacing;
/// otherwise why not (the caller adds the path). For a command that works
/// long before it writes, to refuse its output at the start.
pub fn check_replaceable(path: &Path, ours: Ours) -> std::io::Result<()> {
    let meta = match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
        Ok(m) => m,
    };
    if let Some(what) = not_a_file(path, &meta.file_type()) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "{what}; nothing written (hmauv writes only a regular file, at its own path: \
                 it follows no link)"
            ),
        ));
    }
    if let Ours::WrittenBy { by, test } = ours {
        use std::io::Read as _;
        let mut head = Vec::new();
        std::fs::File::open(path)?
            .take(OURS_HEAD_BYTES)
            .read_to_end(&mut head)?;
        if !test(&String::from_utf8_lossy(&head)) {
            return Err(std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                format!(
                    "exists and was not written by `{by}`; not replaced (remove it or give another path)"
                ),
            ));
        }
    }
    Ok(())
}

/// What the entry at `path` of type `ft` is, in words, when it is not a
/// regular file (`None` for a regular file). A link is described with its
/// target, and whether it dangles or loops.
pub(crate) fn not_a_file(path: &Path, ft: &std::fs::FileType) -> Option<String> {
    use std::os::unix::fs::FileTypeExt as _;
    if ft.is_file() {
        return None;
    }
    if ft.is_symlink() {
        let target = std::fs::read_link(path)
            .map(|t| t.display().to_string())
            .unwrap_or_else(|e| format!("unreadable: {e}"));
        let how = match std::fs::metadata(path) {
            Ok(_) => "a symbolic link",
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => "a dangling symbolic link",
            Err(e) if e.raw_os_error() == Some(nix::libc::ELOOP) => "a symbolic link in a loop",
            Err(_) => "a symbolic link",
        };
        return Some(format!("is {how} (to {target})"));
    }
    let what = if ft.is_dir() {
        "a folder"
    } else if ft.is_fifo() {
        "a fifo"
    } else if ft.is_char_device() {
        "a character device"
    } else if ft.is_block_device() {
        "a block device"
    } else if ft.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    };
    Some(format!("is {what}"))
}

/// This host's name, for temporary names (`localhost` when it cannot be
/// read).
fn host() -> String {
    nix::unistd::gethostname()
        .ok()
        .and_then(|h| h.into_string().ok())
        .filter(|h| !h.is_empty() && !h.contains(['/', '\0']))
        .unwrap_or_else(|| "localhost".to_owned())
}

/// The temporary name of `file_name` for this process: `NAME.tmp-HOST-PID`.
pub(crate) fn temporary_name(file_name: &str) -> String {
    format!("{file_name}.tmp-{}-{}", host(), std::process::id())
}

/// Whether `name` is a temporary of `file_name` ([`temporary_name`], or the
/// earlier `NAME.tmp-PID`) left by a process of this host that is gone.
pub(crate) fn is_stale_temporary(name: &str, file_name: &str) -> bool {
    let Some(rest) = name
        .strip_prefix(file_name)
        .and_then(|r| r.strip_prefix(".tmp-"))
    else {
        return false;
    };
    let (host_part, pid) = match rest.rsplit_once('-') {
        Some((h, p)) => (Some(h), p),
        None => (None, rest),
    };
    let Ok(pid) = pid.parse::<i32>() else {
        return false;
    };
    if host_part.is_some_and(|h| h != host()) || pid <= 0 {
        return false;
    }
    if u32::try_from(pid).is_ok_and(|p| p == std::process::id()) {
        return false;
    }
    // ESRCH: no such process; EPERM: a live process of another user.
    matches!(
        nix::sys::signal::kill(nix::unistd::Pid::from_raw(pid), None),
        Err(nix::errno::Errno::ESRCH)
    )
}

/// Removes the stale temporaries of `file_name` in `dir`
/// ([`is_stale_temporary`]): regular files and links only, never a folder.
pub(crate) fn remove_stale_temporaries(dir: &Path, file_name: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let regular_or_link = e.file_type().is_ok_and(|t| t.is_file() || t.is_symlink());
        if regular_or_link && is_stale_temporary(&name.to_string_lossy(), file_name) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// A file written under a temporary name in its own folder and renamed to
/// its name by [`AtomicFile::commit`]: readers see the old file or the whole
/// new one, never a part. Dropped without a commit (an error, an
/// interruption), it removes its temporary file.
#[derive(Debug)]
pub struct AtomicFile {
    path: PathBuf,
    tmp: PathBuf,
    file: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicFile {
    /// Creates the temporary file beside `path` (module docs), first
    /// removing stale temporaries of the same file. `path` must be absent
    /// or a regular file ([`write_atomic`]); the temporary is created new
    /// (never through a link planted at its name).
    pub fn create(path: &Path) -> std::io::Result<Self> {
        check_replaceable(path, Ours::AnyFile)?;
        let file_name = path
            .file_name()
            .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "names no file"))?
            .to_string_lossy()
            .into_owned();
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        remove_stale_temporaries(&dir, &file_name);
        let tmp = dir.join(temporary_name(&file_name));
        let file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            file: Some(std::io::BufWriter::new(file)),
        })
    }

    /// Flushes, syncs and renames the file to its name, once more checking
    /// that what is at the name may be replaced.
    pub fn commit(mut self) -> std::io::Result<()> {
        let file = self.file.take().expect("committed once");
        let file = file.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        let renamed = check_replaceable(&self.path, Ours::AnyFile)
            .and_then(|()| std::fs::rename(&self.tmp, &self.path));
        if renamed.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        renamed
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.as_mut().expect("open until commit").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.as_mut().expect("open until commit").flush()
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A temporary left by a dead process of this host is removed by the
    /// next write of the same file; one of a live process (pid 1), one of
    /// another host and another file's are kept. A full disk once left
    /// `runs.csv.tmp-PID` that no later sweep removed.
    #[test]
    fn val_stale_temporaries_of_dead_processes_are_removed() {
        let dir = std::env::temp_dir().join(format!("hmauv-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // A pid that has ended: a child waited for.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let names = [
            format!("runs.csv.tmp-{}-{dead}", host()),
            format!("runs.csv.tmp-{dead}"),
            format!("runs.csv.tmp-{}-1", host()),
            format!("runs.csv.tmp-elsewhere.example-{dead}"),
            format!("other.csv.tmp-{}-{dead}", host()),
        ];
        for n in &names {
            std::fs::write(dir.join(n), b"partial").unwrap();
        }
        write_atomic(&dir.join("runs.csv"), b"whole").unwrap();
        let left = |n: &str| dir.join(n).exists();
        assert!(
            !left(&names[0]) && !left(&names[1]),
            "the dead process's temporaries stay"
        );
        assert!(left(&names[2]), "a live process's temporary was removed");
        assert!(left(&names[3]), "another host's temporary was removed");
        assert!(left(&names[4]), "another file's temporary was removed");
        assert_eq!(std::fs::read(dir.join("runs.csv")).unwrap(), b"whole");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
