//! A set-up built by hand is held to the same checks as a scenario file:
//! settings in range, plant and autopilot agreeing on thrusters and on
//! their geometry; and the identity perturbation leaves a run unchanged.

use crate::kit::load;
use hmauv_alloc::{Exact, Layout};
use hmauv_scenarios::{Autopilot, PlantPerturbation, Setup, SetupError, run};

fn spiral() -> Setup {
    let mut sc = load::scenario("spiral.toml");
    sc.spec.scenario.set_duration(2.0);
    load::setup(&sc)
}

/// The parts of `s`, rebuilt into a set-up with `edit` applied to the
/// simulation settings.
fn rebuilt(
    s: &Setup,
    edit: impl FnOnce(&mut hmauv_scenarios::SimulationSpec),
) -> Result<Setup, SetupError> {
    let mut sim = s.simulation().clone();
    edit(&mut sim);
    Setup::new(
        s.plant().clone(),
        s.autopilot().clone(),
        s.trajectory().clone(),
        sim,
        s.duration_s(),
        s.transient_s(),
    )
}

#[test]
fn val_hand_built_setup_is_checked_like_a_file() {
    let s = spiral();
    assert!(rebuilt(&s, |_| {}).is_ok());
    let err = rebuilt(&s, |sim| sim.dt_s = 0.0).unwrap_err();
    assert!(err.to_string().contains("simulation.dt_s"), "{err}");
    let err = rebuilt(&s, |sim| sim.control_period_s = 1.5 * sim.dt_s).unwrap_err();
    assert!(
        err.to_string().contains("simulation.control_period_s"),
        "{err}"
    );
}

#[test]
fn val_plant_and_autopilot_must_agree_on_thrusters() {
    let s = spiral();
    let no_allocator = Autopilot::new(
        s.autopilot().controller().clone(),
        None,
        s.autopilot().nan_policy(),
    );
    let err = Setup::new(
        s.plant().clone(),
        no_allocator,
        s.trajectory().clone(),
        s.simulation().clone(),
        s.duration_s(),
        s.transient_s(),
    )
    .unwrap_err();
    assert!(matches!(err, SetupError::ThrustersMismatch { .. }), "{err}");

    // An allocator designed for a tail thruster 1 cm further aft.
    let text = std::fs::read_to_string(hmauv_testkit::paths::vehicle("hm_auv.toml"))
        .unwrap()
        .replace(
            "position_m = [-0.45, 0.0, 0.0]",
            "position_m = [-0.46, 0.0, 0.0]",
        );
    let other = Layout::from_toml_str(&text, "<moved tail>").unwrap();
    assert_eq!(
        other.thrusters()[2].position_m()[0].to_bits(),
        (-0.46f64).to_bits()
    );
    let err = s
        .with_allocator(Box::new(Exact::new(other).unwrap()))
        .unwrap_err();
    assert_eq!(err, SetupError::GeometryMismatch);
}

/// Multipliers of 1 and offsets of 0 reproduce the nominal run bit for bit
/// (Debug prints every float in shortest round-trip form, so equal strings
/// mean equal bits, NaN fields included).
#[test]
fn regress_identity_perturbation_changes_nothing() {
    let s = spiral();
    let nominal = run(&s, None).unwrap();
    let plant = s.plant().perturbed(&PlantPerturbation::NONE).unwrap();
    let perturbed = run(&s.clone().with_plant(plant).unwrap(), None).unwrap();
    assert_eq!(format!("{nominal:?}"), format!("{perturbed:?}"));
}
