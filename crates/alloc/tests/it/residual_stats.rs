//! Measures ‖B u − τ‖/‖τ‖ over 10 000 seeded random wrenches.
//!
//! `cargo test -p hmauv-alloc --release -- --nocapture residual` prints the
//! numbers. Wrenches: uniform, |X|,|Y|,|Z| ≤ 40 N, |K|,|M|,|N| ≤ 6 N·m,
//! ChaCha8 stream 0 of seed 3.

use crate::common;

use hmauv_alloc::{AsPublished, Constrained, Exact, Layout, PaperCorrected, residual_stats};
use hmauv_random::WrenchBox;

const N: usize = 10_000;
const SEED: u64 = 3;

#[test]
fn val_residual_statistics() {
    let layout = Layout::hm_auv();
    let dist = WrenchBox::default();
    let ap = residual_stats(
        &mut AsPublished::new(&layout).unwrap(),
        dist.samples(SEED, N),
    )
    .unwrap();
    let pc = residual_stats(
        &mut PaperCorrected::new(&layout).unwrap(),
        dist.samples(SEED, N),
    )
    .unwrap();
    let ex = residual_stats(
        &mut Exact::new(layout.clone()).unwrap(),
        dist.samples(SEED, N),
    )
    .unwrap();
    // A layout off the paper's idealisation: side thrusters 5 cm below CO,
    // tail 3 cm above it and 2 cm to starboard.
    let off = common::modified(|i, s| match i {
        2 => s.position_m = [-0.45, 0.02, -0.03],
        _ => s.position_m[2] = 0.05,
    });
    let pc_off = residual_stats(
        &mut PaperCorrected::new(&off.clone()).unwrap(),
        dist.samples(SEED, N),
    )
    .unwrap();
    let ap_off =
        residual_stats(&mut AsPublished::new(&off).unwrap(), dist.samples(SEED, N)).unwrap();
    println!("as_published    (default): {ap}");
    println!("paper_corrected (default): {pc}");
    println!("exact           (default): {ex}");
    // Constrained with dt = 0.5 s (Δ = π: any tilt reachable), so only the
    // ±40 N thrust limits bind: how much of the box is attainable.
    let co = residual_stats(
        &mut Constrained::new(layout.clone(), 0.5).unwrap(),
        dist.samples(SEED, N),
    )
    .unwrap();
    println!("constrained     (default, dt = 0.5 s): {co}");
    println!("as_published    (offset) : {ap_off}");
    println!("paper_corrected (offset) : {pc_off}");

    // The printed formulas do fail often, and are far off when they do not.
    assert!(ap.nan_rate > 0.05 && ap.nan_rate < 1.0, "{ap}");
    assert!(ap.median > 0.1, "{ap}");
    // The corrected superposition is exact on the symmetric planar default...
    assert_eq!(pc.nan_count, 0);
    assert!(pc.max < 1e-13, "{pc}");
    assert!(ex.max < 1e-13, "{ex}");
    // W = I here, so the zero command (residual 1) bounds the QP optimum;
    // 1e-6 covers the solver tolerance.
    assert!(co.nan_count == 0 && co.max <= 1.0 + 1e-6, "{co}");
    // ... and not off it (ignored z/asymmetry couplings), yet far better than
    // as published.
    assert!(
        pc_off.median > 1e-6 && pc_off.median < ap.median,
        "{pc_off}"
    );
}

#[test]
fn regress_stats_deterministic() {
    // Same seed → same numbers, bit for bit (ChaCha8, no global state).
    let layout = Layout::hm_auv();
    let dist = WrenchBox::default();
    let a = residual_stats(
        &mut AsPublished::new(&layout).unwrap(),
        dist.samples(9, 500),
    )
    .unwrap();
    let b = residual_stats(
        &mut AsPublished::new(&layout).unwrap(),
        dist.samples(9, 500),
    )
    .unwrap();
    assert_eq!(a.nan_count, b.nan_count);
    assert!(a.mean.to_bits() == b.mean.to_bits() && a.max.to_bits() == b.max.to_bits());
}
