//! The exact gradient of the prediction's cost: the rollout, then the
//! discrete adjoint backwards through every integration step of
//! [`Predictor::step`] (the derivatives of J(η)ν, of ν̇ = M⁻¹(τ − C(ν)ν −
//! D(ν)ν − g(η)) with C(ν)ν from p = Mν (Fossen 2021 Theorem 3.2, Eq. 3.46
//! for M_RB and Eq. 6.43 for M_A), of the
//! thrust lag and of the servo), checked against finite differences
//! (`val_gradient_matches_finite_differences`).

use nalgebra::{Matrix3, Vector3, Vector6};

use super::{Local, MAX_COMPONENTS, MAX_THRUSTERS, PredState, Predictor, Workspace};

/// The adjoint of a [`PredState`] (same layout).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Adjoint {
    eta: Vector6<f64>,
    nu: Vector6<f64>,
    thrust: [f64; MAX_THRUSTERS],
    tilt: [f64; MAX_THRUSTERS],
}

impl Adjoint {
    fn zeros() -> Self {
        Self {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
            thrust: [0.0; MAX_THRUSTERS],
            tilt: [0.0; MAX_THRUSTERS],
        }
    }
}

impl Predictor {
    /// The cost of `z` and its gradient into `grad` (rollout, then the
    /// discrete adjoint backwards through every integration step).
    pub fn cost_gradient(
        &self,
        z: &[f64],
        ws: &mut Workspace,
        grad: &mut [f64],
    ) -> Result<f64, &'static str> {
        self.rollout(z, ws)?;
        let cost = self.cost_of_rollout(z, ws);
        grad.iter_mut().for_each(|g| *g = 0.0);
        let wt = &self.weights;
        // Input terms.
        let nu = self.nu_stage;
        for k in 0..self.stages {
            for i in 0..self.thrusters {
                let before = if k == 0 {
                    ws.prev_thrust_cmd_n[i] / self.thrust_scale_n
                } else {
                    z[(k - 1) * nu + i]
                };
                let d = z[k * nu + i] - before;
                grad[k * nu + i] += wt.thrust_rate * d;
                if k > 0 {
                    grad[(k - 1) * nu + i] -= wt.thrust_rate * d;
                }
                if let Some(s) = self.tilt_slot[i] {
                    grad[k * nu + s] += wt.tilt_rate * z[k * nu + s];
                }
            }
        }
        // The adjoint of the dynamics.
        let mut lam = Adjoint::zeros();
        for k in (0..self.stages).rev() {
            // Stage-end cost.
            let x = &ws.xs[(k + 1) * self.substeps];
            let r = &ws.refs[k];
            let s = self.stage_factor(k);
            lam.eta += s * wt.eta.component_mul(&(x.eta - r.eta_d));
            lam.nu += s * wt.nu.component_mul(&(x.nu - r.nu_d));
            let mut g_f = [0.0; MAX_THRUSTERS];
            let mut g_w = [0.0; MAX_THRUSTERS];
            for j in (0..self.substeps).rev() {
                let idx = k * self.substeps + j;
                self.adjoint_step(&ws.xs[idx], &ws.locals[idx], &mut lam, &mut g_f, &mut g_w);
            }
            for i in 0..self.thrusters {
                let j = k * nu + i;
                grad[j] += Self::inside(z[j], self.thrust_bounds[i]) * g_f[i] * self.thrust_scale_n;
                if let Some(s) = self.tilt_slot[i] {
                    let j = k * nu + s;
                    grad[j] += Self::inside(z[j], (-1.0, 1.0)) * g_w[i] * self.rate_scale_rad_s[i];
                }
            }
        }
        Ok(cost)
    }

    /// λ of x from λ⁺ of the step's result, in place (`lam` holds λ⁺ on
    /// entry, λ on return); adds ∂J/∂f_cmd and ∂J/∂ω (physical units) of
    /// the step into `g_f`, `g_w`.
    fn adjoint_step(
        &self,
        x: &PredState,
        l: &Local,
        lam: &mut Adjoint,
        g_f: &mut [f64; MAX_THRUSTERS],
        g_w: &mut [f64; MAX_THRUSTERS],
    ) {
        let h = self.h_s;
        // λ⁺'s η and ν are read after λ's begin to change; the thrusts and
        // tilts are updated entry by entry from their own λ⁺.
        let lp_eta = lam.eta;
        let lp_nu = lam.nu;
        let out = lam;
        let v = Vector3::new(x.nu[0], x.nu[1], x.nu[2]);
        let w = Vector3::new(x.nu[3], x.nu[4], x.nu[5]);
        let lam_p = Vector3::new(lp_eta[0], lp_eta[1], lp_eta[2]);
        let lam_a = Vector3::new(lp_eta[3], lp_eta[4], lp_eta[5]);
        let (sphi, cphi) = l.trig.roll();
        let (sth, cth) = l.trig.pitch();
        let (spsi, cpsi) = l.trig.yaw();
        // T's cos θ, guarded as in `guarded_t` (no-op outside 1 mrad of ±90°).
        let cth_t = if cth >= 0.0 {
            cth.max(1e-3)
        } else {
            cth.min(-1e-3)
        };

        // η⁺ = η + h J(η) ν: through ν …
        let jt_p = l.r.transpose() * lam_p;
        let jt_a = l.t.transpose() * lam_a;
        for i in 0..3 {
            out.nu[i] += h * jt_p[i];
            out.nu[3 + i] += h * jt_a[i];
        }
        // … and through the angles: ∂(R v)/∂Θ and ∂(T ω)/∂Θ.
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cphi, -sphi, 0.0, sphi, cphi);
        let ry = Matrix3::new(cth, 0.0, sth, 0.0, 1.0, 0.0, -sth, 0.0, cth);
        let rz = Matrix3::new(cpsi, -spsi, 0.0, spsi, cpsi, 0.0, 0.0, 0.0, 1.0);
        let d_phi = l.r * Vector3::new(0.0, -v[2], v[1]);
        let a = rx * v;
        let d_theta = rz * ry * Vector3::new(a[2], 0.0, -a[0]);
        let rv = l.r * v;
        let d_psi = Vector3::new(-rv[1], rv[0], 0.0);
        let (q, r) = (w[1], w[2]);
        let aa = q * sphi + r * cphi;
        let bb = q * cphi - r * sphi;
        let tth = sth / cth_t;
        let c2 = cth_t * cth_t;
        let t_phi = Vector3::new(bb * tth, -aa, bb / cth_t);
        let t_theta = Vector3::new(aa / c2, 0.0, aa * sth / c2);
        out.eta[3] += h * (lam_p.dot(&d_phi) + lam_a.dot(&t_phi));
        out.eta[4] += h * (lam_p.dot(&d_theta) + lam_a.dot(&t_theta));
        out.eta[5] += h * lam_p.dot(&d_psi);

        // ν⁺ = ν + h M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)).
        let mu = self.m_inv * lp_nu;
        let mu1 = Vector3::new(mu[0], mu[1], mu[2]);
        let mu2 = Vector3::new(mu[3], mu[4], mu[5]);
        // Coriolis, C(ν)ν = [ν₂ × p₁; ν₁ × p₁ + ν₂ × p₂], p = Mν.
        let p = self.m * x.nu;
        let p1 = Vector3::new(p[0], p[1], p[2]);
        let p2 = Vector3::new(p[3], p[4], p[5]);
        let direct_1 = p1.cross(&mu2);
        let direct_2 = p1.cross(&mu1) + p2.cross(&mu2);
        let via_p1 = mu1.cross(&w) + mu2.cross(&v);
        let via_p2 = mu2.cross(&w);
        let via_p = self.m
            * Vector6::new(
                via_p1[0], via_p1[1], via_p1[2], via_p2[0], via_p2[1], via_p2[2],
            );
        let dmp = self.vehicle.damping();
        for i in 0..3 {
            out.nu[i] -= h * (direct_1[i] + via_p[i]);
            out.nu[3 + i] -= h * (direct_2[i] + via_p[3 + i]);
        }
        for i in 0..6 {
            let dd = dmp.linear[i] + 2.0 * dmp.quadratic[i] * x.nu[i].abs();
            out.nu[i] -= h * dd * mu[i];
        }
        // Restoring: −∂g/∂Θ = [(W − B) ∂k; L × ∂k], k = [−sθ, cθ sφ, cθ cφ].
        let k_phi = Vector3::new(0.0, cth * cphi, -cth * sphi);
        let k_theta = Vector3::new(-cth, -sth * sphi, -sth * cphi);
        out.eta[3] += h * (self.w_minus_b * mu1.dot(&k_phi) + mu2.dot(&self.lever.cross(&k_phi)));
        out.eta[4] +=
            h * (self.w_minus_b * mu1.dot(&k_theta) + mu2.dot(&self.lever.cross(&k_theta)));
        // Thrusters: τ = B u, u_i = f_i (cos α_i, sin α_i) for a tilting
        // thruster, u_i = f_i for a fixed one. σ = Bᵀ μ, each entry summed
        // over the rows in order (as nalgebra's Bᵀ μ).
        let mut sigma = [0.0; MAX_COMPONENTS];
        for (sj, col) in sigma.iter_mut().zip(&self.b_cols[..self.components]) {
            let mut acc = col[0] * mu[0];
            for r in 1..6 {
                acc += col[r] * mu[r];
            }
            *sj = acc;
        }
        for i in 0..self.thrusters {
            let o = self.offset[i];
            // f⁺ = f_cmd + (f − f_cmd) e.
            g_f[i] += (1.0 - self.decay[i]) * out.thrust[i];
            if self.tilt_slot[i].is_some() {
                let (c, s) = l.dir[i];
                let (sa, sb) = (sigma[o], sigma[o + 1]);
                let d_f = h * (sa * c + sb * s);
                let d_a = h * x.thrust_n[i] * (-sa * s + sb * c);
                // α⁺ = α + h ω.
                g_w[i] += h * out.tilt[i];
                out.thrust[i] = self.decay[i] * out.thrust[i] + d_f;
                out.tilt[i] += d_a;
            } else {
                out.thrust[i] = self.decay[i] * out.thrust[i] + h * sigma[o];
            }
        }
    }
}
