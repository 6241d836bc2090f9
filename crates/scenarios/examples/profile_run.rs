//! Runs one scenario repeatedly without logging, for profilers:
//!
//! ```sh
//! cargo build --profile xtask -p hmauv-scenarios --example profile_run
//! valgrind --tool=callgrind target/xtask/examples/profile_run SCENARIO [RUNS] [euler|quaternion] [--control-at-dt] [--on-trajectory]
//! ```
//!
//! `--control-at-dt` sets the control period to the integration step (the
//! 1 kHz runner), `--on-trajectory` starts on the trajectory.
//!
//! `callgrind` counts instructions, so its totals repeat exactly on a noisy
//! machine (profiling); divide by the printed step count, or take the
//! difference of two counts with different RUNS to leave out the set-up
//! (`cargo xtask bench` does).

use hmauv_scenarios::{AttitudeMode, InitialCondition};
use hmauv_scenarios::{Scenario, Setup, run};

fn main() -> Result<(), String> {
    let (flags, args): (Vec<String>, Vec<String>) =
        std::env::args().partition(|a| a.starts_with("--"));
    let path = args.get(1).ok_or(
        "usage: profile_run SCENARIO [RUNS] [euler|quaternion] [--control-at-dt] [--on-trajectory]",
    )?;
    let runs: u64 = match args.get(2) {
        Some(n) => n.parse().map_err(|e| format!("RUNS = {n}: {e}"))?,
        None => 1,
    };
    let mut sc = Scenario::load(std::path::Path::new(path)).map_err(|e| e.to_string())?;
    match args.get(3).map(String::as_str) {
        None => {}
        Some("euler") => sc.spec.simulation.attitude = AttitudeMode::Euler,
        Some("quaternion") => sc.spec.simulation.attitude = AttitudeMode::Quaternion,
        Some(other) => return Err(format!("attitude {other}: expected euler or quaternion")),
    }
    for f in &flags {
        match f.as_str() {
            "--control-at-dt" => sc.spec.simulation.control_period_s = sc.spec.simulation.dt_s,
            "--on-trajectory" => sc.spec.simulation.initial = InitialCondition::OnTrajectory,
            other => {
                return Err(format!(
                    "{other}: expected --control-at-dt or --on-trajectory"
                ));
            }
        }
    }
    let setup = Setup::from_scenario(&sc).map_err(|e| e.to_string())?;
    let (mut steps, mut control) = (0, 0);
    for _ in 0..runs {
        let r = run(&setup, None).map_err(|e| e.to_string())?;
        steps += r.integration_steps;
        control += r.control_steps;
    }
    println!("{runs} runs: {steps} integration steps, {control} control steps");
    Ok(())
}
