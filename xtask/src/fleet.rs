//! Two vehicles on the paper's spiral under each bundled controller: the
//! HM-AUV (`scenarios/spiral*.toml`) and the BlueROV2 Heavy
//! (`scenarios/bluerov2_spiral*.toml`), each file run once with its time
//! series, and the numbers the report compares them by: tracking RMS per
//! DOF, thrust, the thrusters' mechanical energy, and what each layout
//! cannot control independently.
//!
//! Invariant: the two files of a [`Pairing`] differ in the vehicle (and
//! the name) only, checked here before anything is compared: each
//! controller's settings are the same for both vehicles, and whatever is
//! designed from a model (gains, switching gains) is designed on each
//! vehicle's own.

use hmauv_alloc::Layout;
use hmauv_model::Dof;
use hmauv_scenarios::ScenarioFile;
use hmauv_scenarios::{LogRow, RunError, RunResult, Scenario, ScenarioError, Setup, run};
use nalgebra::Vector3;

/// One controller flown by both vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pairing {
    /// The controller's name in the report.
    pub controller: &'static str,
    /// The HM-AUV's file, relative to `scenarios/`.
    pub hm_auv: &'static str,
    /// The BlueROV2's file, relative to `scenarios/`.
    pub bluerov2: &'static str,
}

/// The pairings, in report order.
pub const PAIRINGS: [Pairing; 4] = [
    Pairing {
        controller: "PID (pole placement)",
        hm_auv: "spiral.toml",
        bluerov2: "bluerov2_spiral.toml",
    },
    Pairing {
        controller: "PID + feedforward",
        hm_auv: "spiral_feedforward.toml",
        bluerov2: "bluerov2_spiral_feedforward.toml",
    },
    Pairing {
        controller: "sliding mode (bounded)",
        hm_auv: "spiral_sliding_mode.toml",
        bluerov2: "bluerov2_spiral_sliding_mode.toml",
    },
    Pairing {
        controller: "NMPC",
        hm_auv: "spiral_nmpc.toml",
        bluerov2: "bluerov2_spiral_nmpc.toml",
    },
];

/// One vehicle's run of the spiral and its numbers.
#[derive(Debug, Clone)]
pub struct FleetRun {
    /// The scenario file, relative to `scenarios/`.
    pub scenario: &'static str,
    /// The pairing it belongs to.
    pub pairing: Pairing,
    /// The file as run.
    pub spec: ScenarioFile,
    /// The vehicle's name (its file's `vehicle.name`).
    pub vehicle: String,
    /// The layout in one line (`Layout::summary`).
    pub layout: String,
    /// rank B and the directions it cannot produce
    /// (`Actuation`'s one line).
    pub actuation: String,
    /// Whether B has rank 6 (every DOF independently controllable).
    pub full_rank: bool,
    /// The run's result.
    pub result: RunResult,
    /// RMS error per DOF after the transient (m, rad).
    pub rms: [f64; 6],
    /// Largest |f_i| of any thruster at any control instant, N.
    pub peak_thrust_n: f64,
    /// Mean over the control instants of Σ_i |f_i|, N.
    pub mean_total_thrust_n: f64,
    /// ∫ Σ_i |F_i · v_i| dt over the run, J.
    pub energy_j: f64,
}

/// Why a fleet run failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FleetError {
    /// The scenario could not be loaded or built.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// The run stopped.
    #[error("{file}: {source}")]
    Run {
        /// The scenario file.
        file: String,
        /// Why.
        source: RunError,
    },
    /// The spirals differ in more than the vehicle.
    #[error("{file}: {field} differs from {first}'s; the comparison needs them equal")]
    Differ {
        /// The scenario file that differs.
        file: String,
        /// The first scenario file.
        first: &'static str,
        /// The table or key.
        field: &'static str,
    },
    /// The scenario's vehicle has no thrusters.
    #[error("{file}: the vehicle has no thrusters to compare")]
    NoThrusters {
        /// The scenario file.
        file: String,
    },
}

/// Runs every file of [`PAIRINGS`] under `root` (the HM-AUV's, then the
/// BlueROV2's, pairing by pairing) and computes their numbers; refuses a
/// pairing whose files differ in more than the vehicle
/// (`same_but_vehicle`).
pub fn run_fleet(root: &std::path::Path) -> Result<Vec<FleetRun>, FleetError> {
    let mut runs = Vec::with_capacity(2 * PAIRINGS.len());
    for pairing in PAIRINGS {
        let hm = fly(root, pairing, pairing.hm_auv)?;
        let rov = fly(root, pairing, pairing.bluerov2)?;
        same_but_vehicle(&hm.spec, &rov.spec).map_err(|field| FleetError::Differ {
            file: pairing.bluerov2.to_owned(),
            first: pairing.hm_auv,
            field,
        })?;
        runs.extend([hm, rov]);
    }
    Ok(runs)
}

/// One file of a pairing, run and measured.
fn fly(
    root: &std::path::Path,
    pairing: Pairing,
    name: &'static str,
) -> Result<FleetRun, FleetError> {
    let sc = Scenario::load(&root.join("scenarios").join(name))?;
    let setup = Setup::from_scenario(&sc)?;
    let mut log = Vec::new();
    let result = run(&setup, Some(&mut log)).map_err(|source| FleetError::Run {
        file: sc.file.clone(),
        source,
    })?;
    let layout = setup
        .plant()
        .layout()
        .ok_or_else(|| FleetError::NoThrusters {
            file: sc.file.clone(),
        })?;
    let period_s = setup.simulation().control_period_s;
    let thrust = thrust_stats(&log);
    Ok(FleetRun {
        scenario: name,
        pairing,
        spec: sc.spec.clone(),
        vehicle: setup.plant().vehicle().params().vehicle.name.clone(),
        layout: layout.summary(),
        actuation: layout.actuation().to_string(),
        full_rank: layout.actuation().is_full(),
        rms: Dof::ALL.map(|d| result.metrics.after_transient[d].rms),
        peak_thrust_n: thrust.0,
        mean_total_thrust_n: thrust.1,
        energy_j: thruster_energy_j(layout, &log, period_s),
        result,
    })
}

/// Whether two scenario files agree in everything but the vehicle and the
/// name; `Err` names the first table that differs.
fn same_but_vehicle(a: &ScenarioFile, b: &ScenarioFile) -> Result<(), &'static str> {
    let checks = [
        ("[trajectory]", a.trajectory == b.trajectory),
        ("[simulation]", a.simulation == b.simulation),
        ("[controller]", a.controller == b.controller),
        ("[allocation]", a.allocation == b.allocation),
        ("[current]", a.current == b.current),
        ("[observer]", a.observer == b.observer),
        (
            "scenario.duration_s",
            a.scenario.duration_s.to_bits() == b.scenario.duration_s.to_bits(),
        ),
        (
            "scenario.transient_s",
            a.scenario.transient_s.to_bits() == b.scenario.transient_s.to_bits(),
        ),
        (
            "scenario.model_vehicle",
            a.scenario.model_vehicle.is_none() && b.scenario.model_vehicle.is_none(),
        ),
    ];
    match checks.iter().find(|(_, same)| !same) {
        Some((field, _)) => Err(field),
        None => Ok(()),
    }
}

/// (max_{i,t} |f_i|, mean_t Σ_i |f_i|) over the logged control instants.
fn thrust_stats(log: &[LogRow]) -> (f64, f64) {
    let (mut peak, mut sum) = (0.0_f64, 0.0);
    for row in log {
        for f in row.actuators.thrust_n.iter() {
            peak = peak.max(f.abs());
            sum += f.abs();
        }
    }
    (peak, sum / log.len().max(1) as f64)
}

/// The thrusters' mechanical energy ∫ Σ_i |F_i · v_i| dt: F_i the force of
/// thruster i (f_i d̂_i fixed, f_i (cos α_i ê_a + sin α_i ê_b) tilting),
/// v_i = v + ω × r_i the velocity of its mount point (rigid-body
/// kinematics, Fossen 2021 Eq. 2.97 in the body frame; over the ground: the
/// spirals have no current). Each thruster's power counts with its
/// magnitude, whether it drives the vehicle or brakes it, since a propeller
/// spends energy either way. The rectangle rule at the control instants
/// (the log's rows, the actuator state at each t_k held over T_c) —
/// a measure for comparing the vehicles, not a propeller efficiency model.
fn thruster_energy_j(layout: &Layout, log: &[LogRow], period_s: f64) -> f64 {
    let mut sum = 0.0;
    for row in log {
        let v = Vector3::new(row.nu.0[0], row.nu.0[1], row.nu.0[2]);
        let w = Vector3::new(row.nu.0[3], row.nu.0[4], row.nu.0[5]);
        for (i, t) in layout.thrusters().iter().enumerate() {
            let (f, alpha) = (row.actuators.thrust_n[i], row.actuators.tilt_rad[i]);
            let ([a, b], components) = t.mount().directions();
            let force = if components == 1 {
                a.xyz * f
            } else {
                let (s, c) = alpha.sin_cos();
                a.xyz * (f * c) + b.xyz * (f * s)
            };
            let vi = v + w.cross(&t.position().xyz);
            sum += force.dot(&vi).abs();
        }
    }
    sum * period_s
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmauv_alloc::ActuatorState;
    use hmauv_model::PerThruster;
    use hmauv_model::{BodyVelocity, BodyWrench, NedPose};

    fn row(nu: [f64; 6], thrust_n: &[f64], tilt_rad: &[f64]) -> LogRow {
        LogRow {
            t_s: 0.0,
            eta: NedPose(nalgebra::Vector6::zeros()),
            eta_d: NedPose(nalgebra::Vector6::zeros()),
            nu: BodyVelocity(nalgebra::Vector6::from_column_slice(&nu)),
            tau_cmd: BodyWrench::zeros(),
            tau_applied: BodyWrench::zeros(),
            actuators: ActuatorState {
                thrust_n: PerThruster::from_slice(thrust_n).unwrap(),
                tilt_rad: PerThruster::from_slice(tilt_rad).unwrap(),
            },
        }
    }

    fn spec(file: &str) -> ScenarioFile {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        Scenario::load(&root.join("scenarios").join(file))
            .unwrap()
            .spec
    }

    /// Every bundled pairing differs in the vehicle only, and the check
    /// names the first table that differs when another one does.
    #[test]
    fn val_pairings_differ_in_the_vehicle_only() {
        for p in PAIRINGS {
            assert_eq!(
                same_but_vehicle(&spec(p.hm_auv), &spec(p.bluerov2)),
                Ok(()),
                "{}",
                p.controller
            );
        }
        let hm = spec("spiral.toml");
        assert_eq!(
            same_but_vehicle(&hm, &spec("bluerov2_spiral_feedforward.toml")),
            Err("[controller]")
        );
        let mut longer = spec("bluerov2_spiral.toml");
        longer.scenario.duration_s += 1.0;
        assert_eq!(same_but_vehicle(&hm, &longer), Err("scenario.duration_s"));
    }

    /// Hand computation on the BlueROV2's first thruster (at r = (0.156,
    /// 0.111, 0.085) m, pushing along (1, −1, 0)/√2) and fifth (at
    /// (0.12, 0.218, 0) m, pushing along −z): surge u = 1 m/s gives
    /// |f₁/√2 · 1| for the first and 0 for the fifth; a roll rate p = 1 rad/s
    /// moves the first's mount at ω × r = (0, −0.085, 0.111) m/s, giving
    /// |f₁/√2 · 0.085|, and the fifth's at (0, 0, 0.218) m/s, against its
    /// force: |−f₅ · 0.218|. Two rows of T_c = 0.5 s each.
    // The thrust sums are of small integers: exact.
    #[allow(clippy::float_cmp)]
    #[test]
    fn val_thruster_energy_by_hand() {
        let text = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../vehicles/bluerov2_heavy.toml"),
        )
        .unwrap();
        let layout = Layout::from_toml_str(&text, "bluerov2_heavy.toml").unwrap();
        let mut f = [0.0; 8];
        (f[0], f[4]) = (10.0, 20.0);
        let log = [
            row([1.0, 0.0, 0.0, 0.0, 0.0, 0.0], &f, &[0.0; 8]),
            row([0.0, 0.0, 0.0, 1.0, 0.0, 0.0], &f, &[0.0; 8]),
        ];
        let f1 = 10.0 / 2f64.sqrt();
        let by_hand = 0.5 * f1 + 0.5 * (f1 * 0.085 + 20.0 * 0.218);
        let e = thruster_energy_j(&layout, &log, 0.5);
        assert!((e - by_hand).abs() <= 1e-12 * by_hand, "{e} vs {by_hand}");
        assert_eq!(thrust_stats(&log), (20.0, 30.0));
    }
}
