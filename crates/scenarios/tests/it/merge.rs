//! Merging a sharded sweep, against its stated contract: the merge of all
//! shards is byte-identical to the unsharded sweep's `runs.csv` and
//! `summary.json`; a missing, duplicated or foreign shard is refused with
//! one line naming it; a partial merge says what is missing.

use crate::kit::sweep::quietly;
use std::path::{Path, PathBuf};

use hmauv_scenarios::{MergeError, merge, merge_to_dir};
use hmauv_scenarios::{
    SWEEP_FORMAT_VERSION, Sweep, inputs_sha256, rows_csv, run_indices, run_to_dir, shard_range,
    summarize,
};
use hmauv_testkit::paths::workspace_root;

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hmauv-merge-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small sweep of the yaw step (its rotational NRMSE is NaN: the
/// references are constant after the transient) written to `dir`.
fn yaw_sweep(dir: &Path, runs: usize, seed: u64) -> PathBuf {
    let scenario = workspace_root().join("scenarios/step_yaw.toml");
    let text = format!(
        "[sweep]\nname = \"yaw\"\nscenario = \"{}\"\nruns = {runs}\nseed = {seed}\n\n[uncertainty]\nadded_mass_rel = 0.2\ndamping_rel = 0.2\nthrust_limit_rel = 0.3\ncurrent_speed_m_s = [0.0, 0.3]\ncurrent_direction_rad = [0.0, 6.28]\n",
        scenario.display()
    );
    let path = dir.join(format!("yaw-{runs}-{seed}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs shard i of n of `sweep` into `root/shard-i` (one folder per shard)
/// and returns the folders.
fn shards(sweep: &Path, root: &Path, n: usize) -> Vec<PathBuf> {
    (0..n)
        .map(|i| {
            let dir = root.join(format!("shard-{i}"));
            run_to_dir(sweep, &dir, &quietly(Some((i, n)))).unwrap();
            dir
        })
        .collect()
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap()
}

fn assert_one_line(e: &MergeError) -> String {
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "not one line: {msg}");
    msg
}

/// The contract: merging all shards gives the unsharded sweep's files,
/// byte for byte — with failed runs among the rows (the spiral sweep of the
/// Slurm test has one) and a pass rate strictly between 0 and 1, with NaN
/// metrics (the yaw step), with one folder per shard and with all shards
/// in one folder, and with more shards than runs (empty shards).
#[test]
fn val_merge_is_byte_identical_to_unsharded() {
    let root = tmpdir("identical");
    let spiral = workspace_root().join("deploy/slurm/spiral_40.toml");
    let yaw = yaw_sweep(&root, 5, 4);
    // (shards, all in one folder?)
    for (sweep, splits) in [
        (&spiral, [(4, false), (7, true)]),
        (&yaw, [(2, false), (8, true)]),
    ] {
        let name = sweep.file_stem().unwrap().to_string_lossy().into_owned();
        let whole = root.join(format!("{name}-whole"));
        let done = run_to_dir(sweep, &whole, &quietly(None)).unwrap();
        if name == "spiral_40" {
            let s = &done.summary;
            assert!(s.completed < s.runs, "the spiral sweep has no failed run");
            assert!(s.passes > 0 && s.passes < s.runs, "pass rate 0 or 1");
        }
        for (n, one_folder) in splits {
            let dirs = if one_folder {
                let one = root.join(format!("{name}-{n}-one"));
                for i in 0..n {
                    run_to_dir(sweep, &one, &quietly(Some((i, n)))).unwrap();
                }
                vec![one]
            } else {
                shards(sweep, &root.join(format!("{name}-{n}")), n)
            };
            let out = root.join(format!("{name}-{n}-merged"));
            let m = merge_to_dir(&dirs, &out, false).unwrap();
            assert_eq!(m.shards_merged, n);
            for f in ["runs.csv", "summary.json"] {
                assert!(
                    read(&whole.join(f)) == read(&out.join(f)),
                    "{name}, {n} shards: merged {f} differs from the unsharded sweep's"
                );
            }
        }
    }
}

/// A shard absent — never run, or killed before it wrote its summary (its
/// CSV is written first, then the summary, each atomically) — is refused,
/// naming it; nothing is written.
#[test]
fn val_merge_refuses_missing_shard() {
    let root = tmpdir("missing");
    let sweep = yaw_sweep(&root, 8, 1);
    let dirs = shards(&sweep, &root, 4);
    let without_2: Vec<PathBuf> = dirs
        .iter()
        .filter(|d| !d.ends_with("shard-2"))
        .cloned()
        .collect();
    let out = root.join("out");
    let e = merge_to_dir(&without_2, &out, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(
        matches!(
            e,
            MergeError::Missing {
                index: 2,
                count: 4,
                runs: [4, 6],
                others: 0
            }
        ),
        "{e:?}"
    );
    assert!(
        msg.contains("shard 2/4") && msg.contains("runs 4..6"),
        "{msg}"
    );
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
    // Killed after its CSV, before its summary: the folder holds no shard.
    std::fs::remove_file(dirs[1].join("summary-0001-of-0004.json")).unwrap();
    assert!(dirs[1].join("runs-0001-of-0004.csv").exists());
    let e = merge(&dirs, false).unwrap_err();
    assert!(
        matches!(e, MergeError::NoShards { ref dir } if dir == &dirs[1]),
        "{e:?}"
    );
    assert!(assert_one_line(&e).contains("shard-1"));
    assert!(matches!(merge(&[], true), Err(MergeError::NoFolders)));
    let e = merge(&[dirs[0].clone(), dirs[3].clone()], false).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Missing {
                index: 1,
                others: 1,
                ..
            }
        ),
        "{e:?}"
    );
    let msg = assert_one_line(&e);
    assert!(
        msg.contains("shard 1/4")
            && msg.contains("(and 1 more)")
            && msg.contains("--allow-partial"),
        "{msg}"
    );
}

/// The same shard twice — the same folder given twice, or a copy — is
/// refused, naming both copies.
#[test]
fn val_merge_refuses_duplicate_shard() {
    let root = tmpdir("duplicate");
    let sweep = yaw_sweep(&root, 6, 2);
    let dirs = shards(&sweep, &root, 3);
    let copy = root.join("copy-of-1");
    std::fs::create_dir_all(&copy).unwrap();
    for f in ["runs-0001-of-0003.csv", "summary-0001-of-0003.json"] {
        std::fs::copy(dirs[1].join(f), copy.join(f)).unwrap();
    }
    let mut with_copy = dirs.clone();
    with_copy.push(copy.clone());
    let e = merge(&with_copy, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(
        matches!(e, MergeError::Duplicate { index: 1, count: 3, ref path, ref other }
            if path.starts_with(&copy) && other.starts_with(&dirs[1])),
        "{e:?}"
    );
    assert!(
        msg.contains("copy-of-1") && msg.contains("shard-1"),
        "{msg}"
    );
    let twice = vec![
        dirs[0].clone(),
        dirs[1].clone(),
        dirs[1].clone(),
        dirs[2].clone(),
    ];
    assert!(matches!(
        merge(&twice, false),
        Err(MergeError::Duplicate { index: 1, .. })
    ));
}

/// A shard of other inputs — another seed, or the same sweep file over an
/// edited vehicle file — is refused, naming it and the shard it differs
/// from; so is the same sweep split another way.
#[test]
fn val_merge_refuses_foreign_shard() {
    let root = tmpdir("foreign");
    let sweep = yaw_sweep(&root, 8, 1);
    let dirs = shards(&sweep, &root, 4);
    let other_seed = yaw_sweep(&root, 8, 2);
    let foreign = root.join("foreign-2");
    run_to_dir(&other_seed, &foreign, &quietly(Some((2, 4)))).unwrap();
    let mixed = vec![
        dirs[0].clone(),
        dirs[1].clone(),
        foreign.clone(),
        dirs[3].clone(),
    ];
    let e = merge(&mixed, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(
        matches!(e, MergeError::Foreign { ref path, .. } if path.starts_with(&foreign)),
        "{e:?}"
    );
    assert!(
        msg.contains("foreign-2") && msg.contains("shard-0"),
        "{msg}"
    );
    // Even a partial merge does not mix sweeps.
    assert!(matches!(
        merge(&mixed, true),
        Err(MergeError::Foreign { .. })
    ));
    // Split into 3 and into 4.
    let three = root.join("three");
    run_to_dir(&sweep, &three, &quietly(Some((1, 3)))).unwrap();
    let e = merge(&[dirs[0].clone(), three.clone()], true).unwrap_err();
    assert!(
        matches!(
            e,
            MergeError::Split {
                found: 3,
                expected: 4,
                ..
            }
        ),
        "{e:?}"
    );
    assert_one_line(&e);
}

/// `inputs_sha256` covers the texts of the sweep, scenario, vehicle and
/// gains files, not their paths: the same files in another folder hash
/// alike; a changed vehicle or gains file (even by a comment) does not.
#[test]
fn val_inputs_hash_covers_every_input_file() {
    let root = tmpdir("hash");
    let ws = workspace_root();
    let lay_out = |dir: &Path, vehicle_extra: &str, gains_extra: &str| {
        std::fs::create_dir_all(dir).unwrap();
        let vehicle = std::fs::read_to_string(ws.join("vehicles/hm_auv.toml")).unwrap();
        std::fs::write(dir.join("v.toml"), format!("{vehicle}{vehicle_extra}")).unwrap();
        let gains = std::fs::read_to_string(ws.join("gains/spiral_pid_tuned.toml")).unwrap();
        std::fs::write(dir.join("g.toml"), format!("{gains}{gains_extra}")).unwrap();
        let scenario = std::fs::read_to_string(ws.join("scenarios/spiral_tuned.toml"))
            .unwrap()
            .replace("../vehicles/hm_auv.toml", "v.toml")
            .replace("../gains/spiral_pid_tuned.toml", "g.toml");
        assert!(
            scenario.contains("\"g.toml\""),
            "spiral_tuned.toml no longer names its gains file"
        );
        std::fs::write(dir.join("s.toml"), scenario).unwrap();
        let sweep = dir.join("sweep.toml");
        std::fs::write(
            &sweep,
            "[sweep]\nname = \"h\"\nscenario = \"s.toml\"\nruns = 2\nseed = 5\n",
        )
        .unwrap();
        let s = Sweep::load(&sweep).unwrap();
        inputs_sha256(&sweep, &s).unwrap()
    };
    let a = lay_out(&root.join("a"), "", "");
    assert_eq!(a.len(), 64);
    assert!(a.bytes().all(|b| b.is_ascii_hexdigit()));
    assert_eq!(
        lay_out(&root.join("elsewhere/b"), "", ""),
        a,
        "paths must not matter"
    );
    assert_ne!(
        lay_out(&root.join("c"), "# edited\n", ""),
        a,
        "vehicle text not hashed"
    );
    assert_ne!(
        lay_out(&root.join("d"), "", "# edited\n"),
        a,
        "gains text not hashed"
    );
}

/// `--allow-partial`: the runs present, in order, summarised exactly as a
/// sweep of those runs would be, and the missing shard recorded.
#[test]
fn val_partial_merge_records_missing_runs() {
    let root = tmpdir("partial");
    let path = yaw_sweep(&root, 9, 3);
    let dirs = shards(&path, &root, 3);
    let present = vec![dirs[0].clone(), dirs[2].clone()];
    let out = root.join("out");
    let m = merge_to_dir(&present, &out, true).unwrap();
    assert_eq!(m.missing.len(), 1);
    assert_eq!(m.missing[0].runs, [3, 6]);
    let sweep = Sweep::load(&path).unwrap();
    let thr = sweep.spec().sweep.claim_threshold;
    let mut rows = run_indices(&sweep, shard_range(9, 0, 3), &|| ()).unwrap();
    rows.extend(run_indices(&sweep, shard_range(9, 2, 3), &|| ()).unwrap());
    assert!(
        read(&out.join("runs.csv"))
            == rows_csv(
                &rows,
                &sweep.columns(),
                &hmauv_scenarios::Judge::claim(thr),
                true
            )
    );
    let json: serde_json::Value = serde_json::from_slice(&read(&out.join("summary.json"))).unwrap();
    let expected =
        serde_json::to_value(summarize("yaw", &rows, &hmauv_scenarios::Judge::claim(thr))).unwrap();
    for (key, value) in expected.as_object().unwrap() {
        assert_eq!(&json[key], value, "{key}");
    }
    assert_eq!(json["runs"], 6);
    assert_eq!(json["sweep_runs"], 9);
    assert_eq!(json["missing_runs"], 3);
    assert_eq!(
        json["missing_shards"],
        serde_json::json!([{ "index": 1, "count": 3, "runs": [3, 6] }])
    );
    // With nothing missing, --allow-partial is the plain merge.
    let full = root.join("full");
    merge_to_dir(&dirs, &full, true).unwrap();
    let whole = root.join("whole");
    run_to_dir(&path, &whole, &quietly(None)).unwrap();
    assert!(read(&full.join("summary.json")) == read(&whole.join("summary.json")));
}

/// A shard whose files disagree with each other or with its name —
/// a truncated or edited CSV, a renamed summary — is refused, naming the
/// file.
#[test]
fn val_merge_refuses_inconsistent_shard() {
    let root = tmpdir("inconsistent");
    let sweep = yaw_sweep(&root, 6, 1);
    let dirs = shards(&sweep, &root, 2);
    let csv1 = dirs[1].join("runs-0001-of-0002.csv");
    let text = std::fs::read_to_string(&csv1).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // A row lost.
    std::fs::write(&csv1, format!("{}\n{}\n", lines[0], lines[2])).unwrap();
    let e = merge(&dirs, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(
        matches!(e, MergeError::Rows { ref path, .. } if path == &csv1),
        "{e:?}"
    );
    assert!(msg.contains("run 4"), "{msg}");
    // Truncated at the end.
    std::fs::write(&csv1, format!("{}\n{}\n", lines[0], lines[1])).unwrap();
    let msg = assert_one_line(&merge(&dirs, false).unwrap_err());
    assert!(
        msg.contains("runs-0001-of-0002.csv") && msg.contains("truncated"),
        "{msg}"
    );
    // A status edited.
    std::fs::write(&csv1, text.replacen(",ok,", ",fine,", 1)).unwrap();
    let msg = assert_one_line(&merge(&dirs, false).unwrap_err());
    assert!(msg.contains("status `fine`"), "{msg}");
    std::fs::write(&csv1, &text).unwrap();
    merge(&dirs, false).unwrap();
    // The header removed from shard 0.
    let csv0 = dirs[0].join("runs-0000-of-0002.csv");
    let text0 = std::fs::read_to_string(&csv0).unwrap();
    std::fs::write(&csv0, text0.split_once('\n').unwrap().1).unwrap();
    let msg = assert_one_line(&merge(&dirs, false).unwrap_err());
    assert!(
        msg.contains("runs-0000-of-0002.csv") && msg.contains("header"),
        "{msg}"
    );
    std::fs::write(&csv0, &text0).unwrap();
    // A summary renamed to another shard's name.
    std::fs::rename(
        dirs[1].join("summary-0001-of-0002.json"),
        dirs[1].join("summary-0000-of-0002.json"),
    )
    .unwrap();
    let e = merge(&dirs, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(matches!(e, MergeError::Inconsistent { .. }), "{e:?}");
    assert!(
        msg.contains("summary-0000-of-0002.json") && msg.contains("contents say 1/2"),
        "{msg}"
    );
}

/// A merge trusts no row: a derived column edited (the rotational maximum,
/// `pass`), a metric made NaN or infinite, a format version changed, are
/// each refused naming the shard's file, the run and the column; an edit
/// every row check passes (a drawn parameter set to another finite value)
/// is refused by the shard's content hash; a shard summary of another
/// build, or without a format version, is refused. The hostile pass moved
/// a merged pass rate by editing `rotational_nrmse_range_max` and merged a
/// `pass` edited to true; this catches both.
#[test]
fn val_merge_rederives_every_row() {
    let root = tmpdir("rederive");
    let sweep = yaw_sweep(&root, 6, 1);
    let dirs = shards(&sweep, &root, 2);
    let whole = merge(&dirs, false).unwrap();
    let csv0 = std::fs::read_to_string(dirs[0].join("runs-0000-of-0002.csv")).unwrap();
    let header: Vec<&str> = csv0.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let csv1 = dirs[1].join("runs-0001-of-0002.csv");
    let text = std::fs::read_to_string(&csv1).unwrap();
    // Run 3, the shard's first row, completed (no quoted message).
    let (first, rest) = text.split_once('\n').unwrap();
    assert!(first.starts_with("3,ok,,"), "{first}");
    let edited = |name: &str, value: &str| {
        let mut fields: Vec<String> = first.split(',').map(str::to_owned).collect();
        fields[column(name)] = value.to_owned();
        format!("{}\n{rest}", fields.join(","))
    };
    let value = |name: &str| first.split(',').nth(column(name)).unwrap().to_owned();
    let flipped = if value("pass") == "true" {
        "false"
    } else {
        "true"
    };
    let other_format = format!("not this format ({SWEEP_FORMAT_VERSION})");
    for (name, bad, why) in [
        (
            "rotational_nrmse_range_max",
            "0.001".to_owned(),
            "where the row's own values give",
        ),
        (
            "pass",
            flipped.to_owned(),
            "where the row's own values give",
        ),
        ("rms_x", "NaN".to_owned(), "NaN (not measured)"),
        ("nrmse_range_psi", "inf".to_owned(), "finite"),
        ("rms_y", "-1.0".to_owned(), "not negative"),
        ("format_version", "1".to_owned(), other_format.as_str()),
        (
            "rms_z",
            format!("{}0", value("rms_z")),
            "where the row's own values give",
        ),
    ] {
        std::fs::write(&csv1, edited(name, &bad)).unwrap();
        let e = merge(&dirs, false).unwrap_err();
        let msg = assert_one_line(&e);
        assert!(
            matches!(e, MergeError::Rows { ref path, .. } if path == &csv1),
            "{name}: {e:?}"
        );
        assert!(
            msg.contains("run 3") && msg.contains(&format!("column `{name}`")) && msg.contains(why),
            "{name}: {msg}"
        );
    }
    // A run marked as having lost control without the monitor's line.
    std::fs::write(&csv1, edited("status", "lost")).unwrap();
    let e = merge(&dirs, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(
        msg.contains("column `error`") && msg.contains("monitor's line"),
        "{msg}"
    );
    // Self-consistent, so only the content hash sees it.
    let param = header[3];
    std::fs::write(&csv1, edited(param, "0.5")).unwrap();
    let e = merge(&dirs, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(matches!(e, MergeError::Edited { .. }), "{e:?}");
    assert!(
        msg.contains("runs-0001-of-0002.csv") && msg.contains("edited or replaced"),
        "{msg}"
    );
    std::fs::write(&csv1, &text).unwrap();
    assert_eq!(merge(&dirs, false).unwrap().runs_csv, whole.runs_csv);
    // Another build; no format version.
    let summary1 = dirs[1].join("summary-0001-of-0002.json");
    let json = std::fs::read_to_string(&summary1).unwrap();
    let build = format!("\"build\": \"{}\"", hmauv_scenarios::BUILD);
    assert!(json.contains(&build), "{json}");
    std::fs::write(&summary1, json.replace(&build, "\"build\": \"0123abc\"")).unwrap();
    let e = merge(&dirs, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(matches!(e, MergeError::Build { .. }), "{e:?}");
    assert!(
        msg.contains("build 0123abc") && msg.contains("different builds"),
        "{msg}"
    );
    std::fs::write(
        &summary1,
        json.replace(
            &format!("  \"format_version\": {SWEEP_FORMAT_VERSION},\n"),
            "",
        ),
    )
    .unwrap();
    let e = merge(&dirs, false).unwrap_err();
    let msg = assert_one_line(&e);
    assert!(matches!(e, MergeError::Format { found: None, .. }), "{e:?}");
    assert!(msg.contains("before format versions"), "{msg}");
    std::fs::write(&summary1, &json).unwrap();
    merge(&dirs, false).unwrap();
}

/// A merge reads every file under the input cap (`HMAUV_MAX_INPUT_BYTES`):
/// past it the merge is refused naming the file and the variable, before
/// anything is written. Would catch a shard file read whole whatever its
/// size (an endless fifo once grew until memory ran out).
#[test]
fn val_merge_reads_under_the_input_cap() {
    let root = tmpdir("cap");
    let sweep = yaw_sweep(&root, 4, 1);
    let dirs = shards(&sweep, &root, 2);
    let out = root.join("merged");
    let mut args: Vec<String> = vec!["sweep".into(), "merge".into()];
    args.extend(dirs.iter().map(|d| d.display().to_string()));
    args.extend(["--out".into(), out.display().to_string()]);
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(&args)
        .env(hmauv_model::MAX_INPUT_BYTES_VAR, "300")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("summary-0000-of-0002.json")
            && err.contains("more than 300 bytes")
            && err.contains(hmauv_model::MAX_INPUT_BYTES_VAR),
        "{err}"
    );
    assert!(!out.exists(), "nothing written");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_hmauv"))
        .args(&args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
