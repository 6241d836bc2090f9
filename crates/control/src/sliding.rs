//! A model-based sliding-mode controller with a boundary layer, on a
//! body-frame sliding surface with a quaternion attitude error, so that it
//! follows motions through θ = ±90° (the acrobatic loop) where the
//! Euler-angle controllers stop at the singularity.
//!
//! ## Errors and surface
//!
//! Position (NED): e_p = p_d − p, ė_p = ṗ_d − R ν₁.
//!
//! Attitude: q_d = q(Θ_d) from the reference's Euler angles
//! ([`hmauv_model::AttitudeQuat::from_euler`], valid for any Θ_d), and the
//! desired body rate ω_d = T⁻¹(Θ_d) Θ̇_d (Fossen 2021 Eq. 2.42, defined
//! everywhere), ω̇_d = T⁻¹(Θ_d)Θ̈_d + (d/dt T⁻¹)Θ̇_d. The error quaternion
//! q_e = q* ⊗ q_d = (η_e, ε_e) is sign-fixed to η_e ≥ 0 (shortest rotation),
//! and R_e = R(q_e) = RᵀR_d maps ω_d into the body frame. Its kinematics are
//! ε̇_e = ½(η_e I − S(ε_e)) ω̃, ω̃ = R_e ω_d − ω.
//!
//! The reference velocity ν_r and the surface s = ν_r − ν (body frame):
//!
//! ```text
//! ν_r = [ Rᵀ(ṗ_d + Λ_p e_p) ; R_e ω_d + 2 Λ_q ε_e ]
//! ν̇_r = [ −ω × ν_r,₁ + Rᵀ(p̈_d + Λ_p ė_p) ; −ω × (R_e ω_d) + R_e ω̇_d + 2 Λ_q ε̇_e ]
//! ```
//!
//! so s = 0 means ė_p = −Λ_p e_p and ε̇_e = −Λ_q η_e ε_e (the factor 2 makes
//! the small-angle attitude error decay at the same rate Λ as position,
//! since ε_e ≈ ½ × angle error).
//!
//! ## Law (Slotine & Li 1991 §7.2; Fossen 2021 §16.2)
//!
//! ```text
//! τ = M̂ ν̇_r + n̂(ν, q) + K_s s + K_sw sat(s / Φ)      (component-wise sat)
//! ```
//!
//! With the plant M ν̇ = τ − n: M ṡ = −K_s s − K_sw sat(s/Φ) + Δ, where
//! Δ = (M − M̂)ν̇_r + (n − n̂) is the model error. Outside the boundary layer
//! |s_i| > Φ_i the switching term dominates a bounded Δ and drives s into
//! the layer; inside, the saturation is linear (gain K_sw/Φ), which removes
//! the chattering of sign(s) at the price of a residual error of order
//! Φ/Λ.

use hmauv_model::Field;
use hmauv_model::{AttitudeQuat, BodyWrench, Vehicle};
use hmauv_model::{EulerTrig, t_inv_from_trig};
use nalgebra::{Matrix3, Vector3, Vector6};

use crate::gains::GainsError;
use crate::interface::{
    ControlError, Controller, Measurement, Reference, check_finite, check_inputs,
};
use crate::model_terms::t_inv_dot;

/// Sliding-mode gains, body-frame DOF order (surge, sway, heave, roll,
/// pitch, yaw).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingModeGains {
    /// Λ, 1/s: the surface's error-decay rates (position x y z in NED, then
    /// the attitude error's three body axes). > 0.
    pub lambda: [f64; 6],
    /// K_s: linear gain on s, N/(m/s) and N·m/(rad/s). ≥ 0.
    pub k_s: [f64; 6],
    /// K_sw: switching gain, N and N·m; must exceed the model error |Δ_i|
    /// for the sliding condition to hold. ≥ 0.
    pub k_switch: [f64; 6],
    /// Φ: boundary-layer half-width, m/s and rad/s. > 0.
    pub boundary_layer: [f64; 6],
}

impl SlidingModeGains {
    /// A design rule from the vehicle's diagonal inertia m_ii = (M_RB+M_A)_ii:
    /// Λ_i = λ, K_s,i = λ m_ii (so ṡ ≈ −λ s and the nominal error dynamics
    /// have a double pole at −λ), K_sw,i = a_unc m_ii (covers an
    /// acceleration-level model error up to `uncertainty_accel` m/s² or
    /// rad/s²), Φ_i = `boundary_layer`.
    pub fn design(
        vehicle: &Vehicle,
        lambda_rad_s: f64,
        uncertainty_accel: f64,
        boundary_layer: f64,
    ) -> Self {
        let m = vehicle.mass_matrix();
        let mut g = Self {
            lambda: [lambda_rad_s; 6],
            k_s: [0.0; 6],
            k_switch: [0.0; 6],
            boundary_layer: [boundary_layer; 6],
        };
        for i in 0..6 {
            g.k_s[i] = lambda_rad_s * m[(i, i)];
            g.k_switch[i] = uncertainty_accel * m[(i, i)];
        }
        g
    }

    /// A design to a stated disturbance bound, in wrench units: Λ_i = λ,
    /// K_s,i = λ m_ii as in [`SlidingModeGains::design`], and
    ///
    /// ```text
    /// K_sw,i = a m_ii + margin · Δ̄_i        (sliding condition K_sw,i > |Δ_i|)
    /// Φ_i    = max(Φ, K_sw,i T_c / (κ m_ii)),  κ = 1/2
    /// ```
    ///
    /// with Δ̄ = `bound` ([`DisturbanceBound::wrench_bound`]), the model
    /// error the bound states, plus the acceleration-level allowance a =
    /// `uncertainty_accel` of [`SlidingModeGains::design`] for what it does
    /// not (so that the design is never less robust than that rule), and T_c
    /// the control period. Inside the layer the switching term is the linear
    /// gain K_sw,i/Φ_i; sampled at T_c that loop's pole is
    /// 1 − K_sw,i T_c/(Φ_i m_ii), and the floor on Φ_i keeps it at ≥ 1 − κ
    /// (stable, not oscillating) however large the bound. The price is a
    /// wider layer on the light axes (roll): the residual error grows as
    /// Φ_i/λ, which is what an observer or integral action removes.
    pub fn design_to_bound(
        vehicle: &Vehicle,
        lambda_rad_s: f64,
        uncertainty_accel: f64,
        bound: &[f64; 6],
        margin: f64,
        boundary_layer: f64,
        control_period_s: f64,
    ) -> Self {
        const KAPPA: f64 = 0.5;
        let m = vehicle.mass_matrix();
        let mut g = Self::design(vehicle, lambda_rad_s, uncertainty_accel, boundary_layer);
        for i in 0..6 {
            g.k_switch[i] += margin * bound[i];
            g.boundary_layer[i] =
                boundary_layer.max(g.k_switch[i] * control_period_s / (KAPPA * m[(i, i)]));
        }
        g
    }

    /// Checks the constraints above; fields are named `smc.lambda[i]` etc.
    pub fn validate(&self) -> Result<(), GainsError> {
        let file = "<smc config>";
        for (name, arr, strict) in [
            ("lambda", &self.lambda, true),
            ("k_s", &self.k_s, false),
            ("k_switch", &self.k_switch, false),
            ("boundary_layer", &self.boundary_layer, true),
        ] {
            let field = Field::new(file, format!("smc.{name}"));
            for (i, &value) in arr.iter().enumerate() {
                if strict {
                    field.element(i).positive(value)?;
                } else {
                    field.element(i).non_negative(value)?;
                }
            }
        }
        Ok(())
    }
}

/// A bound on the model error Δ = (M − M̂)ν̇ + (n − n̂) that a
/// sliding-mode controller designed on the nominal model must dominate,
/// from the uncertainty a robustness study draws.
///
/// * **CG/CB offsets** of up to δ = `cg_cb_offset_m` per axis, each: the
///   restoring moment r_G × W d − r_B × B d (d the unit "down" vector in the
///   body frame; Fossen 2021 Eq. 4.6) changes by δr_G × W d − δr_B × B d,
///   whose component i is at most δ(|d_j| + |d_k|)(W + B) ≤ √2 δ (W + B)
///   (|d| = 1) at any attitude. The CG offset also moves the rigid body's
///   inertial coupling (the inertia about CO, a vehicle parameter, is
///   kept): M_RB's off-diagonal blocks ∓m S(r_G) and C_RB's r_G terms
///   (Fossen 2021 Eq. 3.44 and 3.57: the force m[ω̇ × r_G + ω × (ω × r_G)],
///   the moment m r_G × (v̇ + ω × v)) change by the same expressions in
///   δr_G, bounded entry-wise with (a ×̄ b) below as
///   m δ [(|ω̇| ×̄ 1) + |ω| ×̄ (|ω| ×̄ 1)] on the forces and
///   m δ (|v̇ + ω × v| ×̄ 1) on the moments, at the reference's motion.
/// * **Coefficients**: every added-mass and damping derivative off by at
///   most the fraction r = `coefficient_rel`. With P = |M_A||ν| (entry-wise
///   absolute values) the changes are bounded term by term:
///   |ΔM_A ν̇| ≤ r |M_A||ν̇|; C_A(ν)ν = [ν₂ × p₁ ; ν₁ × p₁ + ν₂ × p₂] with
///   p = M_A ν (Fossen 2021 Eq. 6.43) changes by at most
///   r [ν₂ ×̄ P₁ ; ν₁ ×̄ P₁ + ν₂ ×̄ P₂], where (a ×̄ b)_i = |a_j||b_k| + |a_k||b_j|;
///   D(ν)ν by at most r (d_lin |ν| + d_quad ν²). These are evaluated at the
///   reference's body velocities and accelerations and the largest over
///   the run is taken (the tracking error's own contribution is left out:
///   the bound is "at the reference's speeds").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceBound {
    /// δ, m: largest CG and CB offset per axis.
    pub cg_cb_offset_m: f64,
    /// r: largest relative error of each added-mass and damping coefficient.
    pub coefficient_rel: f64,
}

impl DisturbanceBound {
    /// Δ̄ per body DOF (N, N·m) for the nominal `vehicle` along the
    /// references `samples` (the run's reference sampled in time; see the
    /// type's docs; the body motion by
    /// [`crate::model_terms::reference_body_motion`], defined at every
    /// attitude).
    pub fn wrench_bound(&self, vehicle: &Vehicle, samples: &[Reference]) -> [f64; 6] {
        let hs = vehicle.hydrostatic();
        let restoring = core::f64::consts::SQRT_2
            * self.cg_cb_offset_m
            * (hs.weight_n.abs() + hs.buoyancy_n.abs());
        let mut bound = [0.0, 0.0, 0.0, restoring, restoring, restoring];
        let m_a = vehicle.m_a().abs();
        let damping = vehicle.damping();
        let m_delta = vehicle.params().rigid_body.mass_kg * self.cg_cb_offset_m;
        for r in samples {
            let (nu, nu_dot) = crate::model_terms::reference_body_motion(r);
            let coupling = cg_coupling(&nu.0, &nu_dot, m_delta);
            let v = nu.0.abs();
            let p = m_a * v;
            let v1 = Vector3::new(v[0], v[1], v[2]);
            let v2 = Vector3::new(v[3], v[4], v[5]);
            let p1 = Vector3::new(p[0], p[1], p[2]);
            let p2 = Vector3::new(p[3], p[4], p[5]);
            let c1 = abs_cross(&v2, &p1);
            let c2 = abs_cross(&v1, &p1) + abs_cross(&v2, &p2);
            let inertial = m_a * nu_dot.abs();
            for i in 0..6 {
                let coriolis = if i < 3 { c1[i] } else { c2[i - 3] };
                let drag = damping.linear[i] * v[i] + damping.quadratic[i] * v[i] * v[i];
                let term = self.coefficient_rel * (inertial[i] + coriolis + drag);
                bound[i] = f64::max(bound[i], restoring_part(i, restoring) + coupling[i] + term);
            }
        }
        bound
    }
}

/// The bound on the change of M_RB ν̇ + C_RB(ν)ν when the CG moves by at
/// most δ per axis, with m δ = `m_delta` (type docs): forces
/// m δ [(|ω̇| ×̄ 1) + |ω| ×̄ (|ω| ×̄ 1)], moments m δ (|v̇ + ω × v| ×̄ 1).
fn cg_coupling(nu: &Vector6<f64>, nu_dot: &Vector6<f64>, m_delta: f64) -> [f64; 6] {
    let ones = Vector3::new(1.0, 1.0, 1.0);
    let v = Vector3::new(nu[0], nu[1], nu[2]);
    let w = Vector3::new(nu[3], nu[4], nu[5]);
    let v_dot = Vector3::new(nu_dot[0], nu_dot[1], nu_dot[2]);
    let w_dot = Vector3::new(nu_dot[3], nu_dot[4], nu_dot[5]);
    let w_abs = w.abs();
    let force = abs_cross(&w_dot.abs(), &ones) + abs_cross(&w_abs, &abs_cross(&w_abs, &ones));
    let moment = abs_cross(&(v_dot + w.cross(&v)).abs(), &ones);
    std::array::from_fn(|i| m_delta * if i < 3 { force[i] } else { moment[i - 3] })
}

/// The restoring part of the bound on DOF i (moments only).
fn restoring_part(i: usize, restoring: f64) -> f64 {
    if i < 3 { 0.0 } else { restoring }
}

/// (a ×̄ b)_i = |a_j||b_k| + |a_k||b_j| for a, b ≥ 0: a bound on |(a′ × b′)_i|
/// for every |a′| ≤ a, |b′| ≤ b entry-wise.
fn abs_cross(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        a[1] * b[2] + a[2] * b[1],
        a[2] * b[0] + a[0] * b[2],
        a[0] * b[1] + a[1] * b[0],
    )
}

/// The sliding-mode controller (module docs). `model` is the controller's
/// copy of the vehicle; it may differ from the plant's.
#[derive(Debug, Clone)]
pub struct SlidingMode {
    gains: SlidingModeGains,
    model: Vehicle,
    last_surface: Vector6<f64>,
}

impl SlidingMode {
    /// Validates the gains.
    pub fn new(gains: SlidingModeGains, model: Vehicle) -> Result<Self, GainsError> {
        gains.validate()?;
        Ok(Self {
            gains,
            model,
            last_surface: Vector6::zeros(),
        })
    }

    /// The gains.
    pub fn gains(&self) -> &SlidingModeGains {
        &self.gains
    }

    /// s = ν_r − ν of the last update (body frame, m/s and rad/s); zero
    /// after a reset. Diagnostic only: it does not affect the next output.
    pub fn last_surface(&self) -> Vector6<f64> {
        self.last_surface
    }

    /// The error quaternion q_e = q* ⊗ q_d with η_e ≥ 0, from the measured
    /// attitude and the reference's Euler angles.
    pub fn attitude_error(reference: &Reference, measured: &Measurement) -> AttitudeQuat {
        let mut q = *measured.attitude();
        q.renormalize();
        let qd = AttitudeQuat::from_euler(&reference.eta_d.attitude());
        let mut qe = q.quaternion().conjugate() * qd.quaternion();
        if qe.w < 0.0 {
            qe = -qe;
        }
        // A product of unit quaternions: unit to rounding.
        AttitudeQuat::from_quaternion_unchecked(qe)
    }
}

/// ν_r and ν̇_r of the module docs, from the reference, the (unit) measured
/// attitude, the measured position (first three entries of η) and ν.
#[inline]
fn reference_velocity(
    g: &SlidingModeGains,
    reference: &Reference,
    q: &AttitudeQuat,
    eta: &hmauv_model::NedPose,
    nu: &hmauv_model::BodyVelocity,
) -> (Vector6<f64>, Vector6<f64>) {
    let r = *q.rotation_ned_from_body().matrix();
    let rt = r.transpose();
    let eta_d = &reference.eta_d.0;
    let eta_d_dot = &reference.eta_d_dot.0;
    let eta_d_ddot = &reference.eta_d_ddot.0;
    let v3 = |v: &Vector6<f64>, k: usize| Vector3::new(v[k], v[k + 1], v[k + 2]);

    // Position.
    let nu = &nu.0;
    let v1 = v3(nu, 0);
    let w = v3(nu, 3);
    let lam_p = Matrix3::from_diagonal(&Vector3::new(g.lambda[0], g.lambda[1], g.lambda[2]));
    let lam_q = Matrix3::from_diagonal(&Vector3::new(g.lambda[3], g.lambda[4], g.lambda[5]));
    let e_p = v3(eta_d, 0) - v3(&eta.0, 0);
    let e_p_dot = v3(eta_d_dot, 0) - r * v1;
    let nu_r1 = rt * (v3(eta_d_dot, 0) + lam_p * e_p);
    let nu_r1_dot = -w.cross(&nu_r1) + rt * (v3(eta_d_ddot, 0) + lam_p * e_p_dot);

    // Attitude.
    let att_d = reference.eta_d.attitude();
    let trig_d = EulerTrig::new(&att_d);
    let t_inv_d = t_inv_from_trig(&trig_d);
    let th_d_dot = v3(eta_d_dot, 3);
    let w_d = t_inv_d * th_d_dot;
    let w_d_dot =
        t_inv_d * v3(eta_d_ddot, 3) + t_inv_dot(&trig_d, th_d_dot[0], th_d_dot[1]) * th_d_dot;
    let qd = AttitudeQuat::from_euler(&att_d);
    let mut qe = q.quaternion().conjugate() * qd.quaternion();
    if qe.w < 0.0 {
        qe = -qe;
    }
    let eps = Vector3::new(qe.i, qe.j, qe.k);
    let eta_e = qe.w;
    let r_e = rt * qd.rotation_ned_from_body().matrix();
    let w_db = r_e * w_d;
    let w_tilde = w_db - w;
    let eps_dot = (w_tilde * eta_e - eps.cross(&w_tilde)) * 0.5;
    let nu_r2 = w_db + lam_q * eps * 2.0;
    let nu_r2_dot = -w.cross(&w_db) + r_e * w_d_dot + lam_q * eps_dot * 2.0;

    (
        Vector6::new(nu_r1[0], nu_r1[1], nu_r1[2], nu_r2[0], nu_r2[1], nu_r2[2]),
        Vector6::new(
            nu_r1_dot[0],
            nu_r1_dot[1],
            nu_r1_dot[2],
            nu_r2_dot[0],
            nu_r2_dot[1],
            nu_r2_dot[2],
        ),
    )
}

#[inline]
fn sat(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

impl Controller for SlidingMode {
    fn name(&self) -> &str {
        "smc"
    }

    fn reset(&mut self) {
        self.last_surface = Vector6::zeros();
    }

    fn update(
        &mut self,
        t_s: f64,
        dt_s: f64,
        reference: &Reference,
        measured: &Measurement,
    ) -> Result<BodyWrench, ControlError> {
        check_inputs(t_s, dt_s, reference, measured)?;
        let g = &self.gains;
        let mut q = *measured.attitude();
        q.renormalize();
        let rot = q.rotation_ned_from_body();
        let (nu_r, nu_r_dot) = reference_velocity(g, reference, &q, measured.eta(), measured.nu());
        let nu = &measured.nu().0;
        let s = nu_r - nu;
        let robust = Vector6::from_fn(|i, _| {
            g.k_s[i] * s[i] + g.k_switch[i] * sat(s[i] / g.boundary_layer[i])
        });
        let tau =
            self.model.mass_matrix() * nu_r_dot + self.model.forcing(measured.nu(), &rot) + robust;
        check_finite(t_s, "tau", &tau)?;
        self.last_surface = s;
        Ok(BodyWrench(tau))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmauv_model::{BodyVelocity, NedPose, NedPoseAccel, NedPoseRate};
    use hmauv_model::{SpheroidSpec, from_spheroid};
    use nalgebra::Quaternion;

    fn reference(t: f64) -> Reference {
        // A smooth reference with all six DOF moving (pitch through ±90° is
        // allowed: only T⁻¹(Θ_d) is used).
        let (s, c) = (0.7 * t).sin_cos();
        Reference {
            eta_d: NedPose(Vector6::new(
                s,
                2.0 * c,
                0.3 * t,
                0.8 * s,
                1.2 * c + 0.5,
                0.4 * t,
            )),
            eta_d_dot: NedPoseRate(Vector6::new(
                0.7 * c,
                -1.4 * s,
                0.3,
                0.56 * c,
                -0.84 * s,
                0.4,
            )),
            eta_d_ddot: NedPoseAccel(Vector6::new(
                -0.49 * s,
                -0.98 * c,
                0.0,
                -0.392 * s,
                -0.588 * c,
                0.0,
            )),
        }
    }

    #[test]
    fn val_reference_velocity_derivative_matches_central_difference() {
        // The state moves with constant body velocity ν: q(t+s) = q ⊗
        // exp(ωs/2) exactly, p(t+s) = p + R(s + s²/2 S(ω) + s³/6 S(ω)²)ν₁ +
        // O(s⁴). ν_r depends on (t, p, q) only, so its central difference
        // over ±h must equal the analytic ν̇_r.
        let g = SlidingModeGains {
            lambda: [0.8, 1.1, 1.3, 0.9, 1.7, 0.6],
            k_s: [0.0; 6],
            k_switch: [0.0; 6],
            boundary_layer: [1.0; 6],
        };
        let t0 = 1.3;
        let nu = BodyVelocity(Vector6::new(0.4, -0.2, 0.3, 0.5, -0.7, 0.9));
        let w = Vector3::new(0.5, -0.7, 0.9);
        let v1 = Vector3::new(0.4, -0.2, 0.3);
        let q0 = AttitudeQuat::from_euler(&hmauv_model::EulerZyx::new(0.3, 0.9, -1.0));
        let p0 = Vector3::new(0.2, 1.5, 0.1);
        let state = |s: f64| -> (AttitudeQuat, NedPose) {
            let a: f64 = w.norm() * s * 0.5;
            let ax: Vector3<f64> = w * (a.sin() / w.norm());
            let q = AttitudeQuat::from_quaternion_unchecked(
                q0.quaternion() * Quaternion::new(a.cos(), ax[0], ax[1], ax[2]),
            );
            let sk = hmauv_model::skew(&w);
            let p = p0
                + q0.rotation_ned_from_body().matrix()
                    * (v1 * s + sk * v1 * (s * s / 2.0) + sk * sk * v1 * (s * s * s / 6.0));
            let eta = NedPose(Vector6::new(p[0], p[1], p[2], 0.0, 0.0, 0.0));
            (q, eta)
        };
        let (q, eta) = state(0.0);
        let (_, nu_r_dot) = reference_velocity(&g, &reference(t0), &q, &eta, &nu);
        let h = 1e-4;
        let at = |s: f64| {
            let (q, eta) = state(s);
            reference_velocity(&g, &reference(t0 + s), &q, &eta, &nu).0
        };
        let fd = (at(h) - at(-h)) / (2.0 * h);
        // Central difference: truncation h²/6·|ν⃛_r| ≈ 1e-8·O(1), rounding
        // ε/h ≈ 1e-12; position series error O(h⁵)/h. 1e-6 leaves margin.
        for i in 0..6 {
            assert!(
                (nu_r_dot[i] - fd[i]).abs() < 1e-6,
                "{i}: analytic {} vs fd {}",
                nu_r_dot[i],
                fd[i]
            );
        }
    }

    #[test]
    fn val_quaternion_sign_does_not_matter() {
        // q and −q are the same attitude: the outputs are bit-identical
        // (the sign fix η_e ≥ 0 and R(q) are both even in q).
        let v = Vehicle::new(from_spheroid(&SpheroidSpec::hm_auv()).unwrap(), "<s>").unwrap();
        let mut a = SlidingMode::new(SlidingModeGains::design(&v, 1.0, 0.5, 0.1), v).unwrap();
        let mut b = a.clone();
        let m = Measurement::from_euler(
            NedPose(Vector6::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6)),
            BodyVelocity(Vector6::new(0.1, 0.0, 0.2, 0.3, 0.0, 0.1)),
        );
        // −q is the same attitude: R(−q) = R(q) exactly, so η is unchanged.
        let neg = Measurement::from_quaternion(
            m.eta().position_ned_m(),
            AttitudeQuat::from_quaternion_unchecked(-*m.attitude().quaternion()),
            *m.nu(),
        );
        let ta = a.update(0.0, 0.01, &reference(0.5), &m).unwrap();
        let tb = b.update(0.0, 0.01, &reference(0.5), &neg).unwrap();
        assert_eq!(ta, tb);
    }

    #[test]
    fn val_gains_are_validated() {
        let v = Vehicle::new(from_spheroid(&SpheroidSpec::hm_auv()).unwrap(), "<s>").unwrap();
        let mut g = SlidingModeGains::design(&v, 1.0, 0.5, 0.1);
        g.boundary_layer[4] = 0.0;
        let e = SlidingMode::new(g, v).unwrap_err();
        assert!(e.to_string().contains("smc.boundary_layer[4]"), "{e}");
    }
}
