//! What one run says about a pass criterion: the one outcome type of the
//! sweeps' pass counts, the report's grid of its own choices and its
//! verdicts.
//!
//! A criterion *holds* or *fails* on a number the run measured; a run that
//! ran to its end but whose loss-of-control monitor flagged it
//! ([`crate::LossOfControl`]) has *lost control*, whatever its number; a
//! run that stopped before the end (diverged, hit the Euler singularity, an
//! error) or gave no number (NaN) has *not measured* it, with the reason.
//! Each user states how it counts the last two: a sweep's pass rate counts
//! them as not passing (a vehicle lost is not a vehicle that tracked;
//! `SweepSummary::passes`) and gives each outcome its own count and
//! interval, the report's grid counts them apart and names them (a
//! stopped run is no evidence about the claim either way).

/// The outcome of one run against one criterion (module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// The criterion holds on the run's number.
    Holds,
    /// The criterion fails on the run's number.
    Fails,
    /// The run ran to its end, but the loss-of-control monitor flagged it:
    /// what it saw (one line).
    LostControl(String),
    /// The run gave no number: why (the run's error, or "NaN").
    NotMeasured(String),
}

impl RunOutcome {
    /// Judges `metric` (a run's number, or why the run gave none) by
    /// `holds`; a NaN number is not measured.
    pub fn judge(metric: Result<f64, String>, holds: impl FnOnce(f64) -> bool) -> Self {
        match metric {
            Err(why) => RunOutcome::NotMeasured(why),
            Ok(v) if v.is_nan() => RunOutcome::NotMeasured("the metric is NaN".to_owned()),
            Ok(v) if holds(v) => RunOutcome::Holds,
            Ok(_) => RunOutcome::Fails,
        }
    }

    /// Whether the criterion holds.
    pub fn holds(&self) -> bool {
        *self == RunOutcome::Holds
    }

    /// Whether the run measured the criterion (it holds or fails; a run
    /// that lost control has not: its number is not the tracking the
    /// criterion asks about).
    pub fn measured(&self) -> bool {
        matches!(self, RunOutcome::Holds | RunOutcome::Fails)
    }

    /// [`RunOutcome::judge`] of a run that may have lost control
    /// (`lost`: the monitor's line): a lost run is
    /// [`RunOutcome::LostControl`] whatever its number.
    pub fn judge_run(
        metric: Result<f64, String>,
        lost: Option<&str>,
        holds: impl FnOnce(f64) -> bool,
    ) -> Self {
        match (metric, lost) {
            (Ok(_), Some(why)) => RunOutcome::LostControl(why.to_owned()),
            (metric, _) => RunOutcome::judge(metric, holds),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand: below the bound holds, above fails, NaN and an error are
    /// not measured (the error's reason kept).
    #[test]
    fn val_judge_by_hand() {
        let below = |v: f64| v < 0.05;
        assert_eq!(RunOutcome::judge(Ok(0.01), below), RunOutcome::Holds);
        assert_eq!(RunOutcome::judge(Ok(0.06), below), RunOutcome::Fails);
        assert!(!RunOutcome::judge(Ok(f64::NAN), below).measured());
        assert_eq!(
            RunOutcome::judge(Err("diverged at t = 3 s".into()), below),
            RunOutcome::NotMeasured("diverged at t = 3 s".into())
        );
        assert!(RunOutcome::Holds.holds() && !RunOutcome::Fails.holds());
    }

    /// A run that lost control is its own outcome, whatever its number;
    /// one that stopped is not measured either way.
    #[test]
    fn val_lost_control_by_hand() {
        let below = |v: f64| v < 0.05;
        let lost = RunOutcome::judge_run(Ok(0.01), Some("tilt"), below);
        assert_eq!(lost, RunOutcome::LostControl("tilt".into()));
        assert!(!lost.holds() && !lost.measured());
        assert_eq!(
            RunOutcome::judge_run(Ok(0.01), None, below),
            RunOutcome::Holds
        );
        assert!(!RunOutcome::judge_run(Err("stopped".into()), Some("tilt"), below).measured());
    }
}
