//! A synthetic run: a log row that implements `Sample`, on the HM-AUV's
//! three tilting thrusters.

use hmauv_alloc::{ActuatorState, Layout};
use hmauv_model::{MAX_THRUSTERS, NedPose, PerThruster};
use nalgebra::Vector6;

/// One step of a synthetic run.
pub struct Row {
    pub t_s: f64,
    pub eta: NedPose,
    pub eta_d: NedPose,
    pub act: ActuatorState,
    /// The step's allocation failed and the last command was held.
    pub held: bool,
}

impl hmauv_plot::Sample for Row {
    fn t_s(&self) -> f64 {
        self.t_s
    }
    fn eta(&self) -> &NedPose {
        &self.eta
    }
    fn eta_d(&self) -> &NedPose {
        &self.eta_d
    }
    fn actuators(&self) -> &ActuatorState {
        &self.act
    }
    fn allocation_held(&self) -> bool {
        self.held
    }
}

/// A row at t with roll φ (rad), the desired pose 0.1 rad ahead in roll,
/// and the given thrusts and tilts.
pub fn row(t_s: f64, roll_rad: f64, thrust_n: &[f64], tilt_rad: &[f64]) -> Row {
    assert!(thrust_n.len() <= MAX_THRUSTERS);
    let pose = |r: f64| NedPose(Vector6::new(0.1 * t_s, 0.0, 0.2 * t_s, r, 0.2, 0.05 * t_s));
    Row {
        t_s,
        eta: pose(roll_rad),
        eta_d: pose(roll_rad + 0.1),
        act: ActuatorState {
            thrust_n: PerThruster::from_slice(thrust_n).expect("few thrusters"),
            tilt_rad: PerThruster::from_slice(tilt_rad).expect("few thrusters"),
        },
        held: false,
    }
}

/// The paper's vehicle's layout.
pub fn hm_auv() -> Layout {
    Layout::hm_auv()
}
