//! When a run steps.

use hmauv_model::step_time;

use crate::config::SimulationSpec;

/// A run's clock: the integration step h, the control period
/// T_c = h·substeps (`simulation.control_period_s` must be a whole multiple
/// of `dt_s`; the period used is that multiple of h, so every control
/// instant falls on an integration step), and the number of control
/// periods, round(duration / T_c). Times come from an integer index,
/// t_k = k·T_c, never from a running sum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// h, s.
    pub step_s: f64,
    /// Integration steps per control period.
    pub substeps: u64,
    /// T_c = h·substeps, s.
    pub period_s: f64,
    /// Control periods in the run.
    pub periods: u64,
}

impl Schedule {
    /// The clock of `sim` over `duration_s`.
    pub fn new(sim: &SimulationSpec, duration_s: f64) -> Self {
        let step_s = sim.dt_s;
        let substeps = (sim.control_period_s / step_s).round() as u64;
        let period_s = step_s * substeps as f64;
        Self {
            step_s,
            substeps,
            period_s,
            periods: (duration_s / period_s).round() as u64,
        }
    }

    /// The start of control period `k`, t_k = k·T_c, s.
    #[inline]
    pub fn time_s(&self, k: u64) -> f64 {
        step_time(0.0, self.period_s, k)
    }
}
