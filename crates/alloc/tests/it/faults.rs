//! Thruster and servo faults in the thruster stage: what each fault
//! delivers of its commands (by hand), and what an allocator told of it
//! does (the others cover the wrench, the lost directions named).

// The zeros compared are exact by construction: a lost thruster is
// commanded 0, a stuck servo holds its own angle, the canonical basis
// rounds below 1e-12 to 0.
#![allow(clippy::float_cmp)]

use approx::assert_relative_eq;
use hmauv_alloc::{
    ActuatorModel, Allocator, Constrained, Demand, Exact, Fault, FaultError, FaultKind, Layout,
    NanPolicy, ThrusterStage,
};

use crate::common::{self, wrench};

/// The BlueROV2 Heavy's stage behind `constrained` (10 ms period) with
/// actuators `model`.
fn rov_stage(model: ActuatorModel) -> ThrusterStage {
    let layout = common::bluerov2();
    let a = Box::new(Constrained::new(layout.clone(), 0.01).unwrap());
    ThrusterStage::new(a, layout, model, NanPolicy::Fail).unwrap()
}

/// Holds `cmd` for `steps` steps of 1 ms.
fn hold(stage: &mut ThrusterStage, thrust: &[f64], tilt: &[f64], steps: usize) {
    stage
        .command(&Demand::Commands(common::command(thrust, tilt)))
        .unwrap();
    for _ in 0..steps {
        stage.advance(0.001).unwrap();
    }
}

/// By hand, on the HM-AUV's three thrusters (lag 0.1 s, servos 2π rad/s):
/// a lost thruster's thrust decays to zero with its lag, a stuck one goes
/// to its thrust whatever it is commanded, a degraded one delivers k times
/// its clamped command, a stuck servo holds its angle, and a slowed one
/// turns at k times its rate. Would catch a fault applied to the wrong
/// thruster, to the command the autopilot sees instead of the one the
/// plant acts on, or a degraded command scaled before its clamp.
#[test]
fn val_each_fault_delivers_as_stated() {
    let mut st = common::exact_stage(ActuatorModel::Dynamic, NanPolicy::Fail);
    let faults = [
        Fault {
            thruster: 0,
            kind: FaultKind::Lost,
        },
        Fault {
            thruster: 1,
            kind: FaultKind::Degraded { efficiency: 0.5 },
        },
        Fault {
            thruster: 2,
            kind: FaultKind::StuckThrust { thrust_n: 7.0 },
        },
    ];
    hold(&mut st, &[10.0, 10.0, 10.0], &[0.0; 3], 3000);
    for f in &faults {
        st.strike(f).unwrap();
    }
    // 60 N on thruster 1 clamps to 40, then halves: 20.
    hold(&mut st, &[10.0, 60.0, -30.0], &[0.0; 3], 3000);
    let s = st.state();
    assert!(s.thrust_n[0].abs() < 1e-9, "lost: {}", s.thrust_n[0]);
    assert_relative_eq!(s.thrust_n[1], 20.0, max_relative = 1e-9);
    assert_relative_eq!(s.thrust_n[2], 7.0, max_relative = 1e-9);
    // Servos: thruster 0 stuck where it stands (0), thruster 1 at a
    // quarter of its 2π rad/s, the tail at its full rate.
    st.strike(&Fault {
        thruster: 0,
        kind: FaultKind::ServoStuck { tilt_rad: None },
    })
    .unwrap();
    st.strike(&Fault {
        thruster: 1,
        kind: FaultKind::ServoSlowed { rate_scale: 0.25 },
    })
    .unwrap();
    hold(&mut st, &[10.0; 3], &[1.0, 1.0, 1.0], 100);
    let s = st.state();
    assert_eq!(s.tilt_rad[0], 0.0, "stuck");
    assert_relative_eq!(
        s.tilt_rad[1],
        0.25 * core::f64::consts::TAU * 0.1,
        max_relative = 1e-9
    );
    // The tail at its full rate: 2π rad/s × 0.1 s, short of its command.
    assert_relative_eq!(
        s.tilt_rad[2],
        core::f64::consts::TAU * 0.1,
        max_relative = 1e-9
    );
}

/// Ideal actuators act on the delivered commands at once: the wrench is B
/// u of what the faults deliver, not the allocation's. Would catch the
/// ideal path keeping the allocation's produced wrench after a fault.
#[test]
fn val_ideal_actuators_deliver_the_faults_commands() {
    let mut st = common::exact_stage(ActuatorModel::Ideal, NanPolicy::Fail);
    st.strike(&Fault {
        thruster: 2,
        kind: FaultKind::Lost,
    })
    .unwrap();
    let tau = wrench([5.0, 3.0, 2.0, 0.1, 0.2, 0.3]);
    st.command(&Demand::Wrench(tau)).unwrap();
    let s = st.state();
    assert_eq!(s.thrust_n[2], 0.0);
    let want = Layout::hm_auv().commanded_wrench(&s.thrust_n, &s.tilt_rad);
    assert_eq!(st.wrench(), want);
    assert!(
        (st.wrench().0 - tau.0).norm() > 1e-3,
        "the tail's share is missing"
    );
}

/// Told of a lost thruster, the BlueROV2 Heavy's constrained allocator
/// never commands it and the other seven still produce every small wrench
/// (rank 6 with two spares; to the QP's 1e-6). Would catch a report that
/// leaves the allocator as it was.
#[test]
fn val_reported_loss_is_covered_by_the_others() {
    let mut st = rov_stage(ActuatorModel::Ideal);
    st.strike(&Fault {
        thruster: 0,
        kind: FaultKind::Lost,
    })
    .unwrap();
    let layout = st.report(0).unwrap();
    assert!(layout.is_failed(0));
    assert_eq!(layout.working_actuation().rank(), 6);
    for k in 0..20 {
        let tau = common::demand(k);
        let small = wrench(std::array::from_fn(|i| tau.0[i] * 0.1));
        st.command(&Demand::Wrench(small)).unwrap();
        assert_eq!(st.state().thrust_n[0], 0.0);
        let rel = (st.wrench().0 - small.0).norm() / small.0.norm();
        assert!(rel < 1e-6, "period {k}: relative residual {rel:e}");
    }
}

/// Told of a thruster stuck at 5 N, the allocator takes its wrench off
/// each demand: the stuck thrust and the others' together produce the
/// demand. Told of a degraded one, it commands it 1/k of its share, and
/// the plant delivers the share. Would catch the stuck wrench not taken
/// off, or a degraded command not divided.
#[test]
fn val_reported_stuck_and_degraded_are_compensated() {
    for kind in [
        FaultKind::StuckThrust { thrust_n: 5.0 },
        FaultKind::Degraded { efficiency: 0.5 },
    ] {
        let mut st = rov_stage(ActuatorModel::Ideal);
        st.strike(&Fault { thruster: 2, kind }).unwrap();
        st.report(2).unwrap();
        let tau = wrench([8.0, -4.0, 6.0, 0.3, -0.2, 0.4]);
        st.command(&Demand::Wrench(tau)).unwrap();
        let rel = (st.wrench().0 - tau.0).norm() / tau.0.norm();
        assert!(rel < 1e-6, "{kind:?}: relative residual {rel:e}");
    }
}

/// The HM-AUV without its tail keeps four force components: rank 4, the
/// sway force Y and a heave–pitch combination lost (the side thrusters
/// tilt about body y), and `exact` never commands the failed thruster.
/// Would catch a failed thruster left in the pseudo-inverse.
#[test]
fn val_hm_auv_without_its_tail() {
    let failed = Layout::hm_auv().with_thrust_limits(2, 0.0, 0.0).unwrap();
    let a = failed.working_actuation();
    assert_eq!(a.rank(), 4);
    assert_eq!(a.unreachable()[0], [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    let mut e = Exact::new(Layout::hm_auv())
        .unwrap()
        .reconfigured(failed)
        .unwrap();
    for k in 0..10 {
        let out = e.allocate(&common::demand(k), &common::ZERO_TILTS).unwrap();
        assert_eq!(out.thrust_n[2], 0.0, "period {k}");
    }
}

/// Faults a layout cannot suffer are refused by name.
#[test]
fn val_bad_faults_are_refused() {
    let l = Layout::hm_auv();
    let check = |thruster, kind| Fault { thruster, kind }.check(&l);
    assert!(matches!(
        check(3, FaultKind::Lost),
        Err(FaultError::NoThruster { index: 3, .. })
    ));
    for (kind, quantity) in [
        (FaultKind::Degraded { efficiency: 1.5 }, "efficiency"),
        (
            FaultKind::Degraded {
                efficiency: f64::NAN,
            },
            "efficiency",
        ),
        (FaultKind::StuckThrust { thrust_n: 41.0 }, "thrust_n"),
        (FaultKind::ServoSlowed { rate_scale: 0.0 }, "rate_scale"),
        (
            FaultKind::ServoStuck {
                tilt_rad: Some(f64::INFINITY),
            },
            "tilt_rad",
        ),
    ] {
        match check(0, kind) {
            Err(FaultError::Invalid { quantity: q, .. }) => assert_eq!(q, quantity),
            other => panic!("{kind:?}: {other:?}"),
        }
    }
    // A limited servo refuses an angle beyond its range.
    let limited = common::modified(|_, s| s.tilt_range_rad = Some([-1.0, 1.0]));
    let f = Fault {
        thruster: 0,
        kind: FaultKind::ServoStuck {
            tilt_rad: Some(1.5),
        },
    };
    assert!(matches!(
        f.check(&limited),
        Err(FaultError::Invalid {
            quantity: "tilt_rad",
            ..
        })
    ));
    // The BlueROV2's fixed thrusters have no servo.
    let f = Fault {
        thruster: 0,
        kind: FaultKind::ServoSlowed { rate_scale: 0.5 },
    };
    assert!(matches!(
        f.check(&common::bluerov2()),
        Err(FaultError::NoServo { .. })
    ));
}
