//! The thrusters as the NMPC sees them: their configuration matrix and
//! kinds, limits and dynamics ([`ThrusterModel`], checked by
//! [`ThrusterModel::validate`]), built from a [`Layout`]
//! ([`ThrusterModel::from_layout`]). Their state now and the commands of a
//! period are `hmauv_alloc`'s [`hmauv_alloc::ActuatorState`] and
//! [`hmauv_alloc::Command`].

use hmauv_alloc::{Layout, Mount};
use nalgebra::DMatrix;

use super::MAX_THRUSTERS;
use super::config::NmpcError;

/// The thruster configuration the NMPC predicts with, as data
/// ([`super::Nmpc::new`] checks it): B (τ = B u,
/// Fossen 2021 Eq. 11.3) and each thruster's kind, limits and dynamics, in
/// thruster order. u lists the force components thruster by thruster: one
/// (f along d̂) for a fixed thruster, two (f cos α, f sin α in its tilt
/// plane) for a tilting one; for the HM-AUV u = [f₁ₓ f₁_z f₂ₓ f₂_z f₃_y
/// f₃_z]ᵀ.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterModel {
    /// The configuration matrix B, 6 × Σ components.
    pub configuration: DMatrix<f64>,
    /// Per thruster, 1..=[`MAX_THRUSTERS`] of them.
    pub thrusters: Vec<ThrusterLimits>,
}

/// How a thruster's force direction is set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ThrusterKind {
    /// Fixed direction: one force component, no tilt.
    Fixed,
    /// Tilting about an axis: two force components, a servo.
    Tilting {
        /// Servo rate limit, rad/s (finite, > 0).
        tilt_rate_max_rad_s: f64,
    },
}

/// One thruster's kind, limits and dynamics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrusterLimits {
    /// Reverse limit, N (≤ 0).
    pub thrust_min_n: f64,
    /// Forward limit, N (> 0).
    pub thrust_max_n: f64,
    /// Thrust lag T, s (≥ 0).
    pub thrust_time_constant_s: f64,
    /// Fixed or tilting (with its servo's rate limit).
    pub kind: ThrusterKind,
}

impl ThrusterLimits {
    /// Force components: 1 (fixed) or 2 (tilting).
    pub fn components(&self) -> usize {
        match self.kind {
            ThrusterKind::Fixed => 1,
            ThrusterKind::Tilting { .. } => 2,
        }
    }
}

impl ThrusterModel {
    /// The model of a layout: its B (the layout's own, column for column)
    /// and each thruster's kind, limits and dynamics. Refuses a tilting
    /// thruster with a limited tilt range (the prediction's tilt is
    /// continuous), naming its field ([`Layout::field`]).
    pub fn from_layout(layout: &Layout) -> Result<Self, NmpcError> {
        let mut thrusters = Vec::with_capacity(layout.len());
        for (i, t) in layout.thrusters().iter().enumerate() {
            let kind = match *t.mount() {
                Mount::Fixed { .. } => ThrusterKind::Fixed,
                Mount::Tilting {
                    tilt_range_rad: Some(_),
                    ..
                } => {
                    return Err(NmpcError::Thruster {
                        field: layout.field(i, "tilt_range_rad"),
                        message: "a limited tilt range: the prediction needs continuous servos",
                    });
                }
                Mount::Tilting {
                    tilt_range_rad: None,
                    tilt_rate_max_rad_s,
                    ..
                } => ThrusterKind::Tilting {
                    tilt_rate_max_rad_s,
                },
            };
            thrusters.push(ThrusterLimits {
                thrust_min_n: t.thrust_min_n(),
                thrust_max_n: t.thrust_max_n(),
                thrust_time_constant_s: t.thrust_time_constant_s(),
                kind,
            });
        }
        Ok(Self {
            configuration: layout.b().clone(),
            thrusters,
        })
    }

    /// Checks that the description holds together and is of a kind the
    /// prediction covers: 1..=[`MAX_THRUSTERS`] thrusters, B of 6 rows and
    /// one column per force component, finite limits with
    /// thrust_max_n > 0 ≥ thrust_min_n, finite servo rates > 0, finite time
    /// constants ≥ 0, a finite B.
    pub fn validate(&self) -> Result<(), NmpcError> {
        let m = self.thrusters.len();
        if !(1..=MAX_THRUSTERS).contains(&m) {
            return Err(NmpcError::Thrusters(format!(
                "{m} thrusters; 1 to {MAX_THRUSTERS} are supported"
            )));
        }
        let components: usize = self.thrusters.iter().map(ThrusterLimits::components).sum();
        let (rows, cols) = self.configuration.shape();
        if rows != 6 || cols != components {
            return Err(NmpcError::Thrusters(format!(
                "the configuration matrix is {rows}×{cols}, the thrusters have {components} force components (6×{components} expected)"
            )));
        }
        for t in &self.thrusters {
            let limits_ok = t.thrust_max_n.is_finite()
                && t.thrust_max_n > 0.0
                && t.thrust_min_n.is_finite()
                && t.thrust_min_n <= 0.0;
            if !limits_ok {
                return Err(NmpcError::Unsupported(
                    "thrust limits must be finite, thrust_max_n > 0 >= thrust_min_n",
                ));
            }
            if let ThrusterKind::Tilting {
                tilt_rate_max_rad_s,
            } = t.kind
                && !(tilt_rate_max_rad_s.is_finite() && tilt_rate_max_rad_s > 0.0)
            {
                return Err(NmpcError::Unsupported(
                    "the tilt-rate limit must be finite and > 0 (an ideal servo is not a rate to plan)",
                ));
            }
            if !(t.thrust_time_constant_s.is_finite() && t.thrust_time_constant_s >= 0.0) {
                return Err(NmpcError::Unsupported(
                    "thrust time constants must be finite and >= 0",
                ));
            }
        }
        if !self.configuration.iter().all(|v| v.is_finite()) {
            return Err(NmpcError::Unsupported(
                "the configuration matrix must be finite",
            ));
        }
        Ok(())
    }
}
