//! Workspace automation: `cargo xtask <task>`.
//!
//! * `report`: regenerates `reports/` (REPORT.md, figures, CSV) — see the
//!   library docs. Every file is written atomically (temporary file in the
//!   same folder, then rename); files of an older report that this one no
//!   longer produces are removed.
//! * `robustness [SWEEP...]`: runs the report's robustness study (`study`
//!   module), or only the named sweeps, and writes it to
//!   `reports/robustness/`.
//! * `sweep [SWEEP.toml…] [--out DIR] [--shard i/n]`: runs Monte Carlo
//!   sweeps (default `sweeps/spiral_1000.toml`) with
//!   `hmauv_scenarios::run_to_dir` (progress bar with ETA; `runs.csv`
//!   and `summary.json` in `target/sweeps/<name>` unless `--out`) and prints
//!   the wall time and runs per second.
//! * `bench [--repeats N] [--parallel-runs N] [--numpy-repeats N]
//!   [--no-instructions]`: times the Rust closed loop (quaternion and Euler
//!   attitude), the parallel throughput and the numpy reference on the
//!   same scenario; prints the ratio; counts instructions per step under
//!   callgrind (see the `bench` module).
//! * `help`: lists the tasks.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Why a task failed.
#[derive(Debug, thiserror::Error)]
enum CliError {
    /// An option the task does not know.
    #[error("unknown option `{0}`")]
    UnknownOption(String),
    /// An option given without its value, or with one that does not parse.
    #[error("{option} needs {what}")]
    MissingValue {
        /// The option.
        option: &'static str,
        /// What it needs.
        what: &'static str,
    },
    /// `--shard i/n` that is not two numbers with 0 <= i < n.
    #[error("--shard {arg}: {why}")]
    Shard {
        /// As given.
        arg: String,
        /// What is wrong.
        why: &'static str,
    },
    /// The report could not be generated.
    #[error(transparent)]
    Report(#[from] xtask::report::ReportError),
    /// README.md has no results block to rewrite.
    #[error("{}: no results block (a `{}` line, then a `{}` line) to rewrite", path.display(), xtask::report::readme::BEGIN, xtask::report::readme::END)]
    NoReadmeBlock {
        /// README.md.
        path: PathBuf,
    },
    /// A report file or folder could not be written.
    #[error("{}: {source}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A sweep failed.
    #[error("{}: {source}", path.display())]
    Sweep {
        /// The sweep file.
        path: PathBuf,
        /// What failed (boxed: the error is large and rare).
        #[source]
        source: Box<hmauv_scenarios::SweepError>,
    },
    /// A benchmark could not run.
    #[error(transparent)]
    Bench(#[from] xtask::bench::BenchError),
    /// The robustness study failed.
    #[error(transparent)]
    Study(#[from] xtask::study::StudyError),
}

const USAGE: &str = "usage: cargo xtask <task> [options]

tasks:
  report   regenerate reports/ (REPORT.md, figures/*.png|svg, *.csv) from the paper's claims,
           errata, ablations, robustness sweeps and sensitivity
  robustness [SWEEP...]
           run the report's robustness study (every sweep of xtask::study, 200+ runs each,
           and a one-at-a-time run at each drawn parameter's bounds) and write it to
           reports/robustness/ (minutes; the report reads it and re-checks its first runs);
           with sweep names (`pid_coef_10pct`), only those
  sweep    [SWEEP.toml...] [--out DIR] [--shard i/n]
           run Monte Carlo sweeps (default sweeps/spiral_1000.toml) with a progress bar;
           writes runs.csv and summary.json to DIR (default target/sweeps/<name>; with
           several sweeps DIR/<name>); prints the wall time and runs/s
  bench    [--repeats N] [--parallel-runs N] [--numpy-repeats N] [--no-instructions]
           time the Rust closed loop on bench/python/spiral_check.toml (quaternion and Euler
           attitude, no logging, median of N = 15 runs after a warm-up), the rayon throughput
           over 64 runs, and the numpy reference (python3 bench/python/speed.py); prints
           ns/step, steps/s, real-time factor and the Rust/numpy ratio; then, unless
           --no-instructions or without valgrind, the instructions per integration step
           under callgrind of the 1 kHz runner and the 80 s spiral
  help     this list
";

fn report() -> Result<(), CliError> {
    let start = Instant::now();
    let root = xtask::workspace_root();
    let out = root.join("reports");
    println!("xtask report: workspace {}", root.display());
    let progress = |s: &str| println!("  [{:5.1} s] {s}", start.elapsed().as_secs_f64());
    let report = xtask::generate(&root, &progress)?;
    for sub in ["figures", "appendix"] {
        std::fs::create_dir_all(out.join(sub)).map_err(|source| CliError::Write {
            path: out.join(sub),
            source,
        })?;
    }
    // The list of files the committed report wrote (read before it is
    // replaced; absent before the first run).
    let old_manifest =
        std::fs::read_to_string(out.join(xtask::report::MANIFEST)).unwrap_or_default();
    let mut changed = 0;
    for f in &report.files {
        let path = out.join(&f.path);
        if std::fs::read(&path).ok().as_deref() == Some(f.bytes.as_slice()) {
            continue;
        }
        hmauv_scenarios::write_atomic(&path, &f.bytes)
            .map_err(|source| CliError::Write { path, source })?;
        changed += 1;
    }
    // README.md's results block, from the same data.
    let readme = root.join("README.md");
    let text = std::fs::read_to_string(&readme).map_err(|source| CliError::Write {
        path: readme.clone(),
        source,
    })?;
    let new =
        xtask::report::readme::replace_block(&text, &report.readme_block).ok_or_else(|| {
            CliError::NoReadmeBlock {
                path: readme.clone(),
            }
        })?;
    if new != text {
        hmauv_scenarios::write_atomic(&readme, new.as_bytes()).map_err(|source| {
            CliError::Write {
                path: readme.clone(),
                source,
            }
        })?;
        changed += 1;
    }
    // Remove the outputs of an earlier version that this one no longer
    // writes: only files the earlier report listed as its own, so that
    // nothing else under reports/ (the mutation report, a user's file) is
    // ever touched, and only regular files, never a link's target.
    let keep: std::collections::BTreeSet<&str> =
        report.files.iter().map(|f| f.path.as_str()).collect();
    for old in old_manifest.lines().filter(|p| !keep.contains(p)) {
        let safe = std::path::Path::new(old)
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        let p = out.join(old);
        if safe && std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_file()) {
            println!("  removing stale {}", p.display());
            let _ = std::fs::remove_file(&p);
        }
    }
    println!(
        "xtask report: {} files in {} ({changed} changed) in {:.1} s",
        report.files.len(),
        out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn robustness(args: &[String]) -> Result<(), CliError> {
    if let Some(a) = args.iter().find(|a| a.starts_with('-')) {
        return Err(CliError::UnknownOption(a.clone()));
    }
    let start = Instant::now();
    let root = xtask::workspace_root();
    let progress = |s: &str| println!("  [{:6.1} s] {s}", start.elapsed().as_secs_f64());
    let ran = xtask::study::run_study(&root, args, &progress)?;
    println!(
        "xtask robustness: {ran} sweeps -> {} in {:.1} s",
        root.join(xtask::study::STUDY_DIR).display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    let bad = |why| CliError::Shard {
        arg: s.to_owned(),
        why,
    };
    let (i, n) = s.split_once('/').ok_or_else(|| bad("expected i/n"))?;
    let i = i.parse().map_err(|_| bad("i is not a number"))?;
    let n = n.parse().map_err(|_| bad("n is not a number"))?;
    if n == 0 || i >= n {
        return Err(bad("need 0 <= i < n"));
    }
    Ok((i, n))
}

fn sweep(args: &[String]) -> Result<(), CliError> {
    let root = xtask::workspace_root();
    let mut files = Vec::new();
    let mut out = None;
    let mut shard = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--out" => {
                out = Some(PathBuf::from(it.next().ok_or(CliError::MissingValue {
                    option: "--out",
                    what: "a directory",
                })?))
            }
            "--shard" => {
                let arg = it.next().ok_or(CliError::MissingValue {
                    option: "--shard",
                    what: "i/n",
                })?;
                shard = Some(parse_shard(arg)?);
            }
            s if s.starts_with("--") => return Err(CliError::UnknownOption(s.to_owned())),
            f => files.push(PathBuf::from(f)),
        }
    }
    if files.is_empty() {
        files.push(root.join("sweeps/spiral_1000.toml"));
    }
    let several = files.len() > 1;
    for f in &files {
        let name = f
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "sweep".into());
        let dir = match &out {
            Some(d) if several => d.join(&name),
            Some(d) => d.clone(),
            None => root.join("target/sweeps").join(&name),
        };
        let start = Instant::now();
        let done = hmauv_scenarios::run_to_dir(f, &dir, shard, true).map_err(|source| {
            CliError::Sweep {
                path: f.clone(),
                source: Box::new(source),
            }
        })?;
        let wall = start.elapsed().as_secs_f64();
        println!("{}", done.line);
        println!(
            "xtask sweep: {} runs in {:.2} s wall ({:.2} s in the runs) = {:.1} runs/s on {} threads",
            done.summary.runs,
            wall,
            done.elapsed_s,
            done.summary.runs as f64 / done.elapsed_s,
            rayon::current_num_threads()
        );
    }
    Ok(())
}

fn bench(args: &[String]) -> Result<(), CliError> {
    use hmauv_scenarios::AttitudeMode;
    use xtask::bench;
    let mut repeats = 15;
    let mut par_runs = 64;
    let mut np_repeats = 3;
    let mut instructions = true;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut num = |option: &'static str| -> Result<usize, CliError> {
            it.next()
                .and_then(|v| v.parse().ok())
                .filter(|v: &usize| *v >= 1)
                .ok_or(CliError::MissingValue {
                    option,
                    what: "a whole number >= 1",
                })
        };
        match a.as_str() {
            "--repeats" => repeats = num("--repeats")?,
            "--parallel-runs" => par_runs = num("--parallel-runs")?,
            "--numpy-repeats" => np_repeats = num("--numpy-repeats")?,
            "--no-instructions" => instructions = false,
            s => return Err(CliError::UnknownOption(s.to_owned())),
        }
    }
    let root = xtask::workspace_root();
    println!(
        "xtask bench: {} (80 s spiral, RK4 h = 1 ms, 100 Hz control, no logging)",
        bench::BENCH_SCENARIO
    );
    let mut euler = None;
    for (name, mode) in [
        ("quaternion", AttitudeMode::Quaternion),
        ("euler", AttitudeMode::Euler),
    ] {
        let t = bench::time_loop(&root, mode, repeats)?;
        println!(
            "  rust serial, {name:<10}: {:.1} ns/step, {:.3e} steps/s, real-time factor {:.0} ({} steps; run median {:.2} ms, min {:.2} ms, {repeats} runs after a warm-up)",
            t.ns_per_step(),
            t.steps_per_s(),
            t.real_time_factor(),
            t.steps,
            1e3 * t.median_s,
            1e3 * t.min_s
        );
        if mode == AttitudeMode::Euler {
            euler = Some(t);
        }
    }
    let logged = bench::time_logged_loop(&root, AttitudeMode::Quaternion, repeats)?;
    let unlogged = bench::time_loop(&root, AttitudeMode::Quaternion, repeats)?;
    println!(
        "  rust serial, quaternion, with the CSV log (in memory): run median {:.2} ms, {:.2}x the same run without logging ({:.2} ms, measured alongside)",
        1e3 * logged.median_s,
        logged.median_s / unlogged.median_s,
        1e3 * unlogged.median_s
    );
    let (steps, wall) = bench::throughput(&root, AttitudeMode::Quaternion, par_runs)?;
    println!(
        "  rust parallel, quaternion: {par_runs} runs on {} threads in {:.3} s: {:.3e} closed-loop RK4 steps/s",
        rayon::current_num_threads(),
        wall,
        steps as f64 / wall
    );
    match bench::numpy(&root, np_repeats) {
        Ok(v) => {
            let ns = v["ns_per_step"].as_f64().unwrap_or(f64::NAN);
            println!(
                "  numpy ({} attitude, python {}, numpy {}): {:.0} ns/step, {:.3e} steps/s, real-time factor {:.2} (fastest of {np_repeats})",
                v["attitude"].as_str().unwrap_or("?"),
                v["python"].as_str().unwrap_or("?"),
                v["numpy"].as_str().unwrap_or("?"),
                ns,
                v["steps_per_s"].as_f64().unwrap_or(f64::NAN),
                v["real_time_factor"].as_f64().unwrap_or(f64::NAN)
            );
            if let Some(e) = euler {
                println!(
                    "  ratio numpy/rust (same scenario, Euler attitude, ns per step): {:.0}x",
                    ns / e.ns_per_step()
                );
            }
        }
        Err(e) => println!("  numpy: skipped ({e})"),
    }
    if !instructions {
        return Ok(());
    }
    let binary = bench::build_profile_run(&root)?;
    for c in &bench::COUNTED {
        match bench::instructions(&root, &binary, c) {
            Ok(n) => println!(
                "  instructions per integration step (callgrind, set-up left out), {}: {:.0} ({} steps counted)",
                c.label, n.per_step, n.steps
            ),
            Err(e @ bench::BenchError::ValgrindNotRunnable(_)) => {
                println!("  instructions: skipped ({e})");
                break;
            }
            Err(e) => return Err(e.into()),
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        None | Some("help") | Some("--help") | Some("-h") => {
            print!("{USAGE}");
            ExitCode::SUCCESS
        }
        Some("report") => match report() {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("xtask report: error: {e}");
                ExitCode::FAILURE
            }
        },
        Some(t @ ("sweep" | "bench" | "robustness")) => {
            let rest: Vec<String> = std::env::args().skip(2).collect();
            let r = match t {
                "sweep" => sweep(&rest),
                "bench" => bench(&rest),
                _ => robustness(&rest),
            };
            match r {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("xtask {t}: error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Some(other) => {
            eprint!("xtask: unknown task `{other}`\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
