//! Residual statistics of an allocator over a sample of wrenches, reusable
//! by the report crate.
//!
//! The caller supplies the wrenches: this crate draws nothing itself (the
//! workspace's seeded generator and the uniform wrench box live in
//! `hmauv_random`, so that a seed gives the same wrenches on
//! every machine). The residual is ‖B u − τ‖₂ / ‖τ‖₂ (unweighted, N and N·m
//! mixed), u from the allocator's thrust and tilt commands. NaN results are
//! counted and excluded from the residual statistics.

use hmauv_model::BodyWrench;

use crate::allocate::{AllocError, Allocator, relative_residual};

/// Summary of relative residuals over a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResidualStats {
    /// Number of wrenches allocated.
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

/// Allocates every wrench of `wrenches` in turn (current tilts zero) and
/// summarises ‖B u − τ‖/‖τ‖ (module docs); `n` is the number of wrenches.
/// Residual fields are NaN if every allocation was NaN.
pub fn residual_stats(
    allocator: &mut dyn Allocator,
    wrenches: impl IntoIterator<Item = BodyWrench>,
) -> Result<ResidualStats, AllocError> {
    let wrenches = wrenches.into_iter();
    let mut res = Vec::with_capacity(wrenches.size_hint().0);
    let mut n = 0;
    let mut nan_count = 0;
    let tilts = vec![0.0; allocator.layout().len()];
    for tau in wrenches {
        n += 1;
        let a = allocator.allocate(&tau, &tilts)?;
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
