//! A deterministic Nelder–Mead simplex minimiser (Nelder & Mead 1965, in the
//! form of Lagarias, Reeds, Wright & Wright 1998, *SIAM J. Optim.* 9(1)) with
//! bound handling by reparametrisation, and [`tune_pid`], the automatic PID
//! tuner's driver.
//!
//! ## Parametrisation
//!
//! The simplex lives in unconstrained internal coordinates y; each
//! coordinate's [`Bound`] maps y to the user's x:
//!
//! ```text
//! Bound::Free               x = y
//! Bound::Positive           x = eʸ                       (log scale, x > 0)
//! Bound::Interval{lo, hi}   x = lo + (hi − lo)/(1 + e⁻ʸ)  (logistic, lo < x < hi)
//! ```
//!
//! ## Iteration (coefficients ρ = 1, χ = 2, γ = ½, σ = ½)
//!
//! Order the n+1 vertices by f (ties by vertex index, so the run is
//! deterministic); with centroid c of the best n: reflect y_r = c + ρ(c − y_w);
//! expand y_e = c + χ(y_r − c) if y_r is the new best; contract outside
//! (c + γ(y_r − c)) or inside (c − γ(c − y_w)) if y_r is no better than the
//! second worst; shrink towards the best vertex (σ) if the contraction fails.
//! Stop when the spread of f over the simplex is ≤ `f_tol` and its diameter
//! (max ∞-norm distance to the best vertex, internal coordinates) is ≤
//! `x_tol`, or after `max_iterations` iterations or `max_evaluations`
//! evaluations. Non-finite objective values are treated as +∞ (a diverged
//! closed-loop run is simply the worst point).

use crate::gains::PidGains;

/// How one coordinate is constrained (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// Unconstrained.
    Free,
    /// x > 0, searched on a log scale.
    Positive,
    /// lo < x < hi, through a logistic map.
    Interval {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

impl Bound {
    fn to_x(self, y: f64) -> f64 {
        match self {
            Bound::Free => y,
            Bound::Positive => y.exp(),
            Bound::Interval { lo, hi } => lo + (hi - lo) / (1.0 + (-y).exp()),
        }
    }

    fn to_y(self, x: f64) -> Option<f64> {
        match self {
            Bound::Free => x.is_finite().then_some(x),
            Bound::Positive => (x.is_finite() && x > 0.0).then(|| x.ln()),
            Bound::Interval { lo, hi } => {
                (x.is_finite() && lo < x && x < hi).then(|| ((x - lo) / (hi - x)).ln())
            }
        }
    }
}

/// Settings of the minimiser.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NelderMead {
    /// Initial simplex: vertex i is y₀ + `initial_step`·e_i (internal
    /// coordinates: for [`Bound::Positive`], 0.5 means a factor e^0.5 ≈ 1.65).
    pub initial_step: f64,
    /// Stop when max f − min f over the simplex ≤ this (and the size test).
    pub f_tol: f64,
    /// Stop when the simplex diameter ≤ this (and the f test).
    pub x_tol: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Objective-evaluation limit: `f` is called at most this many times
    /// (the search stops at the call that would exceed it, mid-iteration
    /// if need be, keeping only evaluated vertices).
    pub max_evaluations: usize,
}

impl Default for NelderMead {
    fn default() -> Self {
        Self {
            initial_step: 0.5,
            f_tol: 1e-10,
            x_tol: 1e-8,
            max_iterations: 10_000,
            max_evaluations: 20_000,
        }
    }
}

/// The outcome of a minimisation.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimResult {
    /// The best point found (user coordinates).
    pub x: Vec<f64>,
    /// f(x).
    pub value: f64,
    /// Iterations done.
    pub iterations: usize,
    /// Objective evaluations done.
    pub evaluations: usize,
    /// True when the tolerances were met (false: a limit stopped it).
    pub converged: bool,
}

/// Why the minimiser refused to start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NelderMeadError {
    /// No coordinates.
    #[error("Nelder–Mead: empty starting point")]
    Empty,
    /// `bounds` and `x0` differ in length.
    #[error("Nelder–Mead: {bounds} bounds for {dims} coordinates")]
    DimensionMismatch {
        /// Length of x0.
        dims: usize,
        /// Length of bounds.
        bounds: usize,
    },
    /// A starting coordinate is outside its bound (or not finite).
    #[error("Nelder–Mead: x0[{index}] = {value} is outside its bound {bound:?}")]
    StartOutsideBounds {
        /// Coordinate index.
        index: usize,
        /// Value given.
        value: f64,
        /// The bound.
        bound: Bound,
    },
    /// lo ≥ hi, or a bound is not finite.
    #[error("Nelder–Mead: bound {index} is empty or not finite: {bound:?}")]
    BadBound {
        /// Coordinate index.
        index: usize,
        /// The bound.
        bound: Bound,
    },
    /// A setting is not finite and positive.
    #[error("Nelder–Mead: setting {name} = {value} must be finite and > 0")]
    BadSetting {
        /// Setting name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}

impl NelderMead {
    /// Minimises `f` from `x0` under `bounds` (one per coordinate).
    pub fn minimize<F: FnMut(&[f64]) -> f64>(
        &self,
        mut f: F,
        x0: &[f64],
        bounds: &[Bound],
    ) -> Result<OptimResult, NelderMeadError> {
        let n = x0.len();
        if n == 0 {
            return Err(NelderMeadError::Empty);
        }
        if bounds.len() != n {
            return Err(NelderMeadError::DimensionMismatch {
                dims: n,
                bounds: bounds.len(),
            });
        }
        for (name, value) in [
            ("initial_step", self.initial_step),
            ("f_tol", self.f_tol),
            ("x_tol", self.x_tol),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(NelderMeadError::BadSetting { name, value });
            }
        }
        for (index, b) in bounds.iter().enumerate() {
            if let Bound::Interval { lo, hi } = *b
                && !(lo.is_finite() && hi.is_finite() && lo < hi)
            {
                return Err(NelderMeadError::BadBound { index, bound: *b });
            }
        }
        let mut y0 = Vec::with_capacity(n);
        for (index, (&value, &bound)) in x0.iter().zip(bounds).enumerate() {
            y0.push(
                bound
                    .to_y(value)
                    .ok_or(NelderMeadError::StartOutsideBounds {
                        index,
                        value,
                        bound,
                    })?,
            );
        }

        let mut evaluations = 0_usize;
        let mut xbuf = vec![0.0; n];
        let budget = self.max_evaluations;
        // `None` once the budget is spent: `f` is never called more than
        // `max_evaluations` times.
        let mut eval = |y: &[f64], evaluations: &mut usize| -> Option<f64> {
            if *evaluations >= budget {
                return None;
            }
            for i in 0..n {
                xbuf[i] = bounds[i].to_x(y[i]);
            }
            *evaluations += 1;
            let v = f(&xbuf);
            Some(if v.is_finite() { v } else { f64::INFINITY })
        };

        // Simplex: vertices and values. A vertex the budget leaves
        // unevaluated counts as +∞ (it is never the best).
        let mut verts: Vec<Vec<f64>> = Vec::with_capacity(n + 1);
        verts.push(y0.clone());
        for i in 0..n {
            let mut v = y0.clone();
            v[i] += self.initial_step;
            verts.push(v);
        }
        let mut vals: Vec<f64> = verts
            .iter()
            .map(|v| eval(v, &mut evaluations).unwrap_or(f64::INFINITY))
            .collect();
        let mut order: Vec<usize> = (0..=n).collect();
        let mut centroid = vec![0.0; n];
        let mut yr = vec![0.0; n];
        let mut ye = vec![0.0; n];
        let mut yc = vec![0.0; n];
        let mut iterations = 0_usize;
        let mut converged = false;

        'search: loop {
            order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]).then(a.cmp(&b)));
            let best = order[0];
            let worst = order[n];
            let second_worst = order[n - 1];
            let spread = vals[worst] - vals[best];
            let diameter = verts
                .iter()
                .flat_map(|v| v.iter().zip(&verts[best]).map(|(a, b)| (a - b).abs()))
                .fold(0.0_f64, f64::max);
            if spread <= self.f_tol && diameter <= self.x_tol {
                converged = true;
                break;
            }
            if iterations >= self.max_iterations || evaluations >= self.max_evaluations {
                break;
            }
            iterations += 1;

            centroid.iter_mut().for_each(|c| *c = 0.0);
            for &k in &order[..n] {
                for i in 0..n {
                    centroid[i] += verts[k][i];
                }
            }
            centroid.iter_mut().for_each(|c| *c /= n as f64);

            for i in 0..n {
                yr[i] = centroid[i] + (centroid[i] - verts[worst][i]);
            }
            let Some(fr) = eval(&yr, &mut evaluations) else {
                break;
            };
            if fr < vals[best] {
                for i in 0..n {
                    ye[i] = centroid[i] + 2.0 * (yr[i] - centroid[i]);
                }
                let Some(fe) = eval(&ye, &mut evaluations) else {
                    // The reflection is evaluated and better: keep it.
                    verts[worst].copy_from_slice(&yr);
                    vals[worst] = fr;
                    break;
                };
                if fe < fr {
                    verts[worst].copy_from_slice(&ye);
                    vals[worst] = fe;
                } else {
                    verts[worst].copy_from_slice(&yr);
                    vals[worst] = fr;
                }
                continue;
            }
            if fr < vals[second_worst] {
                verts[worst].copy_from_slice(&yr);
                vals[worst] = fr;
                continue;
            }
            let accepted = if fr < vals[worst] {
                // Outside contraction.
                for i in 0..n {
                    yc[i] = centroid[i] + 0.5 * (yr[i] - centroid[i]);
                }
                let Some(fc) = eval(&yc, &mut evaluations) else {
                    break;
                };
                (fc <= fr).then_some(fc)
            } else {
                // Inside contraction.
                for i in 0..n {
                    yc[i] = centroid[i] - 0.5 * (centroid[i] - verts[worst][i]);
                }
                let Some(fc) = eval(&yc, &mut evaluations) else {
                    break;
                };
                (fc < vals[worst]).then_some(fc)
            };
            if let Some(fc) = accepted {
                verts[worst].copy_from_slice(&yc);
                vals[worst] = fc;
                continue;
            }
            // Shrink towards the best vertex.
            let vb = verts[best].clone();
            for &k in &order[1..] {
                let mut shrunk = verts[k].clone();
                for i in 0..n {
                    shrunk[i] = vb[i] + 0.5 * (verts[k][i] - vb[i]);
                }
                // A vertex is moved only with its value: one the budget
                // leaves unevaluated stays where it was.
                let Some(v) = eval(&shrunk, &mut evaluations) else {
                    break 'search;
                };
                verts[k] = shrunk;
                vals[k] = v;
            }
        }

        order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]).then(a.cmp(&b)));
        let best = order[0];
        let x = verts[best]
            .iter()
            .zip(bounds)
            .map(|(&y, b)| b.to_x(y))
            .collect();
        Ok(OptimResult {
            x,
            value: vals[best],
            iterations,
            evaluations,
            converged,
        })
    }
}

/// The result of [`tune_pid`].
#[derive(Debug, Clone, PartialEq)]
pub struct TuneResult {
    /// The best gains found.
    pub gains: PidGains,
    /// The optimiser's report (its `x` holds the tuned gains' values in the
    /// order kp, ki, kd, skipping the gains held at zero).
    pub optim: OptimResult,
}

/// Tunes PID gains by minimising `objective` (e.g. the spiral's integrated
/// squared error of a closed-loop run) with [`NelderMead`].
///
/// Every gain that is > 0 in `initial` is searched on a log scale
/// ([`Bound::Positive`]), so gains stay positive and the search is
/// scale-free; gains that are exactly 0 in `initial` stay 0 (a DOF without
/// integral action keeps none). Deterministic for a deterministic objective.
pub fn tune_pid<F: FnMut(&PidGains) -> f64>(
    initial: &PidGains,
    optimiser: &NelderMead,
    mut objective: F,
) -> Result<TuneResult, NelderMeadError> {
    let all = initial.to_array();
    let free: Vec<usize> = (0..18).filter(|&k| all[k] > 0.0).collect();
    let x0: Vec<f64> = free.iter().map(|&k| all[k]).collect();
    let bounds = vec![Bound::Positive; free.len()];
    let fill = |x: &[f64]| {
        let mut a = all;
        for (&k, &v) in free.iter().zip(x) {
            a[k] = v;
        }
        PidGains::from_slice(&a).unwrap_or(*initial)
    };
    let optim = optimiser.minimize(|x| objective(&fill(x)), &x0, &bounds)?;
    Ok(TuneResult {
        gains: fill(&optim.x),
        optim,
    })
}

#[cfg(test)]
// Tests index several parallel arrays per DOF.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn rosenbrock(x: &[f64]) -> f64 {
        (1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)
    }

    #[test]
    fn val_rosenbrock_converges_to_one_one() {
        let nm = NelderMead {
            f_tol: 1e-14,
            x_tol: 1e-10,
            ..NelderMead::default()
        };
        let r = nm
            .minimize(rosenbrock, &[-1.2, 1.0], &[Bound::Free, Bound::Free])
            .unwrap();
        assert!(r.converged, "{r:?}");
        // Known minimum (1, 1), f = 0. Near the minimum f ≈ |Δx|²-scaled, so
        // f_tol = 1e-14 implies |Δx| ≲ 1e-6 along the valley.
        assert_relative_eq!(r.x[0], 1.0, epsilon = 1e-6);
        assert_relative_eq!(r.x[1], 1.0, epsilon = 2e-6);
        assert!(r.value < 1e-12);
        assert!(r.iterations > 10 && r.evaluations > r.iterations);
    }

    #[test]
    fn val_quadratic_5d_converges() {
        // f = Σ w_i (x_i − c_i)², minimum at c.
        let c = [1.0, -2.0, 3.0, 0.5, -0.25];
        let w = [1.0, 10.0, 0.1, 3.0, 1.0];
        let f = |x: &[f64]| (0..5).map(|i| w[i] * (x[i] - c[i]).powi(2)).sum::<f64>();
        let nm = NelderMead {
            f_tol: 1e-16,
            x_tol: 1e-9,
            ..NelderMead::default()
        };
        let r = nm.minimize(f, &[0.0; 5], &[Bound::Free; 5]).unwrap();
        assert!(r.converged);
        for (x, c) in r.x.iter().zip(c) {
            // f spread ≤ 1e-16 with w ≥ 0.1 ⇒ |x − c| ≲ 3e-8.
            assert_relative_eq!(*x, c, epsilon = 1e-6);
        }
    }

    #[test]
    fn val_bounds_and_log_scale() {
        // Unconstrained minimum at (−1, 5e-4·… ); x0 interval-bounded to
        // (0, 2) so the optimum is pushed to the boundary x0 → 0⁺; x1 is
        // log-scaled with its minimum at 1e-3 (3 decades from the start).
        let f = |x: &[f64]| (x[0] + 1.0).powi(2) + (x[1].ln() - (1e-3f64).ln()).powi(2);
        let nm = NelderMead::default();
        let r = nm
            .minimize(
                f,
                &[1.0, 1.0],
                &[Bound::Interval { lo: 0.0, hi: 2.0 }, Bound::Positive],
            )
            .unwrap();
        assert!(r.x[0] > 0.0 && r.x[0] < 1e-3, "{:?}", r.x);
        assert_relative_eq!(r.x[1], 1e-3, max_relative = 1e-4);
    }

    #[test]
    fn regress_deterministic() {
        let nm = NelderMead::default();
        let a = nm
            .minimize(rosenbrock, &[-1.2, 1.0], &[Bound::Free; 2])
            .unwrap();
        let b = nm
            .minimize(rosenbrock, &[-1.2, 1.0], &[Bound::Free; 2])
            .unwrap();
        assert_eq!(a, b);
        assert_eq!(a.x[0].to_bits(), b.x[0].to_bits());
    }

    #[test]
    fn val_non_finite_objective_is_worst() {
        // NaN for x < 0: the search must stay in x ≥ 0 and find x = 2.
        let f = |x: &[f64]| {
            if x[0] < 0.0 {
                f64::NAN
            } else {
                (x[0] - 2.0).powi(2)
            }
        };
        let r = NelderMead::default()
            .minimize(f, &[0.1], &[Bound::Free])
            .unwrap();
        assert_relative_eq!(r.x[0], 2.0, epsilon = 1e-4);
        assert!(r.value.is_finite());
    }

    /// The objective is called exactly `max_evaluations` times when the
    /// search does not converge first, for budgets that end inside the
    /// first simplex, inside a shrink and anywhere else; the best value is
    /// one that was evaluated, never above the start's. `hmauv tune
    /// --max-evals 3` once made 19 runs: the budget was checked only between
    /// iterations.
    #[test]
    fn prop_evaluation_budget_is_exact() {
        // Rosenbrock in 5-D from far away: no convergence within 300 calls.
        let rosen = |x: &[f64]| {
            x.windows(2)
                .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
                .sum::<f64>()
        };
        let x0 = [-1.2, 1.0, -1.2, 1.0, -1.2];
        let bounds = [Bound::Free; 5];
        for budget in 1..=300 {
            let mut calls = 0;
            let mut seen = Vec::new();
            let r = NelderMead {
                max_evaluations: budget,
                ..NelderMead::default()
            }
            .minimize(
                |x| {
                    calls += 1;
                    let v = rosen(x);
                    seen.push(v);
                    v
                },
                &x0,
                &bounds,
            )
            .unwrap();
            assert_eq!(calls, budget, "budget {budget}");
            assert_eq!(r.evaluations, budget);
            assert!(
                seen.contains(&r.value),
                "budget {budget}: best {} never evaluated",
                r.value
            );
            assert!(r.value <= rosen(&x0));
        }
    }

    #[test]
    fn val_errors_are_reported() {
        let nm = NelderMead::default();
        let f = |_: &[f64]| 0.0;
        assert_eq!(nm.minimize(f, &[], &[]), Err(NelderMeadError::Empty));
        assert!(matches!(
            nm.minimize(f, &[1.0], &[]),
            Err(NelderMeadError::DimensionMismatch { dims: 1, bounds: 0 })
        ));
        assert!(matches!(
            nm.minimize(f, &[-1.0], &[Bound::Positive]),
            Err(NelderMeadError::StartOutsideBounds { index: 0, .. })
        ));
        assert!(matches!(
            nm.minimize(f, &[1.0], &[Bound::Interval { lo: 2.0, hi: 1.0 }]),
            Err(NelderMeadError::BadBound { index: 0, .. })
        ));
        let bad = NelderMead {
            initial_step: 0.0,
            ..nm
        };
        assert!(matches!(
            bad.minimize(f, &[1.0], &[Bound::Free]),
            Err(NelderMeadError::BadSetting { .. })
        ));
        // Iteration limit: reported as not converged.
        let short = NelderMead {
            max_iterations: 3,
            ..nm
        };
        let r = short
            .minimize(rosenbrock, &[-1.2, 1.0], &[Bound::Free; 2])
            .unwrap();
        assert!(!r.converged && r.iterations == 3);
    }

    #[test]
    fn val_tune_pid_finds_known_gains() {
        // A synthetic objective with a known optimum in the gains: squared
        // log-distance to target gains; zero gains in `initial` stay zero.
        let target = PidGains {
            kp: [10.0, 20.0, 30.0, 1.0, 2.0, 3.0],
            ki: [1.0, 2.0, 3.0, 0.0, 0.0, 0.0],
            kd: [5.0, 6.0, 7.0, 0.5, 0.6, 0.7],
        };
        let mut initial = target;
        for k in initial.kp.iter_mut().chain(&mut initial.kd) {
            *k *= 3.0;
        }
        for k in initial.ki.iter_mut().take(3) {
            *k *= 0.5;
        }
        let obj = |g: &PidGains| {
            g.to_array()
                .iter()
                .zip(target.to_array())
                .filter(|(_, t)| *t > 0.0)
                .map(|(a, t)| (a.ln() - t.ln()).powi(2))
                .sum::<f64>()
        };
        let nm = NelderMead {
            max_evaluations: 100_000,
            max_iterations: 100_000,
            ..NelderMead::default()
        };
        let r = tune_pid(&initial, &nm, obj).unwrap();
        assert_eq!(r.optim.x.len(), 15);
        for (a, t) in r.gains.to_array().iter().zip(target.to_array()) {
            if t == 0.0 {
                assert!(*a == 0.0);
            } else {
                assert_relative_eq!(*a, t, max_relative = 1e-3);
            }
        }
    }
}
