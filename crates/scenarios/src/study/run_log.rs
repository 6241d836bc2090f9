//! A run's output folder read back for drawing (`hmauv plot RUN_DIR`,
//! `hmauv animate`, `compare --plot`): `summary.json` for the scenario's
//! name, vehicle file and metrics window, `timeseries.csv` for the samples
//! ([`LoggedSample`]: what the figures read of a row).
//!
//! The time series is read whole, within the input cap
//! ([`hmauv_model::max_input_bytes`]); every value must be a number, and
//! the rows must be the summary's control steps (the two files of one
//! run).

use std::path::{Path, PathBuf};

use hmauv_alloc::{ActuatorState, Layout};
use hmauv_model::{NedPose, PerThruster, Vehicle};
use nalgebra::Vector6;
use serde::Deserialize;

use crate::study::compare::CompareError;

/// One row of a run's `timeseries.csv`, as the figures read it.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedSample {
    /// t, s.
    pub t_s: f64,
    /// η (angles continuous, as logged).
    pub eta: NedPose,
    /// η_d.
    pub eta_d: NedPose,
    /// Thrust, N, and tilt, rad, per thruster.
    pub actuators: ActuatorState,
}

impl hmauv_plot::Sample for LoggedSample {
    fn t_s(&self) -> f64 {
        self.t_s
    }
    fn eta(&self) -> &NedPose {
        &self.eta
    }
    fn eta_d(&self) -> &NedPose {
        &self.eta_d
    }
    fn actuators(&self) -> &ActuatorState {
        &self.actuators
    }
}

/// A run folder read back.
#[derive(Debug, Clone)]
pub struct RunLog {
    /// The folder.
    pub dir: PathBuf,
    /// The scenario's name.
    pub name: String,
    /// The plant's vehicle file, as the summary records it.
    pub vehicle_file: PathBuf,
    /// The start of the metrics window, s.
    pub transient_s: f64,
    /// The control period, s.
    pub control_period_s: f64,
    /// The rows, in time order.
    pub samples: Vec<LoggedSample>,
}

#[derive(Deserialize)]
struct Head {
    scenario: String,
    vehicle_file: PathBuf,
    control_period_s: f64,
    control_steps: u64,
    metrics: Window,
}

#[derive(Deserialize)]
struct Window {
    transient_s: f64,
}

impl RunLog {
    /// Reads `dir/summary.json` and `dir/timeseries.csv`.
    pub fn read(dir: &Path) -> Result<Self, CompareError> {
        let summary_path = dir.join("summary.json");
        let (text, _) = hmauv_model::read_text(&summary_path)?;
        let head: Head = serde_json::from_str(&text).map_err(|source| CompareError::Json {
            file: summary_path.clone(),
            source,
        })?;
        let csv_path = dir.join("timeseries.csv");
        let samples = read_samples(&csv_path)?;
        if samples.len() as u64 != head.control_steps {
            return Err(CompareError::Table {
                file: csv_path,
                message: format!(
                    "holds {} rows, but summary.json has control_steps = {}: the two files are \
                     not of one run",
                    samples.len(),
                    head.control_steps
                ),
            });
        }
        Ok(Self {
            dir: dir.to_owned(),
            name: head.scenario,
            vehicle_file: head.vehicle_file,
            transient_s: head.metrics.transient_s,
            control_period_s: head.control_period_s,
            samples,
        })
    }

    /// The plant's thruster layout, from the vehicle file the summary
    /// names (`None` for a run without thrusters: its log's thrusts are
    /// zero columns). The file must still be there and give the log's
    /// number of thrusters.
    pub fn layout(&self) -> Result<Option<Layout>, CompareError> {
        let vehicle = Vehicle::load(&self.vehicle_file).map_err(|e| CompareError::Table {
            file: self.dir.join("summary.json"),
            message: format!("vehicle_file: {e}"),
        })?;
        if vehicle.params().thrusters.is_none() {
            return Ok(None);
        }
        let file = self.vehicle_file.display().to_string();
        let layout =
            Layout::from_vehicle(vehicle.params(), &file).map_err(|e| CompareError::Table {
                file: self.dir.join("summary.json"),
                message: format!("vehicle_file: {e}"),
            })?;
        let logged = self
            .samples
            .first()
            .map_or(0, |s| s.actuators.thrust_n.len());
        if logged != layout.len() {
            return Err(CompareError::Table {
                file: self.dir.join("timeseries.csv"),
                message: format!(
                    "logs {logged} thrusters, but {file} (the summary's vehicle_file) has {}",
                    layout.len()
                ),
            });
        }
        Ok(Some(layout))
    }
}

/// The samples of a time series.
fn read_samples(path: &Path) -> Result<Vec<LoggedSample>, CompareError> {
    let (text, _) = hmauv_model::read_text(path)?;
    let table = |message: String| CompareError::Table {
        file: path.to_owned(),
        message,
    };
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let header = rd
        .headers()
        .map_err(|source| CompareError::Csv {
            file: path.to_owned(),
            source,
        })?
        .clone();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| table(format!("missing column {name:?}")))
    };
    let pose = ["x", "y", "z", "phi", "theta", "psi"];
    let eta: Vec<usize> = pose.iter().map(|n| col(n)).collect::<Result<_, _>>()?;
    let eta_d: Vec<usize> = pose
        .iter()
        .map(|n| col(&format!("{n}_d")))
        .collect::<Result<_, _>>()?;
    let t = col("t")?;
    let thrust: Vec<usize> = (1..)
        .map_while(|i| header.iter().position(|h| h == format!("thrust_{i}")))
        .collect();
    let tilt: Vec<usize> = (1..=thrust.len())
        .map(|i| col(&format!("tilt_{i}")))
        .collect::<Result<_, _>>()?;
    if thrust.len() > hmauv_model::MAX_THRUSTERS {
        return Err(table(format!(
            "{} thrust columns, more than the {} thrusters a vehicle may have",
            thrust.len(),
            hmauv_model::MAX_THRUSTERS
        )));
    }
    let mut out = Vec::new();
    for (k, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|source| CompareError::Csv {
            file: path.to_owned(),
            source,
        })?;
        let line = k + 2;
        let value = |j: usize| -> Result<f64, CompareError> {
            rec.get(j)
                .and_then(|v| v.parse::<f64>().ok())
                .ok_or_else(|| {
                    table(format!(
                        "line {line}, column {:?}: not a number",
                        &header[j]
                    ))
                })
        };
        let six = |cols: &[usize]| -> Result<NedPose, CompareError> {
            let mut v = [0.0; 6];
            for (slot, &j) in v.iter_mut().zip(cols) {
                *slot = value(j)?;
            }
            Ok(NedPose(Vector6::from_column_slice(&v)))
        };
        let per = |cols: &[usize]| -> Result<PerThruster<f64>, CompareError> {
            let values = cols
                .iter()
                .map(|&j| value(j))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(PerThruster::from_slice(&values).expect("at most MAX_THRUSTERS, checked"))
        };
        out.push(LoggedSample {
            t_s: value(t)?,
            eta: six(&eta)?,
            eta_d: six(&eta_d)?,
            actuators: ActuatorState {
                thrust_n: per(&thrust)?,
                tilt_rad: per(&tilt)?,
            },
        });
    }
    Ok(out)
}
