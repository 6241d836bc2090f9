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
//! After each forward-Euler step the [`AntiWindup`] rule of the
//! configuration limits I_{k+1} (module [`crate::anti_windup`]): none, a
//! clamp of ∫e, or conditional integration against the wrench the vehicle
//! can deliver per DOF.

use hmauv_model::wrap_angle;
use hmauv_model::{BodyWrench, Jacobian, NedGeneralizedForce};
use nalgebra::Vector6;

use crate::anti_windup::AntiWindup;
use crate::gains::{GainsError, PidGains};
use crate::interface::{
    ControlError, Controller, Measurement, Reference, check_finite, check_inputs,
};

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
    /// Body wrench directions the thrusters can no longer produce (a
    /// reported fault), orthonormal: the integral does not advance along
    /// them ([`Pid::set_lost_directions`]).
    lost: Option<Box<[[f64; 6]]>>,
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
        config.anti_windup.validate("<pid config>")?;
        let name = match config.law {
            PidLaw::Corrected => "pid",
            PidLaw::AsPublishedEq16 => "pid_eq16_as_published",
        };
        Ok(Self {
            config,
            integral: Vector6::zeros(),
            name,
            lost: None,
        })
    }

    /// The body wrench directions (X Y Z K M N, orthonormal) the thrusters
    /// can no longer produce, after a reported fault
    /// ([`hmauv_alloc::Actuation::unreachable`]): from the next period the
    /// integral's step is projected so that its body wrench J(η)ᵀ K_i ΔI
    /// has no component along them (error the vehicle cannot act on is not
    /// stored). An empty list restores the plain integral.
    pub fn set_lost_directions(&mut self, directions: &[[f64; 6]]) {
        self.lost = (!directions.is_empty()).then(|| directions.into());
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
        let mut e = reference.eta_d.0 - measured.eta().0;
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
        let jacobian = measured
            .jacobian()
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
                let eta_dot = jacobian.pose_rate(measured.nu()).0;
                let e_dot = match self.config.derivative {
                    DerivativeForm::PaperEq15 => -eta_dot,
                    DerivativeForm::Tracking => reference.eta_d_dot.0 - eta_dot,
                };
                p + i + kd.component_mul(&e_dot)
            }
        };
        let tau = jacobian.body_wrench(&NedGeneralizedForce(tau_eta));
        check_finite(t_s, "tau", &tau.0)?;
        let next = self.config.anti_windup.next_integral(
            &self.integral,
            &e,
            &tau_eta,
            &self.config.gains.ki,
            dt_s,
        );
        self.integral = match &self.lost {
            None => next,
            Some(lost) => {
                self.integral + project_step(&jacobian, lost, &ki, &(next - self.integral))
            }
        };
        Ok(PidEval { jacobian, tau })
    }
}

/// The integral step ΔI (η coordinates) without the part whose body wrench
/// lies along `lost` (orthonormal body directions): with v = K_i ΔI and
/// b = J(η)ᵀ v, b' = b − Σ d dᵀ b, v' = J(η)⁻ᵀ b' (J⁻ᵀ = diag(R, T⁻ᵀ):
/// Fossen 2021 Eq. 2.40–2.42), ΔI' = v' / K_i; a DOF without integral gain
/// keeps its step (it adds no wrench).
fn project_step(
    jacobian: &hmauv_model::Jacobian,
    lost: &[[f64; 6]],
    ki: &Vector6<f64>,
    step: &Vector6<f64>,
) -> Vector6<f64> {
    let v = ki.component_mul(step);
    let mut b = jacobian.body_wrench(&NedGeneralizedForce(v)).0;
    for d in lost {
        let d = Vector6::from_column_slice(d);
        b -= d * d.dot(&b);
    }
    let f = jacobian.ned_from_body().matrix() * b.fixed_rows::<3>(0);
    let m = jacobian.body_rate_from_euler_rate().transpose() * b.fixed_rows::<3>(3);
    Vector6::from_fn(|k, _| {
        let vk = if k < 3 { f[k] } else { m[k - 3] };
        if ki[k] > 0.0 { vk / ki[k] } else { step[k] }
    })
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

#[cfg(test)]
// Tests index several parallel arrays per DOF.
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use hmauv_model::{BodyVelocity, EulerZyx, NedPose, NedPoseAccel, NedPoseRate};
    use nalgebra::Matrix3;

    fn gains() -> PidGains {
        PidGains {
            kp: [10.0, 20.0, 30.0, 4.0, 5.0, 6.0],
            ki: [1.0, 2.0, 3.0, 0.4, 0.5, 0.6],
            kd: [7.0, 8.0, 9.0, 0.7, 0.8, 0.9],
        }
    }

    fn pid(law: PidLaw, derivative: DerivativeForm, anti_windup: AntiWindup) -> Pid {
        Pid::new(PidConfig {
            gains: gains(),
            derivative,
            law,
            anti_windup,
        })
        .unwrap()
    }

    fn reference(eta_d: [f64; 6], eta_d_dot: [f64; 6]) -> Reference {
        Reference {
            eta_d: NedPose(Vector6::from_column_slice(&eta_d)),
            eta_d_dot: NedPoseRate(Vector6::from_column_slice(&eta_d_dot)),
            eta_d_ddot: NedPoseAccel(Vector6::zeros()),
        }
    }

    fn measurement(eta: [f64; 6], nu: [f64; 6]) -> Measurement {
        Measurement::from_euler(
            NedPose(Vector6::from_column_slice(&eta)),
            BodyVelocity(Vector6::from_column_slice(&nu)),
        )
    }

    /// R(Θ) and T(Θ) typed in from Fossen 2021 Eq. 2.18 and 2.41, independent
    /// of the model crate's code.
    fn hand_r_t(phi: f64, th: f64, psi: f64) -> (Matrix3<f64>, Matrix3<f64>) {
        let (sf, cf, st, ct, ss, cs) = (
            phi.sin(),
            phi.cos(),
            th.sin(),
            th.cos(),
            psi.sin(),
            psi.cos(),
        );
        let r = Matrix3::new(
            cs * ct,
            -ss * cf + cs * st * sf,
            ss * sf + cs * cf * st,
            ss * ct,
            cs * cf + sf * st * ss,
            -cs * sf + st * ss * cf,
            -st,
            ct * sf,
            ct * cf,
        );
        let t = Matrix3::new(
            1.0,
            sf * st / ct,
            cf * st / ct,
            0.0,
            cf,
            -sf,
            0.0,
            sf / ct,
            cf / ct,
        );
        (r, t)
    }

    /// With body sway (Y) lost, the integral's body wrench
    /// Jᵀ(K_i ∘ I) has no Y component after any step, at an attitude
    /// where Y mixes every earth axis (R and T by hand, Fossen Eq. 2.18 and
    /// 2.41); its other components are those of the plain integral's step
    /// less their Y part. Without lost directions the integral is the
    /// plain one. Would catch a projection in earth coordinates (the Y
    /// component would survive), a missing T⁻ᵀ (the moments would move), or
    /// a projection that leaves the step unscaled by K_i.
    #[test]
    fn val_lost_direction_is_not_integrated() {
        let (phi, th, psi) = (0.3, -0.2, 1.1);
        let r = reference([1.0, -2.0, 0.5, 0.2, 0.1, -0.3], [0.0; 6]);
        let m = measurement([0.0, 0.0, 0.0, phi, th, psi], [0.0; 6]);
        let mut plain = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        let mut lost = plain.clone();
        lost.set_lost_directions(&[[0.0, 1.0, 0.0, 0.0, 0.0, 0.0]]);
        for _ in 0..3 {
            plain.update(0.0, 0.1, &r, &m).unwrap();
            lost.update(0.0, 0.1, &r, &m).unwrap();
        }
        let (rot, t) = hand_r_t(phi, th, psi);
        let ki = Vector6::from_column_slice(&gains().ki);
        let body = |i: &Vector6<f64>| {
            let v = ki.component_mul(i);
            let f = rot.transpose() * v.fixed_rows::<3>(0);
            let mm = t.transpose() * v.fixed_rows::<3>(3);
            [f[0], f[1], f[2], mm[0], mm[1], mm[2]]
        };
        let (bp, bl) = (body(&plain.integral().0), body(&lost.integral().0));
        assert!(bp[1].abs() > 0.1, "the plain integral pushes sway: {bp:?}");
        assert!(bl[1].abs() < 1e-12, "sway integrated: {bl:?}");
        for k in [0, 2, 3, 4, 5] {
            assert_relative_eq!(bl[k], bp[k], max_relative = 1e-12, epsilon = 1e-12);
        }
        lost.set_lost_directions(&[]);
        lost.reset();
        plain.reset();
        lost.update(0.0, 0.1, &r, &m).unwrap();
        plain.update(0.0, 0.1, &r, &m).unwrap();
        assert_eq!(lost.integral(), plain.integral());
    }

    #[test]
    fn val_zero_error_gives_zero_output() {
        // η = η_d at a non-trivial attitude, and ν = J⁻¹η̇_d so that
        // ė = η̇_d − Jν = 0 (tracking form): every term vanishes, at every
        // step (the integral stays 0).
        let eta = [1.0, -2.0, 3.0, 0.3, -0.4, 1.2];
        let eta_d_dot = [0.5, -0.2, 0.1, 0.05, 0.1, -0.2];
        let j = Jacobian::new(&EulerZyx::new(0.3, -0.4, 1.2)).unwrap();
        let nu = j.body_velocity(&NedPoseRate(Vector6::from_column_slice(&eta_d_dot)));
        let r = reference(eta, eta_d_dot);
        let m = measurement(eta, nu.0.into());
        for law in [PidLaw::Corrected, PidLaw::AsPublishedEq16] {
            let mut c = pid(law, DerivativeForm::Tracking, AntiWindup::None);
            for k in 0..5 {
                let tau = c.update(k as f64 * 0.01, 0.01, &r, &m).unwrap();
                // J⁻¹ then J: rounding ~1e-16 relative to |η̇_d| times K_d ≤ 9.
                assert!(tau.0.abs().max() < 1e-13, "{law:?} {k}: {tau:?}");
            }
        }
        // Paper form: ė = −Jν, so zero output needs ν = 0 as well.
        let mut c = pid(
            PidLaw::Corrected,
            DerivativeForm::PaperEq15,
            AntiWindup::None,
        );
        let tau = c
            .update(
                0.0,
                0.01,
                &reference(eta, [0.0; 6]),
                &measurement(eta, [0.0; 6]),
            )
            .unwrap();
        assert!(tau.0.iter().all(|v| *v == 0.0));
    }

    #[test]
    fn val_step_matches_hand_computation() {
        // Two calls at a non-trivial attitude; the second has all three
        // terms: I₁ = e₀·dt (forward Euler), ė = η̇_d − J(η)ν.
        let (phi, th, psi) = (0.3, -0.4, 1.2);
        let eta = [1.0, -2.0, 3.0, phi, th, psi];
        let nu = [0.4, -0.3, 0.2, 0.1, -0.2, 0.3];
        let e0 = [0.5, -0.25, 0.1, 0.2, -0.1, 0.05];
        let e1 = [0.4, -0.2, 0.05, 0.1, -0.05, 0.02];
        let eta_d_dot = [0.1, 0.2, -0.1, 0.02, 0.03, -0.04];
        let dt = 0.02;
        let add =
            |a: &[f64; 6], b: &[f64; 6]| -> [f64; 6] { core::array::from_fn(|i| a[i] + b[i]) };
        let mut c = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        let m = measurement(eta, nu);
        c.update(0.0, dt, &reference(add(&eta, &e0), eta_d_dot), &m)
            .unwrap();
        let tau = c
            .update(dt, dt, &reference(add(&eta, &e1), eta_d_dot), &m)
            .unwrap();

        let (r, t) = hand_r_t(phi, th, psi);
        let v1 = nalgebra::Vector3::new(nu[0], nu[1], nu[2]);
        let w = nalgebra::Vector3::new(nu[3], nu[4], nu[5]);
        let eta_dot = [r * v1, t * w];
        let g = gains();
        let mut tau_eta = [0.0; 6];
        for i in 0..6 {
            let e_dot = eta_d_dot[i] - eta_dot[i / 3][i % 3];
            tau_eta[i] = g.kp[i] * e1[i] + g.ki[i] * e0[i] * dt + g.kd[i] * e_dot;
        }
        let f = r.transpose() * nalgebra::Vector3::new(tau_eta[0], tau_eta[1], tau_eta[2]);
        let mo = t.transpose() * nalgebra::Vector3::new(tau_eta[3], tau_eta[4], tau_eta[5]);
        let want = [f[0], f[1], f[2], mo[0], mo[1], mo[2]];
        for i in 0..6 {
            assert_relative_eq!(tau.0[i], want[i], epsilon = 1e-12, max_relative = 1e-12);
        }
        // The stored integral is now (e₀ + e₁)·dt.
        for i in 0..6 {
            assert_relative_eq!(
                c.integral().0[i],
                (e0[i] + e1[i]) * dt,
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn val_anti_windup_clamps_integral() {
        // Constant error e = 1 in every DOF at zero attitude (J = I) for
        // 1000 steps of 0.01 s: unclamped ∫e reaches 10; clamped stops at
        // the limit, and the output's integral part is K_i·limit.
        let limit = [0.5, 1.0, 2.0, 0.1, 0.2, 0.3];
        let r = reference([1.0, 1.0, 1.0, 1.0, 1.0, 1.0], [0.0; 6]);
        let m = measurement([0.0; 6], [0.0; 6]);
        let mut free = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        let mut clamped = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::Clamp {
                integral_limit: limit,
            },
        );
        let mut tau_c = BodyWrench::zeros();
        for k in 0..1001 {
            free.update(k as f64 * 0.01, 0.01, &r, &m).unwrap();
            tau_c = clamped.update(k as f64 * 0.01, 0.01, &r, &m).unwrap();
        }
        let g = gains();
        for i in 0..6 {
            assert_relative_eq!(free.integral().0[i], 10.01, max_relative = 1e-12);
            assert_relative_eq!(clamped.integral().0[i], limit[i]);
            assert_relative_eq!(
                tau_c.0[i],
                g.kp[i] + g.ki[i] * limit[i],
                max_relative = 1e-12
            );
        }
        // The clamp releases at once when the error changes sign.
        let r_neg = reference([-1.0; 6], [0.0; 6]);
        clamped.update(10.01, 0.01, &r_neg, &m).unwrap();
        for i in 0..6 {
            assert_relative_eq!(
                clamped.integral().0[i],
                limit[i] - 0.01,
                max_relative = 1e-12
            );
        }
    }

    #[test]
    fn val_angle_error_wraps_across_pi() {
        // ψ_d = 3.1, ψ = −3.1: the raw difference 6.2 rad is the short way
        // round −(2π − 6.2) = −0.0832 rad; the same for φ and θ-free DOF.
        let r = reference([0.0, 0.0, 0.0, 3.1, 0.0, 3.1], [0.0; 6]);
        let m = measurement([0.0, 0.0, 0.0, -3.1, 0.0, -3.1], [0.0; 6]);
        let e = Pid::pose_error(&r, &m);
        let want = 6.2 - core::f64::consts::TAU;
        assert_relative_eq!(e[3], want, max_relative = 1e-12);
        assert_relative_eq!(e[5], want, max_relative = 1e-12);
        // And the integral accumulates the wrapped error.
        let mut c = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        c.update(0.0, 0.1, &r, &m).unwrap();
        assert_relative_eq!(c.integral().0[5], want * 0.1, max_relative = 1e-12);
    }

    #[test]
    fn val_as_published_eq16_has_no_derivative_action() {
        // Same error, two very different velocities: Eq. 16 as printed gives
        // the same τ (no ė term) equal to J(η)ᵀ(2K_p e) on the first call;
        // the corrected law's τ changes by J(η)ᵀK_d(−J(η)Δν).
        let eta = [0.0, 0.0, 0.0, 0.2, 0.3, -0.5];
        let r = reference([1.0, 2.0, 3.0, 0.3, 0.1, -0.4], [0.0; 6]);
        let m_slow = measurement(eta, [0.0; 6]);
        let m_fast = measurement(eta, [2.0, -1.0, 0.5, 1.0, -0.5, 0.7]);
        let mut a = pid(
            PidLaw::AsPublishedEq16,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        let mut b = a.clone();
        let ta = a.update(0.0, 0.01, &r, &m_slow).unwrap();
        let tb = b.update(0.0, 0.01, &r, &m_fast).unwrap();
        assert_eq!(ta, tb);
        let j = Jacobian::new(&EulerZyx::new(0.2, 0.3, -0.5)).unwrap();
        let e = Pid::pose_error(&r, &m_slow);
        let twice_p = Vector6::from_fn(|i, _| 2.0 * gains().kp[i] * e[i]);
        let want = j.body_wrench(&NedGeneralizedForce(twice_p));
        for i in 0..6 {
            assert_relative_eq!(ta.0[i], want.0[i], max_relative = 1e-12, epsilon = 1e-12);
        }
        let mut c = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        let mut d = c.clone();
        let tc = c.update(0.0, 0.01, &r, &m_slow).unwrap();
        let td = d.update(0.0, 0.01, &r, &m_fast).unwrap();
        let kd_term = Vector6::from_fn(|i, _| -gains().kd[i] * j.pose_rate(&m_fast.nu).0[i]);
        let diff = j.body_wrench(&NedGeneralizedForce(kd_term));
        for i in 0..6 {
            assert_relative_eq!(
                td.0[i] - tc.0[i],
                diff.0[i],
                max_relative = 1e-10,
                epsilon = 1e-10
            );
        }
        assert!((td.0 - tc.0).norm() > 1.0);
    }

    #[test]
    fn val_paper_eq15_and_tracking_differ_by_kd_eta_d_dot() {
        let eta = [0.0, 0.0, 0.0, 0.2, 0.3, -0.5];
        let eta_d_dot = [0.3, -0.2, 0.1, 0.05, -0.04, 0.03];
        let r = reference([1.0, 2.0, 3.0, 0.3, 0.1, -0.4], eta_d_dot);
        let m = measurement(eta, [0.1, 0.2, 0.3, 0.01, 0.02, 0.03]);
        let mut a = pid(
            PidLaw::Corrected,
            DerivativeForm::PaperEq15,
            AntiWindup::None,
        );
        let mut b = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        let ta = a.update(0.0, 0.01, &r, &m).unwrap();
        let tb = b.update(0.0, 0.01, &r, &m).unwrap();
        let j = Jacobian::new(&EulerZyx::new(0.2, 0.3, -0.5)).unwrap();
        let kd = Vector6::from_fn(|i, _| gains().kd[i] * eta_d_dot[i]);
        let want = j.body_wrench(&NedGeneralizedForce(kd));
        for i in 0..6 {
            assert_relative_eq!(
                tb.0[i] - ta.0[i],
                want.0[i],
                max_relative = 1e-10,
                epsilon = 1e-12
            );
        }
    }

    #[test]
    fn regress_bit_identical_after_reset() {
        let mut c = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::Clamp {
                integral_limit: [1.0; 6],
            },
        );
        let run = |c: &mut Pid| -> Vec<u64> {
            let mut out = Vec::new();
            for k in 0..200 {
                let t = k as f64 * 0.01;
                let r = reference(
                    [t.sin(), t.cos(), 0.1 * t, 0.5 * t.sin(), 0.2, t],
                    [t.cos(), -t.sin(), 0.1, 0.5 * t.cos(), 0.0, 1.0],
                );
                let m = measurement(
                    [0.0, 0.1, 0.0, 0.1, 0.0, 0.0],
                    [0.1, 0.0, 0.0, 0.0, 0.1, 0.0],
                );
                let tau = c.update(t, 0.01, &r, &m).unwrap();
                out.extend(tau.0.iter().map(|v| v.to_bits()));
            }
            out
        };
        let first = run(&mut c);
        c.reset();
        let second = run(&mut c);
        assert_eq!(first, second);
        let mut fresh = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::Clamp {
                integral_limit: [1.0; 6],
            },
        );
        assert_eq!(run(&mut fresh), first);
    }

    #[test]
    fn val_errors_name_time_and_quantity() {
        let mut c = pid(
            PidLaw::Corrected,
            DerivativeForm::Tracking,
            AntiWindup::None,
        );
        let r = reference([0.0; 6], [0.0; 6]);
        let sing = measurement(
            [0.0, 0.0, 0.0, 0.0, core::f64::consts::FRAC_PI_2, 0.0],
            [0.0; 6],
        );
        match c.update(1.5, 0.01, &r, &sing) {
            Err(ControlError::Singularity { t_s, source }) => {
                assert_relative_eq!(t_s, 1.5);
                assert_relative_eq!(source.pitch_rad, core::f64::consts::FRAC_PI_2);
            }
            other => panic!("{other:?}"),
        }
        let mut nan = measurement([0.0; 6], [0.0; 6]);
        nan.nu.0[4] = f64::NAN;
        let err = c.update(2.0, 0.01, &r, &nan).unwrap_err();
        assert!(matches!(
            err,
            ControlError::NonFinite {
                quantity: "nu",
                index: 4,
                ..
            }
        ));
        assert!(err.to_string().contains("t = 2 s"), "{err}");
        let ok = measurement([0.0; 6], [0.0; 6]);
        assert!(matches!(
            c.update(0.0, 0.0, &r, &ok),
            Err(ControlError::InvalidPeriod { .. })
        ));
        // An error leaves the integral untouched.
        assert!(c.integral().0.iter().all(|v| *v == 0.0));
    }

    #[test]
    fn val_config_is_validated() {
        let mut g = gains();
        g.kd[2] = -1.0;
        let e = Pid::new(PidConfig {
            gains: g,
            ..PidConfig::default()
        })
        .unwrap_err();
        assert!(e.to_string().contains("pid.kd[2]"), "{e}");
        let e = Pid::new(PidConfig {
            gains: gains(),
            anti_windup: AntiWindup::Clamp {
                integral_limit: [1.0, 1.0, f64::NAN, 1.0, 1.0, 1.0],
            },
            ..PidConfig::default()
        })
        .unwrap_err();
        assert!(
            e.to_string().contains("anti_windup.integral_limit[2]"),
            "{e}"
        );
    }

    proptest::proptest! {
        #![proptest_config(hmauv_testkit::proptest_config(256))]

        /// Invariant: adding 2πk to any measured or desired Euler angle does
        /// not change the PID's output (the error is wrapped and J(η) is
        /// 2π-periodic). Tolerance: sin/cos and the wrap of angles up to
        /// |2πk| ≈ 60 rad lose ~|angle|·ε ≈ 1e-14 rad; times gains ≤ 30 and
        /// |J| ≤ 1/cos θ ≤ 4 (|θ| < 1.3), 1e-9 absolute is far above it.
        #[test]
        fn prop_pid_output_is_2pi_periodic_in_angles(
            eta in proptest::array::uniform6(-1.3f64..1.3),
            eta_d in proptest::array::uniform6(-3.0f64..3.0),
            nu in proptest::array::uniform6(-1.0f64..1.0),
            k in proptest::array::uniform6(-3i32..=3),
        ) {
            let mut a = pid(PidLaw::Corrected, DerivativeForm::Tracking, AntiWindup::None);
            let mut b = a.clone();
            let r = reference(eta_d, [0.1; 6]);
            let m = measurement(eta, nu);
            let mut eta_k = eta;
            let mut eta_d_k = eta_d;
            for i in 3..6 {
                eta_k[i] += core::f64::consts::TAU * f64::from(k[i]);
                eta_d_k[i] -= core::f64::consts::TAU * f64::from(k[i - 3]);
            }
            for _ in 0..2 {
                let ta = a.update(0.0, 0.01, &r, &m).unwrap();
                let tb = b.update(0.0, 0.01, &reference(eta_d_k, [0.1; 6]), &measurement(eta_k, nu)).unwrap();
                for i in 0..6 {
                    proptest::prop_assert!((ta.0[i] - tb.0[i]).abs() < 1e-9, "{i}: {} vs {}", ta.0[i], tb.0[i]);
                }
            }
        }
    }
}
