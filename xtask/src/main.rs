//! Workspace automation: `cargo xtask <task>`.
//!
//! The tasks and their arguments are `xtask::cli` (clap; `cargo xtask
//! --help`, `cargo xtask TASK --help`):
//!
//! * `report`: regenerates `reports/` (REPORT.md, figures, CSV) — see the
//!   library docs. Every file is written atomically (temporary file in the
//!   same folder, then rename); files of an older report that this one no
//!   longer produces are removed.
//! * `robustness [SWEEP...]`: runs the report's robustness study (`study`
//!   module), or only the named sweeps, and writes it to
//!   `reports/robustness/`.
//! * `sweep [SWEEP.toml…] [--out DIR] [--shard i/n] [--resume]`: runs Monte Carlo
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
//!
//! The command line is parsed in full before anything else: `--help`
//! prints and exits 0, a refused argument exits 2 (clap's message), and
//! only then is the workspace located (`xtask::workspace_root`, which
//! refuses a binary built from another checkout) and the task run.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use xtask::cli::Task;

/// Why a task failed.
#[derive(Debug, thiserror::Error)]
enum CliError {
    /// The workspace could not be located, or is another checkout's.
    #[error(transparent)]
    Workspace(#[from] xtask::WorkspaceError),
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

fn report(root: &Path) -> Result<(), CliError> {
    let start = Instant::now();
    let out = root.join("reports");
    println!("xtask report: workspace {}", root.display());
    let progress = |s: &str| println!("  [{:5.1} s] {s}", start.elapsed().as_secs_f64());
    let report = xtask::generate(root, &progress)?;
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

fn robustness(root: &Path, sweeps: &[String]) -> Result<(), CliError> {
    let start = Instant::now();
    let progress = |s: &str| println!("  [{:6.1} s] {s}", start.elapsed().as_secs_f64());
    let ran = xtask::study::run_study(root, sweeps, &progress)?;
    println!(
        "xtask robustness: {ran} sweeps -> {} in {:.1} s",
        root.join(xtask::study::STUDY_DIR).display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn sweep(
    root: &Path,
    mut files: Vec<PathBuf>,
    out: Option<PathBuf>,
    options: hmauv_scenarios::SweepOptions,
) -> Result<(), CliError> {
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
        let done =
            hmauv_scenarios::run_to_dir(f, &dir, &options).map_err(|source| CliError::Sweep {
                path: f.clone(),
                source: Box::new(source),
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

/// `cargo xtask bench`'s settings (`xtask::cli::Task::Bench`).
struct BenchArgs {
    repeats: usize,
    par_runs: usize,
    np_repeats: usize,
    instructions: bool,
}

fn bench(root: &Path, args: BenchArgs) -> Result<(), CliError> {
    use hmauv_scenarios::AttitudeMode;
    use xtask::bench;
    let BenchArgs {
        repeats,
        par_runs,
        np_repeats,
        instructions,
    } = args;
    println!(
        "xtask bench: {} (80 s spiral, RK4 h = 1 ms, 100 Hz control, no logging)",
        bench::BENCH_SCENARIO
    );
    let mut euler = None;
    for (name, mode) in [
        ("quaternion", AttitudeMode::Quaternion),
        ("euler", AttitudeMode::Euler),
    ] {
        let t = bench::time_loop(root, mode, repeats)?;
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
    let logged = bench::time_logged_loop(root, AttitudeMode::Quaternion, repeats)?;
    let unlogged = bench::time_loop(root, AttitudeMode::Quaternion, repeats)?;
    println!(
        "  rust serial, quaternion, with the CSV log (in memory): run median {:.2} ms, {:.2}x the same run without logging ({:.2} ms, measured alongside)",
        1e3 * logged.median_s,
        logged.median_s / unlogged.median_s,
        1e3 * unlogged.median_s
    );
    let (steps, wall) = bench::throughput(root, AttitudeMode::Quaternion, par_runs)?;
    println!(
        "  rust parallel, quaternion: {par_runs} runs on {} threads in {:.3} s: {:.3e} closed-loop RK4 steps/s",
        rayon::current_num_threads(),
        wall,
        steps as f64 / wall
    );
    match bench::numpy(root, np_repeats) {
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
    let remus = bench::time_remus100(root, repeats)?;
    // Per 0.02 s of simulated time: the source's sample, our control period.
    let rust_ns = 1e9 * remus.median_s / (remus.simulated_s / 0.02);
    println!(
        "  rust REMUS 100 closed loop ({}): {rust_ns:.0} ns per 0.02 s control period (autopilot + 2 RK4 steps of 0.01 s), real-time factor {:.0} (run median {:.2} ms)",
        bench::REMUS100_SCENARIO,
        remus.real_time_factor(),
        1e3 * remus.median_s
    );
    match bench::pvs_remus100(root, np_repeats) {
        Ok(v) => {
            let ns = v["ns_per_step"].as_f64().unwrap_or(f64::NAN);
            println!(
                "  PythonVehicleSimulator remus100 closed loop (python {}, numpy {}): {ns:.0} ns per 0.02 s step (autopilot + dynamics + one Euler step; fastest of {np_repeats}); ratio python/rust per 0.02 s: {:.0}x",
                v["python"].as_str().unwrap_or("?"),
                v["numpy"].as_str().unwrap_or("?"),
                ns / rust_ns
            );
        }
        Err(e) => println!("  PythonVehicleSimulator remus100: skipped ({e})"),
    }
    if !instructions {
        return Ok(());
    }
    let binary = bench::build_profile_run(root)?;
    for c in &bench::COUNTED {
        match bench::instructions(root, &binary, c) {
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

/// Runs `task` on the workspace at `root`.
fn run(task: Task, root: &Path) -> Result<(), CliError> {
    match task {
        Task::Report => report(root),
        Task::Robustness { sweeps } => robustness(root, &sweeps),
        Task::Sweep {
            files,
            out,
            shard,
            resume,
        } => sweep(
            root,
            files,
            out,
            hmauv_scenarios::SweepOptions {
                shard,
                progress: true,
                resume,
                ..Default::default()
            },
        ),
        Task::Bench {
            repeats,
            parallel_runs,
            numpy_repeats,
            no_instructions,
        } => bench(
            root,
            BenchArgs {
                repeats,
                par_runs: parallel_runs,
                np_repeats: numpy_repeats,
                instructions: !no_instructions,
            },
        ),
    }
}

fn main() -> ExitCode {
    // Parse everything first: `--help` and a refused argument end here
    // (clap prints; exit 0 or 2), before the workspace is touched.
    let cli = match xtask::cli::parse(std::env::args_os()) {
        Ok(cli) => cli,
        Err(e) => e.exit(),
    };
    let Some(task) = cli.task else {
        print!("{}", xtask::cli::help());
        return ExitCode::SUCCESS;
    };
    let name = task.name();
    match xtask::workspace_root()
        .map_err(CliError::from)
        .and_then(|root| run(task, &root))
    {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask {name}: error: {e}");
            ExitCode::FAILURE
        }
    }
}
