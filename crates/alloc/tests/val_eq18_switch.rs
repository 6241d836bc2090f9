//! The Eq. 18 switch on the paper's allocators.

use approx::assert_relative_eq;
use hmauv_alloc::{Allocator, AsPublished, PaperCorrected, ThrusterLayout};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;

fn w(v: [f64; 6]) -> BodyWrench {
    BodyWrench(Vector6::from_column_slice(&v))
}

/// With the term (the default and `with_eq18(true)`) the formulas are
/// unchanged bit for bit; without it, at Y = 0 nothing changes either (every
/// Eq. 18 term is proportional to Y).
#[test]
fn val_switch_is_neutral_when_on_or_without_sway() {
    let l = ThrusterLayout::hm_auv();
    let a = AsPublished::new(l.clone()).unwrap();
    let on = AsPublished::new(l.clone()).unwrap().with_eq18(true);
    let off = AsPublished::new(l.clone()).unwrap().with_eq18(false);
    for tau in [
        w([10.0, 3.0, 6.0, 0.1, 0.2, 0.05]),
        w([-4.0, 0.0, 2.0, -0.3, 0.4, 0.1]),
    ] {
        let (fa, ta) = a.formulas(&tau);
        let (fb, tb) = on.formulas(&tau);
        for i in 0..3 {
            assert_eq!(fa[i].to_bits(), fb[i].to_bits());
            assert_eq!(ta[i].to_bits(), tb[i].to_bits());
        }
        if tau.0[1] == 0.0 {
            let (fc, tc) = off.formulas(&tau);
            for i in 0..3 {
                assert_eq!(fa[i].to_bits(), fc[i].to_bits());
                assert_eq!(ta[i].to_bits(), tc[i].to_bits());
            }
        }
    }
}

/// Without the corrected Eq. 18 couple, the sway force's yaw moment about
/// CO (the tail at x₃ produces N = x₃·Y) is no longer cancelled: the produced
/// wrench differs from τ only in N, by exactly x₃·Y (to rounding).
#[test]
fn val_corrected_without_eq18_leaves_tail_yaw() {
    let l = ThrusterLayout::hm_auv();
    let x3 = l.thrusters()[2].position_m[0];
    let mut on = PaperCorrected::new(l.clone()).unwrap();
    let mut off = PaperCorrected::new(l).unwrap().with_eq18(false);
    let tau = w([5.0, 8.0, -3.0, 0.2, 0.1, -0.3]);
    let a = on.allocate(&tau, &[0.0; 3]).unwrap();
    let b = off.allocate(&tau, &[0.0; 3]).unwrap();
    assert_relative_eq!(a.produced.0, tau.0, epsilon = 1e-12);
    let d = b.produced.0 - tau.0;
    for i in 0..5 {
        assert!(d[i].abs() < 1e-12, "component {i} changed by {}", d[i]);
    }
    assert_relative_eq!(d[5].abs(), (x3 * tau.0[1]).abs(), epsilon = 1e-12);
}
