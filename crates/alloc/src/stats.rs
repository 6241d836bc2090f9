//! Residual statistics of an allocator over seeded random wrenches
//! (issue 3 §5), reusable by the report crate.
//!
//! The wrenches are drawn independently and uniformly from the box
//! [`WrenchBox`] (default: |X|, |Y|, |Z| ≤ 40 N — one thruster's limit —
//! and |K|, |M|, |N| ≤ 6 N·m — 40 N on the 0.15 m roll arm) by a SplitMix64
//! generator (Steele, Lea & Flood 2014), so a seed gives the same wrenches
//! on every machine. The residual is ‖B u − τ‖₂ / ‖τ‖₂ (unweighted, N and
//! N·m mixed), u from the allocator's thrust and tilt commands. NaN results
//! are counted and excluded from the residual statistics.

use hmauv_model::BodyWrench;
use nalgebra::Vector6;

use crate::allocation::{AllocError, Allocator, relative_residual};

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
}

/// Half-widths of the uniform wrench box, X Y Z in N, K M N in N·m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchBox(pub [f64; 6]);

impl Default for WrenchBox {
    /// ±40 N forces, ±6 N·m moments (module docs).
    fn default() -> Self {
        Self([40.0, 40.0, 40.0, 6.0, 6.0, 6.0])
    }
}

impl WrenchBox {
    /// One wrench drawn from the box.
    pub fn sample(&self, rng: &mut SplitMix64) -> BodyWrench {
        BodyWrench(Vector6::from_fn(|i, _| rng.symmetric(self.0[i])))
    }
}

/// Summary of relative residuals over a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResidualStats {
    /// Number of wrenches drawn.
    pub n: usize,
    /// How many allocations contained NaN.
    pub nan_count: usize,
    /// nan_count / n.
    pub nan_rate: f64,
    /// Mean relative residual over the non-NaN allocations.
    pub mean: f64,
    /// Median (nearest-rank, lower) over the non-NaN allocations.
    pub median: f64,
    /// 95th percentile (nearest rank).
    pub p95: f64,
    /// Largest.
    pub max: f64,
}

impl core::fmt::Display for ResidualStats {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "n = {}, NaN {} ({:.2} %), residual mean {:.4e}, median {:.4e}, p95 {:.4e}, max {:.4e}",
            self.n,
            self.nan_count,
            100.0 * self.nan_rate,
            self.mean,
            self.median,
            self.p95,
            self.max
        )
    }
}

/// Allocates `n` wrenches from `dist` (seeded with `seed`, current tilts
/// zero) and summarises ‖B u − τ‖/‖τ‖ (module docs). Residual fields are
/// NaN if every allocation was NaN.
pub fn residual_stats(
    allocator: &mut dyn Allocator,
    n: usize,
    seed: u64,
    dist: &WrenchBox,
) -> Result<ResidualStats, AllocError> {
    let mut rng = SplitMix64::new(seed);
    let mut res = Vec::with_capacity(n);
    let mut nan_count = 0;
    for _ in 0..n {
        let tau = dist.sample(&mut rng);
        let a = allocator.allocate(&tau, &[0.0; 3])?;
        let r = relative_residual(&tau, &a);
        if a.is_nan() || r.is_nan() {
            nan_count += 1;
        } else {
            res.push(r);
        }
    }
    res.sort_by(f64::total_cmp);
    let k = res.len();
    let rank = |p: f64| -> f64 {
        if k == 0 {
            f64::NAN
        } else {
            res[((p * k as f64).ceil() as usize).clamp(1, k) - 1]
        }
    };
    Ok(ResidualStats {
        n,
        nan_count,
        nan_rate: if n > 0 {
            nan_count as f64 / n as f64
        } else {
            0.0
        },
        mean: if k > 0 {
            res.iter().sum::<f64>() / k as f64
        } else {
            f64::NAN
        },
        median: rank(0.5),
        p95: rank(0.95),
        max: if k > 0 { res[k - 1] } else { f64::NAN },
    })
}
