//! The three-thruster NMPC against its own output before the thruster
//! layout was generalised: the commands of the first four plans on a fixed
//! problem, their iteration counts, and the cost and gradient at a fixed
//! plan, bit for bit (printed with `{:?}` by the three-thruster code, which
//! round-trips every f64). The generalisation keeps every sum in the same
//! order, so any difference is a change of the three-thruster numbers
//! (re-recorded once since, for a deliberate change: `COMMANDS`).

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

/// Recorded from the three-thruster code, then again when each
/// prediction step's sines and cosines came to follow from the previous
/// step's (addition theorems) instead of fresh `sin_cos` calls: that moved
/// the cost and gradient at a fresh problem by 3.5e-16 and 5.6e-16
/// relative, and the first unconverged 30-iteration plan's thrust by
/// 5.8e-6 N (PANOC's path amplifies the ulps; the later plans start from
/// there, the fourth 0.4 N away). (thrust, tilt) commands.
const COMMANDS: [([f64; 3], [f64; 3]); 4] = [
    (
        [35.72571998101546, -32.41163947787512, -20.0],
        [0.26, -0.13386789313643058, 0.96],
    ),
    (
        [38.07316487644712, -40.0, -20.0],
        [0.32, -0.1838678931364306, 0.9200000122856588],
    ),
    (
        [35.964952538197274, -40.0, -20.0],
        [0.38, -0.23386789313643058, 0.8800000122856587],
    ),
    (
        [39.59473436795886, -40.0, -20.0],
        [0.44, -0.28386789313643057, 0.8400000122856587],
    ),
];

const ITERATIONS: [u32; 4] = [30, 30, 30, 30];

const COST: f64 = 1429.6858279204926;

const GRADIENT: [f64; 30] = [
    361.0129569993177,
    3.375239110459542,
    110.67738643959214,
    175.24960755851745,
    -19.116849845316352,
    -19.823692778043966,
    235.52827255898316,
    42.611240043366806,
    62.24650823269216,
    55.675364190761066,
    7.055072578091707,
    10.469660077968905,
    111.26933837715627,
    39.62211392237043,
    17.102484960225507,
    -10.499814786660137,
    32.145512150134586,
    5.245344591694285,
    50.78035595419911,
    -3.998411868372278,
    0.018636932495517206,
    4.157820500237125,
    -15.104381143197507,
    -4.001405986207703,
    6.481208877425795,
    0.5012143864634594,
    1.4907023017980947,
    0.9357568324219878,
    -0.8083597105342302,
    0.10815631740463758,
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
