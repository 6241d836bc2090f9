//! `Controller::update` allocates nothing: a counting global allocator
//! around many calls of each controller (errors included: `ControlError` is
//! `Copy`).

use hmauv_control::{
    AntiWindup, Controller, Measurement, Pid, PidConfig, PidFeedforward, PidGains, PoleDesign,
    Reference, SlidingMode, SlidingModeGains,
};
use hmauv_model::hydro::{SpheroidSpec, from_spheroid};
use hmauv_model::{BodyVelocity, NedPose, NedPoseAccel, NedPoseRate, Vehicle};
use nalgebra::Vector6;

#[global_allocator]
static GLOBAL: hmauv_testkit::alloc_count::Counting = hmauv_testkit::alloc_count::Counting;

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
