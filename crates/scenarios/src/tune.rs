//! Automatic PID tuning: Nelder–Mead (`hmauv_control::tune_pid`) over the
//! 18 gains of a scenario's PID, minimising its normalised integrated
//! squared error
//!
//! ```text
//! J(K) = Σ_i ISE_i / r_i²,   r_i = range of η_d,i (1 where η_d,i is constant)
//! ```
//!
//! over the whole run, so positions (m) and angles (rad) weigh by their own
//! scale. A run that fails (diverges, hits the Euler singularity) scores +∞.

use hmauv_control::{GainsFile, NelderMead, Pid, PidFeedforward, PidGains, TuneResult};
use hmauv_model::Dof;
use hmauv_model::Field;

use crate::config::{Scenario, ScenarioError};
use crate::sim::autopilot::ControllerBox;
use crate::sim::runner::run;
use crate::sim::setup::Setup;

/// What a tuning run found.
#[derive(Debug, Clone)]
pub struct TuneOutcome {
    /// J at the starting gains.
    pub initial_cost: f64,
    /// The optimiser's result (tuned gains, J, evaluations).
    pub result: TuneResult,
}

/// J(K) for a setup (see the module docs).
pub fn normalised_ise(setup: &mut Setup) -> f64 {
    match run(setup, None) {
        Ok(r) => r
            .metrics
            .whole
            .pairs()
            .map(|(dof, m)| {
                let range = range_of(setup, dof);
                m.ise / (range * range)
            })
            .sum(),
        Err(_) => f64::INFINITY,
    }
}

fn range_of(setup: &Setup, dof: Dof) -> f64 {
    use crate::trajectory::Trajectory;
    let n = 801;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..n {
        let t = setup.duration_s() * k as f64 / (n - 1) as f64;
        let v = setup.trajectory().reference(t).eta_d[dof];
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if hi > lo { hi - lo } else { 1.0 }
}

fn set_gains(setup: &mut Setup, gains: &PidGains) -> bool {
    match setup.controller_mut() {
        ControllerBox::Pid(pid) => {
            let mut cfg = *pid.config();
            cfg.gains = *gains;
            match Pid::new(cfg) {
                Ok(p) => {
                    *pid = p;
                    true
                }
                Err(_) => false,
            }
        }
        ControllerBox::PidFeedforward(ff) => {
            let mut cfg = *ff.pid().config();
            cfg.gains = *gains;
            match Pid::new(cfg) {
                Ok(p) => {
                    *ff = PidFeedforward::new(p, ff.model().clone());
                    true
                }
                Err(_) => false,
            }
        }
        _ => false,
    }
}

fn gains_of(setup: &Setup) -> Option<PidGains> {
    match setup.autopilot().controller() {
        ControllerBox::Pid(pid) => Some(pid.config().gains),
        ControllerBox::PidFeedforward(ff) => Some(ff.pid().config().gains),
        _ => None,
    }
}

/// Tunes the scenario's PID (or the PID of its PID + feedforward) from its
/// configured gains: the optimiser makes at most `max_evaluations`
/// closed-loop runs (exactly that many unless it converges first), after
/// one run that scores the starting gains. Refused when not one run
/// finished ([`ScenarioError::NoFiniteTuning`]): no gains are better than
/// none.
pub fn tune(sc: &Scenario, max_evaluations: usize) -> Result<TuneOutcome, ScenarioError> {
    let mut setup = Setup::from_scenario(sc)?;
    let initial = gains_of(&setup).ok_or_else(|| {
        Field::new(&sc.file, "controller.kind")
            .invalid("tuning needs a `pid` or `pid_feedforward` controller")
    })?;
    let initial_cost = normalised_ise(&mut setup);
    let nm = NelderMead {
        max_evaluations,
        initial_step: 0.3,
        f_tol: 1e-9,
        ..NelderMead::default()
    };
    let result = hmauv_control::tune_pid(&initial, &nm, |g| {
        if set_gains(&mut setup, g) {
            normalised_ise(&mut setup)
        } else {
            f64::INFINITY
        }
    })
    .map_err(|source| ScenarioError::Tuning {
        file: sc.file.clone(),
        source,
    })?;
    if !initial_cost.is_finite() && !result.optim.value.is_finite() {
        return Err(ScenarioError::NoFiniteTuning {
            file: sc.file.clone(),
            runs: result.optim.evaluations + 1,
        });
    }
    Ok(TuneOutcome {
        initial_cost,
        result,
    })
}

/// The gains file for a tuning outcome, recording the command that made it.
pub fn gains_file(outcome: &TuneOutcome, command: &str) -> GainsFile {
    let mut f = GainsFile::new(outcome.result.gains);
    f.produced_by = Some(command.to_owned());
    f.note = Some(format!(
        "Nelder-Mead on the normalised ISE sum_i ISE_i / range_i^2: {:.6e} at the initial gains -> {:.6e} after {} runs",
        outcome.initial_cost, outcome.result.optim.value, outcome.result.optim.evaluations
    ));
    f
}
