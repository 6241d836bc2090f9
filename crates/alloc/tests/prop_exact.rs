//! `exact` reproduces τ.

#![allow(clippy::needless_range_loop)] // index loops over the 3 thrusters / 6 DOF read best

mod common;

use hmauv_alloc::{Allocator, Exact, ThrustComponents, ThrusterLayout};
use proptest::prelude::*;

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(256))]

    /// Invariant: B·u(τ) = τ, u rebuilt from the *polar* commands
    /// (f cos α, f sin α). Tolerance: the backward error of u = B⁻¹τ is
    /// ≲ c·cond₂(B)·ε·‖τ‖ with cond₂(B) ≈ 9.0 for the default layout and
    /// ε = 2.2e-16; the polar round trip adds a few ulp; so the relative
    /// residual is ~1e-14 at worst. 1e-12 leaves two decades of margin yet
    /// fails for any wrong entry of B⁻¹ (which gives O(1) errors).
    #[test]
    fn prop_exact_reproduces_tau(
        v in proptest::array::uniform6(-1.0f64..1.0),
        log_scale in -3.0f64..3.0,
        tilt in proptest::array::uniform3(-3.0f64..3.0),
    ) {
        let s = 10f64.powf(log_scale);
        let tau = common::wrench([40.0 * s * v[0], 40.0 * s * v[1], 40.0 * s * v[2],
                                  6.0 * s * v[3], 6.0 * s * v[4], 6.0 * s * v[5]]);
        let layout = ThrusterLayout::hm_auv();
        let mut ex = Exact::new(layout.clone());
        let a = ex.allocate(&tau, &tilt).unwrap();
        let u = ThrustComponents::from_polar(&a.thrust_n, &a.tilt_rad);
        let produced = layout.matrix().wrench(&u);
        let rel = (produced.0 - tau.0).norm() / tau.0.norm();
        prop_assert!(rel <= 1e-12, "relative residual {rel:e}");
        prop_assert!(a.thrust_n.iter().all(|f| *f >= 0.0));
    }
}

#[test]
fn val_exact_refuses_non_finite_input() {
    let mut ex = Exact::new(ThrusterLayout::hm_auv());
    let tau = common::wrench([0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]);
    assert!(ex.allocate(&tau, &[0.0; 3]).is_err());
    let tau = common::wrench([1.0; 6]);
    assert!(ex.allocate(&tau, &[0.0, f64::INFINITY, 0.0]).is_err());
}

#[test]
fn val_exact_pure_heave_by_hand() {
    // Z = 11: moment-free split a_s = x_t/(2(x_t − x_s)) = 0.45/1.1 on each
    // side thruster, a_t = x_s/(x_s − x_t) = 0.1/0.55 on the tail (hand), all
    // pushing down (tilt +π/2).
    let mut ex = Exact::new(ThrusterLayout::hm_auv());
    let a = ex
        .allocate(&common::wrench([0.0, 0.0, 11.0, 0.0, 0.0, 0.0]), &[0.0; 3])
        .unwrap();
    approx::assert_relative_eq!(a.thrust_n[0], 4.5, max_relative = 1e-12);
    approx::assert_relative_eq!(a.thrust_n[1], 4.5, max_relative = 1e-12);
    approx::assert_relative_eq!(a.thrust_n[2], 2.0, max_relative = 1e-12);
    for t in a.tilt_rad {
        approx::assert_relative_eq!(t, core::f64::consts::FRAC_PI_2, max_relative = 1e-12);
    }
}
