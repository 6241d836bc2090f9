//! `as_published`: paper Eq. 17–20 exactly as printed, defects included.
//!
//! The implemented formulas are the right-hand ("solution") forms of
//! Eq. 19 and Eq. 20, the ones a reader would code:
//!
//! ```text
//! f₁ = √((X/2)² + (N/2x)² − (Y/2x)² + (Z/3)² + (N/w)² + (M/2x)²)      (Eq. 19)
//! f₂ = √((X/2)² − (N/2x)² + (Y/2x)² + (Z/3)² − (N/w)² + (M/2x)²)      (Eq. 19)
//! f₃ = √(Y² + (Z/3)² − (M/t)²),   t read as l                          (Eq. 19)
//! θ₁ = atan2((Z/3 + K/w + M/2l) / (X/2 + N/2x − Y/2x))                 (Eq. 20)
//! θ₂ = atan2(((Z − K)/3 + M/2l) / (X/2 − N/2x + Y/2x))                 (Eq. 20)
//! θ₃ = atan2(((Z − M)/3) / Y)                                          (Eq. 20)
//! ```
//!
//! The one-argument "atan2" of Eq. 20 is evaluated as `atan` of the
//! quotient: θ ∈ [−π/2, π/2], so cos θ ≥ 0 and a side thruster can never
//! push backwards. The commands are (f_i, θ_i) with the tilt convention of
//! [`crate::Thruster`] (θ from ê_a toward ê_b), so u = (f cos θ, f sin θ).
//!
//! ## Defects (all kept here; fixed in [`crate::PaperCorrected`])
//!
//! | # | where | as printed | consistent form |
//! |---|---|---|---|
//! | 1 | Eq. 17, roll | f₁roll = f₂roll = K/w: each side thruster alone supplies K, together 2K | K/2w each (the two share the moment) |
//! | 2 | Eq. 17, yaw | f₁yaw = f₂yaw = N/2x solves f₁ₓ2x_r − f₂ₓ2x_l = N only with opposite signs (with equal signs it gives 0) | ±N/(y₁ − y₂) |
//! | 3 | Eq. 17, pitch | side arm 2l, tail arm l, and M > 0 from downward side thrust | arms −x₁, −x₂, −x₃ from the geometry (downward thrust ahead of CO pitches nose down, M < 0) |
//! | 4 | Eq. 17, heave | Z/3 on each thruster: with unequal arms it makes a pitch moment −(x₁+x₂+x₃)Z/3 | a moment-free split |
//! | 5 | Eq. 18 | f_addsway·2x = Y: equates a moment with a force; Y/2x has units N/m | cancel the tail's yaw x₃Y: ∓x₃Y/(y₁ − y₂) |
//! | 6 | Eq. 19 | √ of the sum of the *squares* of collinear contributions (f₁ₓ² + f₁yaw² + …), not of the squared *sums* | f = √((Σf_x)² + (Σf_z)²) |
//! | 7 | Eq. 19 | minus signs inside the roots (−(Y/2x)², −(N/2x)², −(N/w)², −(M/t)²): negative radicands → NaN | no subtraction under the root |
//! | 8 | Eq. 19 | N/w where Eq. 17 has K/w; M/2x where Eq. 17 has M/2l; M/t (t undefined; read as l) | K/2w, M over the pitch arm |
//! | 9 | Eq. 20 | one-argument atan2: the quadrant is lost (θ ∈ [−π/2, π/2]; 0/0 gives NaN) | two-argument atan2(Σf_z, Σf_x) |
//! | 10 | Eq. 20 | (Z − K)/3 in θ₂ and (Z − M)/3 in θ₃: moments divided as if they were forces shared by 3 | Z/3 − K/w, Z/3 − M/l (superposed, as in θ₁) |
//! | 11 | Eq. 19 | a stray `)²` closes the f₁ formula | typesetting only |
//!
//! A NaN (negative radicand, or 0/0 in θ₃ when Y = 0 and Z = M) is returned
//! with [`AllocStatus::NotANumber`], never replaced.
//!
//! ## The paper's symbols against the geometry
//!
//! The paper gives no dimensions; [`PaperSymbols::from_geometry`] maps:
//!
//! | symbol | meaning in the paper | here (default HM-AUV) |
//! |---|---|---|
//! | w | lateral (roll) arm of the side thrusters | (y₁ − y₂)/2 = 0.15 m |
//! | x = x_r = x_l | yaw arm of the side thrusters' x-forces | the lateral offset (y₁ − y₂)/2 = 0.15 m (an x-force's yaw arm is its y offset) |
//! | l | pitch arm; Eq. 17 gives the sides 2l and the tail l | the tail's arm \|x₃\| = 0.45 m (the only thruster whose printed arm is l itself) |
//! | t | appears only in f₃ = √(… − (M/t)²) | = l |
//!
//! Other readings can be passed with [`AsPublished::with_symbols`].

use hmauv_model::BodyWrench;

use hmauv_model::PerThruster;
use nalgebra::Matrix6;

use super::{AllocError, AllocStatus, Allocation, Allocator, components_of, wrench_of};
use crate::layout::{Layout, PaperGeometry};

/// Numerical values of the paper's moment-arm symbols, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperSymbols {
    /// w: roll arm.
    pub w_m: f64,
    /// x = x_r = x_l: yaw arm.
    pub x_m: f64,
    /// l (and t): pitch arm.
    pub l_m: f64,
}

impl PaperSymbols {
    /// The default mapping of the module table.
    pub fn from_geometry(g: &PaperGeometry) -> Self {
        let p = &g.position_m;
        let half_sep = 0.5 * (p[0][1] - p[1][1]);
        Self {
            w_m: half_sep,
            x_m: half_sep,
            l_m: p[2][0].abs(),
        }
    }

    fn check(&self, allocator: &'static str) -> Result<(), AllocError> {
        for (name, value) in [("w_m", self.w_m), ("x_m", self.x_m), ("l_m", self.l_m)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(AllocError::BadParameter {
                    allocator,
                    name,
                    value,
                });
            }
        }
        Ok(())
    }
}

/// Paper Eq. 17–20 as printed (module docs).
#[derive(Debug, Clone)]
pub struct AsPublished {
    layout: Layout,
    b6: Matrix6<f64>,
    symbols: PaperSymbols,
    /// 1.0 with the Eq. 18 sway–yaw terms, 0.0 without ([`AsPublished::with_eq18`]).
    eq18: f64,
}

/// The paper's geometry of `layout`, or the one-line refusal naming the
/// allocator and what the layout is.
pub(super) fn require_paper_layout(
    layout: &Layout,
    allocator: &'static str,
) -> Result<PaperGeometry, AllocError> {
    layout
        .paper_geometry()
        .ok_or_else(|| AllocError::NotPaperLayout {
            allocator,
            layout: layout.summary(),
        })
}

/// B of a layout in the paper's arrangement (m = 6).
pub(super) fn paper_b6(layout: &Layout) -> Matrix6<f64> {
    layout
        .b6()
        .expect("three tilting thrusters have six components")
}

impl AsPublished {
    /// With the default symbol mapping ([`PaperSymbols::from_geometry`]);
    /// refuses every layout but the paper's arrangement.
    pub fn new(layout: &Layout) -> Result<Self, AllocError> {
        let symbols = PaperSymbols::from_geometry(&require_paper_layout(layout, "as_published")?);
        Self::with_symbols(layout, symbols)
    }

    /// With explicit values for w, x, l.
    pub fn with_symbols(layout: &Layout, symbols: PaperSymbols) -> Result<Self, AllocError> {
        require_paper_layout(layout, "as_published")?;
        symbols.check("as_published")?;
        Ok(Self {
            b6: paper_b6(layout),
            layout: layout.clone(),
            symbols,
            eq18: 1.0,
        })
    }

    /// With (`true`, the default) or without the f_addsway = Y/2x terms of
    /// Eq. 18 in Eq. 19–20, for measuring what that term does. Without
    /// them the formulas are those of the printed Eq. 19–20 with every
    /// (Y/2x) deleted; with them they are unchanged, bit for bit.
    pub fn with_eq18(mut self, on: bool) -> Self {
        self.eq18 = if on { 1.0 } else { 0.0 };
        self
    }

    /// The symbol values in use.
    pub fn symbols(&self) -> &PaperSymbols {
        &self.symbols
    }

    /// Eq. 19 and Eq. 20 as printed: (thrusts, tilts), possibly NaN.
    #[inline]
    pub fn formulas(&self, tau: &BodyWrench) -> ([f64; 3], [f64; 3]) {
        let t = &tau.0;
        let (x_f, y_f, z_f, k, m, n) = (t[0], t[1], t[2], t[3], t[4], t[5]);
        let PaperSymbols {
            w_m: w,
            x_m: x,
            l_m: l,
        } = self.symbols;
        let sq = |v: f64| v * v;
        let e = self.eq18;
        // Eq. 19, right-hand forms.
        let f1 = (sq(x_f / 2.0) + sq(n / (2.0 * x)) - e * sq(y_f / (2.0 * x))
            + sq(z_f / 3.0)
            + sq(n / w)
            + sq(m / (2.0 * x)))
        .sqrt();
        let f2 = (sq(x_f / 2.0) - sq(n / (2.0 * x)) + e * sq(y_f / (2.0 * x)) + sq(z_f / 3.0)
            - sq(n / w)
            + sq(m / (2.0 * x)))
        .sqrt();
        let f3 = (sq(y_f) + sq(z_f / 3.0) - sq(m / l)).sqrt();
        // Eq. 20, right-hand forms; the one-argument atan2 is atan of the quotient.
        let th1 = ((z_f / 3.0 + k / w + m / (2.0 * l))
            / (x_f / 2.0 + n / (2.0 * x) - e * (y_f / (2.0 * x))))
            .atan();
        let th2 = (((z_f - k) / 3.0 + m / (2.0 * l))
            / (x_f / 2.0 - n / (2.0 * x) + e * (y_f / (2.0 * x))))
            .atan();
        let th3 = (((z_f - m) / 3.0) / y_f).atan();
        ([f1, f2, f3], [th1, th2, th3])
    }
}

impl Allocator for AsPublished {
    fn name(&self) -> &'static str {
        "as_published"
    }
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn allocate_finite(&mut self, tau: &BodyWrench, _tilt: &[f64]) -> Allocation {
        let (thrust, tilt) = self.formulas(tau);
        let components = components_of(&self.layout, &thrust, &tilt);
        let produced = wrench_of(&self.layout, Some(&self.b6), &components);
        let nan = thrust.iter().chain(tilt.iter()).any(|v| v.is_nan());
        Allocation {
            thrust_n: PerThruster::from_slice(&thrust).expect("three thrusters"),
            tilt_rad: PerThruster::from_slice(&tilt).expect("three thrusters"),
            components,
            produced,
            binding: PerThruster::filled(3).expect("three thrusters"),
            status: if nan {
                AllocStatus::NotANumber
            } else {
                AllocStatus::Unconstrained
            },
        }
    }
}
