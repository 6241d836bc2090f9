//! `[fault]` of a sweep file: one fault per run, its thruster and its time
//! drawn ([`SweepFaultSpec`]).
//!
//! ```toml
//! [fault]
//! kind = "lost"                       # as a scenario's [[faults]]: lost | stuck | degraded | servo_stuck | servo_slowed
//! thrusters = ["t1", "t2", "t3", "t4"] # drawn uniformly (default: every thruster)
//! t_s = [20.0, 60.0]                  # U(lo, hi), within the run
//! reported = true
//! detection_delay_s = 0.5
//! # thrust_n / efficiency / tilt_rad / rate_scale as the kind needs
//! ```
//!
//! Run i draws its fault from its own stream, [`FAULT_STREAM_BASE`] + i of
//! the sweep's seed, apart from the plant's (stream i): a sweep with a
//! `[fault]` flies the same plants as the same sweep without it, run by
//! run, and the CSV's `fault_thruster` (the layout index) and `fault_t_s`
//! columns say what each run drew. The fault comes on top of the base
//! scenario's own `[[faults]]`.

use hmauv_alloc::Layout;
use hmauv_model::{Field, InputError, Vehicle};
use hmauv_random::Stream;
use serde::{Deserialize, Serialize};

use crate::config::{
    AllocatorChoice, FaultKindChoice, FaultSpec, Scenario, ScenarioError, ScheduledFault,
};
use crate::study::draw::FaultDraw;

/// The streams of the runs' faults: run i draws from stream
/// `FAULT_STREAM_BASE + i` (2⁶¹ + "FLT", far from the plants' 0..runs and
/// the sensors' 2⁶² + …).
pub const FAULT_STREAM_BASE: u64 = (1 << 61) | 0x0046_4C54_0000;

/// `[fault]`: one fault per run of a sweep, its thruster drawn uniformly
/// from `thrusters` and its time from `t_s`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepFaultSpec {
    /// What goes wrong (as `[[faults]]`'s `kind`).
    pub kind: FaultKindChoice,
    /// The thrusters drawn from, uniformly, by name (absent or empty:
    /// every thruster of the vehicle).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub thrusters: Vec<String>,
    /// The range [lo, hi] of the fault's time, s, uniform, within
    /// [0, duration).
    pub t_s: [f64; 2],
    /// `stuck`: the thrust held, N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thrust_n: Option<f64>,
    /// `degraded`: the efficiency, [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub efficiency: Option<f64>,
    /// `servo_stuck`: the angle held, rad (absent: where it stands).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilt_rad: Option<f64>,
    /// `servo_slowed`: the rate's multiplier, (0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_scale: Option<f64>,
    /// Whether the autopilot is told.
    #[serde(default)]
    pub reported: bool,
    /// How long after the fault it is told, s.
    #[serde(default)]
    pub detection_delay_s: f64,
}

/// A sweep's `[fault]` checked against its base scenario's thrusters: the
/// fault of each candidate thruster, ready but for its time.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFault {
    /// One fault per candidate thruster (its `t_s` the range's start),
    /// in the order given.
    candidates: Vec<ScheduledFault>,
    t_s: [f64; 2],
}

impl SweepFaultSpec {
    /// The scenario fault of thruster `name` at `t_s`.
    fn at(&self, name: &str, t_s: f64) -> FaultSpec {
        FaultSpec {
            thruster: name.to_owned(),
            kind: self.kind,
            t_s,
            thrust_n: self.thrust_n,
            efficiency: self.efficiency,
            tilt_rad: self.tilt_rad,
            rate_scale: self.rate_scale,
            reported: self.reported,
            detection_delay_s: self.detection_delay_s,
        }
    }

    /// Checks the table against `layout` (the base scenario's plant) and a
    /// run of `duration_s`, naming `file` and `fault.KEY`: the time range
    /// finite, ordered and within the run, every thruster named one of the
    /// layout's and able to suffer the fault, the values as `[[faults]]`
    /// checks them.
    pub fn resolve(
        &self,
        file: &str,
        layout: Option<&Layout>,
        duration_s: f64,
    ) -> Result<SweepFault, InputError> {
        let field = |key: &str| Field::new(file, format!("fault.{key}"));
        let [lo, hi] = field("t_s").finite_range(self.t_s)?;
        field("t_s").require(lo >= 0.0 && hi < duration_s, || {
            format!("[{lo}, {hi}] is outside the run [0, {duration_s}) s")
        })?;
        let Some(layout) = layout else {
            return Err(
                field("kind").invalid("a fault needs thrusters (allocation.allocator is \"none\")")
            );
        };
        let names: Vec<String> = if self.thrusters.is_empty() {
            layout
                .thrusters()
                .iter()
                .map(|t| t.name().to_owned())
                .collect()
        } else {
            self.thrusters.clone()
        };
        let mut candidates = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            let spec = self.at(name, lo);
            spec.validate(file, "fault", duration_s)?;
            candidates.push(spec.schedule(file, "fault", &format!("thrusters[{k}]"), layout)?);
        }
        Ok(SweepFault {
            candidates,
            t_s: [lo, hi],
        })
    }
}

impl SweepFault {
    /// Run `run`'s fault: a candidate thruster drawn uniformly and a time
    /// U(lo, hi), from stream [`FAULT_STREAM_BASE`] + `run` of `seed`.
    pub fn draw(&self, seed: u64, run: usize) -> FaultDraw {
        let mut rng = Stream::new(seed, FAULT_STREAM_BASE.wrapping_add(run as u64));
        let n = self.candidates.len();
        let k = ((rng.next_f64() * n as f64) as usize).min(n - 1);
        let t_s = rng.uniform(self.t_s[0], self.t_s[1]);
        FaultDraw {
            thruster: self.candidates[k].fault.thruster,
            t_s,
        }
    }

    /// The scheduled fault of a draw (`None` when its thruster is not a
    /// candidate: a draw changed by hand).
    pub fn scheduled(&self, d: &FaultDraw) -> Option<ScheduledFault> {
        let c = self
            .candidates
            .iter()
            .find(|c| c.fault.thruster == d.thruster)?;
        let delay = c.reported_s.map(|r| r - c.t_s);
        Some(ScheduledFault {
            t_s: d.t_s,
            reported_s: delay.map(|dl| d.t_s + dl),
            ..c.clone()
        })
    }

    /// The time range drawn from, s.
    pub fn time_range_s(&self) -> [f64; 2] {
        self.t_s
    }

    /// The layout indices of the candidate thrusters.
    pub fn thrusters(&self) -> Vec<usize> {
        self.candidates.iter().map(|c| c.fault.thruster).collect()
    }
}

/// The base scenario's plant thrusters and the sweep's `[fault]` checked
/// against them (each `None` without one), naming `file` and the key.
pub(super) fn resolve(
    spec: Option<&SweepFaultSpec>,
    file: &str,
    scenario: &Scenario,
) -> Result<(Option<Layout>, Option<SweepFault>), ScenarioError> {
    let layout = plant_layout(scenario)?;
    let Some(f) = spec else {
        return Ok((layout, None));
    };
    let resolved = f.resolve(file, layout.as_ref(), scenario.spec.scenario.duration_s)?;
    let alloc = scenario.spec.allocation.allocator;
    Field::new(file, "fault.reported").require(
        !f.reported || matches!(alloc, AllocatorChoice::Exact | AllocatorChoice::Constrained),
        || {
            format!(
                "a reported fault reconfigures the allocator, and the scenario's \"{}\" cannot take a thruster out",
                alloc.name()
            )
        },
    )?;
    Ok((layout, Some(resolved)))
}

/// The thrusters of the scenario's plant (`None` without an allocator: the
/// wrench is applied as commanded), read as [`Setup::from_scenario`] reads
/// them.
fn plant_layout(sc: &Scenario) -> Result<Option<Layout>, ScenarioError> {
    if sc.spec.allocation.allocator == AllocatorChoice::None {
        return Ok(None);
    }
    let path = sc.vehicle_path();
    let vehicle = Vehicle::load_from(&sc.files, &path)?;
    Ok(Some(Layout::from_vehicle(
        vehicle.params(),
        &path.display().to_string(),
    )?))
}
