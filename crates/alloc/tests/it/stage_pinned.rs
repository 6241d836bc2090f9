//! The thruster stage and the actuators on the HM-AUV's three thrusters,
//! pinned bit for bit to the output recorded from the first, three-thruster
//! stage and allocators of the workspace (the stage and allocators of any
//! layout replaced them and were checked against them bit for bit on the
//! same sequences before they were removed).
//!
//! Each run pins the final wrench, thrusts and tilts, the counts, and a
//! 64-bit FNV-1a digest of the bits of every wrench and state along the
//! way, so that a change in any step of any period shows, not only in the
//! last one. The sequences saturate the thrusters, move the servos at
//! their rate limit and land them, and drive the as-published formulas
//! into NaN (350 of 400 periods, held under `hold_last`).
//!
//! The `constrained` pins were recorded again when the allocator began to
//! turn a servo left at zero thrust toward its part of u* instead of
//! holding it (the other allocators' pins are the first stage's); they
//! stay as `QpSolver::Clarabel`'s, and the active-set method that replaced
//! Clarabel as the default has its own.

use hmauv_alloc::{
    ActuatorModel, Actuators, BoxedAllocator, Constrained, Demand, Layout, NanPolicy, QpSolver,
};

use crate::common;

/// FNV-1a over the little-endian bytes of f64 bits.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn add(&mut self, x: f64) {
        for b in x.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// What the three-thruster stage gave after 400 periods of 10 steps of
/// 1 ms (`demand`, `hold_last`).
struct Pinned {
    wrench: [f64; 6],
    thrust_n: [f64; 3],
    tilt_rad: [f64; 3],
    nan_periods: u64,
    limited_periods: u64,
    actuator_limited_periods: u64,
    digest: u64,
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Runs the stage over the pinned sequence (`common::demand`) and compares
/// bit for bit.
fn check(name: &str, allocator: BoxedAllocator, model: ActuatorModel, want: &Pinned) {
    let mut g = common::stage(allocator, model, NanPolicy::HoldLast);
    let mut h = Fnv::new();
    for k in 0..400 {
        let w = g.command(&Demand::Wrench(common::demand(k))).unwrap();
        w.0.iter().for_each(|&x| h.add(x));
        for _ in 0..10 {
            g.wrench().0.iter().for_each(|&x| h.add(x));
            g.advance(0.001).unwrap();
        }
        let s = g.state();
        s.thrust_n
            .iter()
            .chain(s.tilt_rad.iter())
            .for_each(|&x| h.add(x));
    }
    let s = g.state();
    let what = format!("{name} ({model:?})");
    assert_eq!(
        bits(g.wrench().0.as_slice()),
        bits(&want.wrench),
        "{what}: wrench"
    );
    assert_eq!(bits(&s.thrust_n), bits(&want.thrust_n), "{what}: thrust");
    assert_eq!(bits(&s.tilt_rad), bits(&want.tilt_rad), "{what}: tilt");
    assert_eq!(g.nan_periods(), want.nan_periods, "{what}: NaN periods");
    assert_eq!(g.limited_periods(), want.limited_periods, "{what}: limited");
    assert_eq!(
        g.actuator_limited_periods(),
        want.actuator_limited_periods,
        "{what}: actuator-limited"
    );
    assert_eq!(h.0, want.digest, "{what}: digest {:#018x}", h.0);
}

/// [`check`] with ideal and with dynamic actuators, each on a fresh
/// allocator from `make`.
fn check_both(name: &str, make: impl Fn() -> BoxedAllocator, ideal: &Pinned, dynamic: &Pinned) {
    for (model, want) in [
        (ActuatorModel::Ideal, ideal),
        (ActuatorModel::Dynamic, dynamic),
    ] {
        check(name, make(), model, want);
    }
}

const EXACT_IDEAL: Pinned = Pinned {
    wrench: [
        1.4911295861843854,
        -28.81629167609257,
        16.275808022545363,
        3.3543228335473003,
        3.6344027467936546,
        -1.7445712213518352,
    ],
    thrust_n: [51.86373247390819, 48.92422477104832, 30.362984060704242],
    tilt_rad: [0.28406553678385105, -2.980924414479938, 2.8210352652463575],
    nan_periods: 0,
    limited_periods: 0,
    actuator_limited_periods: 0,
    digest: 0x604a4a5c1874ad58,
};

const EXACT_DYNAMIC: Pinned = Pinned {
    wrench: [
        53.28861072964466,
        15.917277364234494,
        -8.329827085127288,
        -3.4019693598893497,
        11.185075048953259,
        -4.751959671978437,
    ],
    thrust_n: [31.097660061302456, 34.75236417869992, 24.650088812052232],
    tilt_rad: [-0.9293171963984221, -0.06438567316672489, 0.868818689735864],
    nan_periods: 0,
    limited_periods: 0,
    actuator_limited_periods: 400,
    digest: 0xffed36a9f0449d9c,
};

#[test]
fn regress_exact_stage_on_three_thrusters() {
    check_both("exact", common::exact, &EXACT_IDEAL, &EXACT_DYNAMIC);
}

const CONSTRAINED_IDEAL: Pinned = Pinned {
    wrench: [
        1.2557509648526697,
        -15.117668816714978,
        13.94194010974373,
        3.563755950562443,
        -12.856708819670528,
        -1.1873628320580067,
    ],
    thrust_n: [-39.999999999598195, -26.58426526622566, -25.746621612689548],
    tilt_rad: [-2.320683730662407, -0.20886546580526844, 0.9432368800523481],
    nan_periods: 0,
    limited_periods: 400,
    actuator_limited_periods: 0,
    digest: 0xe22ec41017e7ae64,
};

const CONSTRAINED_DYNAMIC: Pinned = Pinned {
    wrench: [
        12.788977959270616,
        2.094425860374911,
        14.589315735694957,
        1.8556440899430575,
        0.12916321452380441,
        -2.3873536731174614,
    ],
    thrust_n: [-16.4485561935307, 1.613349006214662, 3.567065840800282],
    tilt_rad: [-2.3206901701939175, -0.2088761088938731, 0.9432547692018654],
    nan_periods: 0,
    limited_periods: 400,
    actuator_limited_periods: 400,
    digest: 0x85ffda51c28908fe,
};

/// `constrained` with Clarabel (its pins) and with the active-set method
/// (its own).
#[test]
fn regress_constrained_stage_on_three_thrusters() {
    check_both(
        "constrained",
        || {
            Box::new(
                Constrained::new(Layout::hm_auv(), 0.01)
                    .unwrap()
                    .with_solver(QpSolver::Clarabel),
            )
        },
        &CONSTRAINED_IDEAL,
        &CONSTRAINED_DYNAMIC,
    );
    check_both(
        "constrained",
        common::constrained,
        &ACTIVE_SET_IDEAL,
        &ACTIVE_SET_DYNAMIC,
    );
}

/// `constrained` with its default solver, the active-set method (recorded
/// when it replaced Clarabel, whose pins above it keeps as
/// `QpSolver::Clarabel`). Given the same τ and tilts the two agree to
/// 2e-6·‖τ‖ in every period of this sequence (Clarabel's 1e-10 objective
/// tolerance), but fed back through the servos over 400 periods the
/// trajectories part.
const ACTIVE_SET_IDEAL: Pinned = Pinned {
    wrench: [
        1.260794826216923,
        -13.721811464634163,
        13.14794050890971,
        3.236592667850557,
        -12.48461440405249,
        -2.3454485249812578,
    ],
    thrust_n: [-40.0, -28.398588019340362, -24.509875895027452],
    tilt_rad: [-2.382966660409473, -0.2107108934717732, 0.9765936628358709],
    nan_periods: 0,
    limited_periods: 399,
    actuator_limited_periods: 0,
    digest: 0x2dfb8c4a1e180c81,
};

const ACTIVE_SET_DYNAMIC: Pinned = Pinned {
    wrench: [
        11.079470277788444,
        2.9163359638665227,
        13.737295337533062,
        1.472834228036631,
        1.0002244365231459,
        -2.695235275634925,
    ],
    thrust_n: [-13.984020065379134, 0.951158777453621, 5.2091542524687675],
    tilt_rad: [
        -2.3829666604094712,
        -0.21071089347177308,
        0.9765936628358709,
    ],
    nan_periods: 0,
    limited_periods: 399,
    actuator_limited_periods: 400,
    digest: 0xf6a12e8a987de572,
};

const AS_PUBLISHED_IDEAL: Pinned = Pinned {
    wrench: [
        24.692851764620922,
        9.323549318302144,
        43.0602705106307,
        -5.760911748570491,
        -9.852562755145566,
        -7.64610262515705,
    ],
    thrust_n: [24.960778374108752, 45.78327336924593, 13.734188662854637],
    tilt_rad: [0.2997059128296, 1.5523444122799894, -0.8245915403643723],
    nan_periods: 350,
    limited_periods: 0,
    actuator_limited_periods: 0,
    digest: 0x9ded67a61bbb3cd1,
};

const AS_PUBLISHED_DYNAMIC: Pinned = Pinned {
    wrench: [
        69.28333047496051,
        10.37720083434805,
        10.136689723891973,
        2.279060876242787,
        1.6594458699692922,
        -4.213789015052399,
    ],
    thrust_n: [34.6671736080778, 36.49989465292323, 11.458967090347805],
    tilt_rad: [0.2997059128296, -0.1362746411226844, 0.4380122651711722],
    nan_periods: 350,
    limited_periods: 0,
    actuator_limited_periods: 396,
    digest: 0x25debf342c27d389,
};

#[test]
fn regress_as_published_stage_on_three_thrusters() {
    check_both(
        "as_published",
        common::as_published,
        &AS_PUBLISHED_IDEAL,
        &AS_PUBLISHED_DYNAMIC,
    );
}

const PAPER_CORRECTED_IDEAL: Pinned = Pinned {
    wrench: [
        1.4911295861843854,
        -28.816291676092565,
        16.27580802254536,
        3.354322833547301,
        3.634402746793654,
        -1.7445712213518387,
    ],
    thrust_n: [51.8637324739082, 48.92422477104833, 30.362984060704242],
    tilt_rad: [0.28406553678385105, -2.980924414479938, 2.8210352652463575],
    nan_periods: 0,
    limited_periods: 0,
    actuator_limited_periods: 0,
    digest: 0x3f4ef18b26d5cfb6,
};

/// With dynamic actuators the corrected formulas end where `exact` does, bit
/// for bit (final wrench, thrusts, tilts and counts, as recorded); only the
/// path differs (the digest).
const PAPER_CORRECTED_DYNAMIC: Pinned = Pinned {
    digest: 0x9385464a557ce148,
    ..EXACT_DYNAMIC
};

#[test]
fn regress_paper_corrected_stage_on_three_thrusters() {
    check_both(
        "paper_corrected",
        common::paper_corrected,
        &PAPER_CORRECTED_IDEAL,
        &PAPER_CORRECTED_DYNAMIC,
    );
}

/// The actuators alone under 300 commands that saturate, move the servos
/// at their rate limit and land them, with steps of 10 ms and 2 ms (the
/// decay factors recomputed when dt changes).
#[test]
fn regress_actuators_on_three_thrusters() {
    let mut act = Actuators::new(Layout::hm_auv());
    let mut h = Fnv::new();
    for k in 0..300 {
        let s = k as f64 * 0.05;
        let thrust = [
            50.0 * s.sin(),
            -45.0 * (1.3 * s).cos(),
            20.0 * (0.7 * s).sin(),
        ];
        let tilt = [3.0 * s.cos(), -2.5 * (0.4 * s).sin(), 3.1 * (1.7 * s).sin()];
        let dt = if k % 3 == 0 { 0.01 } else { 0.002 };
        act.step(&common::command(&thrust, &tilt), dt).unwrap();
        let st = act.state();
        st.thrust_n
            .iter()
            .chain(st.tilt_rad.iter())
            .for_each(|&x| h.add(x));
        act.produced_wrench().0.iter().for_each(|&x| h.add(x));
    }
    let st = act.state();
    assert_eq!(
        bits(act.produced_wrench().0.as_slice()),
        bits(&[
            19.592175195371755,
            6.112319450054413,
            -14.707266757046163,
            4.1239161852348785,
            1.1505708632111011,
            -8.720296045349416,
        ])
    );
    assert_eq!(
        bits(&st.thrust_n),
        bits(&[30.438163943535546, -23.131917136351937, -6.139974852500851])
    );
    assert_eq!(
        bits(&st.tilt_rad),
        bits(&[0.22139042895499947, 1.1188029568826838, 3.0466448683882748])
    );
    assert_eq!(h.0, 0x8a2ca5f00a69a62c, "digest {:#018x}", h.0);
}
