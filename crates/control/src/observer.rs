//! The disturbance observer ([`DisturbanceObserver`]).

use hmauv_model::{BodyWrench, Dof, PerDof, Vehicle};
use nalgebra::Vector6;

use crate::interface::Measurement;

/// Why an observer could not be built or updated.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ObserverError {
    /// A bandwidth λ_i is not finite and positive.
    #[error("disturbance observer: bandwidth_rad_s[{dof}] = {value} rad/s must be finite and > 0")]
    Bandwidth {
        /// The degree of freedom whose bandwidth is bad.
        dof: Dof,
        /// The value given, rad/s.
        value: f64,
    },
    /// The update period is not finite and positive.
    #[error("disturbance observer: update period dt_s = {dt_s} s must be finite and > 0")]
    Period {
        /// The period given, s.
        dt_s: f64,
    },
    /// An input or the estimate contains NaN or an infinity.
    #[error("disturbance observer: {quantity}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which quantity: `nu`, `attitude`, `tau_applied` or `estimate`.
        quantity: &'static str,
        /// Component index within that quantity.
        index: usize,
        /// The offending value.
        value: f64,
    },
}

/// The observer's memory of the previous update: p = M ν and n(ν, η).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sample {
    momentum: Vector6<f64>,
    forcing: Vector6<f64>,
}

/// A momentum-based nonlinear disturbance observer of the lumped unmodelled
/// wrench (Chen, Ballance, Gawthrop & O'Reilly 2000, "A nonlinear
/// disturbance observer for robotic manipulators", IEEE Trans. Ind.
/// Electron. 47(4); the generalized-momentum form used for marine craft,
/// Fossen 2021 ch. 10–12).
///
/// The plant is the nominal model plus a wrench d that the model does not
/// have (parameter errors, CG/CB offsets, currents, actuator error), in the
/// body frame:
///
/// ```text
/// M ν̇ + n(ν, η) = τ + d,     n(ν, η) = C(ν)ν + D(ν)ν + g(η)
/// ```
///
/// with M and n the nominal model's ([`Vehicle::mass_matrix`],
/// [`Vehicle::forcing`]). With the generalized momentum p = M ν (M
/// constant, so ṗ = τ + d − n), the observer
///
/// ```text
/// d̂ = z + L p,     ż = −L z − L (L p − n(ν, η) + τ)
/// ```
///
/// (equivalently d̂ = L (p − ∫(τ + d̂ − n) dt)) gives d̂̇ = L (d − d̂), so the
/// estimate error e_d = d − d̂ obeys ė_d = −L e_d + ḋ: each component of d̂
/// is d through a first-order low-pass of bandwidth λ_i, L = diag(λ_i),
/// time constant 1/λ_i, transfer function λ_i / (s + λ_i). No acceleration
/// is measured: ν̇ enters only through the momentum difference.
///
/// # Discretisation
///
/// Exact for the first-order filter (zero-order-hold equivalent), not the
/// forward-Euler update of ż. Over one update period h from t_k to t_{k+1},
/// with τ the wrench held over it, the mean disturbance is, exactly,
///
/// ```text
/// d̄_k = (p_{k+1} − p_k)/h − τ + (1/h)∫n dt ≈ (p_{k+1} − p_k)/h − τ + (n_k + n_{k+1})/2
/// ```
///
/// (the integral of n by the trapezoidal rule, error h²/12 · n̈), and
/// d̂̇ = L (d̄_k − d̂) integrated exactly over the period is
///
/// ```text
/// d̂_{k+1} = α d̂_k + (1 − α) d̄_k,     α_i = e^{−λ_i h}
/// ```
///
/// Why: the update is stable and the filter's pole is exactly e^{−λh} for
/// every λh (forward Euler needs λh < 2 and puts the pole at 1 − λh,
/// (λh)²/2 off e^{−λh} per step), a constant d is
/// recovered with no bias other than the trapezoid's, and nothing depends
/// on how the period compares with 1/λ. The cost is one sample of memory
/// (p and n at the previous update).
///
/// In short: a momentum-based nonlinear disturbance observer of the lumped
/// wrench d in M ν̇ + n(ν, η) = τ + d.
///
/// Call [`DisturbanceObserver::update`] once per period with the state
/// measured now and the wrench that was applied over the period that just
/// ended. The first call after [`DisturbanceObserver::new`] or
/// [`DisturbanceObserver::reset`] only records the state (there is no
/// momentum difference yet) and returns the initial estimate, zero.
#[derive(Debug, Clone, PartialEq)]
pub struct DisturbanceObserver {
    bandwidth_rad_s: PerDof<f64>,
    estimate: Vector6<f64>,
    previous: Option<Sample>,
}

impl DisturbanceObserver {
    /// An observer with bandwidth λ_i (rad/s) per degree of freedom: the
    /// estimate of d_i follows d_i through λ_i / (s + λ_i). Every λ_i must be
    /// finite and positive; the first that is not is named in the error.
    pub fn new(bandwidth_rad_s: PerDof<f64>) -> Result<Self, ObserverError> {
        for (dof, &value) in bandwidth_rad_s.pairs() {
            if !(value.is_finite() && value > 0.0) {
                return Err(ObserverError::Bandwidth { dof, value });
            }
        }
        Ok(Self {
            bandwidth_rad_s,
            estimate: Vector6::zeros(),
            previous: None,
        })
    }

    /// The bandwidths λ_i, rad/s.
    pub fn bandwidth_rad_s(&self) -> &PerDof<f64> {
        &self.bandwidth_rad_s
    }

    /// The current estimate d̂ = [X Y Z K M N]ᵀ, body frame, N and N·m.
    pub fn estimate(&self) -> BodyWrench {
        BodyWrench(self.estimate)
    }

    /// Forgets the estimate and the previous sample: afterwards the observer
    /// behaves bit-identically to a freshly built one.
    pub fn reset(&mut self) {
        self.estimate = Vector6::zeros();
        self.previous = None;
    }

    /// One update after a period of `dt_s` seconds: `measured` is the state
    /// now, `tau_applied` the wrench (body frame, N and N·m) held over the
    /// period since the previous update, `vehicle` the nominal model whose M
    /// and n(ν, η) the disturbance is measured against. Returns the new
    /// estimate d̂ (body frame, N and N·m).
    ///
    /// Implements d̂_{k+1} = α d̂_k + (1 − α) [(p_{k+1} − p_k)/h − τ +
    /// (n_k + n_{k+1})/2], α_i = e^{−λ_i h}, p = M ν: the exact discretisation
    /// of d̂̇ = L (d − d̂) for the disturbance's mean over the period (Chen et
    /// al. 2000 in momentum form; see the module documentation).
    ///
    /// Allocation-free. On an error the observer's state is unchanged.
    pub fn update(
        &mut self,
        dt_s: f64,
        vehicle: &Vehicle,
        measured: &Measurement,
        tau_applied: &BodyWrench,
    ) -> Result<BodyWrench, ObserverError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ObserverError::Period { dt_s });
        }
        check_finite("nu", &measured.nu().0)?;
        let q = measured.attitude().quaternion();
        check_finite("attitude", &nalgebra::Vector4::new(q.w, q.i, q.j, q.k))?;
        check_finite("tau_applied", &tau_applied.0)?;

        // Renormalised as the controllers do, so that a quaternion that has
        // drifted by rounding still gives an orthonormal R for g(η).
        let mut attitude = *measured.attitude();
        attitude.renormalize();
        let rotation = attitude.rotation_ned_from_body();
        let now = Sample {
            momentum: vehicle.mass_matrix() * measured.nu().0,
            forcing: vehicle.forcing(measured.nu(), &rotation),
        };
        let Some(before) = self.previous else {
            self.previous = Some(now);
            return Ok(self.estimate());
        };

        // d̄ = Δp/h − τ + (n_k + n_{k+1})/2: the disturbance's mean over the
        // period from the momentum balance ṗ = τ + d − n, n by the trapezoid.
        let mean_disturbance = (now.momentum - before.momentum) / dt_s - tau_applied.0
            + (before.forcing + now.forcing) * 0.5;
        let mut next = self.estimate;
        for (i, &lambda) in self.bandwidth_rad_s.iter().enumerate() {
            // 1 − α = −expm1(−λh), accurate also when λh is tiny.
            let gain = -(-lambda * dt_s).exp_m1();
            next[i] += gain * (mean_disturbance[i] - next[i]);
        }
        check_finite("estimate", &next)?;
        self.estimate = next;
        self.previous = Some(now);
        Ok(self.estimate())
    }
}

/// Checks that every component of `v` is finite.
fn check_finite<const N: usize>(
    quantity: &'static str,
    v: &nalgebra::SVector<f64, N>,
) -> Result<(), ObserverError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ObserverError::NonFinite {
            quantity,
            index,
            value: v[index],
        }),
        None => Ok(()),
    }
}
