//! Integral anti-windup for the PID's ∫e (η coordinates: m·s for x y z,
//! rad·s for φ θ ψ), applied after each forward-Euler step I_k + e_k·dt_k.
//!
//! [`AntiWindup::None`] integrates without bound. [`AntiWindup::Clamp`]
//! clamps each component of the integral state to ±`integral_limit[i]`, so
//! the integral contribution can never exceed K_i,i·limit_i.
//!
//! [`AntiWindup::Conditional`] (conditional integration, Åström & Hägglund
//! 2006 §3.5, "Integrator windup"): with w_i the generalized force the
//! vehicle can deliver on DOF i (N for x y z, N·m for φ θ ψ; the
//! scenarios crate derives it from B and the thrust limits), component i of
//! ∫e is **not advanced** in a period where the commanded τ_η,i already
//! exceeds ±w_i and e_i would push it further out (sign e_i = sign τ_η,i,
//! K_i ≥ 0), and the integral is clamped so that |K_i,i ∫e_i| ≤ w_i. While the
//! thrusters are saturated (the spiral's first seconds from rest) the
//! integral therefore stops growing instead of storing error it cannot act
//! on, and it can never ask for more than the axis can deliver.

use hmauv_model::Field;
use nalgebra::Vector6;

use crate::gains::GainsError;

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
        /// |∫e_i| ≤ integral_limit\[i\].
        integral_limit: [f64; 6],
    },
    /// Conditional integration against the axes' authority (module docs):
    /// `wrench_limit[i]` = w_i > 0 in N (x y z) and N·m (φ θ ψ), η order.
    Conditional {
        /// The generalized force the vehicle can deliver per DOF.
        wrench_limit: [f64; 6],
    },
}

impl AntiWindup {
    /// Refuses clamp limits that are negative or NaN (+inf: no clamp on
    /// that DOF) and wrench limits that are not finite and positive, naming
    /// the element (`anti_windup.integral_limit[2]`) of `file`.
    pub fn validate(&self, file: &str) -> Result<(), GainsError> {
        match self {
            AntiWindup::None => {}
            AntiWindup::Clamp { integral_limit } => {
                let field = Field::new(file, "anti_windup.integral_limit").or_infinite();
                for (i, &value) in integral_limit.iter().enumerate() {
                    field.element(i).non_negative(value)?;
                }
            }
            AntiWindup::Conditional { wrench_limit } => {
                let field = Field::new(file, "anti_windup.wrench_limit");
                for (i, &value) in wrench_limit.iter().enumerate() {
                    field.element(i).positive(value)?;
                }
            }
        }
        Ok(())
    }

    /// I_{k+1} from I_k = `integral`: the forward-Euler step with the error
    /// `e` over `dt_s`, then this rule (module docs). `tau_eta` is the
    /// period's commanded generalized force and `ki` the integral gains.
    #[inline]
    pub fn next_integral(
        &self,
        integral: &Vector6<f64>,
        e: &Vector6<f64>,
        tau_eta: &Vector6<f64>,
        ki: &[f64; 6],
        dt_s: f64,
    ) -> Vector6<f64> {
        let mut next = integral + e * dt_s;
        match self {
            AntiWindup::None => {}
            AntiWindup::Clamp { integral_limit } => {
                for (n, &l) in next.iter_mut().zip(integral_limit) {
                    *n = n.clamp(-l, l);
                }
            }
            AntiWindup::Conditional { wrench_limit } => {
                for k in 0..6 {
                    let w = wrench_limit[k];
                    let pushing_out = tau_eta[k].abs() > w && e[k] * tau_eta[k] > 0.0;
                    if pushing_out {
                        next[k] = integral[k];
                    }
                    if ki[k] > 0.0 {
                        let l = w / ki[k];
                        next[k] = next[k].clamp(-l, l);
                    }
                }
            }
        }
        next
    }
}

#[cfg(test)]
// The rule's arithmetic is one forward-Euler step and a clamp: the
// results are compared exactly, against the same operations.
#[allow(clippy::float_cmp)]
mod tests {
    use super::*;

    const KI: [f64; 6] = [1.0, 2.0, 3.0, 0.4, 0.5, 0.6];
    const W: [f64; 6] = [5.0, 5.0, 5.0, 1.0, 1.0, 1.0];
    const DT: f64 = 0.01;

    fn v(x: f64) -> Vector6<f64> {
        Vector6::repeat(x)
    }

    #[test]
    fn val_conditional_holds_the_integral_while_the_demand_is_beyond_reach() {
        let rule = AntiWindup::Conditional { wrench_limit: W };
        let i0 = v(0.3);
        // Demand beyond w and the error pushing it further: I stays, bit
        // for bit.
        assert_eq!(rule.next_integral(&i0, &v(1.0), &v(10.0), &KI, DT), i0);
        // The same demand with the error of the other sign: integrating
        // reduces it, so it is allowed (forward Euler, exactly).
        assert_eq!(
            rule.next_integral(&i0, &v(-1.0), &v(10.0), &KI, DT),
            i0 + v(-1.0) * DT
        );
        // Within reach: plain forward Euler, as without a rule.
        let free = AntiWindup::None.next_integral(&i0, &v(1.0), &v(0.5), &KI, DT);
        assert_eq!(rule.next_integral(&i0, &v(1.0), &v(0.5), &KI, DT), free);
    }

    #[test]
    fn val_conditional_caps_the_integral_demand_at_the_limit() {
        // |K_i I| ≤ w whatever the error: from I at the cap, a step that
        // would pass it lands on w/K_i exactly.
        let rule = AntiWindup::Conditional { wrench_limit: W };
        let cap = Vector6::from_fn(|k, _| W[k] / KI[k]);
        let next = rule.next_integral(&cap, &v(1.0), &v(0.0), &KI, DT);
        assert_eq!(next, cap);
        let next = rule.next_integral(&(-cap), &v(-1.0), &v(0.0), &KI, DT);
        assert_eq!(next, -cap);
        // K_i = 0 on a DOF: its integral has no demand to cap.
        let mut ki = KI;
        ki[2] = 0.0;
        let next = rule.next_integral(&v(100.0), &v(1.0), &v(0.0), &ki, DT);
        assert_eq!(next[2], 100.0 + DT);
    }

    #[test]
    fn val_limits_are_validated_naming_the_element() {
        let mut w = W;
        w[3] = 0.0;
        let e = AntiWindup::Conditional { wrench_limit: w }
            .validate("<f>")
            .unwrap_err();
        assert!(e.to_string().contains("anti_windup.wrench_limit[3]"), "{e}");
        let mut l = [1.0; 6];
        l[2] = f64::NAN;
        let e = AntiWindup::Clamp { integral_limit: l }
            .validate("<f>")
            .unwrap_err();
        assert!(
            e.to_string().contains("anti_windup.integral_limit[2]"),
            "{e}"
        );
        assert!(
            AntiWindup::Clamp {
                integral_limit: [f64::INFINITY; 6]
            }
            .validate("<f>")
            .is_ok()
        );
    }
}
