//! The paper's earth-frame PID (Eq. 15–16), per DOF, with its as-published
//! variant.
//!
//! ```text
//! e   = η_d − η                 angles wrapped to (−π, π]          (Eq. 15)
//! ė   = −J(η)ν                  DerivativeForm::PaperEq15           (Eq. 15)
//! ė   = η̇_d − J(η)ν             DerivativeForm::Tracking
//! τ_η = K_p e + K_i ∫e + K_d ė   PidLaw::Corrected
//! τ_η = K_p e + K_i ∫e + K_p e   PidLaw::AsPublishedEq16 (Eq. 16 as printed:
//!                               K_p twice, no derivative term)
//! τ   = J(η)ᵀ τ_η                                                   (Eq. 16)
//! ```
//!
//! ## Integration rule
//!
//! ∫e is integrated by forward Euler at the control rate: the call at t_k
//! uses I_k, then stores I_{k+1} = clamp(I_k + e_k·dt_k). This is the exact
//! integral of the sampled error as the zero-order hold presents it
//! (e held at e_j over [t_j, t_j + dt_j)); the first call after a reset has
//! no integral action (I₀ = 0).
//!
//! ## Anti-windup
//!
//! [`AntiWindup::Clamp`]: each component of the integral state is clamped to
//! ±`integral_limit[i]` (m·s for x y z, rad·s for φ θ ψ) after every update,
//! so the integral contribution can never exceed K_i,i·limit_i.
//! [`AntiWindup::None`] integrates without bound.

use hmauv_model::frames::wrap_angle;
use hmauv_model::{BodyWrench, Jacobian, NedGeneralizedForce};
use nalgebra::Vector6;

use crate::gains::{GainsError, PidGains};
use crate::{ControlError, Controller, Measurement, Reference, check_finite, check_inputs};

/// Which error derivative feeds the K_d term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DerivativeForm {
    /// ė = −J(η)ν, as the paper's Eq. 15 writes it (exact only for a
    /// constant set point).
    PaperEq15,
    /// ė = η̇_d − J(η)ν, the true derivative of e for a moving reference.
    #[default]
    Tracking,
}

/// Which control law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PidLaw {
    /// Eq. 16 exactly as printed: τ = J(η)ᵀ(K_p e + K_i ∫e + K_p e), i.e.
    /// twice the proportional term and **no derivative action** (the
    /// [`DerivativeForm`] is then unused).
    AsPublishedEq16,
    /// τ = J(η)ᵀ(K_p e + K_i ∫e + K_d ė), the PID the paper's text describes.
    #[default]
    Corrected,
}

/// Integral anti-windup.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum AntiWindup {
    /// No limit on ∫e.
    #[default]
    None,
    /// Clamp each component of ∫e to ±`integral_limit[i]` (m·s or rad·s,
    /// η order); a limit must be ≥ 0 (`f64::INFINITY` disables it for that
    /// DOF).
    Clamp {
        /// |∫e_i| ≤ integral_limit[i].
        integral_limit: [f64; 6],
    },
}

/// Everything that defines a [`Pid`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidConfig {
    /// K_p, K_i, K_d per DOF.
    pub gains: PidGains,
    /// ė choice.
    pub derivative: DerivativeForm,
    /// Corrected or as-published law.
    pub law: PidLaw,
    /// Integral anti-windup.
    pub anti_windup: AntiWindup,
}

impl Default for PidGains {
    fn default() -> Self {
        Self::zeros()
    }
}

/// ∫e, the integral of the pose error in η coordinates: m·s for x y z,
/// rad·s for φ θ ψ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseErrorIntegral(pub Vector6<f64>);

/// The earth-frame PID of paper Eq. 15–16 (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    config: PidConfig,
    integral: Vector6<f64>,
    name: &'static str,
}

/// The parts of one PID evaluation, for the controllers that build on it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PidEval {
    /// J(η) at the measured attitude.
    pub jacobian: Jacobian,
    /// τ = J(η)ᵀ τ_η.
    pub tau: BodyWrench,
}

impl Pid {
    /// A PID in its reset state. Refuses gains that are negative or not
    /// finite, and integral limits that are negative or NaN (field names as
    /// in a gains file: `pid.kp[3]`, `anti_windup.integral_limit[2]`).
    pub fn new(config: PidConfig) -> Result<Self, GainsError> {
        config.gains.validate("<pid config>")?;
        if let AntiWindup::Clamp { integral_limit } = &config.anti_windup {
            for (i, &value) in integral_limit.iter().enumerate() {
                if value.is_nan() || value < 0.0 {
                    return Err(GainsError::Invalid {
                        file: "<pid config>".to_owned(),
                        field: format!("anti_windup.integral_limit[{i}]"),
                        value,
                    });
                }
            }
        }
        let name = match config.law {
            PidLaw::Corrected => "pid",
            PidLaw::AsPublishedEq16 => "pid_eq16_as_published",
        };
        Ok(Self {
            config,
            integral: Vector6::zeros(),
            name,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PidConfig {
        &self.config
    }

    /// The current integral state I_k (used by the next call).
    pub fn integral(&self) -> PoseErrorIntegral {
        PoseErrorIntegral(self.integral)
    }

    /// e = η_d − η with the three angle errors wrapped to (−π, π] (Eq. 15).
    #[inline]
    pub fn pose_error(reference: &Reference, measured: &Measurement) -> Vector6<f64> {
        let mut e = reference.eta_d.0 - measured.eta.0;
        for i in 3..6 {
            e[i] = wrap_angle(e[i]);
        }
        e
    }

    /// One evaluation; advances the integral.
    #[inline]
    pub(crate) fn eval(
        &mut self,
        t_s: f64,
        dt_s: f64,
        reference: &Reference,
        measured: &Measurement,
    ) -> Result<PidEval, ControlError> {
        check_inputs(t_s, dt_s, reference, measured)?;
        let jacobian = Jacobian::new(&measured.eta.attitude())
            .map_err(|source| ControlError::Singularity { t_s, source })?;
        let g = &self.config.gains;
        let kp = Vector6::from_column_slice(&g.kp);
        let ki = Vector6::from_column_slice(&g.ki);
        let kd = Vector6::from_column_slice(&g.kd);
        let e = Self::pose_error(reference, measured);
        let p = kp.component_mul(&e);
        let i = ki.component_mul(&self.integral);
        let tau_eta = match self.config.law {
            PidLaw::AsPublishedEq16 => p + i + p,
            PidLaw::Corrected => {
                let eta_dot = jacobian.pose_rate(&measured.nu).0;
                let e_dot = match self.config.derivative {
                    DerivativeForm::PaperEq15 => -eta_dot,
                    DerivativeForm::Tracking => reference.eta_d_dot.0 - eta_dot,
                };
                p + i + kd.component_mul(&e_dot)
            }
        };
        let tau = jacobian.body_wrench(&NedGeneralizedForce(tau_eta));
        check_finite(t_s, "tau", &tau.0)?;
        // Forward Euler, then the clamp.
        let mut next = self.integral + e * dt_s;
        if let AntiWindup::Clamp { integral_limit } = &self.config.anti_windup {
            for k in 0..6 {
                let l = integral_limit[k];
                next[k] = next[k].clamp(-l, l);
            }
        }
        self.integral = next;
        Ok(PidEval { jacobian, tau })
    }
}

impl Controller for Pid {
    fn name(&self) -> &str {
        self.name
    }

    fn reset(&mut self) {
        self.integral = Vector6::zeros();
    }

    fn update(
        &mut self,
        t_s: f64,
        dt_s: f64,
        reference: &Reference,
        measured: &Measurement,
    ) -> Result<BodyWrench, ControlError> {
        Ok(self.eval(t_s, dt_s, reference, measured)?.tau)
    }
}
