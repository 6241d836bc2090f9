//! The workspace's seeded random numbers: one generator, in one place.
//!
//! Everything random in a run or a measurement — the Monte Carlo draws of a
//! sweep ([`crate::sweep::draw`]), the Gauss–Markov current
//! ([`crate::current`]) and the wrench samples of the allocation residual
//! statistics ([`WrenchBox`], for [`hmauv_alloc::residual_stats`]) — comes
//! from [`SplitMix64`] (Steele, Lea & Flood 2014), so a seed gives the same
//! numbers on every machine, with no global state. Replacing the generator
//! changes every seeded result; it is done here or nowhere.

use hmauv_model::BodyWrench;
use nalgebra::Vector6;

/// SplitMix64 (Steele, Lea & Flood, OOPSLA 2014): a tiny, fast, fully
/// deterministic 64-bit generator; adequate for test-input sampling.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// Seeds the generator.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [−a, a).
    pub fn symmetric(&mut self, a: f64) -> f64 {
        a * (2.0 * self.next_f64() - 1.0)
    }

    /// Standard normal N(0, 1) by Box–Muller, from two uniforms (one value
    /// per pair; the sine half is not kept, so every call draws twice).
    pub fn normal(&mut self) -> f64 {
        // 1 − U keeps the logarithm's argument in (0, 1].
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (core::f64::consts::TAU * u2).cos()
    }
}

/// Half-widths of a uniform box of body wrenches, X Y Z in N, K M N in N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchBox(pub [f64; 6]);

impl Default for WrenchBox {
    /// ±40 N forces (one thruster's limit), ±6 N·m moments (40 N on the
    /// 0.15 m roll arm).
    fn default() -> Self {
        Self([40.0, 40.0, 40.0, 6.0, 6.0, 6.0])
    }
}

impl WrenchBox {
    /// One wrench drawn from the box, components in the order X Y Z K M N.
    pub fn sample(&self, rng: &mut SplitMix64) -> BodyWrench {
        BodyWrench(Vector6::from_fn(|i, _| rng.symmetric(self.0[i])))
    }

    /// `n` wrenches drawn independently from the box by a generator seeded
    /// with `seed`.
    pub fn samples(self, seed: u64, n: usize) -> impl Iterator<Item = BodyWrench> {
        let mut rng = SplitMix64::new(seed);
        (0..n).map(move |_| self.sample(&mut rng))
    }
}
