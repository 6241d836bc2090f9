//! The three-thruster NMPC against its own output before the thruster
//! layout was generalised: the commands of the first four plans on a fixed
//! problem, their iteration counts, and the cost and gradient at a fixed
//! plan, bit for bit (printed with `{:?}` by the three-thruster code, which
//! round-trips every f64). The generalisation keeps every sum in the same
//! order, so any difference is a change of the three-thruster numbers.

use hmauv_control::{Measurement, Nmpc, NmpcConfig, ThrusterKind, ThrusterLimits, ThrusterModel};
use hmauv_model::{BodyVelocity, NedPose};
use nalgebra::Vector6;

use crate::common;

use crate::common::{Ramp, hm_auv_b, interior_plan, vehicle};

fn tilting(thrust_min_n: f64, thrust_max_n: f64, rate: f64, tc: f64) -> ThrusterLimits {
    ThrusterLimits {
        thrust_min_n,
        thrust_max_n,
        thrust_time_constant_s: tc,
        kind: ThrusterKind::Tilting {
            tilt_rate_max_rad_s: rate,
        },
    }
}

/// Recorded from the three-thruster code: (thrust, tilt) commands.
const COMMANDS: [([f64; 3], [f64; 3]); 4] = [
    (
        [35.725714229515575, -32.411637074862355, -20.0],
        [0.26, -0.13386788624068702, 0.96],
    ),
    (
        [38.07208128376101, -40.0, -20.0],
        [0.32, -0.183867886240687, 0.9200000104418297],
    ),
    (
        [35.81211077667807, -40.0, -20.0],
        [0.38, -0.233867886240687, 0.8800000104418296],
    ),
    (
        [39.99659539567155, -40.0, -20.0],
        [0.44, -0.283867886240687, 0.8400000104418296],
    ),
];

const ITERATIONS: [u32; 4] = [30, 30, 30, 30];

const COST: f64 = 1427.9362753460068;

const GRADIENT: [f64; 30] = [
    359.0034856359303,
    3.2662883706910057,
    110.74052120434392,
    173.575812153894,
    -19.06100378042768,
    -19.805884034971257,
    234.21753466212618,
    42.302904049400794,
    62.42583038158082,
    55.187738181733174,
    6.991762112879336,
    10.453103144235547,
    110.6109598710853,
    39.330543791195716,
    17.27322286135127,
    -10.447986544376064,
    31.95975385213317,
    5.236252381992456,
    50.48599605257789,
    -4.007816209344216,
    0.018636932495517206,
    4.131321744132881,
    -15.024527102809934,
    -3.9980530443821207,
    6.454827576347028,
    0.4968684597649873,
    1.4951564541771252,
    0.9314336390981887,
    -0.8050701280946825,
    0.10793921477965752,
];

/// Unequal limits, rates and lags (one lag zero), so that every
/// per-thruster term is exercised; 30 iterations per plan, not converged,
/// so that the whole solver path is compared.
#[test]
fn regress_three_thruster_commands_and_gradient() {
    let veh = vehicle();
    let model = ThrusterModel {
        configuration: hm_auv_b(),
        thrusters: vec![
            tilting(-30.0, 40.0, 6.0, 0.1),
            tilting(-40.0, 35.0, 5.0, 0.05),
            tilting(-20.0, 20.0, 4.0, 0.0),
        ],
    };
    let config = NmpcConfig {
        horizon_s: 0.5,
        max_iterations: 30,
        ..NmpcConfig::default()
    };
    let mut nmpc = Nmpc::new(veh, model, config).unwrap();
    let meas = Measurement::from_euler(
        NedPose(Vector6::new(0.0, 0.0, 0.2, 0.1, -0.2, 0.9)),
        BodyVelocity(Vector6::new(0.1, 0.0, 0.05, 0.0, 0.1, -0.1)),
    );
    let (mut thrust, mut tilt) = (vec![3.0, -2.0, 1.0], vec![0.2, -0.1, 1.0]);
    for (k, (f, a)) in COMMANDS.iter().enumerate() {
        let thr = common::state(&thrust, &tilt);
        let cmd = nmpc
            .plan(k as f64 * 0.01, 0.01, &Ramp, &meas, &thr)
            .unwrap();
        assert!(
            cmd.thrust_n.as_slice() == f,
            "plan {k}: thrust {:?}",
            cmd.thrust_n
        );
        assert!(
            cmd.tilt_rad.as_slice() == a,
            "plan {k}: tilt {:?}",
            cmd.tilt_rad
        );
        thrust.copy_from_slice(&cmd.thrust_n);
        tilt.copy_from_slice(&cmd.tilt_rad);
    }
    assert_eq!(nmpc.solve_log().iterations, ITERATIONS);
    let n = nmpc.stages() * nmpc.vars_per_stage();
    assert_eq!(n, GRADIENT.len());
    let z = interior_plan(n);
    let mut g = vec![0.0; n];
    let c = nmpc.cost_gradient(&z, &mut g).unwrap();
    assert!(c == COST, "cost {c:?}");
    assert!(g == GRADIENT, "gradient {g:?}");
}
