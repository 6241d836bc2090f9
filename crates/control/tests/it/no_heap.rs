//! `Controller::update` and the NMPC's cost and gradient allocate nothing:
//! a counting global allocator around many calls of each controller (errors
//! included: `ControlError` is `Copy`).

use hmauv_control::{
    AntiWindup, Controller, Measurement, Pid, PidConfig, PidFeedforward, PidGains, PoleDesign,
    Reference, SlidingMode, SlidingModeGains,
};
use hmauv_model::{BodyVelocity, NedPose, NedPoseAccel, NedPoseRate, Vehicle};
use hmauv_model::{SpheroidSpec, from_spheroid};
use nalgebra::Vector6;

#[test]
fn val_update_does_not_allocate() {
    let v = Vehicle::new(
        from_spheroid(&SpheroidSpec::hm_auv()).unwrap(),
        "<spheroid>",
    )
    .unwrap();
    let gains = PidGains::pole_placement(&v, &PoleDesign::uniform(2.0, 1.0, 5.0)).unwrap();
    let pid = Pid::new(PidConfig {
        gains,
        anti_windup: AntiWindup::Clamp {
            integral_limit: [1.0; 6],
        },
        ..PidConfig::default()
    })
    .unwrap();
    let mut pid_c = pid.clone();
    let mut ff = PidFeedforward::new(pid, v.clone());
    let mut smc = SlidingMode::new(SlidingModeGains::design(&v, 1.0, 0.5, 0.1), v).unwrap();
    let r = Reference {
        eta_d: NedPose(Vector6::new(1.0, 0.5, 2.0, 0.8, -0.4, 1.1)),
        eta_d_dot: NedPoseRate(Vector6::new(0.1, 0.3, 0.25, 0.9, -0.2, 0.25)),
        eta_d_ddot: NedPoseAccel(Vector6::new(-0.1, 0.02, 0.0, -0.3, -0.1, 0.0)),
    };
    let m = Measurement::from_euler(
        NedPose(Vector6::new(0.98, 0.52, 1.99, 0.75, -0.38, 1.12)),
        BodyVelocity(Vector6::new(0.3, -0.05, 0.1, 0.85, -0.15, 0.3)),
    );
    let mut eta_singular = *m.eta();
    eta_singular.0[4] = core::f64::consts::FRAC_PI_2;
    let singular = Measurement::from_euler(eta_singular, *m.nu());
    assert!(hmauv_testkit::alloc_count::counting_is_installed());
    let (sink, allocations) = hmauv_testkit::alloc_count::allocations_in(|| {
        let mut sink = 0.0;
        for k in 0..100 {
            let t = f64::from(k) * 0.01;
            sink += pid_c.update(t, 0.01, &r, &m).unwrap().0[0];
            sink += ff.update(t, 0.01, &r, &m).unwrap().0[1];
            sink += smc.update(t, 0.01, &r, &m).unwrap().0[2];
            sink += f64::from(u8::from(ff.update(t, 0.01, &r, &singular).is_err()));
        }
        pid_c.reset();
        ff.reset();
        smc.reset();
        sink
    });
    assert!(sink.is_finite());
    assert_eq!(allocations, 0, "update allocated {allocations} times");
}

/// The NMPC's rollout and adjoint allocate nothing (the workspace is
/// allocated at construction; states are fixed-capacity and written in
/// place), on the HM-AUV's three tilting thrusters and on the BlueROV2's
/// eight fixed ones. The first evaluation may allocate once (the
/// workspace's copy of the rolled-out plan); the next 100, on two plans in
/// turn so that each rolls out again, must not.
#[test]
fn val_nmpc_cost_gradient_does_not_allocate() {
    use hmauv_control::{Nmpc, NmpcConfig, ReferencePreview, ThrusterModel};
    struct Hold;
    impl ReferencePreview for Hold {
        fn reference_at(&self, t: f64) -> Reference {
            Reference::hold(NedPose(Vector6::new(0.1 * t, 0.0, 1.0, 0.1, -0.1, 0.3)))
        }
    }
    for file in ["hm_auv.toml", "bluerov2_heavy.toml"] {
        let path = hmauv_testkit::paths::vehicle(file);
        let v = Vehicle::load(&path).unwrap();
        let layout = hmauv_alloc::Layout::from_vehicle(v.params(), file).expect("thrusters");
        let model = ThrusterModel::from_layout(&layout).unwrap();
        let m = model.thrusters.len();
        let mut nmpc = Nmpc::new(v, model, NmpcConfig::default()).unwrap();
        let meas = Measurement::from_euler(
            NedPose(Vector6::new(0.0, 0.1, 1.1, 0.05, 0.0, 0.2)),
            BodyVelocity(Vector6::new(0.1, 0.0, 0.0, 0.0, 0.1, 0.0)),
        );
        let (thrust, tilt) = (vec![1.0; m], vec![0.1; m]);
        let thr = crate::common::state(&thrust, &tilt);
        nmpc.set_problem(0.0, &Hold, &meas, &thr).unwrap();
        let n = nmpc.stages() * nmpc.vars_per_stage();
        let z1: Vec<f64> = (0..n).map(|j| 0.3 * (j as f64 * 0.7).sin()).collect();
        let z2: Vec<f64> = z1.iter().map(|v| v * 0.9).collect();
        let mut grad = vec![0.0; n];
        nmpc.cost_gradient(&z1, &mut grad).unwrap();
        let (sink, allocations) = hmauv_testkit::alloc_count::allocations_in(|| {
            let mut sink = 0.0;
            for k in 0..100 {
                let z = if k % 2 == 0 { &z2 } else { &z1 };
                sink += nmpc.cost_gradient(z, &mut grad).unwrap();
            }
            sink
        });
        assert!(sink.is_finite());
        assert_eq!(
            allocations, 0,
            "{file}: {allocations} allocations in 100 evaluations"
        );
    }
}
