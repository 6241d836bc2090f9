//! An interrupted sweep resumes: its finished runs are kept in
//! `CSV.partial` as it goes, `--resume` makes only the others, and the
//! result is byte-identical to an uninterrupted sweep's, whether it was
//! stopped by a signal or killed (SIGKILL) at any moment. Partial results
//! are never dropped silently, mixed with another sweep's or taken back
//! when edited.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use hmauv_scenarios::{JournalError, SweepError, SweepOptions, run_to_dir, run_to_dir_until};
use hmauv_testkit::paths::workspace_root;

use crate::kit::cli::{hmauv, spawn_hmauv};
use crate::kit::sweep::{contents as files, fresh_dir};

/// A quick sweep of the yaw step written to `dir`.
fn yaw_sweep(dir: &Path, runs: usize, seed: u64) -> PathBuf {
    let scenario = workspace_root().join("scenarios/step_yaw.toml");
    let text = format!(
        "[sweep]\nname = \"yaw\"\nscenario = \"{}\"\nruns = {runs}\nseed = {seed}\n\n\
         [uncertainty]\nadded_mass_rel = 0.2\ndamping_rel = 0.2\nthrust_limit_rel = 0.3\n\
         current_speed_m_s = [0.0, 0.3]\ncurrent_direction_rad = [0.0, 6.28]\n",
        scenario.display()
    );
    let path = dir.join(format!("yaw-{runs}-{seed}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

fn options(shard: Option<(usize, usize)>, resume: bool) -> SweepOptions {
    SweepOptions {
        shard,
        progress: false,
        resume,
        ..Default::default()
    }
}

/// Runs `sweep` into `out`, stopped once `after` runs have been started.
fn stopped(sweep: &Path, out: &Path, opts: &SweepOptions, after: usize) -> SweepError {
    let started = AtomicUsize::new(0);
    let stop = || started.fetch_add(1, Ordering::SeqCst) >= after;
    run_to_dir_until(sweep, out, opts, &stop).unwrap_err()
}

/// The contract: a sweep stopped after some runs, then resumed, writes the
/// files an uninterrupted sweep writes, byte for byte, unsharded and
/// sharded, also when resumed twice; it says how many runs it took back and
/// removes its partial results. The Slurm test's spiral sweep has a failed
/// run, whose quoted message is among the kept records. Would catch a
/// resume that reruns kept runs with other draws, drops or duplicates a
/// row, or summarises kept rows differently from fresh ones.
#[test]
fn val_resumed_sweep_is_byte_identical() {
    let dir = fresh_dir("resume-identical");
    let sweep = workspace_root().join("deploy/slurm/spiral_40.toml");
    for shard in [None, Some((1, 3))] {
        let whole = dir.join(format!("whole-{shard:?}"));
        run_to_dir(&sweep, &whole, &options(shard, false)).unwrap();
        let expected = files(&whole);
        assert!(
            expected.iter().all(|(name, _)| !name.ends_with(".partial")),
            "{expected:?}"
        );
        let out = dir.join(format!("resumed-{shard:?}"));
        let failed = expected
            .iter()
            .any(|(_, bytes)| String::from_utf8_lossy(bytes).contains(",failed,\""));
        assert!(failed || shard.is_some(), "a failed run among the rows");
        let e = stopped(&sweep, &out, &options(shard, false), 4);
        let SweepError::Stopped { kept, runs, .. } = e else {
            panic!("{e}")
        };
        assert!(kept > 0 && kept < runs, "{kept} of {runs}");
        let names: Vec<String> = files(&out).into_iter().map(|(n, _)| n).collect();
        assert_eq!(names.len(), 1, "only the partial results: {names:?}");
        assert!(names[0].ends_with(".csv.partial"), "{names:?}");
        // Resumed, and stopped again: the kept runs only grow.
        let SweepError::Stopped { kept: again, .. } =
            stopped(&sweep, &out, &options(shard, true), 3)
        else {
            panic!("not stopped")
        };
        assert!(again >= kept, "{again} < {kept}");
        let done = run_to_dir(&sweep, &out, &options(shard, true)).unwrap();
        assert_eq!(done.resumed, again);
        assert!(
            done.line.contains(&format!("{again} of them resumed")),
            "{}",
            done.line
        );
        assert_eq!(files(&out), expected, "{shard:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Partial results are never silently dropped or mixed: a sweep without
/// `--resume` refuses a folder holding them; those of another sweep (another
/// seed) or another shard are refused; a torn last entry (a process killed
/// mid-write) is cut off and its run made again; an edited entry is
/// refused naming the byte and the column; a second sweep of the same shard
/// into the same folder refuses while the first holds the file. Each
/// message is one line naming the file.
#[test]
fn val_partial_results_are_checked() {
    let dir = fresh_dir("resume-checked");
    let sweep = yaw_sweep(&dir, 10, 4);
    let whole = dir.join("whole");
    run_to_dir(&sweep, &whole, &options(None, false)).unwrap();
    let expected = files(&whole);
    let out = dir.join("out");
    stopped(&sweep, &out, &options(None, false), 4);
    let partial = out.join("runs.csv.partial");
    let kept = std::fs::read(&partial).unwrap();
    let one_line = |e: SweepError| {
        let msg = e.to_string();
        assert!(!msg.contains('\n'), "not one line: {msg}");
        assert!(msg.contains(&partial.display().to_string()), "{msg}");
        (e, msg)
    };
    // Not asked to resume.
    let (e, msg) = one_line(run_to_dir(&sweep, &out, &options(None, false)).unwrap_err());
    assert!(
        matches!(e, SweepError::Journal(JournalError::Exists { .. })),
        "{msg}"
    );
    assert!(msg.contains("--resume"), "{msg}");
    assert_eq!(std::fs::read(&partial).unwrap(), kept, "left as it was");
    // Another sweep's (another seed: other inputs).
    let other = yaw_sweep(&dir, 10, 5);
    let (e, msg) = one_line(run_to_dir(&other, &out, &options(None, true)).unwrap_err());
    assert!(
        matches!(e, SweepError::Journal(JournalError::Foreign { .. })),
        "{msg}"
    );
    assert!(msg.contains("inputs_sha256"), "{msg}");
    // Another shard's: the file name is the shard's, so put it there.
    let shard_partial = out.join("runs-0000-of-0002.csv.partial");
    std::fs::copy(&partial, &shard_partial).unwrap();
    let msg = run_to_dir(&sweep, &out, &options(Some((0, 2)), true))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("shard 0/2 runs 0..5"), "{msg}");
    std::fs::remove_file(&shard_partial).unwrap();
    // An edited entry: the first entry's format version (its last field).
    let text = String::from_utf8(kept.clone()).unwrap();
    let v = hmauv_scenarios::SWEEP_FORMAT_VERSION;
    let edited = text.replacen(&format!(",{v}\n"), &format!(",{}\n", v - 1), 1);
    assert_ne!(edited, text);
    std::fs::write(&partial, &edited).unwrap();
    let (e, msg) = one_line(run_to_dir(&sweep, &out, &options(None, true)).unwrap_err());
    assert!(
        matches!(e, SweepError::Journal(JournalError::Corrupt { .. })),
        "{msg}"
    );
    assert!(
        msg.contains("byte ") && msg.contains("column `format_version`"),
        "{msg}"
    );
    // Another sweep holds it.
    std::fs::write(&partial, &kept).unwrap();
    let holder = std::fs::File::open(&partial).unwrap();
    holder.try_lock().unwrap();
    let (e, msg) = one_line(run_to_dir(&sweep, &out, &options(None, true)).unwrap_err());
    assert!(
        matches!(e, SweepError::Journal(JournalError::Busy { .. })),
        "{msg}"
    );
    drop(holder);
    // A torn last entry: 7 bytes short. Resumed, stopped again (so entries
    // follow where the torn one was cut off) and resumed to the end.
    std::fs::write(&partial, &kept[..kept.len() - 7]).unwrap();
    stopped(&sweep, &out, &options(None, true), 2);
    let done = run_to_dir(&sweep, &out, &options(None, true)).unwrap();
    assert!(done.resumed > 0, "{}", done.line);
    assert_eq!(files(&out), expected);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sweep killed with SIGKILL at several moments (before its first run,
/// in its runs, at random points of its writes) and then resumed, with the
/// `hmauv` command, writes the uninterrupted sweep's bytes each time.
/// Would catch a torn entry taken back, or a kill that leaves the partial
/// results unreadable.
#[test]
fn val_killed_sweep_resumes_to_the_same_bytes() {
    let dir = fresh_dir("resume-killed");
    let sweep = yaw_sweep(&dir, 24, 6);
    let whole = dir.join("whole");
    let ok = hmauv(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        whole.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let expected = files(&whole);
    for (k, wait_ms) in [5, 150, 400, 700].into_iter().enumerate() {
        let out = dir.join(format!("killed-{k}"));
        let args = [
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ];
        let mut child = spawn_hmauv(&args);
        std::thread::sleep(Duration::from_millis(wait_ms));
        child.kill().unwrap();
        child.wait().unwrap();
        let mut resume = args.to_vec();
        resume.push("--resume");
        let o = hmauv(&resume);
        assert!(
            o.status.success(),
            "killed after {wait_ms} ms: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(files(&out), expected, "killed after {wait_ms} ms");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
