//! Runs one scenario repeatedly without logging, for profilers:
//!
//! ```sh
//! cargo build --profile xtask -p hmauv-scenarios --example profile_run
//! valgrind --tool=callgrind target/xtask/examples/profile_run SCENARIO [RUNS] [euler|quaternion]
//! ```
//!
//! `callgrind` counts instructions, so its totals repeat exactly on a noisy
//! machine (profiling); divide by the printed step count.

use hmauv_scenarios::AttitudeMode;
use hmauv_scenarios::{Scenario, Setup, run};

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: profile_run SCENARIO [RUNS] [euler|quaternion]")?;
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
