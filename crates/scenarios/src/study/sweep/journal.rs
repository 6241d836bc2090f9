//! A sweep's partial results, kept while it runs, so that an interrupted
//! sweep resumes where it stopped (`hmauv sweep --resume`).
//!
//! Beside the CSV it will write (`runs.csv`, or a shard's
//! `runs-IIII-of-NNNN.csv`), a sweep keeps `NAME.partial`: a head naming
//! the sweep — the format, the inputs hash (which covers the build,
//! [`super::inputs_sha256`]) and the shard with its runs — then one entry
//! per finished run, in the order they finish:
//!
//! ```text
//! run K LEN\n
//! LEN bytes: run K's CSV record, exactly as the runs CSV holds it
//! ```
//!
//! An entry is appended in one write, so a process killed at any moment
//! leaves whole entries and at most one torn one at the end, which a
//! resume cuts off (its run is made again). A resume takes back an entry
//! only after [`check_record`] finds it a row the sweep could have written
//! for a run of this shard not taken yet; anything else in the file is
//! refused, naming the byte where it is. Once the sweep's CSV and summary
//! are written, the file is removed.
//!
//! The file is locked while a sweep holds it, so a second sweep into the
//! same folder and shard refuses to start instead of mixing entries.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Read as _, Write as _};
use std::ops::Range;
use std::os::unix::fs::OpenOptionsExt as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use super::results::{RunTally, SWEEP_FORMAT_VERSION, check_record};

/// Why partial results could not be kept or taken back. Each message is
/// one line naming the file.
#[derive(Debug, thiserror::Error)]
pub enum JournalError {
    /// The file could not be opened, read, written or removed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Something other than a regular file sits at the path.
    #[error("{}: not a regular file; refusing to keep partial results there", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
    },
    /// Another sweep holds the file.
    #[error(
        "{}: another sweep of this shard is writing into this folder; refusing to run a second one",
        path.display()
    )]
    Busy {
        /// The file.
        path: PathBuf,
    },
    /// Larger than the input cap.
    #[error(
        "{}: more than {cap} bytes, the input cap (set {} to raise it)",
        path.display(),
        hmauv_model::MAX_INPUT_BYTES_VAR
    )]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The cap, bytes.
        cap: u64,
    },
    /// Partial results exist and the sweep was not asked to resume.
    #[error(
        "{}: holds {runs} runs of an interrupted sweep; --resume runs only the rest, or remove the file to start over",
        path.display()
    )]
    Exists {
        /// The file.
        path: PathBuf,
        /// Whole entries in it.
        runs: usize,
    },
    /// Partial results of other inputs, another shard or another build.
    #[error(
        "{}: partial results of another sweep ({why}); remove the file to start over",
        path.display()
    )]
    Foreign {
        /// The file.
        path: PathBuf,
        /// The first line of its head that differs.
        why: String,
    },
    /// An entry that is not one this sweep writes.
    #[error("{}: byte {offset}: {why}; remove the file to start over", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// Where the entry starts.
        offset: usize,
        /// What is wrong.
        why: String,
    },
}

/// A run taken back from the file: its index, its CSV record and its
/// tally.
pub type KeptRun = (usize, Vec<u8>, RunTally);

/// The open, locked file of a running sweep.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: Mutex<File>,
}

/// What the file must start with for the sweep of `inputs_sha256`, shard
/// `shard` = (i, n), runs `runs`.
pub fn journal_head(inputs_sha256: &str, shard: (usize, usize), runs: &Range<usize>) -> String {
    format!(
        "hmauv sweep partial results, format {SWEEP_FORMAT_VERSION}\ninputs_sha256 {inputs_sha256}\nshard {}/{} runs {}..{}\n",
        shard.0, shard.1, runs.start, runs.end
    )
}

/// What a sweep's journal checks its entries against.
#[derive(Debug, Clone, Copy)]
pub struct Expect<'a> {
    /// [`journal_head`].
    pub head: &'a str,
    /// The runs CSV header.
    pub header: &'a [String],
    /// How the rows are judged.
    pub judge: &'a super::Judge,
    /// The shard's runs.
    pub runs: &'a Range<usize>,
}

impl Journal {
    /// Opens (creating) the file at `path` and locks it. A file without
    /// entries is started afresh; one with entries is refused unless
    /// `resume`, and then its whole entries are checked and returned in
    /// run order, and a torn last entry is cut off.
    pub fn open(
        path: &Path,
        expect: &Expect<'_>,
        resume: bool,
    ) -> Result<(Self, Vec<KeptRun>), JournalError> {
        let io = |source| JournalError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .custom_flags(nix::libc::O_NOFOLLOW | nix::libc::O_CLOEXEC | nix::libc::O_NONBLOCK)
            .open(path)
            .map_err(|source| match source.raw_os_error() {
                Some(nix::libc::ELOOP) => JournalError::NotAFile {
                    path: path.to_path_buf(),
                },
                _ => io(source),
            })?;
        if !file.metadata().map_err(io)?.is_file() {
            return Err(JournalError::NotAFile {
                path: path.to_path_buf(),
            });
        }
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(JournalError::Busy {
                    path: path.to_path_buf(),
                });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        let cap = hmauv_model::max_input_bytes();
        let mut bytes = Vec::new();
        (&mut file)
            .take(cap.saturating_add(1))
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() as u64 > cap {
            return Err(JournalError::TooLarge {
                path: path.to_path_buf(),
                cap,
            });
        }
        let journal = Self {
            path: path.to_path_buf(),
            file: Mutex::new(file),
        };
        let (kept, whole) = if bytes.is_empty() {
            (Vec::new(), 0)
        } else {
            journal.take_back(&bytes, expect)?
        };
        if !kept.is_empty() && !resume {
            return Err(JournalError::Exists {
                path: path.to_path_buf(),
                runs: kept.len(),
            });
        }
        let file = journal.file.lock().unwrap_or_else(|e| e.into_inner());
        if whole == 0 {
            // Nothing kept: start the file afresh with this sweep's head.
            file.set_len(0).map_err(io)?;
            (&*file).write_all(expect.head.as_bytes()).map_err(io)?;
        } else if whole < bytes.len() {
            // A torn last entry: its run is made again.
            file.set_len(whole as u64).map_err(io)?;
        }
        drop(file);
        Ok((journal, kept))
    }

    /// The whole entries of `bytes` (module docs), checked against
    /// `expect`, and where the last whole one ends (0 when the head is not
    /// whole, or the file holds no entry and may be started afresh).
    fn take_back(
        &self,
        bytes: &[u8],
        expect: &Expect<'_>,
    ) -> Result<(Vec<KeptRun>, usize), JournalError> {
        let head = expect.head.as_bytes();
        if bytes.len() < head.len() && head.starts_with(bytes) {
            // Killed while writing the head: no entry yet.
            return Ok((Vec::new(), 0));
        }
        if !bytes.starts_with(head) {
            let found = String::from_utf8_lossy(&bytes[..bytes.len().min(head.len())]).into_owned();
            let why = found
                .lines()
                .zip(expect.head.lines())
                .find(|(a, b)| a != b)
                .map_or_else(
                    || "not a sweep's partial results".to_owned(),
                    |(a, b)| format!("`{}` where this sweep has `{b}`", a.escape_debug()),
                );
            return Err(JournalError::Foreign {
                path: self.path.clone(),
                why,
            });
        }
        let mut kept: BTreeMap<usize, (Vec<u8>, RunTally)> = BTreeMap::new();
        let mut at = head.len();
        while at < bytes.len() {
            let corrupt = |why: String| JournalError::Corrupt {
                path: self.path.clone(),
                offset: at,
                why,
            };
            let Some(eol) = bytes[at..].iter().position(|&b| b == b'\n') else {
                break;
            };
            let line = std::str::from_utf8(&bytes[at..at + eol])
                .map_err(|_| corrupt("not an entry line".into()))?;
            let (run, len) = parse_entry_line(line)
                .ok_or_else(|| corrupt(format!("`{}` is not `run K LEN`", line.escape_debug())))?;
            let start = at + eol + 1;
            let Some(end) = start.checked_add(len).filter(|&e| e <= bytes.len()) else {
                break;
            };
            if !expect.runs.contains(&run) {
                return Err(corrupt(format!(
                    "run {run} is not of this shard (runs {}..{})",
                    expect.runs.start, expect.runs.end
                )));
            }
            if kept.contains_key(&run) {
                return Err(corrupt(format!("run {run} twice")));
            }
            let record = &bytes[start..end];
            let tally = record_tally(record, run, expect).map_err(&corrupt)?;
            kept.insert(run, (record.to_vec(), tally));
            at = end;
        }
        let whole = if kept.is_empty() { 0 } else { at };
        Ok((
            kept.into_iter()
                .map(|(run, (record, tally))| (run, record, tally))
                .collect(),
            whole,
        ))
    }

    /// Appends run `run`'s CSV record, in one write.
    pub fn append(&self, run: usize, record: &[u8]) -> Result<(), JournalError> {
        let mut entry = format!("run {run} {}\n", record.len()).into_bytes();
        entry.extend_from_slice(record);
        let file = self.file.lock().unwrap_or_else(|e| e.into_inner());
        (&*file)
            .write_all(&entry)
            .map_err(|source| JournalError::Io {
                path: self.path.clone(),
                source,
            })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes the file (its runs are in the sweep's CSV now), then lets
    /// go of the lock.
    pub fn remove(self) -> Result<(), JournalError> {
        std::fs::remove_file(&self.path).map_err(|source| JournalError::Io {
            path: self.path.clone(),
            source,
        })
    }
}

/// `run K LEN` → (K, LEN), decimal digits only.
fn parse_entry_line(line: &str) -> Option<(usize, usize)> {
    let mut parts = line.strip_prefix("run ")?.split(' ');
    let number = |s: Option<&str>| {
        s.filter(|s| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()))?
            .parse()
            .ok()
    };
    let run = number(parts.next())?;
    let len = number(parts.next())?;
    parts.next().is_none().then_some((run, len))
}

/// The tally of one entry's record: a single CSV record, ending in a
/// newline, of run `run`, that [`check_record`] takes.
pub fn record_tally(record: &[u8], run: usize, expect: &Expect<'_>) -> Result<RunTally, String> {
    if record.last() != Some(&b'\n') {
        return Err(format!("run {run}: the record does not end its line"));
    }
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(record);
    let mut records = reader.records();
    let parsed = records
        .next()
        .transpose()
        .map_err(|e| format!("run {run}: {e}"))?
        .ok_or_else(|| format!("run {run}: an empty record"))?;
    if records.next().is_some() {
        return Err(format!("run {run}: more than one record"));
    }
    if parsed.get(0) != Some(run.to_string().as_str()) {
        return Err(format!("an entry of run {run} holds another run's record"));
    }
    check_record(&parsed, expect.header, expect.judge)
        .map_err(|fault| format!("run {run}: {fault}"))
}
