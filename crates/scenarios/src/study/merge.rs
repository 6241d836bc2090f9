//! Putting a sharded sweep back together.
//!
//! `hmauv sweep FILE --shard i/n --out DIR` writes `runs-IIII-of-NNNN.csv`
//! and `summary-IIII-of-NNNN.json` (a [`ShardSummary`](crate::study::sweep::ShardSummary)). [`merge`] reads the
//! shards found in one or more folders and checks, before it writes
//! anything, that they are the parts of one sweep: the same inputs hash
//! ([`crate::study::sweep::inputs_sha256`]), the same split into n shards, each shard
//! present once, each shard's CSV holding exactly its runs in order. Then it
//! gives `runs.csv` and `summary.json` byte-identical to the unsharded
//! sweep's: the rows are written back through the same CSV writer and the
//! summary is computed by [`summarize_tallies`], as the sweep computes it.
//!
//! A merge trusts no row: each is checked to be one the sweep could have
//! written ([`check_record`]: its derived columns re-derived from its
//! metrics, every metric finite or the sweep's "not measured"), and each
//! shard's CSV must hash to what its summary recorded, so an edit after the
//! sweep is refused, naming the shard's file, the run and the column.
//! Shards of another format ([`SWEEP_FORMAT_VERSION`]) or made by another
//! build ([`crate::BUILD`], part of the inputs hash) are refused.
//!
//! A missing shard is refused unless the merge is partial
//! (`--allow-partial`); a partial merge's `summary.json` is the summary of
//! the runs present plus `sweep_runs` and `missing_shards`, so it can never
//! be mistaken for the whole sweep.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::output::write_atomic;
use crate::study::draw::Parameter;
use crate::study::sweep::{
    Judge, RunTally, SWEEP_FORMAT_VERSION, ShardInfo, SweepSummary, check_record, csv_header,
    sha256_hex, shard_csv_name, shard_range, shard_summary_name, summarize_tallies, summary_json,
};

/// Why a merge wrote nothing. Each message is one line naming the shard
/// (its file) or the folder.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A file could not be read, or is larger than the input cap.
    #[error(transparent)]
    Input(#[from] hmauv_model::InputError),
    /// A folder or file could not be read.
    #[error("{}: cannot read: {source}", path.display())]
    Read {
        /// The folder or file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// No folder was given.
    #[error("no shard folders given")]
    NoFolders,
    /// A folder given holds no shard.
    #[error("{}: no shard summaries (summary-IIII-of-NNNN.json) in this folder", dir.display())]
    NoShards {
        /// The folder.
        dir: PathBuf,
    },
    /// A shard summary is not JSON of the expected form.
    #[error("{}: not a shard summary: {source}", path.display())]
    Json {
        /// The summary file.
        path: PathBuf,
        /// The parser's error.
        source: serde_json::Error,
    },
    /// The summary's own account of the shard disagrees with its file name,
    /// or its runs are not the shard's runs.
    #[error("{}: {message}", path.display())]
    Inconsistent {
        /// The summary file.
        path: PathBuf,
        /// What disagrees.
        message: String,
    },
    /// A shard summary of another format than this code's.
    #[error(
        "{}: a shard of sweep format {}, this hmauv ({}) merges format {SWEEP_FORMAT_VERSION} only; rerun the shard with this build",
        path.display(),
        found.map_or_else(|| "1 (before format versions)".to_owned(), |v| v.to_string()),
        crate::study::sweep::VERSION
    )]
    Format {
        /// The summary file.
        path: PathBuf,
        /// Its `format_version`, if it has one.
        found: Option<u64>,
    },
    /// A shard made by another build than the first shard.
    #[error(
        "{}: made by build {found}, but {} by build {expected}; shards of different builds are refused (a change of the code changes the rows): rerun one with the other's build",
        path.display(),
        reference.display()
    )]
    Build {
        /// The shard's summary.
        path: PathBuf,
        /// Its build and version, `BUILD (hmauv VERSION)`.
        found: String,
        /// The first shard's summary.
        reference: PathBuf,
        /// The first shard's build and version.
        expected: String,
    },
    /// A shard's CSV is not the file its summary was written with.
    #[error(
        "{}: its content (sha256 {found}) is not what {} recorded (sha256 {expected}): edited or replaced after the sweep",
        path.display(),
        summary.display()
    )]
    Edited {
        /// The CSV file.
        path: PathBuf,
        /// Its summary.
        summary: PathBuf,
        /// The CSV's hash.
        found: String,
        /// The recorded hash.
        expected: String,
    },
    /// A shard of other sweep inputs than the first shard.
    #[error(
        "{}: a shard of other sweep inputs (sha256 {found}) than {} (sha256 {expected}); refusing to mix sweeps",
        path.display(),
        reference.display()
    )]
    Foreign {
        /// The foreign shard's summary.
        path: PathBuf,
        /// Its inputs hash.
        found: String,
        /// The first shard's summary.
        reference: PathBuf,
        /// The first shard's inputs hash.
        expected: String,
    },
    /// The same sweep split another way.
    #[error(
        "{}: shard of a split into {found} (sweep of {found_runs} runs), but {} is of a split into {expected} ({expected_runs} runs)",
        path.display(),
        reference.display()
    )]
    Split {
        /// The shard's summary.
        path: PathBuf,
        /// Its n.
        found: usize,
        /// Its sweep's runs.
        found_runs: usize,
        /// The first shard's summary.
        reference: PathBuf,
        /// The first shard's n.
        expected: usize,
        /// The first shard's sweep's runs.
        expected_runs: usize,
    },
    /// The same shard twice.
    #[error("{}: shard {index}/{count} is given twice (also {})", path.display(), other.display())]
    Duplicate {
        /// The second copy's summary.
        path: PathBuf,
        /// The first copy's summary.
        other: PathBuf,
        /// i.
        index: usize,
        /// n.
        count: usize,
    },
    /// A shard is absent (and the merge is not partial).
    #[error(
        "shard {index}/{count} ({}, runs {}..{}) is missing{}; --allow-partial merges the shards present",
        shard_summary_name(*index, *count),
        runs[0],
        runs[1],
        if *others > 0 { format!(" (and {others} more)") } else { String::new() }
    )]
    Missing {
        /// i.
        index: usize,
        /// n.
        count: usize,
        /// Its runs, `[start, end)`.
        runs: [usize; 2],
        /// How many further shards are missing.
        others: usize,
    },
    /// A shard's CSV could not be parsed.
    #[error("{}: {source}", path.display())]
    Csv {
        /// The CSV file.
        path: PathBuf,
        /// The parser's error.
        source: csv::Error,
    },
    /// A shard's CSV does not hold its runs as a sweep writes them.
    #[error("{}: {message}", path.display())]
    Rows {
        /// The CSV file.
        path: PathBuf,
        /// Which row or field is wrong.
        message: String,
    },
    /// An output could not be written.
    #[error("{}: {source}", path.display())]
    Write {
        /// The folder or file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// The output folder cannot be one (a file, a device, a dangling link).
    #[error(transparent)]
    Folder(#[from] crate::output::FolderError),
}

/// The format of a shard summary, read before the rest.
#[derive(Debug, Clone, Deserialize)]
struct ShardFormat {
    #[serde(default)]
    format_version: Option<u64>,
}

/// What a merge reads of a shard summary (the rest is recomputed).
#[derive(Debug, Clone, Deserialize)]
struct ShardHead {
    name: String,
    claim_threshold: f64,
    shard: ShardInfo,
    #[serde(default)]
    overrides: Option<String>,
}

impl ShardHead {
    /// How the sweep judged its rows: the claim and its criteria.
    fn judge(&self) -> Judge {
        Judge {
            claim_threshold: self.claim_threshold,
            criteria: self.shard.criteria.clone(),
            combine: self.shard.combine,
        }
    }
}

/// One shard found: its files and what its summary says.
#[derive(Debug, Clone)]
struct Shard {
    summary_path: PathBuf,
    csv_path: PathBuf,
    head: ShardHead,
}

/// A shard that was not there, in a partial merge's summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct MissingShard {
    /// i.
    pub index: usize,
    /// n.
    pub count: usize,
    /// Its runs, `[start, end)`.
    pub runs: [usize; 2],
}

/// A partial merge's `summary.json`: the summary of the runs present, the
/// size of the whole sweep and the shards (hence runs) that are missing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PartialSummary {
    /// The summary of the runs present.
    #[serde(flatten)]
    pub summary: SweepSummary,
    /// Runs of the whole sweep.
    pub sweep_runs: usize,
    /// Runs missing from this summary.
    pub missing_runs: usize,
    /// The shards missing.
    pub missing_shards: Vec<MissingShard>,
}

/// A merge, in memory.
#[derive(Debug, Clone)]
pub struct Merged {
    /// `runs.csv`.
    pub runs_csv: Vec<u8>,
    /// `summary.json`.
    pub summary_json: String,
    /// The summary of the runs merged.
    pub summary: SweepSummary,
    /// Shards merged.
    pub shards_merged: usize,
    /// Shards of the sweep.
    pub shards_total: usize,
    /// Shards missing (empty unless partial).
    pub missing: Vec<MissingShard>,
}

/// The shard (i, n) a file name `summary-IIII-of-NNNN.json` names.
fn parse_summary_name(name: &str) -> Option<(usize, usize)> {
    let (i, n) = name
        .strip_prefix("summary-")?
        .strip_suffix(".json")?
        .split_once("-of-")?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !digits(i) || !digits(n) {
        return None;
    }
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// The shards in one folder, by file name.
fn find_shards(dir: &Path) -> Result<Vec<(PathBuf, usize, usize)>, MergeError> {
    let read = |source| MergeError::Read {
        path: dir.to_path_buf(),
        source,
    };
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(read)? {
        let entry = entry.map_err(read)?;
        let name = entry.file_name();
        if let Some((i, n)) = name.to_str().and_then(parse_summary_name) {
            found.push((entry.path(), i, n));
        }
    }
    if found.is_empty() {
        return Err(MergeError::NoShards {
            dir: dir.to_path_buf(),
        });
    }
    found.sort();
    Ok(found)
}

/// Reads one shard summary and checks it against its file name and the
/// shard arithmetic.
fn read_shard(path: &Path, index: usize, count: usize) -> Result<Shard, MergeError> {
    let text = read_capped(path)?;
    let json = |source| MergeError::Json {
        path: path.to_path_buf(),
        source,
    };
    let format: ShardFormat = serde_json::from_str(&text).map_err(json)?;
    if format.format_version != Some(u64::from(SWEEP_FORMAT_VERSION)) {
        return Err(MergeError::Format {
            path: path.to_path_buf(),
            found: format.format_version,
        });
    }
    let head: ShardHead = serde_json::from_str(&text).map_err(json)?;
    let info = &head.shard;
    let inconsistent = |message: String| MergeError::Inconsistent {
        path: path.to_path_buf(),
        message,
    };
    if (info.index, info.count) != (index, count) {
        return Err(inconsistent(format!(
            "the file name says shard {index}/{count}, its contents say {}/{}",
            info.index, info.count
        )));
    }
    if index >= count {
        return Err(inconsistent(format!("shard {index}/{count}: need i < n")));
    }
    let range = shard_range(info.sweep_runs, index, count);
    if info.runs != [range.start, range.end] {
        return Err(inconsistent(format!(
            "runs {}..{} are not shard {index}/{count} of a sweep of {} runs",
            info.runs[0], info.runs[1], info.sweep_runs
        )));
    }
    let csv_path = path.with_file_name(shard_csv_name(index, count));
    Ok(Shard {
        summary_path: path.to_path_buf(),
        csv_path,
        head,
    })
}

/// A file's text, read under the input cap
/// ([`hmauv_model::max_input_bytes`]: a fifo or an endless file is refused
/// there).
fn read_capped(path: &Path) -> Result<String, MergeError> {
    Ok(hmauv_model::read_text(path)?.0)
}

/// Refuses a shard that is not a part of the same sweep as `reference`.
fn check_same_sweep(shard: &Shard, reference: &Shard) -> Result<(), MergeError> {
    let (a, r) = (&shard.head, &reference.head);
    // The build is part of the inputs hash; named first, it says why two
    // hashes differ when it is the reason.
    if (&a.shard.build, &a.shard.version) != (&r.shard.build, &r.shard.version) {
        let named = |i: &ShardInfo| format!("{} (hmauv {})", i.build, i.version);
        return Err(MergeError::Build {
            path: shard.summary_path.clone(),
            found: named(&a.shard),
            reference: reference.summary_path.clone(),
            expected: named(&r.shard),
        });
    }
    if a.shard.inputs_sha256 != r.shard.inputs_sha256 {
        return Err(MergeError::Foreign {
            path: shard.summary_path.clone(),
            found: a.shard.inputs_sha256.clone(),
            reference: reference.summary_path.clone(),
            expected: r.shard.inputs_sha256.clone(),
        });
    }
    if (a.shard.count, a.shard.sweep_runs) != (r.shard.count, r.shard.sweep_runs) {
        return Err(MergeError::Split {
            path: shard.summary_path.clone(),
            found: a.shard.count,
            found_runs: a.shard.sweep_runs,
            reference: reference.summary_path.clone(),
            expected: r.shard.count,
            expected_runs: r.shard.sweep_runs,
        });
    }
    // The inputs hash covers the sweep file, hence its name and threshold;
    // a difference here means a summary was edited.
    if a.name != r.name || a.claim_threshold.to_bits() != r.claim_threshold.to_bits() {
        return Err(MergeError::Inconsistent {
            path: shard.summary_path.clone(),
            message: format!(
                "name or claim_threshold differ from {} although the inputs hash is the same",
                reference.summary_path.display()
            ),
        });
    }
    Ok(())
}

/// The shards of `dirs`, sorted by index, checked to be the distinct parts
/// of one sweep.
fn collect_shards(dirs: &[PathBuf]) -> Result<Vec<Shard>, MergeError> {
    if dirs.is_empty() {
        return Err(MergeError::NoFolders);
    }
    let mut shards = Vec::new();
    for dir in dirs {
        for (path, i, n) in find_shards(dir)? {
            shards.push(read_shard(&path, i, n)?);
        }
    }
    // Stable: of two copies of a shard, the one given first is kept as the
    // reference the other is named against.
    shards.sort_by_key(|s| s.head.shard.index);
    let reference = shards[0].clone();
    for (k, shard) in shards.iter().enumerate() {
        check_same_sweep(shard, &reference)?;
        if k > 0 && shards[k - 1].head.shard.index == shard.head.shard.index {
            return Err(MergeError::Duplicate {
                path: shard.summary_path.clone(),
                other: shards[k - 1].summary_path.clone(),
                index: shard.head.shard.index,
                count: shard.head.shard.count,
            });
        }
    }
    Ok(shards)
}

/// The shards of a split into `count` that are not among `shards`.
fn missing_shards(shards: &[Shard], count: usize, sweep_runs: usize) -> Vec<MissingShard> {
    let mut present = vec![false; count];
    for s in shards {
        present[s.head.shard.index] = true;
    }
    (0..count)
        .filter(|&i| !present[i])
        .map(|i| {
            let r = shard_range(sweep_runs, i, count);
            MissingShard {
                index: i,
                count,
                runs: [r.start, r.end],
            }
        })
        .collect()
}

/// One row of a shard's CSV: its run index, its fields, its tally.
type Row = (usize, csv::StringRecord, RunTally);

/// One shard's CSV rows, checked to be its runs in order, each a row the
/// sweep could have written ([`check_record`]), and the file to be the
/// one its summary hashed; with their tallies.
fn read_rows(shard: &Shard) -> Result<Vec<Row>, MergeError> {
    let path = &shard.csv_path;
    let (bytes, _) = hmauv_model::read_bytes(path)?;
    let rows_error = |message: String| MergeError::Rows {
        path: path.clone(),
        message,
    };
    let header = shard_header(shard)?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(bytes.as_slice());
    let mut records = reader.records();
    let info = &shard.head.shard;
    // Only shard 0 starts with the header (so that the shards concatenate
    // to the whole sweep's CSV).
    if info.index == 0 {
        let first = records
            .next()
            .transpose()
            .map_err(|source| MergeError::Csv {
                path: path.clone(),
                source,
            })?;
        if first.as_ref().is_none_or(|r| r.iter().ne(header.iter())) {
            return Err(rows_error(
                "shard 0 must start with the sweep's CSV header".into(),
            ));
        }
    }
    let mut rows = Vec::new();
    let mut expected = info.runs[0];
    for record in records {
        let record = record.map_err(|source| MergeError::Csv {
            path: path.clone(),
            source,
        })?;
        let line = record.position().map_or(0, csv::Position::line);
        if record.len() != header.len() {
            return Err(rows_error(format!(
                "line {line}: {} fields, the header has {}",
                record.len(),
                header.len()
            )));
        }
        if record[0] != expected.to_string() {
            return Err(rows_error(format!(
                "line {line}: run `{}` where run {expected} belongs (shard {}/{} holds runs {}..{})",
                &record[0], info.index, info.count, info.runs[0], info.runs[1]
            )));
        }
        let tally = check_record(&record, &header, &shard.head.judge())
            .map_err(|fault| rows_error(format!("line {line}, run {expected}: {fault}")))?;
        rows.push((expected, record, tally));
        expected += 1;
    }
    if expected != info.runs[1] {
        return Err(rows_error(format!(
            "ends at run {expected}, shard {}/{} holds runs {}..{} (truncated?)",
            info.index, info.count, info.runs[0], info.runs[1]
        )));
    }
    // Last: a row-level message names the run and column of an edit; the
    // hash catches the edits that keep every row self-consistent.
    let found = sha256_hex(&bytes);
    if found != info.runs_csv_sha256 {
        return Err(MergeError::Edited {
            path: path.clone(),
            summary: shard.summary_path.clone(),
            found,
            expected: info.runs_csv_sha256.clone(),
        });
    }
    Ok(rows)
}

/// The sweep's CSV header as a shard records it: the base columns and the
/// further columns its summary names (thrusters beyond three, rigid body).
fn shard_header(shard: &Shard) -> Result<Vec<String>, MergeError> {
    let mut params = Parameter::all();
    for name in &shard.head.shard.rigid_body_columns {
        params.push(
            Parameter::extra_by_name(name).ok_or_else(|| MergeError::Rows {
                path: shard.csv_path.clone(),
                message: format!("its summary names an unknown parameter column `{name}`"),
            })?,
        );
    }
    Ok(csv_header(&params, &shard.head.judge()))
}

/// The merged `runs.csv`: the header, then every row in run order, through
/// the CSV writer the sweep uses (so the bytes are the sweep's).
fn merged_csv<'a>(
    header: &[String],
    records: impl IntoIterator<Item = &'a csv::StringRecord>,
) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).expect("in-memory");
    for r in records {
        w.write_record(r).expect("in-memory");
    }
    w.into_inner().expect("in-memory")
}

/// Merges the shards found in `dirs` in memory. Every shard of the split
/// must be there unless `allow_partial`.
pub fn merge(dirs: &[PathBuf], allow_partial: bool) -> Result<Merged, MergeError> {
    let shards = collect_shards(dirs)?;
    let head = shards[0].head.clone();
    let (count, sweep_runs) = (head.shard.count, head.shard.sweep_runs);
    let missing = missing_shards(&shards, count, sweep_runs);
    if let (false, Some(first)) = (allow_partial, missing.first()) {
        return Err(MergeError::Missing {
            index: first.index,
            count,
            runs: first.runs,
            others: missing.len() - 1,
        });
    }
    let mut rows = Vec::new();
    for shard in &shards {
        rows.extend(read_rows(shard)?);
    }
    let runs_csv = merged_csv(
        &shard_header(&shards[0])?,
        rows.iter().map(|(_, record, _)| record),
    );
    let mut summary = summarize_tallies(
        &head.name,
        rows.into_iter().map(|(run, _, tally)| (run, tally)),
        &head.judge(),
    );
    summary.overrides = head.overrides.clone();
    let summary_json = if missing.is_empty() {
        summary_json(&summary)
    } else {
        let partial = PartialSummary {
            summary: summary.clone(),
            sweep_runs,
            missing_runs: missing.iter().map(|m| m.runs[1] - m.runs[0]).sum(),
            missing_shards: missing.clone(),
        };
        serde_json::to_string_pretty(&partial).expect("serialisable")
    };
    Ok(Merged {
        runs_csv,
        summary_json,
        summary,
        shards_merged: shards.len(),
        shards_total: count,
        missing,
    })
}

/// Merges the shards of `dirs` and writes `runs.csv` and `summary.json` to
/// `out`, atomically; nothing is written when the merge is refused.
pub fn merge_to_dir(
    dirs: &[PathBuf],
    out: &Path,
    allow_partial: bool,
) -> Result<Merged, MergeError> {
    let merged = merge(dirs, allow_partial)?;
    let write = |path: &Path| {
        let path = path.to_path_buf();
        move |source| MergeError::Write { path, source }
    };
    crate::output::ensure_folder(out)?;
    let csv_path = out.join("runs.csv");
    write_atomic(&csv_path, &merged.runs_csv).map_err(write(&csv_path))?;
    let json_path = out.join("summary.json");
    write_atomic(&json_path, merged.summary_json.as_bytes()).map_err(write(&json_path))?;
    Ok(merged)
}
