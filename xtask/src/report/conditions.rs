//! The one-line conditions of a run (controller, allocation, actuators,
//! integrator, steps, attitude state, trajectory, current) shown in the
//! claims and ablation tables.

use hmauv_model::Dof;
use hmauv_scenarios::ScenarioFile;
use hmauv_scenarios::TrajectorySpec;

use crate::format::{deg, omega_name, sig, snake};

/// Short conditions of a run: controller, allocation, actuators,
/// integrator, step, attitude state, ω, current.
pub fn conditions(s: &ScenarioFile) -> String {
    let omega = match &s.trajectory {
        Some(TrajectorySpec::LogSpiral(l)) => format!("ω = {}", omega_name(l.omega_rad_s)),
        Some(TrajectorySpec::Step(st)) => {
            let dof = Dof::ALL[st.dof.min(5)];
            let by = if dof.is_rotational() {
                deg(st.amplitude, 3)
            } else {
                format!("{} m", sig(st.amplitude, 3))
            };
            format!("step of {} by {by}", dof.name())
        }
        Some(_) => "other trajectory".into(),
        None => "no trajectory".into(),
    };
    let ctrl = match &s.controller {
        hmauv_scenarios::ControllerSpec::Pid {
            law, derivative, ..
        } => {
            format!("PID ({}, ė {})", snake(law), snake(derivative))
        }
        c => c.name().to_owned(),
    };
    // The NMPC commands the thrusters itself: the file's allocator is not
    // in its loop, so naming it would misdescribe the run.
    let alloc = match &s.controller {
        hmauv_scenarios::ControllerSpec::Nmpc { .. } => {
            "none in the loop (the NMPC commands the thrusters)".to_owned()
        }
        _ => snake(&s.allocation.allocator),
    };
    format!(
        "{ctrl}; alloc {alloc}; actuators {}; {} h = {} ms, T_c = {} ms; {} attitude; C_RB {}; {omega}; current {}",
        snake(&s.allocation.actuators),
        snake(&s.simulation.integrator),
        sig(1e3 * s.simulation.dt_s, 3),
        sig(1e3 * s.simulation.control_period_s, 3),
        snake(&s.simulation.attitude),
        snake(&s.simulation.coriolis),
        match s.current {
            hmauv_scenarios::CurrentSpec::None => "none".to_owned(),
            hmauv_scenarios::CurrentSpec::Constant {
                velocity_ned_m_s: v,
            } => format!("[{}, {}, {}] m/s NED", v[0], v[1], v[2]),
            _ => "gauss_markov".to_owned(),
        }
    )
}

/// How a scenario's PID gains are set, from its file ("pole placement
/// (ω_n = 2.00 rad/s, ζ = 1.00, integral pole at −ω_n/5.00)", "from
/// `gains/….toml`", "explicit"); `None` for a controller without PID gains.
pub fn gains_text(s: &ScenarioFile) -> Option<String> {
    use hmauv_scenarios::{ControllerSpec, GainsSpec};
    let gains = match &s.controller {
        ControllerSpec::Pid { gains, .. } | ControllerSpec::PidFeedforward { gains, .. } => gains,
        _ => return None,
    };
    Some(match gains {
        GainsSpec::PolePlacement {
            omega_n_rad_s,
            zeta,
            integral_ratio,
        } => format!(
            "pole placement (ω_n = {} rad/s, ζ = {}, integral pole at −ω_n/{})",
            sig(*omega_n_rad_s, 3),
            sig(*zeta, 3),
            sig(*integral_ratio, 3)
        ),
        GainsSpec::File { path } => format!("from `{}`", path.display()),
        GainsSpec::Explicit { .. } => "explicit K_p, K_i, K_d".into(),
    })
}
