//! The extended thrust configuration matrix B.
//!
//! Thruster i at r_i with in-plane basis (ê_a, ê_b) (see [`crate::layout`])
//! contributes the force f_ia ê_a + f_ib ê_b at r_i, i.e. the wrench
//! Σ [F; r × F] (Fossen 2021 §11.2.1, Eq. 11.7–11.9). Stacking the six
//! components u = [f₁ₐ f₁ᵦ f₂ₐ f₂ᵦ f₃ₐ f₃ᵦ]ᵀ gives τ = B u with columns
//!
//! ```text
//! B[:, 2i]   = [ê_a; r_i × ê_a]       B[:, 2i+1] = [ê_b; r_i × ê_b]
//! ```
//!
//! For the paper's arrangement (sides about y, tail about x)
//! u = [f₁ₓ f₁_z f₂ₓ f₂_z f₃_y f₃_z]ᵀ and, with r_i = (x_i, y_i, z_i),
//!
//! ```text
//!        f₁ₓ   f₁_z   f₂ₓ   f₂_z   f₃_y   f₃_z
//! X  ⎡   1     0      1     0      0      0  ⎤
//! Y  ⎢   0     0      0     0      1      0  ⎥
//! Z  ⎢   0     1      0     1      0      1  ⎥
//! K  ⎢   0     y₁     0     y₂    −z₃     y₃ ⎥
//! M  ⎢   z₁   −x₁     z₂   −x₂     0     −x₃ ⎥
//! N  ⎣  −y₁    0     −y₂    0      x₃     0  ⎦
//! ```
//!
//! ## When B is singular
//!
//! Expanding det B along the Y row (only f₃_y enters it) and reordering the
//! remaining 5×5 minor into the blocks (X, N | f₁ₓ, f₂ₓ) and
//! (Z, K, M | f₁_z, f₂_z, f₃_z) — block-triangular, because the x-forces do
//! not enter Z or K — gives
//!
//! ```text
//! det B = (y₁ − y₂) · Δ,    Δ = x₁(y₃ − y₂) + x₂(y₁ − y₃) + x₃(y₂ − y₁)
//! ```
//!
//! Δ is twice the signed area of the triangle formed by the three thruster
//! positions projected onto the body x–y plane. So **B is singular iff the
//! two side thrusters have the same lateral offset (y₁ = y₂: their x-forces
//! give no independent yaw), or the three thrusters' x–y projections are
//! collinear (Δ = 0: the three vertical forces cannot set Z, K and M
//! independently)**. The z offsets never matter. The default HM-AUV has
//! y₁ − y₂ = 0.30 m and Δ = 0.165 m², det B = 0.0495 m³.

use nalgebra::{Matrix6, Vector3, Vector6};

use hmauv_model::BodyWrench;

use crate::spec::{ThrusterSpec, TiltAxis};

/// Thrust components u = [f₁ₐ f₁ᵦ f₂ₐ f₂ᵦ f₃ₐ f₃ᵦ]ᵀ, N, each pair in its
/// thruster's tilt plane (for the HM-AUV [f₁ₓ f₁_z f₂ₓ f₂_z f₃_y f₃_z]ᵀ,
/// body frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustComponents(pub Vector6<f64>);

impl ThrustComponents {
    /// u = 0.
    #[inline]
    pub fn zeros() -> Self {
        Self(Vector6::zeros())
    }

    /// (f_ia, f_ib) of thruster `i` (0 = right, 1 = left, 2 = tail).
    #[inline]
    pub fn pair(&self, i: usize) -> (f64, f64) {
        (self.0[2 * i], self.0[2 * i + 1])
    }

    /// From signed thrusts and tilt angles: f_ia = f_i cos α_i,
    /// f_ib = f_i sin α_i.
    #[inline]
    pub fn from_polar(thrust_n: &[f64; 3], tilt_rad: &[f64; 3]) -> Self {
        let mut u = Vector6::zeros();
        for i in 0..3 {
            let (s, c) = tilt_rad[i].sin_cos();
            u[2 * i] = thrust_n[i] * c;
            u[2 * i + 1] = thrust_n[i] * s;
        }
        Self(u)
    }

    /// Polar form with non-negative thrust: f_i = ‖(f_ia, f_ib)‖,
    /// α_i = atan2(f_ib, f_ia) ∈ (−π, π]. The norm is
    /// √(a² + b²) rather than `hypot` (cheaper; overflow would need
    /// forces beyond 1e154 N).
    #[inline]
    pub fn to_polar(&self) -> ([f64; 3], [f64; 3]) {
        let mut f = [0.0; 3];
        let mut a = [0.0; 3];
        for i in 0..3 {
            let (fa, fb) = self.pair(i);
            f[i] = (fa * fa + fb * fb).sqrt();
            a[i] = fb.atan2(fa);
        }
        (f, a)
    }
}

/// B, B⁻¹ and cond₂(B) of a layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfigMatrix {
    b: Matrix6<f64>,
    b_inv: Matrix6<f64>,
    condition: f64,
    det: f64,
}

impl ConfigMatrix {
    /// Builds B from the specs (module docs); B⁻¹ by LU with partial pivoting
    /// (all zeros if B is exactly singular; [`crate::ThrusterLayout::new`]
    /// refuses such layouts).
    pub fn new(specs: &[ThrusterSpec; 3]) -> Self {
        let mut b = Matrix6::zeros();
        for (i, spec) in specs.iter().enumerate() {
            let r = spec.position().xyz;
            let (ea, eb) = spec.tilt_axis.basis();
            for (k, e) in [ea.xyz, eb.xyz].iter().enumerate() {
                let m: Vector3<f64> = r.cross(e);
                let col = 2 * i + k;
                for j in 0..3 {
                    b[(j, col)] = e[j];
                    b[(j + 3, col)] = m[j];
                }
            }
        }
        let sv = b.svd(false, false).singular_values;
        let (smax, smin) = (sv.max(), sv.min());
        let condition = if smin > 0.0 {
            smax / smin
        } else {
            f64::INFINITY
        };
        let lu = b.lu();
        let det = lu.determinant();
        let b_inv = lu.try_inverse().unwrap_or_else(Matrix6::zeros);
        Self {
            b,
            b_inv,
            condition,
            det,
        }
    }

    /// B (6×6).
    #[inline]
    pub fn b(&self) -> &Matrix6<f64> {
        &self.b
    }

    /// B⁻¹ (6×6), precomputed.
    #[inline]
    pub fn b_inv(&self) -> &Matrix6<f64> {
        &self.b_inv
    }

    /// cond₂(B) = σ_max / σ_min (∞ if singular). Mixes N and N·m, so it
    /// depends on the unit of length (metres here).
    #[inline]
    pub fn condition_number(&self) -> f64 {
        self.condition
    }

    /// det B (LU).
    #[inline]
    pub fn determinant(&self) -> f64 {
        self.det
    }

    /// τ = B u.
    #[inline]
    pub fn wrench(&self, u: &ThrustComponents) -> BodyWrench {
        BodyWrench(self.b * u.0)
    }

    /// u = B⁻¹ τ.
    #[inline]
    pub fn solve(&self, tau: &BodyWrench) -> ThrustComponents {
        ThrustComponents(self.b_inv * tau.0)
    }

    /// The closed form det B = (y₁ − y₂) Δ of the module docs, for the
    /// paper's arrangement (sides about y, tail about x); `None` otherwise.
    pub fn paper_determinant(specs: &[ThrusterSpec; 3]) -> Option<f64> {
        let paper = specs[0].tilt_axis == TiltAxis::Y
            && specs[1].tilt_axis == TiltAxis::Y
            && specs[2].tilt_axis == TiltAxis::X;
        paper.then(|| {
            let [x1, y1, _] = specs[0].position_m;
            let [x2, y2, _] = specs[1].position_m;
            let [x3, y3, _] = specs[2].position_m;
            (y1 - y2) * (x1 * (y3 - y2) + x2 * (y1 - y3) + x3 * (y2 - y1))
        })
    }

    /// Human-readable reason why B is singular (used in errors).
    pub fn singularity_reason(specs: &[ThrusterSpec; 3]) -> String {
        if Self::paper_determinant(specs).is_some() {
            let [x1, y1, _] = specs[0].position_m;
            let [x2, y2, _] = specs[1].position_m;
            let [x3, y3, _] = specs[2].position_m;
            let delta = x1 * (y3 - y2) + x2 * (y1 - y3) + x3 * (y2 - y1);
            format!(
                "det B = (y1 - y2)·Δ with y1 - y2 = {:.6e} m and Δ = x1(y3-y2) + x2(y1-y3) + x3(y2-y1) = {delta:.6e} m²; \
                 B is singular iff the side thrusters share a lateral offset (y1 = y2) or the x-y projections \
                 of the three thrusters are collinear (Δ = 0)",
                y1 - y2
            )
        } else {
            "the tilt planes and positions leave some wrench direction unreachable (rank B < 6)"
                .to_owned()
        }
    }
}
