//! The actuator tracks: one convention (signed thrust, continuous tilt)
//! that keeps every sample's force.

use std::f64::consts::PI;

use hmauv_plot::{actuator_tracks, tilt_rate_rad_s};
use proptest::prelude::*;

use crate::common::{Row, hm_auv, row};

/// The force components (f cos α, f sin α) of a thruster.
fn force(f: f64, alpha: f64) -> (f64, f64) {
    (f * alpha.cos(), f * alpha.sin())
}

proptest! {
    #![proptest_config(hmauv_testkit::proptest_config(64))]

    /// Whatever representation a log uses (an allocator's f ≥ 0 with α
    /// anywhere on the circle, or a signed f), each track sample is the
    /// same force, and consecutive tilts differ by at most π/2 (no false
    /// jump). A track that dropped the sign flip, or moved α by 2π instead
    /// of π, fails the first; one that kept the raw α fails the second.
    #[test]
    fn prop_tracks_keep_the_force_and_never_jump(
        steps in proptest::collection::vec((-40.0_f64..40.0, -3.0 * PI..3.0 * PI), 2..60)
    ) {
        let layout = hm_auv();
        let log: Vec<Row> = steps
            .iter()
            .enumerate()
            .map(|(k, &(f, a))| row(0.1 * k as f64, 0.0, &[f, f, f], &[a, a, a]))
            .collect();
        let tracks = actuator_tracks(&log, &layout);
        prop_assert_eq!(tracks.len(), 3);
        for tr in &tracks {
            for (k, &(f, a)) in steps.iter().enumerate() {
                let (x0, y0) = force(f, a);
                let (x1, y1) = force(tr.thrust_n[k], tr.tilt_rad[k]);
                // Rounding of α + kπ with |k| ≤ a few: 1e-12 of the 40 N scale.
                prop_assert!((x0 - x1).abs() < 1e-9 && (y0 - y1).abs() < 1e-9);
                if k > 0 {
                    prop_assert!((tr.tilt_rad[k] - tr.tilt_rad[k - 1]).abs() <= PI / 2.0 + 1e-12);
                }
            }
        }
    }
}

/// An exact allocation's α jumps by π where the asked force passes through
/// zero (f ≥ 0): the track shows a continuous tilt and the thrust changing
/// sign, and the tilt rate stays that of the servo's motion.
#[test]
fn val_a_pi_jump_shows_as_a_sign_change() {
    let layout = hm_auv();
    let mut log = Vec::new();
    for k in 0..20 {
        let t = 0.1 * k as f64;
        // The asked force (1 − t) ê_a at a slowly turning α = 0.05 t.
        let fa = 1.0 - t;
        let (f, a) = if fa >= 0.0 {
            (fa, 0.05 * t)
        } else {
            (-fa, 0.05 * t + PI)
        };
        log.push(row(t, 0.0, &[f, 0.0, 0.0], &[a, 0.0, 0.0]));
    }
    let tr = &actuator_tracks(&log, &layout)[0];
    for k in 0..20 {
        let t = 0.1 * k as f64;
        assert!((tr.tilt_rad[k] - 0.05 * t).abs() < 1e-12, "tilt at t = {t}");
        assert!(
            (tr.thrust_n[k] - (1.0 - t)).abs() < 1e-12,
            "thrust at t = {t}"
        );
    }
    let rate = tilt_rate_rad_s(tr);
    assert_eq!(rate[0].to_bits(), 0.0_f64.to_bits());
    for r in &rate[1..] {
        assert!((r - 0.05).abs() < 1e-9, "rate {r}");
    }
}
