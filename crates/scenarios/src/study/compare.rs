//! `hmauv compare DIR...`: runs side by side. Each DIR is an `hmauv run`
//! output (`summary.json`, `timeseries.csv`); [`read_run`] gathers what the
//! comparison shows into a [`RunDigest`] — the summary's metrics as they
//! are, and two effort figures computed from the time series — and
//! [`comparison_table`] lays the digests out as named columns, which
//! `output::compare_csv` and `output::compare_markdown` format.
//!
//! Effort, at the control instants t_k of the log (rectangle rule with the
//! control period T_c, as the metrics' ISE; with dynamic actuators the
//! wrench moves within a period, so both are the control-rate estimate):
//!
//! * actuator work W = Σ_k τ_applied(t_k) · ν(t_k) T_c, J — the work the
//!   thrusters' wrench does on the body (power τᵀν, Fossen 2021 §8.1:
//!   force · linear velocity plus moment · angular velocity);
//! * thrust impulse I = Σ_k Σ_i |f_i(t_k)| T_c, N·s — the thrusters'
//!   effort whatever its direction.

use std::path::{Path, PathBuf};

use hmauv_model::Dof;
use serde::Deserialize;

use crate::sim::metrics::DofMetrics;
use crate::study::sweep::CriterionMetric;

/// Why a run folder could not be read.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A file could not be read, or is larger than the input cap.
    #[error(transparent)]
    Input(#[from] hmauv_model::InputError),
    /// A file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// `summary.json` is not a run summary.
    #[error("{file}: not an `hmauv run` summary: {source}")]
    Json {
        /// The file.
        file: PathBuf,
        /// Why.
        source: serde_json::Error,
    },
    /// `timeseries.csv` could not be parsed.
    #[error("{file}: {source}")]
    Csv {
        /// The file.
        file: PathBuf,
        /// Why.
        source: csv::Error,
    },
    /// A column or value of `timeseries.csv` is missing or not a number.
    #[error("{file}: {message}")]
    Table {
        /// The file.
        file: PathBuf,
        /// Which column or line.
        message: String,
    },
    /// Fewer than one folder.
    #[error("compare: give at least one run folder")]
    NoRuns,
}

/// The fields of `summary.json` the comparison reads.
#[derive(Debug, Clone, Deserialize)]
struct SummaryFields {
    scenario: String,
    controller: String,
    allocator: String,
    attitude: String,
    control_period_s: f64,
    metrics: MetricsFields,
    // NaN is written as null.
    rotational_nrmse_range_max: Option<f64>,
    translational_rms_max_m: Option<f64>,
    alloc_nan_periods: u64,
    alloc_limited_periods: u64,
    // Absent from summaries written before it was counted.
    #[serde(default)]
    actuator_limited_periods: Option<u64>,
    // One row of the time series per control period.
    control_steps: u64,
}

#[derive(Debug, Clone, Deserialize)]
struct MetricsFields {
    after_transient: [DofFields; 6],
    transient_s: f64,
}

#[derive(Debug, Clone, Deserialize)]
struct DofFields {
    rms: Option<f64>,
    max_abs: Option<f64>,
    nrmse_range: Option<f64>,
}

/// One run as the comparison shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunDigest {
    /// The folder.
    pub dir: String,
    /// Scenario name.
    pub scenario: String,
    /// Controller, allocator, attitude state.
    pub controller: String,
    /// Allocator.
    pub allocator: String,
    /// Attitude state.
    pub attitude: String,
    /// Start of the after-transient window, s.
    pub transient_s: f64,
    /// After-transient RMS, max |e| and NRMSE (range) per DOF (NaN where
    /// the summary has null).
    pub after_transient: [[f64; 3]; 6],
    /// The claim metrics of the summary.
    pub rotational_nrmse_range_max: f64,
    /// m.
    pub translational_rms_max_m: f64,
    /// Control periods in which a thruster limit bound the allocation.
    pub alloc_limited_periods: u64,
    /// Control periods in which the actuators clipped (a thrust command, a
    /// servo at its rate limit, a tilt at a range end); `None` for a
    /// summary that does not record it.
    pub actuator_limited_periods: Option<u64>,
    /// Control periods in which as-published allocation gave NaN.
    pub alloc_nan_periods: u64,
    /// Actuator work W, J (module docs).
    pub actuator_work_j: f64,
    /// Thrust impulse I, N·s (module docs).
    pub thrust_impulse_n_s: f64,
    /// The run's `summary.json`, for the metrics a pass column or a chosen
    /// column reads ([`CriterionMetric::summary_pointer`]).
    pub summary: serde_json::Value,
}

/// A summary's text, read under the input cap
/// ([`hmauv_model::max_input_bytes`]: a fifo or an endless file is refused
/// there). The time series is streamed instead, row by row.
fn read(path: &Path) -> Result<String, CompareError> {
    Ok(hmauv_model::read_text(path)?.0)
}

/// Reads one run folder.
pub fn read_run(dir: &Path) -> Result<RunDigest, CompareError> {
    let summary_path = dir.join("summary.json");
    let text = read(&summary_path)?;
    let json = |source| CompareError::Json {
        file: summary_path.clone(),
        source,
    };
    let s: SummaryFields = serde_json::from_str(&text).map_err(json)?;
    let summary: serde_json::Value = serde_json::from_str(&text).map_err(json)?;
    let csv_path = dir.join("timeseries.csv");
    let (actuator_work_j, thrust_impulse_n_s, rows) = effort(&csv_path, s.control_period_s)?;
    // The pair must be of one run: a time series of another run (or only
    // a header) would give another run's effort, or none, silently.
    if rows != s.control_steps {
        return Err(CompareError::Table {
            file: csv_path,
            message: format!(
                "holds {rows} rows, but summary.json has control_steps = {} (one row per \
                 control period): the two files are not of one run",
                s.control_steps
            ),
        });
    }
    let nan = |x: Option<f64>| x.unwrap_or(f64::NAN);
    Ok(RunDigest {
        dir: dir.display().to_string(),
        scenario: s.scenario,
        controller: s.controller,
        allocator: s.allocator,
        attitude: s.attitude,
        transient_s: s.metrics.transient_s,
        after_transient: s
            .metrics
            .after_transient
            .map(|m| [nan(m.rms), nan(m.max_abs), nan(m.nrmse_range)]),
        rotational_nrmse_range_max: nan(s.rotational_nrmse_range_max),
        translational_rms_max_m: nan(s.translational_rms_max_m),
        alloc_limited_periods: s.alloc_limited_periods,
        actuator_limited_periods: s.actuator_limited_periods,
        alloc_nan_periods: s.alloc_nan_periods,
        actuator_work_j,
        thrust_impulse_n_s,
        summary,
    })
}

/// W and I of the module docs from a time series, read row by row (memory
/// does not grow with the run), and the rows read.
fn effort(path: &Path, period_s: f64) -> Result<(f64, f64, u64), CompareError> {
    let file = std::fs::File::open(path).map_err(|source| CompareError::Io {
        file: path.to_owned(),
        source,
    })?;
    let csv_err = |source| CompareError::Csv {
        file: path.to_owned(),
        source,
    };
    let mut rd = csv::Reader::from_reader(std::io::BufReader::new(file));
    let header = rd.headers().map_err(csv_err)?.clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| CompareError::Table {
                file: path.to_owned(),
                message: format!("missing column {name:?}"),
            })
    };
    let tau = ["tau_x", "tau_y", "tau_z", "tau_k", "tau_m", "tau_n"].map(col);
    let nu = ["u", "v", "w", "p", "q", "r"].map(col);
    let tau = tau.into_iter().collect::<Result<Vec<_>, _>>()?;
    let nu = nu.into_iter().collect::<Result<Vec<_>, _>>()?;
    // Every thruster the log has (thrust_1..m: three for the HM-AUV, eight
    // for the BlueROV2 Heavy), in column order.
    let thrust: Vec<usize> = (1..)
        .map_while(|i| header.iter().position(|h| h == format!("thrust_{i}")))
        .collect();
    if thrust.is_empty() {
        col("thrust_1")?;
    }
    let (mut power_sum, mut thrust_sum) = (0.0, 0.0);
    let mut rec = csv::StringRecord::new();
    let mut line = 1;
    while rd.read_record(&mut rec).map_err(csv_err)? {
        line += 1;
        let value = |j: usize| -> Result<f64, CompareError> {
            rec.get(j)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| CompareError::Table {
                    file: path.to_owned(),
                    message: format!("line {line}, column {:?}: not a number", &header[j]),
                })
        };
        for (&a, &b) in tau.iter().zip(&nu) {
            power_sum += value(a)? * value(b)?;
        }
        for &j in &thrust {
            thrust_sum += value(j)?.abs();
        }
    }
    Ok((power_sum * period_s, thrust_sum * period_s, line - 1))
}

/// A comparison table: column names and one row of cells per run (text or
/// a number, formatted by the writers).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// One row per run.
    pub rows: Vec<Vec<Cell>>,
}

/// One cell of a [`Table`].
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// Text.
    Text(String),
    /// A number (NaN where the run has none).
    Number(f64),
    /// A count.
    Count(u64),
}

/// A pass column of a comparison: the run's `metric` below `below`
/// (`hmauv compare --pass METRIC<BOUND`); a run that lost control passes
/// none, and a NaN metric is "not measured".
#[derive(Debug, Clone, PartialEq)]
pub struct PassColumn {
    /// The metric.
    pub metric: CriterionMetric,
    /// The bound, in the metric's unit.
    pub below: f64,
}

impl PassColumn {
    /// The paper's claim 3: rotational NRMSE(range) below 5 %.
    pub const CLAIM: PassColumn = PassColumn {
        metric: CriterionMetric::RotationalNrmseRangeMax,
        below: 0.05,
    };

    /// Parses `METRIC<BOUND`, e.g. `translational_rms_max_m<0.005`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = |why: String| format!("--pass {text}: {why}");
        let (metric, bound) = text.split_once('<').ok_or_else(|| {
            bad("expected METRIC<BOUND, e.g. translational_rms_max_m<0.005".into())
        })?;
        let metric: CriterionMetric = serde_json::from_value(serde_json::Value::String(
            metric.trim().to_owned(),
        ))
        .map_err(|_| {
            bad(format!(
                "unknown metric `{}`; one of {}",
                metric.trim(),
                CriterionMetric::ALL.map(CriterionMetric::name).join(", ")
            ))
        })?;
        let below: f64 = bound
            .trim()
            .parse()
            .ok()
            .filter(|b: &f64| b.is_finite())
            .ok_or_else(|| {
                bad(format!(
                    "the bound `{}` is not a finite number",
                    bound.trim()
                ))
            })?;
        Ok(Self { metric, below })
    }

    /// The column's name: `pass: METRIC < BOUND`.
    pub fn name(&self) -> String {
        format!("pass: {} < {}", self.metric.name(), self.below)
    }

    /// The verdict for one run: `yes`, `no`, `lost control` or `not
    /// measured` (NaN).
    pub fn verdict(&self, run: &RunDigest) -> &'static str {
        if run.summary["loss_of_control"].is_object() {
            return "lost control";
        }
        let v = metric_value(run, self.metric);
        if v.is_nan() {
            "not measured"
        } else if v < self.below {
            "yes"
        } else {
            "no"
        }
    }
}

/// A metric of a run's summary (NaN where it is null or absent).
fn metric_value(run: &RunDigest, metric: CriterionMetric) -> f64 {
    run.summary
        .pointer(metric.summary_pointer())
        .and_then(serde_json::Value::as_f64)
        .unwrap_or(f64::NAN)
}

/// What a comparison shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CompareSettings {
    /// A label per run, in order, for the `run` column (empty: the
    /// folders).
    pub labels: Vec<String>,
    /// The pass columns, after `run` (empty: none).
    pub passes: Vec<PassColumn>,
}

/// The columns `hmauv compare` prints unless told otherwise: who ran, the
/// claims' metrics, the other metrics a criterion may bound, effort.
pub const DEFAULT_COLUMNS: &[&str] = &[
    "run",
    "controller",
    "rotational_nrmse_range_max",
    "translational_rms_max_m",
    "position_error_max_m",
    "attitude_angle_max_rad",
    "settling_time_s",
    "actuator_work_j",
];

impl Table {
    /// The table with only `names` (and every pass column, after `run`),
    /// in that order; an unknown name is refused listing the known ones.
    pub fn select(&self, names: &[String]) -> Result<Table, String> {
        let mut keep: Vec<usize> = Vec::new();
        for name in names {
            let i = self.columns.iter().position(|c| c == name).ok_or_else(|| {
                format!(
                    "--columns: no column `{name}`; the columns are {}",
                    self.columns
                        .iter()
                        .filter(|c| !c.starts_with("pass: "))
                        .cloned()
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })?;
            keep.push(i);
            if name == "run" {
                keep.extend(
                    (0..self.columns.len()).filter(|&j| self.columns[j].starts_with("pass: ")),
                );
            }
        }
        Ok(Table {
            columns: keep.iter().map(|&i| self.columns[i].clone()).collect(),
            rows: self
                .rows
                .iter()
                .map(|r| keep.iter().map(|&i| r[i].clone()).collect())
                .collect(),
        })
    }
}

/// The comparison of the runs, in the order given: identity, the claim
/// metrics, saturation counts, effort, then per DOF (after the transient)
/// RMS, max |e| and NRMSE by range.
pub fn comparison_table(runs: &[RunDigest]) -> Table {
    comparison_table_with(runs, &CompareSettings::default())
        .expect("no labels to count, no pass column")
}

/// [`comparison_table`] with `settings`: each run's label in the `run`
/// column (the folder beside it, as `dir`), a pass column per
/// [`PassColumn`] after it, and the further metrics a criterion may bound
/// after the claims'. The labels must be one per run.
pub fn comparison_table_with(
    runs: &[RunDigest],
    settings: &CompareSettings,
) -> Result<Table, String> {
    if !settings.labels.is_empty() && settings.labels.len() != runs.len() {
        return Err(format!(
            "--label: {} labels for {} runs (give one per run folder, in order)",
            settings.labels.len(),
            runs.len()
        ));
    }
    for (k, label) in settings.labels.iter().enumerate() {
        if label.is_empty() || label.chars().any(char::is_control) {
            return Err(format!(
                "--label {label:?}: a label is one line of text (not empty, no newline or other control character)"
            ));
        }
        if settings.labels[..k].contains(label) {
            return Err(format!(
                "--label {label:?}: given twice (each run needs its own label)"
            ));
        }
    }
    let mut table = base_table(runs);
    // Every metric a criterion may bound but the claims' two, which the
    // base table has.
    let extra = &CriterionMetric::ALL[2..];
    // After the claims' two metrics (run, scenario, controller, allocator,
    // attitude, rotational, translational).
    let at = 7;
    for (k, m) in extra.iter().enumerate() {
        table.columns.insert(at + k, m.name());
        for (row, run) in table.rows.iter_mut().zip(runs) {
            row.insert(at + k, Cell::Number(metric_value(run, *m)));
        }
    }
    for (k, p) in settings.passes.iter().enumerate() {
        table.columns.insert(1 + k, p.name());
        for (row, run) in table.rows.iter_mut().zip(runs) {
            row.insert(1 + k, Cell::Text(p.verdict(run).to_owned()));
        }
    }
    if !settings.labels.is_empty() {
        table
            .columns
            .insert(1 + settings.passes.len(), "dir".into());
        for (row, label) in table.rows.iter_mut().zip(&settings.labels) {
            let dir = std::mem::replace(&mut row[0], Cell::Text(label.clone()));
            row.insert(1 + settings.passes.len(), dir);
        }
    }
    Ok(table)
}

/// The columns every comparison has.
fn base_table(runs: &[RunDigest]) -> Table {
    let mut columns: Vec<String> = [
        "run",
        "scenario",
        "controller",
        "allocator",
        "attitude",
        "rotational_nrmse_range_max",
        "translational_rms_max_m",
        "alloc_limited_periods",
        "actuator_limited_periods",
        "alloc_nan_periods",
        "actuator_work_j",
        "thrust_impulse_n_s",
    ]
    .map(str::to_owned)
    .into();
    for d in Dof::ALL {
        for m in ["rms", "max", "nrmse"] {
            columns.push(format!("{}_{m}", d.name()));
        }
    }
    let rows = runs
        .iter()
        .map(|r| {
            let mut row = vec![
                Cell::Text(r.dir.clone()),
                Cell::Text(r.scenario.clone()),
                Cell::Text(r.controller.clone()),
                Cell::Text(r.allocator.clone()),
                Cell::Text(r.attitude.clone()),
                Cell::Number(r.rotational_nrmse_range_max),
                Cell::Number(r.translational_rms_max_m),
                Cell::Count(r.alloc_limited_periods),
                r.actuator_limited_periods
                    .map_or_else(|| Cell::Text("not recorded".into()), Cell::Count),
                Cell::Count(r.alloc_nan_periods),
                Cell::Number(r.actuator_work_j),
                Cell::Number(r.thrust_impulse_n_s),
            ];
            row.extend(r.after_transient.iter().flatten().map(|&x| Cell::Number(x)));
            row
        })
        .collect();
    Table { columns, rows }
}

/// Reads every folder, in order.
pub fn read_runs(dirs: &[PathBuf]) -> Result<Vec<RunDigest>, CompareError> {
    if dirs.is_empty() {
        return Err(CompareError::NoRuns);
    }
    dirs.iter().map(|d| read_run(d)).collect()
}

/// The metric values a digest holds, for a check against its summary.
impl RunDigest {
    /// One DOF's after-transient (RMS, max |e|, NRMSE by range).
    pub fn dof(&self, d: Dof) -> [f64; 3] {
        self.after_transient[d.index()]
    }
}

/// The same triple from a run's metrics (for tests and library callers).
pub fn dof_triple(m: &DofMetrics) -> [f64; 3] {
    [m.rms, m.max_abs, m.nrmse_range]
}

/// A comparison table ([`comparison_table`]) as CSV: numbers in their
/// shortest round-trip form (NaN as `NaN`), text quoted where needed.
pub fn compare_csv(t: &Table) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut buf = ryu::Buffer::new();
    w.write_record(&t.columns).expect("writing to memory");
    for row in &t.rows {
        let cells: Vec<String> = row
            .iter()
            .map(|c| match c {
                Cell::Text(s) => s.clone(),
                Cell::Number(x) => buf.format(*x).to_owned(),
                Cell::Count(n) => n.to_string(),
            })
            .collect();
        w.write_record(&cells).expect("writing to memory");
    }
    w.into_inner().expect("writing to memory")
}

/// A comparison table as markdown, one row per run (numbers to four
/// significant figures, NaN as `—`; `|` in text escaped).
pub fn compare_markdown(t: &Table) -> String {
    let cell = |c: &Cell| match c {
        Cell::Text(s) => s.replace('|', "\\|"),
        Cell::Number(x) if x.is_nan() => "—".to_owned(),
        Cell::Number(x) if *x == 0.0 || (1e-3..1e5).contains(&x.abs()) => {
            let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
            format!("{x:.digits$}")
        }
        Cell::Number(x) => format!("{x:.3e}"),
        Cell::Count(n) => n.to_string(),
    };
    let mut out = format!("| {} |\n", t.columns.join(" | "));
    out.push_str(&format!("|{}\n", "---|".repeat(t.columns.len())));
    for row in &t.rows {
        let cells: Vec<String> = row.iter().map(cell).collect();
        out.push_str(&format!("| {} |\n", cells.join(" | ")));
    }
    out
}
