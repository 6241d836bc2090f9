//! When a run's faults strike and are reported: the integration steps of
//! each event ([`FaultClock`]), and what each did ([`FaultRecord`], in the
//! result and `summary.json`).
//!
//! A fault at `t_s` strikes at the first integration step that starts at
//! or after `t_s` (step ⌈t_s / h⌉, integer, as every time of a run), and a
//! report at `t_s + detection_delay_s` likewise; a report reconfigures the
//! autopilot from that step, so the next control period allocates without
//! the thruster ([`hmauv_alloc::ThrusterStage::report`]).

use hmauv_alloc::ThrusterStage;
use serde::Serialize;

use crate::config::ScheduledFault;
use crate::sim::autopilot::ControllerBox;
use crate::sim::record::RunError;

/// One event of the clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FaultEvent {
    /// Fault `i` strikes the plant.
    Strike(usize),
    /// The autopilot is told of fault `i`.
    Report(usize),
}

/// The events of a run in step order (module docs).
#[derive(Debug, Clone)]
pub(crate) struct FaultClock {
    /// (integration step, event), sorted by step; strikes before reports
    /// at the same step, then in the faults' order.
    events: Vec<(u64, FaultEvent)>,
    next: usize,
}

/// The first integration step at or after `t_s` with steps of `h_s`
/// (within 1e-9 of a step counts as on it, so that t_s = 40 with h = 1 ms
/// is step 40 000 despite rounding).
fn step_at(t_s: f64, h_s: f64) -> u64 {
    let x = t_s / h_s;
    let r = x.round();
    if (x - r).abs() <= 1e-9 * r.max(1.0) {
        r as u64
    } else {
        x.ceil() as u64
    }
}

impl FaultClock {
    /// The clock of `faults` with integration steps of `h_s`.
    pub(crate) fn new(faults: &[ScheduledFault], h_s: f64) -> Self {
        let mut events = Vec::with_capacity(2 * faults.len());
        for (i, f) in faults.iter().enumerate() {
            events.push((step_at(f.t_s, h_s), FaultEvent::Strike(i)));
            if let Some(r) = f.reported_s {
                events.push((step_at(r, h_s), FaultEvent::Report(i)));
            }
        }
        // Stable: equal keys keep the order above.
        events.sort_by_key(|&(k, e)| (k, matches!(e, FaultEvent::Report(_))));
        Self { events, next: 0 }
    }

    /// The step of the next event (`u64::MAX` when none is left).
    pub(crate) fn next_step(&self) -> u64 {
        self.events.get(self.next).map_or(u64::MAX, |e| e.0)
    }

    /// The next event due at step `k` or before, taken off the clock.
    pub(crate) fn due(&mut self, k: u64) -> Option<FaultEvent> {
        let &(step, event) = self.events.get(self.next)?;
        (step <= k).then(|| {
            self.next += 1;
            event
        })
    }
}

/// A run's faults in progress: the clock of their events and what each
/// did so far.
#[derive(Debug, Clone)]
pub(crate) struct FaultSchedule<'a> {
    faults: &'a [ScheduledFault],
    clock: FaultClock,
    records: Vec<FaultRecord>,
}

impl<'a> FaultSchedule<'a> {
    /// The schedule of `faults` with integration steps of `h_s`.
    pub(crate) fn new(faults: &'a [ScheduledFault], h_s: f64) -> Self {
        Self {
            faults,
            clock: FaultClock::new(faults, h_s),
            records: faults.iter().map(FaultRecord::pending).collect(),
        }
    }

    /// The step of the next event (`u64::MAX` when none is left).
    pub(crate) fn next_step(&self) -> u64 {
        self.clock.next_step()
    }

    /// What each fault did so far.
    pub(crate) fn records(&self) -> &[FaultRecord] {
        &self.records
    }

    /// What each fault did, for the run's result.
    pub(crate) fn into_records(self) -> Vec<FaultRecord> {
        self.records
    }

    /// The events due at integration step `k` (time `t_s`): a strike
    /// changes the plant's thrusters (`stage`), a report reconfigures the
    /// allocator, the controller's integral (the directions lost) and the
    /// NMPC's bounds. Returns the step of the next event.
    pub(crate) fn fire(
        &mut self,
        k: u64,
        t_s: f64,
        mut stage: Option<&mut ThrusterStage>,
        controller: &mut ControllerBox,
    ) -> Result<u64, RunError> {
        while let Some(event) = self.clock.due(k) {
            let Some(th) = stage.as_deref_mut() else {
                return Err(RunError::NoThrusters { t_s });
            };
            let (FaultEvent::Strike(i) | FaultEvent::Report(i)) = event;
            let fault = &self.faults[i];
            let fail = |why: String| RunError::Fault {
                t_s,
                thruster: fault.thruster.clone(),
                why,
            };
            match event {
                FaultEvent::Strike(_) => {
                    th.strike(&fault.fault).map_err(|e| fail(e.to_string()))?;
                    self.records[i].struck_s = Some(t_s);
                }
                FaultEvent::Report(_) => {
                    let layout = th
                        .report(fault.fault.thruster)
                        .map_err(|e| fail(e.to_string()))?;
                    let actuation = layout.working_actuation();
                    controller
                        .reconfigure(&layout, actuation.unreachable())
                        .map_err(|e| fail(e.to_string()))?;
                    let r = &mut self.records[i];
                    r.reported_s = Some(t_s);
                    r.rank_after_report = Some(actuation.rank());
                    r.lost_directions = actuation.unreachable().to_vec();
                }
            }
        }
        Ok(self.clock.next_step())
    }
}

/// What one fault did in a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultRecord {
    /// The thruster's name.
    pub thruster: String,
    /// The kind, as the file names it.
    pub kind: &'static str,
    /// When it struck, s (`None`: the run ended before).
    pub struck_s: Option<f64>,
    /// When the autopilot was told, s (`None`: never, or not yet at the
    /// end).
    pub reported_s: Option<f64>,
    /// rank B of what the autopilot's allocator kept after the report.
    pub rank_after_report: Option<usize>,
    /// The wrench directions (X Y Z K M N) it lost by then
    /// ([`hmauv_alloc::Actuation::unreachable`]).
    pub lost_directions: Vec<[f64; 6]>,
}

impl FaultRecord {
    /// A fault that has not struck yet.
    pub(crate) fn pending(f: &ScheduledFault) -> Self {
        Self {
            thruster: f.thruster.clone(),
            kind: f.kind.name(),
            struck_s: None,
            reported_s: None,
            rank_after_report: None,
            lost_directions: Vec::new(),
        }
    }
}
