//! Shared helpers for the integration tests.
#![allow(dead_code)]

use hmauv_alloc::{ThrusterLayout, ThrusterSpec};
use hmauv_model::BodyWrench;
use nalgebra::Vector6;
use proptest::test_runner::{Config, RngSeed};

/// The default layout with every thruster changed by `f`.
pub fn modified(f: impl Fn(usize, &mut ThrusterSpec)) -> ThrusterLayout {
    let mut t = *ThrusterLayout::hm_auv().thrusters();
    for (i, s) in t.iter_mut().enumerate() {
        f(i, s);
    }
    ThrusterLayout::new(t, "<test>").unwrap()
}

/// τ from six numbers.
pub fn wrench(v: [f64; 6]) -> BodyWrench {
    BodyWrench(Vector6::from_column_slice(&v))
}

/// Proptest settings: `cases` cases from a fixed seed, so CI runs exactly
/// the cases a developer ran (a random seed once drew a rare solver stall
/// that no later run could reproduce), and no failure files are written (the
/// failing input is printed). Set `PROPTEST_RNG_SEED` to explore others.
pub fn config(cases: u32) -> Config {
    let seed = std::env::var("PROPTEST_RNG_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0x4855_4d41_5556);
    Config {
        cases,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    }
}
