//! # hmauv-random
//!
//! The workspace's seeded random numbers: one generator, in one place.
//!
//! Everything random in a run or a measurement — the Monte Carlo draws of a
//! sweep (`hmauv_scenarios`' sweep draws), the Gauss–Markov current
//! (`hmauv_scenarios`' current model) and the wrench samples of the allocation residual
//! statistics ([`WrenchBox`], for `hmauv_alloc::residual_stats`) — comes
//! from [`Stream`]: ChaCha with 8 rounds (`rand_chacha::ChaCha8Rng`,
//! Bernstein 2008), keyed by a 64-bit seed and numbered by a 64-bit stream
//! id. Distinct stream ids of one seed are distinct keystreams of the cipher
//! (2⁶⁴ streams of 2⁷⁰ bytes each), so run i's numbers depend on (seed, i)
//! alone and never repeat another run's — which a hand-seeded generator
//! (seed ⊕ f(i) into a counter-based mixer) does not guarantee. A seed gives
//! the same numbers on every machine, with no global state. Replacing the
//! generator changes every seeded result; it is done here or nowhere.

use hmauv_model::BodyWrench;
use nalgebra::Vector6;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// One seeded stream of random numbers (module docs).
#[derive(Debug, Clone)]
pub struct Stream {
    rng: ChaCha8Rng,
}

impl Stream {
    /// Stream `id` of `seed`. The 64-bit seed is expanded to ChaCha's
    /// 256-bit key by `SeedableRng::seed_from_u64` (PCG32, as documented by
    /// `rand_core`); `id` is ChaCha's stream number.
    pub fn new(seed: u64, id: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(id);
        Self { rng }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// Uniform in [0, 1) with 53 random bits (`rand`'s `StandardUniform`
    /// for `f64`: the high 53 bits of a `u64` × 2⁻⁵³).
    pub fn next_f64(&mut self) -> f64 {
        self.rng.random::<f64>()
    }

    /// Uniform in [−a, a).
    pub fn symmetric(&mut self, a: f64) -> f64 {
        a * (2.0 * self.next_f64() - 1.0)
    }

    /// Uniform in [lo, hi) (lo when lo = hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Standard normal N(0, 1) (`rand_distr::StandardNormal`, the ziggurat
    /// method of Marsaglia & Tsang 2000).
    pub fn normal(&mut self) -> f64 {
        self.rng.sample(StandardNormal)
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
    pub fn sample(&self, rng: &mut Stream) -> BodyWrench {
        BodyWrench(Vector6::from_fn(|i, _| rng.symmetric(self.0[i])))
    }

    /// `n` wrenches drawn independently from the box by stream 0 of `seed`.
    pub fn samples(self, seed: u64, n: usize) -> impl Iterator<Item = BodyWrench> {
        let mut rng = Stream::new(seed, 0);
        (0..n).map(move |_| self.sample(&mut rng))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Same (seed, id) → the same numbers bit for bit; another id or seed →
    /// other numbers (a stream is not a shifted copy of another: none of
    /// the first 1000 values of stream 1 occurs among the first 1000 of
    /// stream 0).
    #[test]
    fn val_streams_reproducible_and_distinct() {
        let take = |seed, id| {
            let mut s = Stream::new(seed, id);
            (0..1000).map(|_| s.next_u64()).collect::<Vec<_>>()
        };
        assert_eq!(take(1, 0), take(1, 0));
        let a: std::collections::HashSet<u64> = take(1, 0).into_iter().collect();
        assert!(take(1, 1).iter().all(|v| !a.contains(v)));
        assert!(take(2, 0).iter().all(|v| !a.contains(v)));
    }
}
