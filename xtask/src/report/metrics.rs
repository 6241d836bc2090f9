//! Numbers derived from a run's metrics for the tables (no simulation):
//! the report's summary figures of a [`RunResult`], and per-DOF metrics
//! over a later window than the runner's, computed from the time series.

use hmauv_control::Reference;
use hmauv_model::{Dof, PerDof};
use hmauv_scenarios::MetricsAccumulator;
use hmauv_scenarios::{DofMetrics, LogRow, RunResult};

use crate::format::DEG_PER_RAD;
use crate::runs::RunRecord;

/// Start of the tables' late window ("t ≥ 20 s"), s: the configurations
/// compared once the start-up transient is over.
pub const LATE_WINDOW_S: f64 = 20.0;

/// RMS of DOF `d` after the transient, in m or deg.
pub fn rms_disp(m: &DofMetrics, d: Dof) -> f64 {
    if d.is_rotational() {
        m.rms * DEG_PER_RAD
    } else {
        m.rms
    }
}

/// The rotational DOF with the largest RMS after the transient (the last
/// of equals).
pub fn rot_argmax(r: &RunResult) -> Dof {
    let a = &r.metrics.after_transient;
    Dof::ROTATIONAL
        .into_iter()
        .max_by(|&i, &j| a[i].rms.total_cmp(&a[j].rms))
        .unwrap_or(Dof::Pitch)
}

/// The rotational DOF with the largest NRMSE by range after the transient.
pub fn rot_argmax_nrmse(r: &RunResult) -> Dof {
    let a = &r.metrics.after_transient;
    Dof::ROTATIONAL
        .into_iter()
        .max_by(|&i, &j| a[i].nrmse_range.total_cmp(&a[j].nrmse_range))
        .unwrap_or(Dof::Pitch)
}

/// Largest translational RMS after the transient, m.
pub fn trans_rms(r: &RunResult) -> f64 {
    r.metrics.translational_rms_max_m()
}

/// Largest rotational NRMSE by range after the transient (claim 3).
pub fn rot_nrmse(r: &RunResult) -> f64 {
    r.metrics.rotational_nrmse_range_max()
}

/// Largest rotational NRMSE by the RMS of η_d after the transient.
pub fn rot_nrmse_rms(r: &RunResult) -> f64 {
    hmauv_scenarios::max_over(
        Dof::ROTATIONAL
            .iter()
            .map(|&d| r.metrics.after_transient[d].nrmse_rms),
    )
}

/// The metrics of an empty window: NaN (a zero would read as perfect
/// tracking).
pub const NO_METRICS: DofMetrics = DofMetrics::EMPTY;

/// Per-DOF metrics over t ≥ `t0_s` from a log, for the windows the runner
/// does not keep: the scenarios crate's own accumulator fed with the log's
/// rows, the window start as its transient (so the error, the wrapping of
/// the angles and the order of summation are the runner's). Every field is
/// NaN when no sample lies in the window (no run, or a run that stopped
/// before `t0_s`).
pub fn window_metrics(log: &[LogRow], control_period_s: f64, t0_s: f64) -> PerDof<DofMetrics> {
    let mut acc = MetricsAccumulator::new(control_period_s, t0_s);
    for r in log {
        // The attitude-angle metrics are not read from this window.
        acc.push(r.t_s, &Reference::hold(r.eta_d), &r.eta, 0.0);
    }
    acc.finish()
        .after_transient
        .map(|m| if m.samples == 0 { NO_METRICS } else { m })
}

/// [`window_metrics`] of a run's log over t ≥ [`LATE_WINDOW_S`] (NaN
/// without a log).
pub fn late_window(r: &RunRecord) -> PerDof<DofMetrics> {
    let period = r
        .scenario
        .as_ref()
        .map_or(f64::NAN, |s| s.simulation.control_period_s);
    window_metrics(&r.log, period, LATE_WINDOW_S)
}

pub use hmauv_scenarios::{
    rotational_nrmse_range_max as window_rot_nrmse, translational_rms_max_m as window_trans_rms,
};

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t: f64, xd: f64, x: f64) -> LogRow {
        use hmauv_model::NedPose;
        let pose = |x| NedPose(nalgebra::Vector6::new(x, 0.0, 0.0, 0.0, 0.0, 0.0));
        crate::test_rows::log_row(t, pose(xd), pose(x))
    }

    /// Window metrics against a hand computation: constant error 0.1 m in
    /// x over a desired range of 2 m gives RMS 0.1, NRMSE 0.05; samples
    /// before t0 are ignored; a constant desired signal (pitch, zero
    /// error) is normalised by its fixed scale, not left out.
    #[test]
    fn val_window_metrics_hand() {
        let log = [row(0.0, 0.0, 5.0), row(1.0, -1.0, -1.1), row(2.0, 1.0, 0.9)];
        let w = window_metrics(&log, 0.01, 1.0);
        approx::assert_relative_eq!(w[Dof::X].rms, 0.1, max_relative = 1e-12);
        approx::assert_relative_eq!(w[Dof::X].nrmse_range, 0.05, max_relative = 1e-12);
        assert_eq!(w[Dof::Pitch].nrmse_range.to_bits(), 0.0f64.to_bits());
        assert_eq!(
            w[Dof::Pitch].nrmse_range_by,
            hmauv_scenarios::Normaliser::FixedScale
        );
        approx::assert_relative_eq!(window_trans_rms(&w), 0.1, max_relative = 1e-12);
    }

    /// An empty window gives NaN, not zero (a zero would read as perfect
    /// tracking).
    #[test]
    fn val_window_metrics_empty_is_nan() {
        let w = window_metrics(&[row(0.0, 0.0, 1.0)], 0.01, 20.0);
        assert!(w.iter().all(|m| m.rms.is_nan() && m.nrmse_range.is_nan()));
        assert!(window_trans_rms(&w).is_nan() && window_rot_nrmse(&w).is_nan());
        assert!(window_metrics(&[], 0.01, 0.0)[Dof::X].rms.is_nan());
    }
}
