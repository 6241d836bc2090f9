//! One function per `hmauv` command, each returning its one-line error.

use hmauv_alloc::Layout;
use hmauv_model::Vehicle;
use std::path::{Path, PathBuf};

use crate::{CsvRows, Ours, ResultFolder, Summary, check_replaceable, ensure_folder};
use crate::{InputKind, SpheroidInputs, reference_markdown, write_schemas};
use crate::{RunError, RunResult, Scenario, Setup};
use crate::{StreamError, run_streaming};
use crate::{write_atomic, write_replacing};
use nalgebra::Matrix6;
use serde_json::json;

use super::{SweepArgs, SweepCommand, say_line, signals};

fn rows(m: &Matrix6<f64>) -> Vec<Vec<f64>> {
    (0..6)
        .map(|i| (0..6).map(|j| m[(i, j)]).collect())
        .collect()
}

/// The files of a run's result folder: the run's two, and the figures
/// `hmauv plot RUN_DIR` draws into it ([`crate::run_figures`]), which a
/// new run into the folder removes (they were of the earlier run).
pub(super) const RUN_FILES: &[&str] = &[
    "timeseries.csv",
    "summary.json",
    "trajectory.png",
    "trajectory.svg",
    "translation.png",
    "translation.svg",
    "rotation.png",
    "rotation.svg",
    "actuators.png",
    "actuators.svg",
    "roll.gif",
];

/// Streams the run's time series to `csv_path` (a new file in the staging
/// folder), stopping at a signal ([`signals`]).
fn stream_run(setup: &Setup, csv_path: &Path) -> std::io::Result<Result<RunResult, RunError>> {
    // A run without thrusters logs three zeros (the columns as they were).
    let thrusters = setup.plant().layout().map_or(3, hmauv_alloc::Layout::len);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(csv_path)?;
    let mut rows = CsvRows::with_columns(
        std::io::BufWriter::new(file),
        thrusters,
        setup.navigation().is_some(),
    )?;
    let outcome = run_streaming(setup, &mut |r| {
        if let Some(sig) = signals::received() {
            return Err(std::io::Error::new(
                std::io::ErrorKind::Interrupted,
                format!("interrupted by {}", signals::name(sig)),
            ));
        }
        rows.push(r)
    });
    match outcome {
        Ok(result) => {
            rows.into_inner().into_inner().map_err(|e| e.into_error())?;
            Ok(Ok(result))
        }
        Err(StreamError::Run(e)) => Ok(Err(e)),
        Err(StreamError::Sink(e)) => Err(e),
    }
}

/// The warning for a vehicle file whose thrusters are the first files'
/// named tables (read as ever; the list is the form to write).
fn warn_named_tables(layout: Option<&Layout>, vehicle: &Path) {
    if layout.is_some_and(Layout::uses_named_tables) {
        eprintln!(
            "warning: {}: [thrusters.right], [thrusters.left] and [thrusters.tail] are the old \
             form of the thrusters; write them as a [[thrusters.thruster]] list \
             (`hmauv vehicle migrate {} --in-place` rewrites the file)",
            vehicle.display(),
            shell_word(&vehicle.display().to_string())
        );
    }
}

/// `hmauv run`: the result folder keeps the earlier result until the new
/// one is complete, then holds the new one ([`ResultFolder`]).
pub(super) fn cmd_run(
    scenario: &Path,
    out: &Path,
    overrides: &crate::Overrides,
) -> Result<(), String> {
    let sc = Scenario::load_with(scenario, &hmauv_model::Files::disk(), overrides)
        .map_err(|e| e.to_string())?;
    let setup = Setup::from_scenario(&sc).map_err(|e| e.to_string())?;
    warn_named_tables(setup.plant().layout(), &sc.vehicle_path());
    for w in sc.unit_warnings() {
        eprintln!("hmauv: warning: {w}");
    }
    signals::watch();
    let folder = ResultFolder::begin(out, RUN_FILES).map_err(|e| e.to_string())?;
    let csv_path = folder.path("timeseries.csv");
    let kept = "; the earlier result (if any) is kept";
    let result = match stream_run(&setup, &csv_path) {
        Ok(Ok(result)) => result,
        Ok(Err(e)) => return Err(format!("{}: {e}{kept}", sc.file)),
        Err(e) => {
            let at = match signals::received() {
                Some(_) => out.to_path_buf(),
                None => out.join("timeseries.csv"),
            };
            return Err(format!("{}: {e}{kept}", at.display()));
        }
    };
    let authority = setup.reference_authority();
    if let Some(w) = &authority {
        eprintln!("hmauv: warning: {}: {w}", sc.file);
    }
    if let Some(l) = &result.loss_of_control {
        eprintln!("hmauv: warning: {}: {l}", sc.file);
    }
    let summary = Summary::new(&sc, &result).with_authority(authority);
    let json_path = folder.path("summary.json");
    std::fs::write(&json_path, summary.to_json().as_bytes())
        .map_err(|e| format!("{}: {e}{kept}", out.join("summary.json").display()))?;
    if let Some(sig) = signals::received() {
        return Err(format!(
            "{}: interrupted by {}{kept}",
            out.display(),
            signals::name(sig)
        ));
    }
    folder.commit().map_err(|e| e.to_string())?;
    say!(
        "{}: {} control steps; rotational NRMSE(range) max {:.4}, translational RMS max {:.4} m -> {}",
        sc.spec.scenario.name,
        result.control_steps,
        summary.rotational_nrmse_range_max,
        summary.translational_rms_max_m,
        out.display()
    );
    Ok(())
}

/// The speed a finned vehicle's single failures are judged at, m/s: any
/// speed ahead gives the same directions (a fin's force scales with the
/// square of the speed, its directions do not), 1 m/s keeps the numbers
/// plain.
const SURFACE_FAULT_SPEED_M_S: f64 = 1.0;

/// `hmauv vehicle faults` for fins and propellers: what each one's loss
/// takes of the directions the layout steers.
fn surface_faults(file: &str, s: &hmauv_alloc::Surfaces, as_json: bool) -> Result<(), String> {
    let speed = SURFACE_FAULT_SPEED_M_S;
    if as_json {
        let doc = json!({
            "file": file,
            "controls": s.controls().iter().map(|d| d.name()).collect::<Vec<_>>(),
            "speed_m_s": speed,
            "single_failures": crate::surface_failures(s, speed),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&doc).expect("serialisable")
        );
    } else {
        println!(
            "{file}: what the fins and propellers keep of the directions they steer ({}) when one fails, moving ahead (a fin steers only through the flow)\n",
            s.controls()
                .iter()
                .map(|d| d.name())
                .collect::<Vec<_>>()
                .join(", ")
        );
        print!("{}", crate::surface_failure_table(s, speed));
    }
    Ok(())
}

/// `hmauv vehicle faults`: the single-failure analysis
/// ([`crate::single_failures`]) as a Markdown table, or JSON; for fins and
/// propellers, [`crate::surface_failures`].
pub(super) fn cmd_vehicle_faults(path: &Path, as_json: bool) -> Result<(), String> {
    let v = Vehicle::load(path).map_err(|e| e.to_string())?;
    let file = path.display().to_string();
    if let Some(s) =
        hmauv_alloc::Surfaces::from_vehicle(v.params(), &file).map_err(|e| e.to_string())?
    {
        return surface_faults(&file, &s, as_json);
    }
    if v.params().thrusters.is_none() {
        return Err(format!(
            "{file}: thrusters: the vehicle has no [thrusters] table to fail"
        ));
    }
    let layout = Layout::from_vehicle(v.params(), &file).map_err(|e| e.to_string())?;
    warn_named_tables(Some(&layout), path);
    if as_json {
        let doc = json!({
            "file": file,
            "intact": crate::intact(&layout),
            "single_failures": crate::single_failures(&layout),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&doc).expect("serialisable")
        );
    } else {
        println!(
            "{file}: what the thrusters keep when one fails (authority along each body axis alone, by the minimum-norm allocation; — where a lost direction has a part along the axis)\n"
        );
        print!("{}", crate::single_failure_table(&layout));
    }
    Ok(())
}

pub(super) fn cmd_vehicle_show(path: &Path, as_json: bool) -> Result<(), String> {
    let v = Vehicle::load(path).map_err(|e| e.to_string())?;
    let file = path.display().to_string();
    let general = match &v.params().thrusters {
        Some(_) => Some(Layout::from_vehicle(v.params(), &file).map_err(|e| e.to_string())?),
        None => None,
    };
    warn_named_tables(general.as_ref(), path);
    // The table as written, cond(B) from B's singular values, rank B and
    // what it cannot produce.
    let cond = general.as_ref().map(|g| {
        let s = g.actuation().singular_values();
        s[0] / s[5]
    });
    let p = v.params();
    let hs = v.hydrostatic();
    let doc = json!({
        "file": file,
        "name": p.vehicle.name,
        "mass_kg": p.rigid_body.mass_kg,
        "m_rb": rows(v.m_rb()),
        "m_a": rows(v.m_a()),
        "m": rows(v.mass_matrix()),
        "damping_linear": p.damping.linear,
        "damping_quadratic": p.damping.quadratic,
        "weight_n": hs.weight_n,
        "buoyancy_n": hs.buoyancy_n,
        "r_g_m": [hs.cg_m.xyz[0], hs.cg_m.xyz[1], hs.cg_m.xyz[2]],
        "r_b_m": [hs.cb_m.xyz[0], hs.cb_m.xyz[1], hs.cb_m.xyz[2]],
        "thrusters": p.thrusters.as_ref().map(|t| serde_json::to_value(t).unwrap_or_default()),
        "thrust_config_condition_number": cond,
        "thruster_count": general.as_ref().map(Layout::len),
        "actuation_rank": general.as_ref().map(|g| g.actuation().rank()),
        "actuation": general.as_ref().map(|g| g.actuation().to_string()),
    });
    if as_json {
        say!(
            "{}",
            serde_json::to_string_pretty(&doc).expect("serialisable")
        );
    } else {
        say!("{} ({file})", p.vehicle.name);
        say!(
            "mass {:.4} kg, W = {:.3} N, B = {:.3} N",
            p.rigid_body.mass_kg,
            hs.weight_n,
            hs.buoyancy_n
        );
        say!("M = M_RB + M_A ={:.5}", v.mass_matrix());
        say!("linear damping    {:?}", p.damping.linear);
        say!("quadratic damping {:?}", p.damping.quadratic);
        if let (Some(g), Some(cond)) = (&general, cond) {
            say!("thrusters: {}, cond(B) = {cond:.3}", g.summary());
            for (i, t) in g.thrusters().iter().enumerate() {
                say!("  {} {} at {:?} m", i + 1, t.name(), t.position_m());
            }
            say!("actuation: {}", g.actuation());
        }
    }
    Ok(())
}

/// `text` as one shell word.
fn shell_word(text: &str) -> String {
    if !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+".contains(c))
    {
        text.to_owned()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

pub(super) fn cmd_vehicle_migrate(
    path: &Path,
    out: Option<&Path>,
    in_place: bool,
) -> Result<(), String> {
    let (text, name) = hmauv_model::read_text(path).map_err(|e| e.to_string())?;
    let migrated = hmauv_alloc::migrate_named_tables(&text, &name).map_err(|e| e.to_string())?;
    let target = match (out, in_place) {
        (Some(o), _) => {
            if std::fs::symlink_metadata(o).is_ok() {
                return Err(format!(
                    "{}: exists; vehicle migrate --out writes a new file (or use --in-place)",
                    o.display()
                ));
            }
            o
        }
        (None, true) => {
            let regular = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_file());
            if !regular {
                return Err(format!(
                    "{name}: not a regular file; vehicle migrate --in-place replaces only one"
                ));
            }
            path
        }
        (None, false) => {
            say!("{}", migrated.trim_end_matches('\n'));
            return Ok(());
        }
    };
    write_atomic(target, migrated.as_bytes()).map_err(|e| format!("{}: {e}", target.display()))?;
    eprintln!(
        "{name}: the three named thruster tables rewritten as [[thrusters.thruster]] -> {}",
        target.display()
    );
    Ok(())
}

pub(super) fn cmd_vehicle_spheroid(
    inputs: SpheroidInputs,
    schema: Option<&str>,
    out: &Path,
) -> Result<(), String> {
    let mut command = format!(
        "hmauv vehicle spheroid --length-m {:?} --diameter-m {:?} --density-kg-m3 {:?} --name {}",
        inputs.length_m,
        inputs.diameter_m,
        inputs.density_kg_m3,
        shell_word(&inputs.name)
    );
    if let Some(d) = &inputs.description {
        command.push_str(&format!(" --description {}", shell_word(d)));
    }
    // Each goes into a comment line of the file: a newline would end the
    // comment and break the TOML (reported as a parse error of a file that
    // was never written).
    for (flag, text) in [
        ("--name", Some(&inputs.name)),
        ("--description", inputs.description.as_ref()),
    ] {
        if text.is_some_and(|t| t.chars().any(char::is_control)) {
            return Err(format!(
                "vehicle spheroid: {flag}: must be one line of text (no newline or other control character)"
            ));
        }
    }
    if let Some(s) = schema {
        if s.is_empty() || s.contains(['\n', '\r']) {
            return Err("vehicle spheroid: --schema: must be one non-empty line".into());
        }
        command.push_str(&format!(" --schema {}", shell_word(s)));
    }
    command.push_str(" --out FILE");
    let design = crate::design_spheroid(inputs).map_err(|e| format!("vehicle spheroid: {e}"))?;
    let mut text = crate::spheroid_toml(&design, &command);
    if let Some(s) = schema {
        text.insert_str(0, &format!("#:schema {s}\n"));
    }
    // The file must load as any vehicle file does (mass and inertia bounds,
    // M positive-definite, the thruster layout) before it is written.
    let name = out.display().to_string();
    let params =
        hmauv_model::VehicleParams::from_toml_str(&text, &name).map_err(|e| e.to_string())?;
    Layout::from_vehicle(&params, &name).map_err(|e| e.to_string())?;
    let v = Vehicle::new(params, &name).map_err(|e| e.to_string())?;
    write_replacing(out, text.as_bytes(), SPHEROID_FILE).map_err(|e| format!("{name}: {e}"))?;
    say!(
        "{}: m = {:.4} kg, L = {} m, D = {} m -> {name}",
        v.params().vehicle.name,
        v.params().rigid_body.mass_kg,
        design.spec.length_m,
        design.spec.diameter_m
    );
    Ok(())
}

/// A vehicle file `hmauv vehicle spheroid` wrote (its header says so).
const SPHEROID_FILE: Ours = Ours::WrittenBy {
    by: "hmauv vehicle spheroid",
    test: |head| {
        head.contains("a prolate-spheroid vehicle, written by\n#   hmauv vehicle spheroid ")
    },
};

/// A gains file `hmauv tune` wrote (its `produced_by` says so).
const TUNED_GAINS_FILE: Ours = Ours::WrittenBy {
    by: "hmauv tune",
    test: |head| {
        head.lines()
            .any(|l| l.starts_with("produced_by = \"hmauv tune "))
    },
};

pub(super) fn cmd_tune(
    scenario: &Path,
    out: &Path,
    max_evals: usize,
    overrides: &crate::Overrides,
) -> Result<(), String> {
    let sc = Scenario::load_with(scenario, &hmauv_model::Files::disk(), overrides)
        .map_err(|e| e.to_string())?;
    // Refused before the tuning's runs, not after them.
    check_replaceable(out, TUNED_GAINS_FILE).map_err(|e| format!("{}: {e}", out.display()))?;
    let outcome = crate::tune(&sc, max_evals).map_err(|e| e.to_string())?;
    let mut command = format!(
        "hmauv tune {} --out {} --max-evals {max_evals}",
        scenario.display(),
        out.display()
    );
    if !overrides.is_empty() {
        command.push(' ');
        command.push_str(&overrides.command_text());
    }
    let file = crate::gains_file(&outcome, &command);
    let text = file.to_toml_string().map_err(|e| e.to_string())?;
    write_replacing(out, text.as_bytes(), TUNED_GAINS_FILE)
        .map_err(|e| format!("{}: {e}", out.display()))?;
    say!(
        "{}: J {:.4e} -> {:.4e} in {} optimiser runs (of --max-evals {max_evals}) and 1 at the starting gains -> {}",
        sc.spec.scenario.name,
        outcome.initial_cost,
        outcome.result.optim.value,
        outcome.result.optim.evaluations,
        out.display()
    );
    Ok(())
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard: expected i/n with 0 <= i < n, got `{s}`");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

pub(super) fn cmd_sweep(
    path: &Path,
    out: &Path,
    options: &crate::SweepOptions,
) -> Result<(), String> {
    signals::watch();
    let stop = || signals::received().is_some();
    let done = crate::run_to_dir_until(path, out, options, &stop).map_err(|e| {
        match (e, signals::received()) {
            (e @ crate::SweepError::Stopped { .. }, Some(sig)) => {
                format!("{e} (by {})", signals::name(sig))
            }
            (e, _) => e.to_string(),
        }
    })?;
    say!("{}", done.line);
    Ok(())
}

pub(super) fn cmd_sweep_merge(
    dirs: &[PathBuf],
    out: &Path,
    allow_partial: bool,
) -> Result<(), String> {
    let m = crate::merge_to_dir(dirs, out, allow_partial).map_err(|e| e.to_string())?;
    let rate = crate::pass_rate_text(&m.summary);
    if m.missing.is_empty() {
        say!(
            "{}: {} shards, {} runs merged, pass rate {rate} -> {}",
            m.summary.name,
            m.shards_merged,
            m.summary.runs,
            out.display()
        );
    } else {
        let absent: Vec<String> = m
            .missing
            .iter()
            .map(|s| {
                format!(
                    "{}/{} (runs {}..{})",
                    s.index, s.count, s.runs[0], s.runs[1]
                )
            })
            .collect();
        say!(
            "{}: PARTIAL: {} of {} shards, {} runs merged; missing {}; pass rate of the runs present {rate} -> {}",
            m.summary.name,
            m.shards_merged,
            m.shards_total,
            m.summary.runs,
            absent.join(", "),
            out.display()
        );
    }
    Ok(())
}

pub(super) fn cmd_sweep_args(args: SweepArgs) -> Result<(), String> {
    match (args.command, args.sweep, args.out) {
        (
            Some(SweepCommand::Merge {
                dirs,
                out,
                allow_partial,
            }),
            _,
            _,
        ) => cmd_sweep_merge(&dirs, &out, allow_partial),
        (None, Some(sweep), Some(out)) => {
            let options = crate::SweepOptions {
                shard: args.shard.as_deref().map(parse_shard).transpose()?,
                progress: !args.quiet,
                resume: args.resume,
                overrides: args.changes.overrides()?,
            };
            cmd_sweep(&sweep, &out, &options)
        }
        // clap requires FILE and --out without a subcommand.
        (None, _, _) => Err("sweep: needs FILE and --out DIR".into()),
    }
}

/// What `hmauv compare` is asked to show.
pub(super) struct CompareArgs {
    pub(super) labels: Vec<String>,
    pub(super) passes: Vec<String>,
    pub(super) columns: Vec<String>,
    pub(super) plot: bool,
}

pub(super) fn cmd_compare(
    dirs: &[PathBuf],
    out: Option<&Path>,
    args: &CompareArgs,
) -> Result<(), String> {
    use crate::{compare_csv, compare_markdown};
    let passes = if args.passes.is_empty() {
        vec![crate::PassColumn::CLAIM]
    } else {
        args.passes
            .iter()
            .map(|p| crate::PassColumn::parse(p))
            .collect::<Result<_, _>>()?
    };
    let settings = crate::CompareSettings {
        labels: args.labels.clone(),
        passes,
    };
    let runs = crate::read_runs(dirs).map_err(|e| e.to_string())?;
    let table = crate::comparison_table_with(&runs, &settings)?;
    let shown = match args.columns.as_slice() {
        [all] if all == "all" => table.clone(),
        [] => table.select(
            &crate::DEFAULT_COLUMNS
                .iter()
                .map(|c| (*c).to_owned())
                .collect::<Vec<_>>(),
        )?,
        chosen => table.select(chosen)?,
    };
    let md = compare_markdown(&shown);
    let mut figures = Vec::new();
    if args.plot {
        let logs = dirs
            .iter()
            .map(|d| crate::RunLog::read(d).map_err(|e| e.to_string()))
            .collect::<Result<Vec<_>, _>>()?;
        let named: Vec<(String, &[crate::LoggedSample])> = logs
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let label = settings
                    .labels
                    .get(k)
                    .cloned()
                    .unwrap_or_else(|| l.dir.display().to_string());
                (label, l.samples.as_slice())
            })
            .collect();
        let transient_s = logs.first().map_or(0.0, |l| l.transient_s);
        figures = crate::compare_figure(&named, transient_s)
            .map_err(|e| format!("compare --plot: {e}"))?;
    }
    if let Some(out) = out {
        ensure_folder(out).map_err(|e| e.to_string())?;
        let mut files = vec![
            ("compare.csv".to_owned(), compare_csv(&table)),
            ("compare.md".to_owned(), md.clone().into_bytes()),
        ];
        files.extend(figures.into_iter().map(|f| (f.name, f.bytes)));
        for (name, bytes) in files {
            let p = out.join(name);
            write_atomic(&p, &bytes).map_err(|e| format!("{}: {e}", p.display()))?;
        }
    }
    say!("{}", md.trim_end());
    Ok(())
}

/// The bundled `scenarios/` folder: that of the workspace holding the
/// current folder (a checkout's own files, even when this binary was built
/// in another), else that of the checkout the binary was built from, if it
/// is still there.
fn bundled_scenarios_dir() -> Result<PathBuf, String> {
    let is_workspace = |d: &Path| {
        std::fs::read_to_string(d.join("Cargo.toml"))
            .is_ok_and(|t| t.lines().any(|l| l.trim() == "[workspace]"))
            && d.join("scenarios").is_dir()
    };
    let here = std::env::current_dir().ok();
    if let Some(root) = here
        .as_deref()
        .and_then(|h| h.ancestors().find(|d| is_workspace(d)))
    {
        return Ok(root.join("scenarios"));
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    if built.is_dir() {
        return Ok(built);
    }
    Err(format!(
        "list: the bundled scenarios were in {} (the checkout hmauv was built from), which is \
         no longer there, and no workspace holds the current folder; give --dir DIR",
        built.display()
    ))
}

pub(super) fn cmd_list(dir: Option<PathBuf>) -> Result<(), String> {
    let dir = match dir {
        Some(d) => d,
        None => bundled_scenarios_dir()?,
    };
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map_err(|e| format!("{}: cannot list: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    entries.sort();
    for p in entries {
        match Scenario::load(&p) {
            Ok(sc) => say!(
                "{:<28} {}",
                p.file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default(),
                sc.spec.scenario.description
            ),
            Err(e) => say!("{:<28} (invalid: {e})", p.display()),
        }
    }
    Ok(())
}

pub(super) fn cmd_schema(
    kind: Option<&str>,
    out: Option<&Path>,
    markdown: bool,
) -> Result<(), String> {
    if markdown {
        say!("{}", reference_markdown().trim_end());
        return Ok(());
    }
    match (kind.and_then(InputKind::from_name), out) {
        (_, Some(dir)) => {
            for path in write_schemas(dir)? {
                say!("wrote {}", path.display());
            }
        }
        (Some(kind), None) => say!("{}", kind.schema_text().trim_end()),
        (None, None) => return Err("schema: needs KIND or --out DIR".into()),
    }
    Ok(())
}
