//! Time integrators: explicit Euler (the scheme of paper Eq. 21), classical
//! RK4 (the default) and adaptive Dormand–Prince 5(4), the reference.
//!
//! Time is always computed from an integer step index, t_k = t₀ + k·h
//! ([`step_time`]), never accumulated with `t += h`, so long runs do not
//! collect rounding drift in t.

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// A first-order system ẋ = f(t, x) of fixed size.
pub trait OdeSystem<const N: usize> {
    /// Evaluation error.
    type Error;
    /// f(t, x).
    fn derivative(&self, t: f64, x: &SVector<f64, N>) -> Result<SVector<f64, N>, Self::Error>;
    /// Projects a state back onto its manifold after a step (quaternion
    /// renormalisation); identity by default.
    fn project(&self, _x: &mut SVector<f64, N>) {}
    /// One classical RK4 step without the projection. A system may override
    /// it with an evaluation that shares work between the four stages, equal
    /// to [`rk4_step_classical`] up to rounding.
    #[inline]
    fn rk4_step(
        &self,
        t: f64,
        h: f64,
        x: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, Self::Error> {
        rk4_step_classical(self, t, h, x)
    }
}

/// x + k·a, element by element.
#[inline(always)]
pub(crate) fn axpy<const N: usize>(
    x: &SVector<f64, N>,
    k: &SVector<f64, N>,
    a: f64,
) -> SVector<f64, N> {
    let mut out = *x;
    for i in 0..N {
        out[i] = x[i] + k[i] * a;
    }
    out
}

/// t_k = t₀ + k·h.
#[inline]
pub fn step_time(t0: f64, h: f64, k: u64) -> f64 {
    t0 + (k as f64) * h
}

/// One classical fourth-order Runge–Kutta step (Butcher tableau
/// c = (0, ½, ½, 1), b = (1/6, 1/3, 1/3, 1/6)), without the projection:
///
/// ```text
/// k₁ = f(t, x),            k₂ = f(t + h/2, x + h/2·k₁),
/// k₃ = f(t + h/2, x + h/2·k₂),  k₄ = f(t + h, x + h·k₃),
/// x⁺ = x + h/6·(k₁ + 2k₂ + 2k₃ + k₄)
/// ```
///
/// The default of [`OdeSystem::rk4_step`].
#[inline]
pub fn rk4_step_classical<const N: usize, S: OdeSystem<N> + ?Sized>(
    sys: &S,
    t: f64,
    h: f64,
    x: &SVector<f64, N>,
) -> Result<SVector<f64, N>, S::Error> {
    let half = 0.5 * h;
    let k1 = sys.derivative(t, x)?;
    let k2 = sys.derivative(t + half, &axpy(x, &k1, half))?;
    let k3 = sys.derivative(t + half, &axpy(x, &k2, half))?;
    let k4 = sys.derivative(t + h, &axpy(x, &k3, h))?;
    Ok(rk4_combine(x, &k1, &k2, &k3, &k4, h))
}

/// x + (k₁ + (k₂ + k₃)·2 + k₄)·(h/6), element-wise so it inlines (the
/// arithmetic is that of the vector form, operation for operation).
#[inline(always)]
pub(crate) fn rk4_combine<const N: usize>(
    x: &SVector<f64, N>,
    k1: &SVector<f64, N>,
    k2: &SVector<f64, N>,
    k3: &SVector<f64, N>,
    k4: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let sixth = h / 6.0;
    let mut out = *x;
    for i in 0..N {
        out[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * sixth;
    }
    out
}

/// A fixed-step explicit scheme.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum FixedStep {
    /// x_{k+1} = x_k + h f(t_k, x_k): first order; the scheme of paper Eq. 21.
    Euler,
    /// Classical fourth-order Runge–Kutta.
    #[default]
    Rk4,
}

impl FixedStep {
    /// Order of accuracy.
    pub fn order(self) -> u32 {
        match self {
            FixedStep::Euler => 1,
            FixedStep::Rk4 => 4,
        }
    }

    /// One step from (t, x) of size h; the system's projection is applied to
    /// the result.
    #[inline]
    pub fn step<const N: usize, S: OdeSystem<N>>(
        self,
        sys: &S,
        t: f64,
        h: f64,
        x: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, S::Error> {
        let mut next = match self {
            FixedStep::Euler => x + sys.derivative(t, x)? * h,
            FixedStep::Rk4 => sys.rk4_step(t, h, x)?,
        };
        sys.project(&mut next);
        Ok(next)
    }

    /// `n` steps of size h from t₀, time from the step index.
    pub fn integrate<const N: usize, S: OdeSystem<N>>(
        self,
        sys: &S,
        t0: f64,
        h: f64,
        n: u64,
        x0: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, S::Error> {
        let mut x = *x0;
        for k in 0..n {
            x = self.step(sys, step_time(t0, h, k), h, &x)?;
        }
        Ok(x)
    }
}

/// Why adaptive integration stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AdaptiveError<E> {
    /// The controller asked for a step below `h_min`.
    #[error("step size {h} s below the minimum at t = {} s", crate::sig6(.t))]
    StepTooSmall {
        /// Time reached, s.
        t: f64,
        /// The step size asked for, s.
        h: f64,
    },
    /// More than `max_steps` attempts.
    #[error("more than {max_steps} steps before t = {} s", crate::sig6(.t))]
    TooManySteps {
        /// Time reached, s.
        t: f64,
        /// The limit.
        max_steps: u64,
    },
    /// The state became NaN or infinite.
    #[error("state not finite at t = {} s", crate::sig6(.t))]
    NonFinite {
        /// Time reached, s.
        t: f64,
    },
    /// The system's own error.
    #[error("{0}")]
    System(E),
}

/// Adaptive Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett &
/// Wanner, *Solving ODEs I*, Table 5.2), advancing with the 5th-order
/// solution (local extrapolation) and error
/// ‖(x₅ − x₄)/(atol + rtol·max(|x|, |x₅|))‖_RMS ≤ 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DormandPrince45 {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Initial step, s.
    pub h_init: f64,
    /// Smallest step allowed, s.
    pub h_min: f64,
    /// Largest step allowed, s.
    pub h_max: f64,
    /// Maximum number of step attempts.
    pub max_steps: u64,
}

impl Default for DormandPrince45 {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-12,
            h_init: 1e-3,
            h_min: 1e-12,
            h_max: 0.1,
            max_steps: 10_000_000,
        }
    }
}

/// Statistics of one adaptive integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct AdaptiveStats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
}

// Dormand–Prince coefficients (Hairer–Nørsett–Wanner Table 5.2).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// e_i = b_i − b*_i (5th minus 4th order weights).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

impl DormandPrince45 {
    /// Integrates from (t₀, x₀) to exactly t₁ (> t₀).
    pub fn integrate<const N: usize, S: OdeSystem<N>>(
        &self,
        sys: &S,
        t0: f64,
        t1: f64,
        x0: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, AdaptiveStats), AdaptiveError<S::Error>> {
        let mut stats = AdaptiveStats::default();
        let mut t = t0;
        let mut x = *x0;
        let mut h = self.h_init.min(self.h_max).min(t1 - t0);
        let mut k1 = sys.derivative(t, &x).map_err(AdaptiveError::System)?;
        let mut attempts = 0_u64;
        while t < t1 {
            attempts += 1;
            if attempts > self.max_steps {
                return Err(AdaptiveError::TooManySteps {
                    t,
                    max_steps: self.max_steps,
                });
            }
            let last = t + h >= t1;
            if last {
                h = t1 - t;
            }
            let f = |tt: f64, xx: SVector<f64, N>| sys.derivative(tt, &xx);
            let k2 = f(t + C2 * h, x + k1 * (A21 * h)).map_err(AdaptiveError::System)?;
            let k3 = f(t + C3 * h, x + (k1 * A31 + k2 * A32) * h).map_err(AdaptiveError::System)?;
            let k4 = f(t + C4 * h, x + (k1 * A41 + k2 * A42 + k3 * A43) * h)
                .map_err(AdaptiveError::System)?;
            let k5 = f(
                t + C5 * h,
                x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h,
            )
            .map_err(AdaptiveError::System)?;
            let k6 = f(
                t + h,
                x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h,
            )
            .map_err(AdaptiveError::System)?;
            let x5 = x + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
            let k7 = f(t + h, x5).map_err(AdaptiveError::System)?;
            let err_vec = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
            let mut sum = 0.0;
            for i in 0..N {
                let sc = self.atol + self.rtol * x[i].abs().max(x5[i].abs());
                let r = err_vec[i] / sc;
                sum += r * r;
            }
            let err = (sum / N as f64).sqrt();
            if !err.is_finite() {
                if x5.iter().all(|v| v.is_finite()) {
                    h *= 0.2;
                    continue;
                }
                return Err(AdaptiveError::NonFinite { t });
            }
            if err <= 1.0 {
                t = if last { t1 } else { t + h };
                x = x5;
                sys.project(&mut x);
                k1 = if last {
                    k7
                } else {
                    sys.derivative(t, &x).map_err(AdaptiveError::System)?
                };
                stats.accepted += 1;
            } else {
                stats.rejected += 1;
            }
            // Standard controller: h ← h · clamp(0.9 err^(−1/5), 0.2, 5).
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            h = (h * factor).min(self.h_max);
            if h < self.h_min && t < t1 {
                return Err(AdaptiveError::StepTooSmall { t, h });
            }
        }
        Ok((x, stats))
    }
}
