//! Small statistics for Monte Carlo results: the Wilson score interval of a
//! pass rate and Spearman's rank correlation with its confidence interval.
//! Generic: they know nothing of sweeps.

/// z of the two-sided 95 % normal interval, Φ⁻¹(0.975).
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson score interval (Wilson 1927; Agresti & Coull 1998) of a binomial
/// proportion with `k` successes in `n` trials at normal quantile `z`:
///
/// p̂ = k/n, centre = (p̂ + z²/2n)/(1 + z²/n),
/// half-width = z/(1 + z²/n) · √(p̂(1 − p̂)/n + z²/4n²).
///
/// Unlike p̂ ± z√(p̂(1−p̂)/n) it stays inside [0, 1] and does not collapse
/// to a point at k = 0 or k = n. `None` for n = 0 (no trials, no interval).
pub fn wilson_interval(k: usize, n: usize, z: f64) -> Option<[f64; 2]> {
    if n == 0 || k > n {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2n = z * z / n;
    let centre = (p + 0.5 * z2n) / (1.0 + z2n);
    let half = z / (1.0 + z2n) * (p * (1.0 - p) / n + 0.25 * z2n / n).sqrt();
    Some([(centre - half).max(0.0), (centre + half).min(1.0)])
}

/// Ranks of `x` (1-based), ties given their average rank; values compared
/// by `f64::total_cmp` (so +∞ ranks last, and a NaN would rank after it).
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && x[order[j + 1]].total_cmp(&x[order[i]]).is_eq() {
            j += 1;
        }
        // Positions i..=j (0-based) share the mean of ranks i+1 ..= j+1.
        let mean = 0.5 * ((i + 1) + (j + 1)) as f64;
        for &o in &order[i..=j] {
            r[o] = mean;
        }
        i = j + 1;
    }
    r
}

/// Pearson's correlation of two equally long samples; `None` when either is
/// constant or shorter than 2.
pub fn pearson(x: &[f64], y: &[f64]) -> Option<f64> {
    let n = x.len();
    if n < 2 || y.len() != n {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n as f64;
    let my = y.iter().sum::<f64>() / n as f64;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// Spearman's rank correlation ρ_s: Pearson's correlation of the ranks
/// (ties averaged). `None` when either sample is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    pearson(&ranks(x), &ranks(y))
}

/// 95 % interval of a Spearman correlation ρ from n pairs by the Fisher
/// transform with the Fieller–Hartley–Pearson (1957) standard error
/// √(1.06/(n − 3)): tanh(atanh ρ ± z·se). `None` for n ≤ 3.
pub fn spearman_interval(rho: f64, n: usize, z: f64) -> Option<[f64; 2]> {
    if n <= 3 {
        return None;
    }
    let se = (1.06 / (n as f64 - 3.0)).sqrt();
    let f = rho.clamp(-1.0 + 1e-15, 1.0 - 1e-15).atanh();
    Some([(f - z * se).tanh(), (f + z * se).tanh()])
}

/// The complementary error function erfc(x) = (2/√π) ∫ₓ^∞ e^(−t²) dt, by
/// the Chebyshev fit of Press et al., *Numerical Recipes in C* (2nd ed.
/// 1992, §6.2, `erfcc`): fractional error below 1.2e-7 everywhere, ample
/// for a p-value compared with 0.05.
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let ans = t * (-z * z + poly).exp();
    if x >= 0.0 { ans } else { 2.0 - ans }
}

/// Two-sided p-value of a Spearman correlation ρ from n pairs against
/// ρ = 0, by the same Fisher transform as [`spearman_interval`]:
/// z = atanh ρ / √(1.06/(n − 3)), p = erfc(|z|/√2). So p < 0.05 exactly
/// when the 95 % interval excludes 0. `None` for n ≤ 3.
pub fn spearman_p_value(rho: f64, n: usize) -> Option<f64> {
    if n <= 3 {
        return None;
    }
    let se = (1.06 / (n as f64 - 3.0)).sqrt();
    let z = rho.clamp(-1.0 + 1e-15, 1.0 - 1e-15).atanh() / se;
    Some(erfc(z.abs() / std::f64::consts::SQRT_2))
}

/// The median of the paired differences d_i = x_i − y_i with its
/// distribution-free confidence interval: the order statistics
/// [d_(k), d_(n+1−k)], k = ⌊(n − z√n)/2⌋ (the sign test's interval for a
/// median by the normal approximation to Bin(n, ½); Conover 1999, §3.2).
/// ±∞ differences are allowed (a run that failed on one side only); a
/// pair whose difference is NaN is an error of the caller. `None` when
/// n < 6 (no interval at 95 %) or a difference is NaN; the median is NaN
/// when the two middle differences are infinities of opposite sign.
pub fn paired_median_difference(x: &[f64], y: &[f64], z: f64) -> Option<(f64, [f64; 2])> {
    let mut d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    let n = d.len();
    if n < 6 || d.iter().any(|v| v.is_nan()) {
        return None;
    }
    d.sort_by(f64::total_cmp);
    let median = if n % 2 == 1 {
        d[n / 2]
    } else {
        let (lo, hi) = (d[n / 2 - 1], d[n / 2]);
        // Two equal middle values are the median as they are (two equal
        // infinities too); an infinity of each sign gives NaN, no median.
        if lo.to_bits() == hi.to_bits() {
            lo
        } else {
            0.5 * (lo + hi)
        }
    };
    let k = ((n as f64 - z * (n as f64).sqrt()) / 2.0).floor().max(1.0) as usize;
    Some((median, [d[k - 1], d[n - k]]))
}

/// McNemar's exact test of paired outcomes (McNemar 1947; the exact form,
/// e.g. Fagerland et al. 2013): two controllers flown on the same drawn
/// plants, `b` runs where only the first passes, `c` where only the second
/// does. Under "no difference" each discordant pair is a fair coin, so the
/// two-sided p-value is p = min(1, 2 · P[X ≤ min(b, c)]) for X ~ Bin(b + c, ½);
/// 1 when there is no discordant pair. Sums in log space (no 2⁻ⁿ underflow).
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    let low = b.min(c);
    // ln C(n, k) − n ln 2, from k = 0 upward.
    let mut ln_term = -(n as f64) * std::f64::consts::LN_2;
    let mut terms = Vec::with_capacity(low + 1);
    for k in 0..=low {
        terms.push(ln_term);
        ln_term += ((n - k) as f64).ln() - ((k + 1) as f64).ln();
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tail = top.exp() * terms.iter().map(|t| (t - top).exp()).sum::<f64>();
    (2.0 * tail).min(1.0)
}

/// Holm's step-down adjustment of `p` (Holm 1979): the i-th smallest
/// p-value of m times (m − i + 1), made non-decreasing in that order and
/// capped at 1. Controls the family-wise error rate over the m tests; the
/// adjusted values are returned in the input order.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut out = vec![0.0; m];
    let mut running = 0.0_f64;
    for (i, &k) in order.iter().enumerate() {
        running = running.max(((m - i) as f64 * p[k]).min(1.0));
        out[k] = running;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The median of 1..=9 minus 0 is 5 with the interval [d_(k), d_(10−k)],
    /// k = ⌊(9 − 1.96·3)/2⌋ = 1: [1, 9]; for 100 differences 1..=100,
    /// k = ⌊(100 − 19.6)/2⌋ = 40: median 50.5, [40, 61]; an infinite
    /// difference sorts last; fewer than 6 pairs or a NaN give none.
    /// Catches the order statistics off by one and the median of an even
    /// count taken as one middle value.
    #[test]
    fn val_paired_median_difference_by_hand() {
        let x: Vec<f64> = (1..=9).map(f64::from).collect();
        let (m, ci) = paired_median_difference(&x, &[0.0; 9], Z95).unwrap();
        assert_eq!((m, ci), (5.0, [1.0, 9.0]));
        let x: Vec<f64> = (1..=100).map(f64::from).collect();
        let (m, ci) = paired_median_difference(&x, &vec![0.0; 100], Z95).unwrap();
        assert_eq!((m, ci), (50.5, [40.0, 61.0]));
        let mut x = vec![1.0; 7];
        x[0] = f64::INFINITY;
        let (m, ci) = paired_median_difference(&x, &[0.0; 7], Z95).unwrap();
        assert_eq!((m, ci[1]), (1.0, f64::INFINITY));
        assert!(paired_median_difference(&[1.0; 5], &[0.0; 5], Z95).is_none());
        assert!(paired_median_difference(&[f64::NAN; 8], &[0.0; 8], Z95).is_none());
    }

    /// erfc against tabulated values (Abramowitz & Stegun 1964, Table 7.1:
    /// erfc 0.5 = 0.4795001222, erfc 1 = 0.1572992071, erfc 2 =
    /// 0.0046777350) within the fit's 1.2e-7 fractional error, and the
    /// reflection erfc(−x) = 2 − erfc(x). Catches a coefficient or the
    /// reflection wrong.
    #[test]
    fn val_erfc_tabulated() {
        for (x, want) in [
            (0.0, 1.0),
            (0.5, 0.479_500_122_2),
            (1.0, 0.157_299_207_1),
            (2.0, 0.004_677_735_0),
        ] {
            assert_relative_eq!(erfc(x), want, max_relative = 1.2e-7);
            assert_relative_eq!(erfc(-x), 2.0 - want, max_relative = 1.2e-7);
        }
    }

    /// The p-value and the 95 % interval agree: p < 0.05 exactly when the
    /// interval excludes 0, on both sides of the boundary (ρ at which
    /// atanh ρ = z·se, times 0.99 and 1.01), and p = 1 at ρ = 0.
    #[test]
    fn val_spearman_p_value_matches_interval() {
        let n = 200;
        let edge = (Z95 * (1.06 / (n as f64 - 3.0)).sqrt()).tanh();
        for rho in [0.99 * edge, 1.01 * edge, -0.99 * edge, -1.01 * edge, 0.5] {
            let p = spearman_p_value(rho, n).unwrap();
            let [lo, hi] = spearman_interval(rho, n, Z95).unwrap();
            assert_eq!(
                p < 0.05,
                lo > 0.0 || hi < 0.0,
                "ρ = {rho}: p = {p}, [{lo}, {hi}]"
            );
        }
        assert_relative_eq!(
            spearman_p_value(0.0, n).unwrap(),
            1.0,
            max_relative = 1.2e-7
        );
        assert!(spearman_p_value(0.5, 3).is_none());
    }

    /// Hand values from the formula above (z = 1.959964): 18 of 100 →
    /// [0.117002, 0.266674]; 0 of 50 → [0, z²/(n + z²)] = [0, 0.071348];
    /// n = 0 has none.
    #[test]
    fn val_wilson_hand() {
        let [lo, hi] = wilson_interval(18, 100, Z95).unwrap();
        assert_relative_eq!(lo, 0.117_002, max_relative = 1e-5);
        assert_relative_eq!(hi, 0.266_674, max_relative = 1e-5);
        let [lo, hi] = wilson_interval(0, 50, Z95).unwrap();
        assert_eq!(lo.to_bits(), 0.0f64.to_bits());
        assert_relative_eq!(hi, Z95 * Z95 / (50.0 + Z95 * Z95), max_relative = 1e-12);
        assert!(wilson_interval(0, 0, Z95).is_none());
    }

    /// Ties take the mean rank; Spearman of a monotone map is 1, of a
    /// reversed one −1; a hand example with a tie: x = 1 2 3 4 5,
    /// y = 2 1 4 3 3 → ranks 2 1 5 3.5 3.5 (by hand:
    /// Σ(rx − 3)(ry − 3) = 5.5, Σ(rx − 3)² = 10, Σ(ry − 3)² = 9.5,
    /// ρ = 5.5/√95 = 0.56429).
    #[test]
    fn val_ranks_and_spearman() {
        assert_eq!(ranks(&[3.0, 1.0, 2.0, 2.0]), vec![4.0, 1.0, 2.5, 2.5]);
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let cube: Vec<f64> = x.iter().map(|v: &f64| v.powi(3)).collect();
        assert_relative_eq!(spearman(&x, &cube).unwrap(), 1.0);
        let rev: Vec<f64> = x.iter().map(|v| -v).collect();
        assert_relative_eq!(spearman(&x, &rev).unwrap(), -1.0);
        let y = [2.0, 1.0, 4.0, 3.0, 3.0];
        assert_relative_eq!(
            spearman(&x, &y).unwrap(),
            5.5 / 95f64.sqrt(),
            max_relative = 1e-12
        );
        assert!(spearman(&x, &[1.0; 5]).is_none());
    }

    /// The interval contains ρ, narrows with n, and is symmetric in atanh.
    #[test]
    fn val_spearman_interval() {
        let [a, b] = spearman_interval(0.3, 200, Z95).unwrap();
        assert!(a < 0.3 && 0.3 < b);
        let [c, d] = spearman_interval(0.3, 2000, Z95).unwrap();
        assert!(d - c < b - a);
        assert_relative_eq!(
            0.3f64.atanh() - a.atanh(),
            b.atanh() - 0.3f64.atanh(),
            max_relative = 1e-12
        );
        assert!(spearman_interval(0.3, 3, Z95).is_none());
    }

    /// Exact McNemar p-values by hand: b = 0, c = 5 gives 2/2⁵; b = 1,
    /// c = 9 gives 2·(1 + 10)/2¹⁰; no discordant pair gives 1; the test is
    /// symmetric; b = c gives 1 (capped); a large n does not underflow
    /// (b = 0, c = 2000: 2⁻¹⁹⁹⁹, about 3.5e-602, below f64, so 0).
    #[test]
    fn val_mcnemar_exact_by_hand() {
        assert!((mcnemar_exact(0, 5) - 2.0 / 32.0).abs() < 1e-15);
        assert!((mcnemar_exact(1, 9) - 2.0 * 11.0 / 1024.0).abs() < 1e-15);
        assert!((mcnemar_exact(9, 1) - mcnemar_exact(1, 9)).abs() < 1e-15);
        assert_eq!(mcnemar_exact(0, 0).to_bits(), 1.0f64.to_bits());
        assert_eq!(mcnemar_exact(7, 7).to_bits(), 1.0f64.to_bits());
        // b = 3, c = 12, n = 15: P[X ≤ 3] = (1 + 15 + 105 + 455)/32768.
        assert!((mcnemar_exact(3, 12) - 2.0 * 576.0 / 32768.0).abs() < 1e-15);
        let p = mcnemar_exact(100, 900);
        assert!(p > 0.0 && p < 1e-100, "{p}");
        assert_eq!(mcnemar_exact(0, 2000).to_bits(), 0.0f64.to_bits());
    }

    /// Holm by hand: m = 4 p-values 0.01, 0.04, 0.03, 0.005 become
    /// 0.005·4, 0.01·3, then max(0.03·2, ·) = 0.06, max(0.04·1, 0.06) = 0.06.
    #[test]
    fn val_holm_by_hand() {
        let adj = holm(&[0.01, 0.04, 0.03, 0.005]);
        let want = [0.03, 0.06, 0.06, 0.02];
        for (a, w) in adj.iter().zip(want) {
            assert!((a - w).abs() < 1e-15, "{adj:?}");
        }
        // Capped at 1, and never below an earlier (smaller) adjusted value.
        assert!(holm(&[0.6, 0.9]).iter().all(|&a| (a - 1.0).abs() < 1e-15));
    }
}
