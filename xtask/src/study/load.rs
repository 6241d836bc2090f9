//! Reading the committed study back, and checking what is read: every
//! `summary.json` against the summary of its own `runs.csv`, and a sample
//! of runs re-run bit for bit ([`spot_check_runs`]).

use std::collections::HashMap;
use std::path::Path;

use hmauv_scenarios::{
    Parameter, RunTally, Sweep, SweepSummary, rows_csv, run_indices, summarize_tallies,
    summary_json,
};
use rayon::prelude::*;

use super::{
    Bar, Case, CaseResult, MIDPOINT_ROW, SPOT_CHECK_DRAWN, SPOT_CHECK_RUNS, StudyError, SweepRun,
    Tornado, cases, io, malformed,
};

fn read_text(path: &Path) -> Result<String, StudyError> {
    std::fs::read_to_string(path).map_err(io(path))
}

/// Reads a `runs.csv` written by [`hmauv_scenarios::rows_csv`].
fn read_runs(path: &Path, text: &str) -> Result<Vec<SweepRun>, StudyError> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r
        .headers()
        .map_err(|e| malformed(path, e.to_string()))?
        .clone();
    let col: HashMap<&str, usize> = header.iter().enumerate().map(|(i, h)| (h, i)).collect();
    let index = |name: &str| {
        col.get(name)
            .copied()
            .ok_or_else(|| malformed(path, format!("no column `{name}`")))
    };
    let params: Vec<usize> = Parameter::all()
        .into_iter()
        .map(|p| index(&p.name()))
        .collect::<Result<_, _>>()?;
    let (run_i, status_i, error_i, rot_i, trans_i) = (
        index("run")?,
        index("status")?,
        index("error")?,
        index("rotational_nrmse_range_max")?,
        index("translational_rms_max_m")?,
    );
    let dof_i = [
        index("nrmse_range_phi")?,
        index("nrmse_range_theta")?,
        index("nrmse_range_psi")?,
    ];
    let mut out = Vec::new();
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| malformed(path, e.to_string()))?;
        let num = |i: usize| -> Result<f64, StudyError> {
            rec.get(i)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| {
                    malformed(
                        path,
                        format!("row {}: column {i} is not a number", line + 2),
                    )
                })
        };
        let run = rec
            .get(run_i)
            .and_then(|v| v.parse::<usize>().ok())
            .ok_or_else(|| malformed(path, format!("row {}: bad run index", line + 2)))?;
        let ok = matches!(rec.get(status_i), Some("ok" | "lost"));
        let field = |i: usize| rec.get(i).unwrap_or("");
        let tally = RunTally::from_fields(
            field(status_i),
            field(error_i),
            field(rot_i),
            field(trans_i),
            &[],
        )
        .map_err(|why| malformed(path, format!("row {}: {why}", line + 2)))?;
        out.push(SweepRun {
            run,
            params: params.iter().map(|&i| num(i)).collect::<Result<_, _>>()?,
            rot: ok.then(|| num(rot_i)).transpose()?,
            trans_m: ok.then(|| num(trans_i)).transpose()?,
            rot_dof: ok
                .then(|| -> Result<[f64; 3], StudyError> {
                    Ok([num(dof_i[0])?, num(dof_i[1])?, num(dof_i[2])?])
                })
                .transpose()?,
            tally,
        });
    }
    Ok(out)
}

/// Reads a `tornado.csv` written by [`super::run_study`].
pub(super) fn read_tornado(path: &Path, text: &str) -> Result<Tornado, StudyError> {
    let by_name: HashMap<String, Parameter> = Parameter::all()
        .into_iter()
        .map(|p| (p.name(), p))
        .collect();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let mut bars = Vec::new();
    let mut mid = None;
    for (line, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| malformed(path, e.to_string()))?;
        let field = |i: usize| rec.get(i).unwrap_or("");
        let opt = |i: usize| -> Result<Option<f64>, StudyError> {
            match field(i) {
                "" => Ok(None),
                v => v.parse::<f64>().map(Some).map_err(|_| {
                    malformed(path, format!("row {}: `{v}` is not a number", line + 2))
                }),
            }
        };
        if field(0) == MIDPOINT_ROW {
            mid = opt(5)?;
            continue;
        }
        let parameter = *by_name.get(field(0)).ok_or_else(|| {
            malformed(
                path,
                format!("row {}: unknown parameter `{}`", line + 2, field(0)),
            )
        })?;
        let need = |i: usize| {
            opt(i)?.ok_or_else(|| malformed(path, format!("row {}: empty bound", line + 2)))
        };
        bars.push(Bar {
            parameter,
            bounds: [need(1)?, need(2)?],
            rot: [opt(3)?, opt(4)?],
        });
    }
    Ok(Tornado { mid, bars })
}

/// The runs of a sweep of `total` runs that the report re-runs: the first
/// [`SPOT_CHECK_RUNS`], then [`SPOT_CHECK_DRAWN`] more (all runs when there
/// are no more), each the next 64 bits of the SHA-256 of the sweep's files
/// and seed (`sweep_files_sha256`, hex: the same for every build) modulo
/// `total`, skipping runs already chosen and drawing again from the hash
/// of the hash when its bits run out. In run order; deterministic for given
/// inputs, and moved by any change of them.
pub fn spot_check_runs(files_sha256: &str, total: usize) -> Vec<usize> {
    use sha2::Digest as _;
    let want = (SPOT_CHECK_RUNS + SPOT_CHECK_DRAWN).min(total);
    let mut runs: Vec<usize> = (0..SPOT_CHECK_RUNS.min(total)).collect();
    let mut bits = files_sha256.to_owned();
    // A bounded number of rounds (each 4 draws), then the smallest runs
    // not yet chosen: the loop ends for any hash and any sweep size.
    for _ in 0..64 {
        if runs.len() >= want {
            break;
        }
        for chunk in bits.as_bytes().chunks(16) {
            let Ok(v) = u64::from_str_radix(std::str::from_utf8(chunk).unwrap_or(""), 16) else {
                continue;
            };
            let i = (v % total as u64) as usize;
            if runs.len() < want && !runs.contains(&i) {
                runs.push(i);
            }
        }
        bits = format!("{:x}", sha2::Sha256::digest(bits.as_bytes()));
    }
    for i in 0..total {
        if runs.len() >= want {
            break;
        }
        if !runs.contains(&i) {
            runs.push(i);
        }
    }
    runs.sort_unstable();
    runs
}

/// Re-runs the runs `runs` of `sweep` and compares their rows with the
/// committed `runs.csv` text, byte for byte (its row count first).
fn spot_check(
    sweep: &Sweep,
    path: &Path,
    committed: &str,
    runs: &[usize],
) -> Result<(), StudyError> {
    let total = sweep.spec().sweep.runs;
    let lines: Vec<&str> = committed.split_inclusive('\n').collect();
    let recorded = lines.len().saturating_sub(1);
    if recorded != total {
        return Err(StudyError::Stale {
            path: path.to_path_buf(),
            why: format!("{recorded} rows, the sweep file asks for {total} runs"),
        });
    }
    for &i in runs {
        let rows = run_indices(sweep, i..i + 1, &|| {})?;
        let fresh = rows_csv(&rows, &sweep.columns(), &sweep.judge(), false);
        let fresh = String::from_utf8(fresh).expect("the CSV writer writes UTF-8");
        if lines.get(i + 1) != Some(&fresh.as_str()) {
            return Err(StudyError::Stale {
                path: path.to_path_buf(),
                why: format!("run {i} re-run differs from the committed row"),
            });
        }
    }
    Ok(())
}

/// The committed `summary.json` text must be the summary of the committed
/// rows, recomputed by the sweep's own code, byte for byte.
fn check_summary(
    sweep: &Sweep,
    path: &Path,
    committed: &str,
    runs: &[SweepRun],
) -> Result<SweepSummary, StudyError> {
    let s = &sweep.spec().sweep;
    let recomputed = summarize_tallies(
        &s.name,
        runs.iter().map(|r| (r.run, r.tally.clone())),
        &sweep.judge(),
    );
    if summary_json(&recomputed) != committed {
        return Err(StudyError::Stale {
            path: path.to_path_buf(),
            why: "not the summary of the committed runs.csv".to_owned(),
        });
    }
    Ok(recomputed)
}

/// Reads one sweep's committed results and checks them (module docs).
fn load_case(root: &Path, case: Case) -> Result<CaseResult, StudyError> {
    let file = root.join(case.file());
    let sweep = Sweep::load(&file)?;
    let dir = root.join(case.dir());
    let runs_path = dir.join("runs.csv");
    let runs_text = read_text(&runs_path)?;
    let hash = hmauv_scenarios::sweep_files_sha256(&file, &sweep)?;
    spot_check(
        &sweep,
        &runs_path,
        &runs_text,
        &spot_check_runs(&hash, sweep.spec().sweep.runs),
    )?;
    let runs = read_runs(&runs_path, &runs_text)?;
    let summary_path = dir.join("summary.json");
    let summary = check_summary(&sweep, &summary_path, &read_text(&summary_path)?, &runs)?;
    let tornado_path = dir.join("tornado.csv");
    let tornado = read_tornado(&tornado_path, &read_text(&tornado_path)?)?;
    Ok(CaseResult {
        case,
        scenario: sweep.spec().sweep.scenario.display().to_string(),
        uncertainty: sweep.spec().uncertainty,
        summary,
        runs,
        tornado,
        observer_input: sweep.scenario().spec.observer.map(|o| o.wrench_input),
        attitude: Some(sweep.scenario().spec.simulation.attitude),
    })
}

/// Reads the committed study (every sweep in [`cases`] order), after the
/// spot check of each.
pub fn load_study(root: &Path) -> Result<Vec<CaseResult>, StudyError> {
    cases()
        .par_iter()
        .map(|&case| load_case(root, case))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spot check passes on the committed rows and fails, naming the
    /// command, when one digit of a re-run row changes — the first run's
    /// or a drawn one's — or a row is missing.
    #[test]
    fn val_spot_check_detects_stale_rows() {
        let root = crate::workspace_root().expect("the workspace");
        let case = cases()[0];
        let file = root.join(case.file());
        let sweep = Sweep::load(&file).unwrap();
        let path = root.join(case.dir()).join("runs.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        let runs = spot_check_runs(
            &hmauv_scenarios::sweep_files_sha256(&file, &sweep).unwrap(),
            sweep.spec().sweep.runs,
        );
        assert_eq!(runs.len(), SPOT_CHECK_RUNS + SPOT_CHECK_DRAWN);
        spot_check(&sweep, &path, &text, &runs).unwrap();
        // Change the last digit of a checked run's first drawn value.
        for &run in [runs[0], *runs.last().unwrap()].iter() {
            let row: String = text.lines().nth(run + 1).unwrap().to_owned();
            let fields: Vec<&str> = row.split(',').collect();
            let v = fields[3];
            let last = v.chars().last().unwrap();
            let bumped = format!(
                "{}{}",
                &v[..v.len() - 1],
                if last == '1' { '2' } else { '1' }
            );
            let changed = text.replacen(&row, &row.replacen(v, &bumped, 1), 1);
            let e = spot_check(&sweep, &path, &changed, &runs)
                .unwrap_err()
                .to_string();
            assert!(e.contains("cargo xtask robustness"), "{e}");
            assert!(e.contains(&format!("run {run} ")), "{e}");
        }
        let short: String = text.lines().take(10).map(|l| format!("{l}\n")).collect();
        assert!(matches!(
            spot_check(&sweep, &path, &short, &runs),
            Err(StudyError::Stale { .. })
        ));
    }

    /// The drawn runs: the first two, then three more from the hash, in
    /// run order, all distinct and in range; another hash draws others; a
    /// sweep of four runs re-runs all four.
    #[test]
    fn val_spot_check_runs_are_drawn_from_the_hash() {
        let a = spot_check_runs(&"0123456789abcdef".repeat(4), 200);
        assert_eq!(a.len(), 5);
        assert_eq!(&a[..2], &[0, 1]);
        assert!(a.windows(2).all(|w| w[0] < w[1]) && a[4] < 200);
        let b = spot_check_runs(&"fedcba9876543210".repeat(4), 200);
        assert_ne!(a, b);
        assert_eq!(spot_check_runs(&"0".repeat(64), 4), vec![0, 1, 2, 3]);
        assert_eq!(spot_check_runs("", 3), vec![0, 1, 2]);
        assert_eq!(spot_check_runs(&"f".repeat(64), 0), Vec::<usize>::new());
    }

    /// The committed summary is the summary of the committed rows; a
    /// summary with one pass more, or rows with one run's outcome changed,
    /// are refused naming the command.
    #[test]
    fn val_summary_is_recomputed_from_the_rows() {
        let root = crate::workspace_root().expect("the workspace");
        let case = cases()[0];
        let sweep = Sweep::load(&root.join(case.file())).unwrap();
        let dir = root.join(case.dir());
        let runs_path = dir.join("runs.csv");
        let runs = read_runs(&runs_path, &std::fs::read_to_string(&runs_path).unwrap()).unwrap();
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let s = check_summary(&sweep, &path, &text, &runs).unwrap();
        let mut edited = s.clone();
        edited.passes -= 1;
        let e = check_summary(&sweep, &path, &summary_json(&edited), &runs).unwrap_err();
        assert!(e.to_string().contains("cargo xtask robustness"), "{e}");
        let mut failed = runs.clone();
        failed[7].tally = RunTally::Failed("diverged".into());
        assert!(check_summary(&sweep, &path, &text, &failed).is_err());
    }
}
