//! The `hmauv` command line: the argument types and their dispatch here,
//! one function per command in `commands.rs`. The binary only calls
//! [`main`].
//!
//! Errors are one line naming the file and the field, with a non-zero exit;
//! no output file is written unless the run succeeds (and then atomically).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use crate::SpheroidInputs;

/// Writes one line to stdout. A closed pipe (the reader has stopped, as
/// `hmauv list | head` does) ends the program quietly with success; any
/// other write error ends it with a one-line error.
fn say_line(line: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(line).and_then(|()| out.write_all(b"\n")) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("hmauv: stdout: {e}");
        std::process::exit(1);
    }
}

/// `println!` through [`say_line`].
macro_rules! say {
    ($($arg:tt)*) => {
        say_line(format_args!($($arg)*))
    };
}

mod commands;
mod drawing;
mod signals;
use commands::*;
use drawing::{cmd_animate, cmd_plot};

#[derive(Parser)]
#[command(
    name = "hmauv",
    version = concat!(env!("CARGO_PKG_VERSION"), " (build ", env!("HMAUV_BUILD"), ")"),
    about = "HM-AUV simulation: paper reproduction and beyond"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario; writes DIR/timeseries.csv and DIR/summary.json.
    Run {
        /// Scenario TOML file.
        scenario: PathBuf,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        changes: Changes,
    },
    /// Draw a run: DIR/trajectory, translation, rotation (the errors with
    /// the claims' bounds) and actuators (.png and .svg) and DIR/roll.gif
    /// (the body axes and thrust vectors animated over the whole run). The
    /// run is a scenario file (run first) or an `hmauv run` output folder
    /// (read back).
    Plot {
        /// Scenario TOML file, or an `hmauv run` output folder.
        scenario: PathBuf,
        /// Output folder (created if missing); default: the run folder
        /// itself (a scenario file needs --out).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Simulated time between the animation's frames, s (> 0; at most
        /// 1000 frames).
        #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
        frame_step_s: f64,
    },
    /// Animate a finished run: its body axes and thrust vectors over time,
    /// as a GIF (the drawing of `hmauv plot`'s roll.gif and the report's
    /// animations).
    Animate {
        /// An `hmauv run` output folder (summary.json, timeseries.csv; the
        /// vehicle file its summary names must be there).
        run_dir: PathBuf,
        /// The GIF file to write (replaces only a GIF file).
        #[arg(long)]
        out: PathBuf,
        /// Simulated time between frames, s (> 0; at most 1000 frames).
        #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
        frame_step_s: f64,
        /// Frame size, px (square; 64 to 2048).
        #[arg(long, default_value_t = 480, value_parser = clap::value_parser!(u32).range(64..=2048))]
        size_px: u32,
    },
    /// Vehicle files.
    Vehicle {
        #[command(subcommand)]
        command: VehicleCommand,
    },
    /// Tune a scenario's PID gains (Nelder–Mead on the normalised ISE) and
    /// write them as a gains file.
    Tune {
        /// Scenario TOML file (controller `pid` or `pid_feedforward`).
        scenario: PathBuf,
        /// Gains file to write.
        #[arg(long)]
        out: PathBuf,
        /// Closed-loop runs the optimiser may make (≥ 1; one more run scores
        /// the starting gains).
        #[arg(long, default_value_t = 400, value_parser = clap::value_parser!(u32).range(1..))]
        max_evals: u32,
        #[command(flatten)]
        changes: Changes,
    },
    /// Run a Monte Carlo sweep (`hmauv sweep FILE --out DIR [--shard i/n]`),
    /// or merge its shards (`hmauv sweep merge DIR... --out DIR`).
    Sweep(SweepArgs),
    /// Runs side by side: per-DOF RMS, max and NRMSE after the transient,
    /// the claim metrics, saturation counts and effort, printed as
    /// markdown; with --out DIR also written as DIR/compare.csv and
    /// DIR/compare.md.
    Compare {
        /// `hmauv run` output folders (summary.json, timeseries.csv).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Folder for compare.csv (every column), compare.md (the columns
        /// printed) and, with --plot, compare_errors.png and .svg (created
        /// if missing).
        #[arg(long)]
        out: Option<PathBuf>,
        /// A label per run folder, in order (repeat; default: the folders).
        #[arg(long = "label")]
        labels: Vec<String>,
        /// A pass column: METRIC<BOUND, e.g. translational_rms_max_m<0.005
        /// (repeat; default: the paper's claim 3,
        /// rotational_nrmse_range_max<0.05).
        #[arg(long = "pass", value_name = "METRIC<BOUND")]
        passes: Vec<String>,
        /// The columns printed, comma-separated, or `all` (default: run,
        /// controller, the claims' metrics, the largest position and
        /// attitude errors, the settling time and the actuator work; the
        /// pass columns always follow `run`).
        #[arg(long, value_delimiter = ',')]
        columns: Vec<String>,
        /// Overlay the runs' position and attitude errors over time in
        /// OUT/compare_errors.png and .svg (needs --out).
        #[arg(long, requires = "out")]
        plot: bool,
    },
    /// Print the JSON Schema of an input file (vehicle, scenario, sweep,
    /// gains), for editors and validators; with --out DIR, write all four
    /// as DIR/KIND.schema.json.
    Schema {
        /// The kind of file whose schema to print.
        #[arg(value_parser = ["vehicle", "scenario", "sweep", "gains"], required_unless_present_any = ["out", "markdown"])]
        kind: Option<String>,
        /// Folder for the four schemas (created if missing).
        #[arg(long, conflicts_with_all = ["kind", "markdown"])]
        out: Option<PathBuf>,
        /// Print the Markdown reference of every key of every input file
        /// (docs/reference.md) instead.
        #[arg(long, conflicts_with = "kind")]
        markdown: bool,
    },
    /// List the bundled scenarios.
    List {
        /// Folder to list (default: the workspace's `scenarios/`).
        #[arg(long)]
        dir: Option<PathBuf>,
    },
}

/// `hmauv sweep`: the sweep file is a positional argument, as it always was,
/// and `merge` is an optional subcommand beside it. A first argument spelled
/// `merge` is the subcommand; a sweep file of that name is given as `./merge`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// Sweep TOML file. Writes DIR/runs.csv and DIR/summary.json; with
    /// --shard i/n, runs-IIII-of-NNNN.csv (the header only in shard 0, so
    /// the shards' CSVs concatenate to the whole sweep's) and
    /// summary-IIII-of-NNNN.json (with the shard and its sweep's inputs hash).
    #[arg(required = true)]
    sweep: Option<PathBuf>,
    /// Output folder.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// This machine's part, `i/n` with 0 ≤ i < n.
    #[arg(long, allow_hyphen_values = true)]
    shard: Option<String>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Continue an interrupted sweep of the same inputs, shard and build
    /// into the same DIR: take back the runs it kept (DIR/runs.csv.partial,
    /// or the shard's) and make only the others; the files written are
    /// byte-identical to an uninterrupted sweep's. Without it, a sweep
    /// refuses a folder holding such partial results.
    #[arg(long)]
    resume: bool,
    #[command(flatten)]
    changes: Changes,
}

/// Changes to a scenario where it is run, recorded in `summary.json`.
#[derive(Args, Clone, Default)]
struct Changes {
    /// Fly this vehicle file in place of the scenario's `scenario.vehicle`
    /// (a path from the current folder; the gains and allocation stay the
    /// scenario's). For a sweep, the base scenario's.
    #[arg(long)]
    vehicle: Option<PathBuf>,
    /// Change one key of the scenario file before it is checked, as
    /// `table.key=value` with a TOML value (`simulation.dt_s=0.002`,
    /// `controller.kind=sliding_mode`, `trajectory.omega_rad_s=0.19635`;
    /// text needs no quotes); repeat for more. For a sweep, keys of its
    /// base scenario.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl Changes {
    fn overrides(&self) -> Result<crate::Overrides, String> {
        crate::Overrides::parse(self.vehicle.clone(), &self.set)
    }
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Check that the shards in DIR... are the parts of one sweep, each once,
    /// and write runs.csv and summary.json byte-identical to the unsharded
    /// sweep's.
    Merge {
        /// Folders holding shards (summary-IIII-of-NNNN.json and
        /// runs-IIII-of-NNNN.csv); a folder may hold several.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Merge the shards present when some are missing; summary.json then
        /// records the missing shards and runs.
        #[arg(long)]
        allow_partial: bool,
    },
}

#[derive(Subcommand)]
enum VehicleCommand {
    /// Print M_RB, M_A, M, damping, W, B, r_g, r_b and the thruster geometry.
    Show {
        /// Vehicle TOML file.
        vehicle: PathBuf,
        /// As JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write a complete vehicle file for a prolate-spheroid hull: rigid
    /// body, added mass (Lamb), damping (paper Eq. 11) and the default
    /// thruster layout scaled to the hull, each number with its formula.
    Spheroid {
        /// Hull length L, m.
        #[arg(long, allow_hyphen_values = true)]
        length_m: f64,
        /// Hull diameter D, m (< L).
        #[arg(long, allow_hyphen_values = true)]
        diameter_m: f64,
        /// Water density, kg/m³.
        #[arg(long, default_value_t = 1025.0, allow_hyphen_values = true)]
        density_kg_m3: f64,
        /// `[vehicle] name`.
        #[arg(long, default_value = "spheroid")]
        name: String,
        /// `[vehicle] description` (default: the hull's dimensions).
        #[arg(long)]
        description: Option<String>,
        /// Write `#:schema SCHEMA` as the file's first line, for editors
        /// that complete and check keys (a path relative to the file, or a
        /// URL, of `hmauv schema vehicle`'s output).
        #[arg(long)]
        schema: Option<String>,
        /// The vehicle file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// The single-failure analysis of the vehicle's thrusters: for each
    /// thruster lost (and each servo stuck at its zero angle), rank B, the
    /// wrench directions lost and the authority left along each body axis.
    Faults {
        /// Vehicle TOML file.
        vehicle: PathBuf,
        /// As JSON.
        #[arg(long)]
        json: bool,
    },
    /// Rewrite a vehicle file's three named thruster tables
    /// (`[thrusters.right]`, `.left`, `.tail`) as the `[[thrusters.thruster]]`
    /// list, every other line as it was; checked to give the same thrusters
    /// bit for bit. Prints the result unless `--out` or `--in-place`.
    Migrate {
        /// Vehicle TOML file.
        vehicle: PathBuf,
        /// Write the result here (a new file: an existing one is refused).
        #[arg(long, conflicts_with = "in_place")]
        out: Option<PathBuf>,
        /// Replace the vehicle file itself (atomically).
        #[arg(long)]
        in_place: bool,
    },
}

/// Parses the arguments and runs the command; an error is printed as one
/// line, `hmauv: …`.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scenario,
            out,
            changes,
        } => changes
            .overrides()
            .and_then(|o| cmd_run(&scenario, &out, &o)),
        Command::Plot {
            scenario,
            out,
            frame_step_s,
        } => cmd_plot(&scenario, out.as_deref(), frame_step_s),
        Command::Animate {
            run_dir,
            out,
            frame_step_s,
            size_px,
        } => cmd_animate(&run_dir, &out, frame_step_s, size_px),
        Command::Vehicle {
            command: VehicleCommand::Show { vehicle, json },
        } => cmd_vehicle_show(&vehicle, json),
        Command::Vehicle {
            command: VehicleCommand::Faults { vehicle, json },
        } => cmd_vehicle_faults(&vehicle, json),
        Command::Vehicle {
            command:
                VehicleCommand::Migrate {
                    vehicle,
                    out,
                    in_place,
                },
        } => cmd_vehicle_migrate(&vehicle, out.as_deref(), in_place),
        Command::Vehicle {
            command:
                VehicleCommand::Spheroid {
                    length_m,
                    diameter_m,
                    density_kg_m3,
                    name,
                    description,
                    schema,
                    out,
                },
        } => cmd_vehicle_spheroid(
            SpheroidInputs {
                length_m,
                diameter_m,
                density_kg_m3,
                name,
                description,
            },
            schema.as_deref(),
            &out,
        ),
        Command::Tune {
            scenario,
            out,
            max_evals,
            changes,
        } => changes
            .overrides()
            .and_then(|o| cmd_tune(&scenario, &out, max_evals as usize, &o)),
        Command::Sweep(args) => cmd_sweep_args(args),
        Command::Compare {
            dirs,
            out,
            labels,
            passes,
            columns,
            plot,
        } => cmd_compare(
            &dirs,
            out.as_deref(),
            &CompareArgs {
                labels,
                passes,
                columns,
                plot,
            },
        ),
        Command::List { dir } => cmd_list(dir),
        Command::Schema {
            kind,
            out,
            markdown,
        } => cmd_schema(kind.as_deref(), out.as_deref(), markdown),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(msg) => {
            eprintln!("hmauv: {msg}");
            // Stopped by a signal: the status a shell gives a process the
            // signal ended (128 + its number).
            signals::received().map_or(ExitCode::FAILURE, |s| {
                ExitCode::from(signals::exit_status(s))
            })
        }
    }
}
