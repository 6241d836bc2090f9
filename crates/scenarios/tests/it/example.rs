//! The extension example (`examples/custom_mission.rs`: a user's controller
//! on a user's trajectory) builds and flies in the test run, so CI runs it;
//! and a user's trajectory and controller give the same run as the bundled
//! ones they copy.

#[path = "../../examples/custom_mission.rs"]
mod custom_mission;

use crate::kit::load::{scenario, setup};
use hmauv_scenarios::{Autopilot, ControllerBox};
use hmauv_scenarios::{Setup, run};
use hmauv_scenarios::{Trajectory, TrajectorySpec};

#[test]
fn val_custom_mission_example_runs() {
    custom_mission::main().unwrap();
}

/// The spiral as a user's trajectory and the scenario's PID as a user's
/// controller: the run is the bundled one bit for bit (the extension points
/// add no step of their own).
#[test]
fn val_custom_parts_fly_as_the_bundled_ones() {
    #[derive(Debug, Clone)]
    struct Wrapped(hmauv_control::Pid);
    impl hmauv_control::Controller for Wrapped {
        fn name(&self) -> &str {
            "wrapped"
        }
        fn reset(&mut self) {
            self.0.reset();
        }
        fn update(
            &mut self,
            t: f64,
            dt: f64,
            r: &hmauv_control::Reference,
            m: &hmauv_control::Measurement,
        ) -> Result<hmauv_model::BodyWrench, hmauv_control::ControlError> {
            self.0.update(t, dt, r, m)
        }
    }
    struct Same(TrajectorySpec);
    impl Trajectory for Same {
        fn reference(&self, t: f64) -> hmauv_control::Reference {
            self.0.reference(t)
        }
    }
    let mut sc = scenario("spiral.toml");
    sc.spec.scenario.set_duration(20.0);
    let bundled = setup(&sc);
    let ControllerBox::Pid(pid) = bundled.autopilot().controller().clone() else {
        panic!("spiral.toml flies a PID");
    };
    let allocator = hmauv_scenarios::make_allocator(
        hmauv_scenarios::AllocatorChoice::Exact,
        bundled.plant().layout().unwrap(),
        sc.spec.simulation.control_period_s,
    )
    .unwrap();
    let custom = Setup::new(
        bundled.plant().clone(),
        Autopilot::new(
            ControllerBox::custom(Wrapped(pid)),
            allocator,
            bundled.autopilot().nan_policy(),
        ),
        TrajectorySpec::custom(Same(bundled.trajectory().clone())),
        bundled.simulation().clone(),
        bundled.duration_s(),
        bundled.transient_s(),
    )
    .unwrap();
    let (a, b) = (run(&bundled, None).unwrap(), run(&custom, None).unwrap());
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
}
