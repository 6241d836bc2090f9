//! Loaders for the bundled files: a test that needs the default vehicle or
//! a bundled scenario gets it in one call, with a panic message naming the
//! file if the bundled input itself is broken.

use hmauv_scenarios::{Scenario, Setup};

use hmauv_testkit::paths;

/// A bundled scenario, e.g. `scenario("spiral.toml")`.
pub fn scenario(name: &str) -> Scenario {
    let p = paths::scenario(name);
    Scenario::load(&p).unwrap_or_else(|e| panic!("bundled scenario {}: {e}", p.display()))
}

/// A scenario's set-up (vehicle, thrusters, controller, allocator built).
pub fn setup(sc: &Scenario) -> Setup {
    Setup::from_scenario(sc).unwrap_or_else(|e| panic!("set-up of {}: {e}", sc.file))
}
