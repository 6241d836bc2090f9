//! What one run says about a pass criterion: the one outcome type of the
//! sweeps' pass counts, the report's grid of its own choices and its
//! verdicts.
//!
//! A criterion *holds* or *fails* on a number the run measured; a run that
//! stopped before the end (diverged, hit the Euler singularity, an error)
//! or gave no number (NaN) has *not measured* it, with the reason. Each
//! user states how it counts a run that was not measured: a sweep's pass
//! rate counts it as not passing (a vehicle lost is not a vehicle that
//! tracked; `SweepSummary::passes`), the report's grid
//! counts it apart and names it (a stopped run is no evidence about the
//! claim either way).

/// The outcome of one run against one criterion (module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// The criterion holds on the run's number.
    Holds,
    /// The criterion fails on the run's number.
    Fails,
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

    /// Whether the run measured the criterion (it holds or fails).
    pub fn measured(&self) -> bool {
        !matches!(self, RunOutcome::NotMeasured(_))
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
}
