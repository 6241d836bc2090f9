//! When a run's faults strike and are reported: the integration steps of
//! each event ([`FaultClock`]), and what each did ([`FaultRecord`], in the
//! result and `summary.json`).
//!
//! A fault at `t_s` strikes at the first integration step that starts at
//! or after `t_s` (step ⌈t_s / h⌉, integer, as every time of a run), and a
//! report at `t_s + detection_delay_s` likewise; a report reconfigures the
//! autopilot from that step, so the next control period allocates without
//! the thruster ([`hmauv_alloc::ThrusterStage::report`]).

use serde::Serialize;

use crate::config::ScheduledFault;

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
