//! Allocator variants the report needs for the Eq. 18 ablation, which
//! `hmauv-alloc` has no switch for (a wish in the report: a
//! `with_eq18(bool)` on `AsPublished` and `PaperCorrected`).
//!
//! * [`AsPublishedWithoutEq18`]: paper Eq. 19–20 as printed with every
//!   f_addsway = Y/2x term (Eq. 18) deleted, everything else as printed.
//! * [`PaperCorrectedWithoutEq18`]: the corrected superposition with its
//!   sway–yaw couple ∓x₃Y/(y₁ − y₂) (the consistent form of Eq. 18) deleted.

use hmauv_alloc::{
    AllocError, AllocStatus, Allocation, Allocator, BindingLimits, PaperCorrected, PaperSymbols,
    ThrustComponents, ThrusterLayout,
};
use hmauv_model::BodyWrench;

/// Paper Eq. 19–20 as printed, without the Eq. 18 sway–yaw terms:
///
/// ```text
/// f₁ = √((X/2)² + (N/2x)² + (Z/3)² + (N/w)² + (M/2x)²)
/// f₂ = √((X/2)² − (N/2x)² + (Z/3)² − (N/w)² + (M/2x)²)
/// f₃ = √(Y² + (Z/3)² − (M/l)²)
/// θ₁ = atan((Z/3 + K/w + M/2l) / (X/2 + N/2x))
/// θ₂ = atan(((Z − K)/3 + M/2l) / (X/2 − N/2x))
/// θ₃ = atan(((Z − M)/3) / Y)
/// ```
///
/// i.e. `hmauv_alloc::AsPublished::formulas` with the (Y/2x)² terms of f₁,
/// f₂ and the Y/2x terms of the θ₁, θ₂ denominators removed. NaN (negative
/// radicand) is reported as [`AllocStatus::NotANumber`], as the original.
#[derive(Debug, Clone)]
pub struct AsPublishedWithoutEq18 {
    layout: ThrusterLayout,
    symbols: PaperSymbols,
}

impl AsPublishedWithoutEq18 {
    /// With the alloc crate's default reading of w, x, l
    /// (`PaperSymbols::from_layout`).
    pub fn new(layout: ThrusterLayout) -> Self {
        let symbols = PaperSymbols::from_layout(&layout);
        Self { layout, symbols }
    }

    /// The formulas of the type docs: (thrusts, tilts), possibly NaN.
    pub fn formulas(&self, tau: &BodyWrench) -> ([f64; 3], [f64; 3]) {
        let t = &tau.0;
        let (x_f, y_f, z_f, k, m, n) = (t[0], t[1], t[2], t[3], t[4], t[5]);
        let PaperSymbols {
            w_m: w,
            x_m: x,
            l_m: l,
        } = self.symbols;
        let sq = |v: f64| v * v;
        let f1 =
            (sq(x_f / 2.0) + sq(n / (2.0 * x)) + sq(z_f / 3.0) + sq(n / w) + sq(m / (2.0 * x)))
                .sqrt();
        let f2 = (sq(x_f / 2.0) - sq(n / (2.0 * x)) + sq(z_f / 3.0) - sq(n / w)
            + sq(m / (2.0 * x)))
        .sqrt();
        let f3 = (sq(y_f) + sq(z_f / 3.0) - sq(m / l)).sqrt();
        let th1 = ((z_f / 3.0 + k / w + m / (2.0 * l)) / (x_f / 2.0 + n / (2.0 * x))).atan();
        let th2 = (((z_f - k) / 3.0 + m / (2.0 * l)) / (x_f / 2.0 - n / (2.0 * x))).atan();
        let th3 = (((z_f - m) / 3.0) / y_f).atan();
        ([f1, f2, f3], [th1, th2, th3])
    }
}

fn check(tau: &BodyWrench, tilt: &[f64; 3]) -> Result<(), AllocError> {
    for (index, &value) in tau.0.iter().enumerate() {
        if !value.is_finite() {
            return Err(AllocError::NonFiniteWrench { index, value });
        }
    }
    for (thruster, &value) in tilt.iter().enumerate() {
        if !value.is_finite() {
            return Err(AllocError::NonFiniteTilt { thruster, value });
        }
    }
    Ok(())
}

impl Allocator for AsPublishedWithoutEq18 {
    fn name(&self) -> &'static str {
        "as_published_without_eq18"
    }
    fn layout(&self) -> &ThrusterLayout {
        &self.layout
    }
    fn allocate(
        &mut self,
        tau: &BodyWrench,
        current_tilt_rad: &[f64; 3],
    ) -> Result<Allocation, AllocError> {
        check(tau, current_tilt_rad)?;
        let (thrust_n, tilt_rad) = self.formulas(tau);
        let components = ThrustComponents::from_polar(&thrust_n, &tilt_rad);
        let nan = thrust_n.iter().chain(tilt_rad.iter()).any(|v| v.is_nan());
        Ok(Allocation {
            thrust_n,
            tilt_rad,
            components,
            produced: self.layout.matrix().wrench(&components),
            binding: [BindingLimits::default(); 3],
            status: if nan {
                AllocStatus::NotANumber
            } else {
                AllocStatus::Unconstrained
            },
        })
    }
}

/// The corrected superposition without its sway–yaw couple.
///
/// `PaperCorrected` puts f₁ₓ, f₂ₓ = X/2 ± (x₃Y − N)/(y₁ − y₂); dropping x₃Y
/// is the same as allocating τ with N replaced by N + x₃Y, so this wrapper
/// does exactly that. The produced wrench is B u of the resulting commands
/// (it then carries the uncancelled tail yaw moment x₃Y).
#[derive(Debug, Clone)]
pub struct PaperCorrectedWithoutEq18 {
    inner: PaperCorrected,
    x_tail_m: f64,
}

impl PaperCorrectedWithoutEq18 {
    /// Needs the paper's arrangement (as `PaperCorrected::new`).
    pub fn new(layout: ThrusterLayout) -> Result<Self, AllocError> {
        let x_tail_m = layout.thrusters()[2].position_m[0];
        Ok(Self {
            inner: PaperCorrected::new(layout)?,
            x_tail_m,
        })
    }
}

impl Allocator for PaperCorrectedWithoutEq18 {
    fn name(&self) -> &'static str {
        "paper_corrected_without_eq18"
    }
    fn layout(&self) -> &ThrusterLayout {
        self.inner.layout()
    }
    fn allocate(
        &mut self,
        tau: &BodyWrench,
        current_tilt_rad: &[f64; 3],
    ) -> Result<Allocation, AllocError> {
        check(tau, current_tilt_rad)?;
        let mut shifted = *tau;
        shifted.0[5] += self.x_tail_m * tau.0[1];
        self.inner.allocate(&shifted, current_tilt_rad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hmauv_alloc::AsPublished;
    use nalgebra::Vector6;

    fn w(v: [f64; 6]) -> BodyWrench {
        BodyWrench(Vector6::from_column_slice(&v))
    }

    /// With Y = 0 the Eq. 18 terms vanish, so the variant must equal the
    /// alloc crate's as-published formulas bit for bit (same operations).
    #[test]
    fn val_without_eq18_equals_as_published_when_no_sway() {
        let layout = ThrusterLayout::hm_auv();
        let a = AsPublished::new(layout.clone()).unwrap();
        let b = AsPublishedWithoutEq18::new(layout);
        let tau = w([10.0, 0.0, 6.0, 0.1, 0.2, 0.05]);
        let (fa, ta) = a.formulas(&tau);
        let (fb, tb) = b.formulas(&tau);
        for i in 0..3 {
            approx::assert_relative_eq!(fa[i], fb[i], max_relative = 1e-15);
            approx::assert_relative_eq!(ta[i], tb[i], max_relative = 1e-15);
        }
    }

    /// With Y ≠ 0 the variant differs from the printed formulas (the Eq. 18
    /// terms are really gone): hand value f₁ = √((X/2)²) = 5 for τ = (10, 4, 0…).
    #[test]
    fn val_without_eq18_hand_value() {
        let b = AsPublishedWithoutEq18::new(ThrusterLayout::hm_auv());
        let (f, t) = b.formulas(&w([10.0, 4.0, 0.0, 0.0, 0.0, 0.0]));
        approx::assert_relative_eq!(f[0], 5.0, max_relative = 1e-15);
        approx::assert_relative_eq!(f[1], 5.0, max_relative = 1e-15);
        approx::assert_relative_eq!(f[2], 4.0, max_relative = 1e-15);
        approx::assert_relative_eq!(t[0], 0.0);
        let a = AsPublished::new(ThrusterLayout::hm_auv()).unwrap();
        let (fa, _) = a.formulas(&w([10.0, 4.0, 0.0, 0.0, 0.0, 0.0]));
        assert!((fa[0] - 5.0).abs() > 1.0 || fa[0].is_nan());
    }

    /// A pure sway force: the corrected allocator cancels the tail's yaw
    /// moment (produced N = 0); without the couple the produced N is the
    /// tail's moment x₃·Y (B's yaw row: x₃ f₃ᵧ), to rounding.
    #[test]
    fn val_corrected_without_eq18_leaves_tail_yaw() {
        let layout = ThrusterLayout::hm_auv();
        let x3 = layout.thrusters()[2].position_m[0];
        let mut with = PaperCorrected::new(layout.clone()).unwrap();
        let mut without = PaperCorrectedWithoutEq18::new(layout).unwrap();
        let tau = w([0.0, 8.0, 0.0, 0.0, 0.0, 0.0]);
        let a = with.allocate(&tau, &[0.0; 3]).unwrap();
        let b = without.allocate(&tau, &[0.0; 3]).unwrap();
        approx::assert_abs_diff_eq!(a.produced.0[5], 0.0, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(b.produced.0[5], x3 * 8.0, epsilon = 1e-12);
        approx::assert_abs_diff_eq!(b.produced.0[1], 8.0, epsilon = 1e-12);
    }
}
