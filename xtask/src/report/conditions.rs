//! The one-line conditions of a run (controller, allocation, actuators,
//! integrator, steps, attitude state, trajectory, current) shown in the
//! claims and ablation tables.

use hmauv_model::Dof;
use hmauv_scenarios::TrajectorySpec;
use hmauv_scenarios::config::ScenarioFile;

use crate::format::{omega_name, sig, snake};

/// Short conditions of a run: controller, allocation, actuators,
/// integrator, step, attitude state, ω, current.
pub fn conditions(s: &ScenarioFile) -> String {
    let omega = match &s.trajectory {
        Some(TrajectorySpec::LogSpiral(l)) => format!("ω = {}", omega_name(l.omega_rad_s)),
        Some(TrajectorySpec::Step(st)) => format!(
            "step of {} by {}",
            Dof::ALL[st.dof.min(5)].name(),
            sig(st.amplitude, 3)
        ),
        Some(_) => "other trajectory".into(),
        None => "no trajectory".into(),
    };
    let ctrl = match &s.controller {
        hmauv_scenarios::config::ControllerSpec::Pid {
            law, derivative, ..
        } => {
            format!("PID ({}, ė {})", snake(law), snake(derivative))
        }
        c => c.name().to_owned(),
    };
    format!(
        "{ctrl}; alloc {}; actuators {}; {} h = {} ms, T_c = {} ms; {} attitude; C_RB {}; {omega}; current {}",
        snake(&s.allocation.allocator),
        snake(&s.allocation.actuators),
        snake(&s.simulation.integrator),
        sig(1e3 * s.simulation.dt_s, 3),
        sig(1e3 * s.simulation.control_period_s, 3),
        snake(&s.simulation.attitude),
        snake(&s.simulation.coriolis),
        match s.current {
            hmauv_scenarios::current::CurrentSpec::None => "none".to_owned(),
            hmauv_scenarios::current::CurrentSpec::Constant {
                velocity_ned_m_s: v,
            } => format!("[{}, {}, {}] m/s NED", v[0], v[1], v[2]),
            _ => "gauss_markov".to_owned(),
        }
    )
}
