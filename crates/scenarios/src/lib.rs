//! # hmauv-scenarios
//!
//! The paper's closed loop (Fig. 3) end to end, and what runs it. The
//! source is a folder per job:
//!
//! * `trajectory/`: η_d(t), η̇_d, η̈_d analytically ([`TrajectorySpec`]:
//!   the logarithmic spiral of paper Eq. 22, station keeping, a helix,
//!   steps, an acrobatic loop) and from data (waypoints and CSV tables
//!   joined by quintic Hermite segments; chains of any of them).
//! * `config.rs`, `config/`: the scenario file ([`Scenario`]) and its errors
//!   ([`ScenarioError`]).
//! * `sim/`: one run — the [`Plant`] as it is ([`Plant::perturbed`] is the
//!   one way to change it), the [`Autopilot`] designed on the nominal
//!   model, the [`Setup`] of both with the trajectory and settings, the
//!   [`ClosedLoop`] ([`ClosedLoop::step`]: one zero-order-hold control
//!   period with divergence checks), [`run`], and what a run records
//!   ([`RunResult`]) and measures ([`Metrics`]).
//! * `study/`: many runs — seeded Monte Carlo sweeps ([`Sweep`],
//!   [`run_to_dir`], sharding), what each run draws ([`draw`]), the merge
//!   of a sharded sweep ([`merge_to_dir`]), pass-rate and rank statistics
//!   ([`spearman`], [`RunTally`]), runs side by side
//!   ([`comparison_table`]).
//! * `output.rs`: `timeseries.csv` and `summary.json`, written atomically.
//! * `tune.rs`: Nelder–Mead PID tuning on a scenario's normalised ISE
//!   ([`tune`]).
//! * `vehicle/`: a complete vehicle file from hull geometry
//!   ([`design_spheroid`], [`spheroid_toml`]; `hmauv vehicle spheroid`).
//!
//! Every name has one path, at this crate's root.

mod cli;
mod config;
mod current;
mod figures;
mod output;
mod reference;
mod sim;
mod study;
mod trajectory;
mod tune;
mod vehicle;

pub use cli::main as cli_main;
pub use config::{
    ActuatorChoice, AllocatorChoice, AttitudeMode, ControllerSpec, CoriolisChoice,
    DerivativeChoice, FaultKindChoice, FaultSpec, GainsSpec, InitialCondition, MonitorSpec,
    NanPolicyChoice, NavigationMode, NavigationSpec, ObserverInput, OpenLoopSpec, Overrides,
    PidLawChoice, Scenario, ScenarioError, ScenarioFile, ScheduledFault, Setting, SimulationSpec,
    WrenchSegment,
};
pub use current::{CurrentProcess, CurrentSpec};
pub use figures::{
    CLAIM_BANDS, FigureFile, FigureSettings, compare_figure, figures_of, run_figures,
};
pub use output::{
    AtomicFile, CSV_HEADER, CsvRows, ESTIMATE_COLUMNS, FolderError, Ours, ResultFolder, Summary,
    check_replaceable, csv_header, csv_header_with, ensure_folder, timeseries_csv, write_atomic,
    write_replacing,
};
pub use reference::{InputKind, reference_markdown, write_schemas};
pub use sim::authority::{
    AuthorityWarning, ReferenceRun, SHORT_SEGMENT_PERIODS, axis_authority, reference_authority,
};
pub use sim::autopilot::{Autopilot, ControllerBox, PeriodInput};
pub use sim::build::make_allocator;
pub use sim::closed_loop::{ClosedLoop, EulerLoop, QuatLoop};
pub use sim::faults::FaultRecord;
pub use sim::metrics::{
    CROSS_TRACK_MIN_SPEED_M_S, DofMetrics, Metrics, MetricsAccumulator, Normaliser,
    SETTLE_ANGLE_RAD, SETTLE_POSITION_M, attitude_error_angle, max_over,
    rotational_nrmse_range_max, translational_rms_max_m,
};
pub use sim::monitor::{LossCause, LossOfControl, MonitorPeaks, tilt_error_angle};
pub use sim::navigation::{EstimateRow, NavigationSetup, NavigationStats};
pub use sim::outcome::RunOutcome;
pub use sim::plant::{PerturbError, Plant, PlantPerturbation, ThrusterScales, rigid_body_change};
pub use sim::record::{ContinuousAngles, LogRow, RunError, RunResult};
pub use sim::runner::{StreamError, run, run_streaming};
pub use sim::schedule::Schedule;
pub use sim::setup::{Setup, SetupError};
pub use sim::state_rep::{EulerRep, QuatRep, StateRep};
pub use sim::torpedo_metrics::{FinActivity, LegSettling, PathMetrics, TorpedoMetrics};
pub use study::compare::{
    CompareSettings, DEFAULT_COLUMNS, PassColumn, RunDigest, Table, compare_csv, compare_markdown,
    comparison_table, comparison_table_with, dof_triple, read_run, read_runs,
};
pub use study::draw::{Draw, FaultDraw, Parameter, Stability, Uncertainty, draw};
pub use study::merge::{MergeError, merge, merge_to_dir};
pub use study::run_log::{LoggedSample, RunLog};
pub use study::stats::{
    Z95, erfc, holm, mcnemar_exact, paired_median_difference, pearson, spearman, spearman_interval,
    spearman_p_value, wilson_interval,
};
pub use study::sweep::{
    BUILD, Combine, Criterion, CriterionMetric, CriterionShare, FAULT_STREAM_BASE, JournalError,
    Judge, MAX_CRITERIA, Outcomes, RowFault, RunTally, SWEEP_FORMAT_VERSION, ShardInfo,
    ShardSummary, Share, Sweep, SweepError, SweepFault, SweepFaultSpec, SweepOptions, SweepSummary,
    VERSION, check_record, inputs_sha256, pass_rate_text, rows_csv, run_draw, run_indices,
    run_indices_until, run_to_dir, run_to_dir_until, shard_range, summarize, summarize_tallies,
    summary_json, sweep_files_sha256, with_drawn_fault,
};
pub use trajectory::path::{
    CsvPath, MAX_TABLE_ROWS, MAX_TABLE_ROWS_VAR, Waypoints, max_table_rows, parse_path_csv,
};
pub use trajectory::{
    AcrobaticLoop, Chain, Entry, HeldOutside, Helix, LogSpiral, StationKeeping, Step, Trajectory,
    TrajectorySpec,
};
pub use tune::{gains_file, tune};
pub use vehicle::faults::{
    FailedPart, SingleFailure, SurfaceFailure, intact, single_failure_table, single_failures,
    surface_failure_table, surface_failures,
};
pub use vehicle::file::spheroid_toml;
pub use vehicle::spheroid::{SpheroidInputs, design_spheroid};
