//! `paper_corrected`: the superposition of paper Eq. 17–20, made
//! consistent.
//!
//! Same idea as the paper: each DOF is assigned to the thrusters the paper
//! assigns it to, each contribution is written in closed form, the
//! contributions are summed per component, and the thrust and tilt follow
//! from the sums. The fixes (defect numbers of [`crate::AsPublished`]):
//! moment arms and signs from the geometry (#2, #3, #8), a shared moment is
//! split between its thrusters (#1), the heave split produces no pitch (#4),
//! the sway–yaw compensation of Eq. 18 cancels the tail's yaw *moment* x₃Y
//! with a force couple of the side thrusters (#5), components are summed
//! before the magnitude is taken (#6, #7, #10) and the tilt uses the
//! two-argument atan2 (#9).
//!
//! With w = (y₁ − y₂)/2, x_s = (x₁ + x₂)/2 (side thrusters), x_t = x₃ (tail):
//!
//! ```text
//! f₁ₓ = X/2 + x_t Y/(2w) − N/(2w)          f₂ₓ = X/2 − x_t Y/(2w) + N/(2w)
//! f₃_y = Y
//! f₁_z = a_s Z + K/(2w) + p                f₂_z = a_s Z − K/(2w) + p
//! f₃_z = a_t Z − 2p
//! a_s = x_t / (2(x_t − x_s)),  a_t = −x_s / (x_t − x_s)     (heave: Σ = 1, no pitch)
//! p   = M / (2(x_t − x_s))                                   (pitch couple: no heave)
//! f_i = √(f_ia² + f_ib²),  θ_i = atan2(f_ib, f_ia)
//! ```
//!
//! Substituting into B (see [`crate::PaperGeometry`]) shows B u = τ **exactly when
//! the layout is the paper's idealisation**: port/starboard symmetric
//! (y₂ = −y₁, x₁ = x₂, y₃ = 0) with every thruster in the body x–y plane
//! (z_i = 0) — true of the default HM-AUV. Otherwise the residual is the
//! couplings this superposition ignores: X and the side z-offsets → M,
//! Y and z₃ → K, asymmetric arms. The residual statistics in
//! [`crate::stats`] quantify it. Limits are ignored.

use hmauv_model::BodyWrench;

use hmauv_model::{PerComponent, PerThruster};
use nalgebra::Matrix6;

use super::published::{paper_b6, require_paper_layout};
use super::{AllocError, AllocStatus, Allocation, Allocator, components_of, polar, wrench_of};
use crate::layout::Layout;

/// The corrected superposition (module docs).
#[derive(Debug, Clone)]
pub struct PaperCorrected {
    layout: Layout,
    b6: Matrix6<f64>,
    /// 1/(2w)
    inv_2w: f64,
    x_t: f64,
    a_s: f64,
    a_t: f64,
    /// 1/(2(x_t − x_s))
    inv_pitch: f64,
    /// 1.0 with the Eq. 18 sway–yaw couple, 0.0 without.
    eq18: f64,
}

impl PaperCorrected {
    /// Needs the paper's arrangement, y₁ > y₂ and x_t ≠ x_s.
    pub fn new(layout: &Layout) -> Result<Self, AllocError> {
        let p = require_paper_layout(layout, "paper_corrected")?.position_m;
        let two_w = p[0][1] - p[1][1];
        if two_w.is_nan() || two_w <= 0.0 {
            return Err(AllocError::BadParameter {
                allocator: "paper_corrected",
                name: "y1 - y2",
                value: two_w,
            });
        }
        let x_s = 0.5 * (p[0][0] + p[1][0]);
        let x_t = p[2][0];
        let d = x_t - x_s;
        if d == 0.0 {
            return Err(AllocError::BadParameter {
                allocator: "paper_corrected",
                name: "x_t - x_s",
                value: d,
            });
        }
        Ok(Self {
            b6: paper_b6(layout),
            layout: layout.clone(),
            inv_2w: 1.0 / two_w,
            x_t,
            a_s: x_t / (2.0 * d),
            a_t: -x_s / d,
            inv_pitch: 1.0 / (2.0 * d),
            eq18: 1.0,
        })
    }

    /// With (`true`, the default) or without the consistent form of Eq. 18,
    /// the side-thruster couple ∓x₃Y/(y₁ − y₂) that cancels the tail's yaw
    /// moment, for measuring what it does.
    pub fn with_eq18(mut self, on: bool) -> Self {
        self.eq18 = if on { 1.0 } else { 0.0 };
        self
    }

    /// The summed components u (module formulas).
    #[inline]
    pub fn components(&self, tau: &BodyWrench) -> PerComponent {
        let t = &tau.0;
        let (x_f, y_f, z_f, k, m, n) = (t[0], t[1], t[2], t[3], t[4], t[5]);
        let yaw = (self.eq18 * (self.x_t * y_f) - n) * self.inv_2w;
        let roll = k * self.inv_2w;
        let p = m * self.inv_pitch;
        PerComponent::from_slice(&[
            0.5 * x_f + yaw,
            self.a_s * z_f + roll + p,
            0.5 * x_f - yaw,
            self.a_s * z_f - roll + p,
            y_f,
            self.a_t * z_f - 2.0 * p,
        ])
        .expect("six components")
    }
}

impl Allocator for PaperCorrected {
    fn name(&self) -> &'static str {
        "paper_corrected"
    }
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn allocate_finite(&mut self, tau: &BodyWrench, _tilt: &[f64]) -> Allocation {
        let c = self.components(tau);
        let (thrust_n, tilt_rad) = polar(&self.layout, &c);
        // Produced from the polar commands, as the actuators would realise them.
        let components = components_of(&self.layout, &thrust_n, &tilt_rad);
        Allocation {
            thrust_n,
            tilt_rad,
            components,
            produced: wrench_of(&self.layout, Some(&self.b6), &components),
            binding: PerThruster::filled(3).expect("three thrusters"),
            status: AllocStatus::Unconstrained,
        }
    }
}
