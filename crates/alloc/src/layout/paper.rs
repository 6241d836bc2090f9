//! The paper's arrangement as a layout value: three tilting thrusters,
//! right (1) and left (2) on the hull tilting about body y (force in the
//! x–z plane), tail (3) tilting about body x (force in the y–z plane).
//!
//! ## B for this arrangement
//!
//! With u = [f₁ₓ f₁_z f₂ₓ f₂_z f₃_y f₃_z]ᵀ and r_i = (x_i, y_i, z_i):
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

use core::f64::consts::TAU;

use hmauv_model::{Body, Vec3};

use super::Layout;
use super::thruster::{Mount, ThrustLimits, Thruster, TiltingSpec};

/// The paper's three thrusters of a layout in its arrangement
/// ([`Layout::paper_geometry`]): their positions, in the
/// paper's order (right, left, tail).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperGeometry {
    /// r₁, r₂, r₃, body frame, m.
    pub position_m: [[f64; 3]; 3],
}

/// (ê_a, ê_b) of the paper's thrusters: x̂, ẑ for the sides, ŷ, ẑ for the
/// tail.
fn paper_basis(i: usize) -> (Vec3<Body>, Vec3<Body>) {
    let z = Vec3::new(0.0, 0.0, 1.0);
    if i < 2 {
        (Vec3::new(1.0, 0.0, 0.0), z)
    } else {
        (Vec3::new(0.0, 1.0, 0.0), z)
    }
}

impl PaperGeometry {
    /// The paper's thrusters of `layout`: three tilting thrusters whose
    /// tilt planes are the paper's (module docs), in that order; `None`
    /// for any other layout.
    pub fn of(layout: &Layout) -> Option<Self> {
        if layout.len() != 3 {
            return None;
        }
        let mut position_m = [[0.0; 3]; 3];
        for (i, t) in layout.thrusters().iter().enumerate() {
            let Mount::Tilting { e_a, e_b, .. } = *t.mount() else {
                return None;
            };
            if (e_a, e_b) != paper_basis(i) {
                return None;
            }
            position_m[i] = t.position_m();
        }
        Some(Self { position_m })
    }

    /// det B in closed form, (y₁ − y₂)·Δ (module docs), m³.
    pub fn determinant(&self) -> f64 {
        let [x1, y1, _] = self.position_m[0];
        let [x2, y2, _] = self.position_m[1];
        let [x3, y3, _] = self.position_m[2];
        (y1 - y2) * (x1 * (y3 - y2) + x2 * (y1 - y3) + x3 * (y2 - y1))
    }

    /// Why B is singular, with the numbers (used in errors).
    pub fn singularity_reason(&self) -> String {
        let [x1, y1, _] = self.position_m[0];
        let [x2, y2, _] = self.position_m[1];
        let [x3, y3, _] = self.position_m[2];
        let delta = x1 * (y3 - y2) + x2 * (y1 - y3) + x3 * (y2 - y1);
        format!(
            "det B = (y1 - y2)·Δ with y1 - y2 = {:.6e} m and Δ = x1(y3-y2) + x2(y1-y3) + x3(y2-y1) = {delta:.6e} m²; \
             B is singular iff the side thrusters share a lateral offset (y1 = y2) or the x-y projections \
             of the three thrusters are collinear (Δ = 0)",
            y1 - y2
        )
    }
}

impl Layout {
    /// The default HM-AUV (stated assumptions; the paper gives none): side
    /// thrusters at (0.10, ±0.15, 0) m tilting about y, tail at
    /// (−0.45, 0, 0) m tilting about x, ±40 N, 2π rad/s, T = 0.1 s,
    /// continuous tilt. Equals the `[thrusters]` of `vehicles/hm_auv.toml`
    /// (a test checks this).
    pub fn hm_auv() -> Self {
        let limits = ThrustLimits {
            thrust_max_n: 40.0,
            thrust_min_n: -40.0,
            thrust_time_constant_s: 0.1,
        };
        let tilting = |name: &str, position_m: [f64; 3], tilt_axis: [f64; 3], zero_direction| {
            let spec = TiltingSpec {
                position_m,
                tilt_axis,
                zero_direction,
                tilt_range_rad: None,
                tilt_rate_max_rad_s: TAU,
                limits,
            };
            Thruster::tilting(name, &spec, "<hm_auv default>", "thrusters")
                .expect("the default thrusters are valid")
        };
        let side = ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]);
        let thrusters = vec![
            tilting("right", [0.10, 0.15, 0.0], side.0, side.1),
            tilting("left", [0.10, -0.15, 0.0], side.0, side.1),
            tilting("tail", [-0.45, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ];
        Self::new(thrusters, "<hm_auv default>").expect("the default layout is valid")
    }
}
