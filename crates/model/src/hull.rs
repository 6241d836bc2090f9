//! The hull forces of a slender, streamlined body moving fast through the
//! water (a torpedo AUV), beyond the diagonal damping of paper Eq. 12: the
//! vehicle file's optional `[hull]` table.
//!
//! ```toml
//! [hull]
//! water_density_kg_m3 = 1026.0
//! linear_damping_decay_s_m = [3.0, 3.0, 0.0, 0.0, 0.0, 0.0]  # D_lin,i · e^(−k_i U_r)
//! added_mass_coriolis = "without_munk_moments"               # or "full"
//! [hull.body_lift]     # lift and drag of the hull at its angle of attack
//! reference_area_m2 = 0.2128
//! zero_lift_drag_coefficient = 0.0584
//! lift_slope_per_rad = 0.2398
//! oswald_efficiency = 0.7
//! aspect_ratio = 0.1696
//! [hull.cross_flow]    # strip-theory cross-flow drag in sway and yaw
//! length_m = 1.6
//! draft_m = 0.19
//! drag_coefficient_2d = 1.1449
//! strips = 20
//! ```
//!
//! Each term is Fossen's (2021) as PythonVehicleSimulator implements it for
//! the REMUS 100; the formulas are on the functions. A vehicle without
//! `[hull]` has none of them, and its dynamics keep their bits.

use nalgebra::{Matrix6, Vector6};
use serde::{Deserialize, Serialize};

use crate::input::{Field, InputError};

/// The most strips a cross-flow integral may have: far beyond the 20 the
/// REMUS 100's source uses, and a bound on the work per evaluation.
pub const MAX_CROSS_FLOW_STRIPS: u32 = 1000;

/// Which added-mass Coriolis terms the dynamics keep.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum AddedMassCoriolis {
    /// Every term of C_A(ν_r) (Fossen 2021 Eq. 6.43).
    #[default]
    Full,
    /// C_A(ν_r) without the entries (1,5), (5,1), (3,5), (5,3), (1,6),
    /// (6,1), (2,6) and (6,2): the Munk moments in pitch and yaw and the
    /// surge terms they pair with. Fossen's REMUS 100 removes them because,
    /// without quadratic rotational damping, they destabilise the model
    /// (PythonVehicleSimulator `remus100.py`, "CA-terms in roll, pitch and
    /// yaw can destabilize the model"); the body lift and the cross-flow
    /// drag stand in for them.
    WithoutMunkMoments,
}

/// `[hull.body_lift]`: the hull as a low-aspect-ratio wing in the vertical
/// plane (Fossen 2021 §8.4.2 with the lift and drag of Beard & McLain 2012).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BodyLift {
    /// S, the reference area the coefficients are given on, m².
    pub reference_area_m2: f64,
    /// C_D0, the drag coefficient at zero lift (on S), ≥ 0.
    pub zero_lift_drag_coefficient: f64,
    /// C_Lα, lift coefficient per radian of angle of attack, ≥ 0.
    pub lift_slope_per_rad: f64,
    /// e, the Oswald efficiency of the induced drag C_L²/(π e AR), in (0, 1].
    pub oswald_efficiency: f64,
    /// AR, the aspect ratio of the induced drag, > 0.
    pub aspect_ratio: f64,
}

/// `[hull.cross_flow]`: the hull as strips across its length, each with a
/// two-dimensional drag coefficient (Fossen 2021 §6.7, strip theory).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CrossFlow {
    /// L, the length integrated over, centred on CO, m.
    pub length_m: f64,
    /// T, the strip's height facing the cross flow, m.
    pub draft_m: f64,
    /// C_d,2D, the drag coefficient of a strip (Hoerner's curve), ≥ 0.
    pub drag_coefficient_2d: f64,
    /// n: the strips are at x = −L/2 + i L/n, i = 0..n (n + 1 points, both
    /// ends included, each weighted L/n, as the source sums them).
    pub strips: u32,
}

/// `[hull]` (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HullSpec {
    /// ρ, kg/m³, of the lift and the cross-flow drag.
    pub water_density_kg_m3: f64,
    /// k_i ≥ 0, s/m: the linear damping of DOF i is multiplied by
    /// e^(−k_i U_r), U_r = ‖ν_r,1‖ (it vanishes at speed, where the
    /// quadratic drag and the lift take over; Fossen's REMUS 100 uses 3 in
    /// surge and sway). Default: none.
    #[serde(default)]
    pub linear_damping_decay_s_m: [f64; 6],
    /// The added-mass Coriolis terms kept.
    #[serde(default)]
    pub added_mass_coriolis: AddedMassCoriolis,
    /// The hull's lift and drag, if modelled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub body_lift: Option<BodyLift>,
    /// The cross-flow drag, if modelled.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_flow: Option<CrossFlow>,
}

impl HullSpec {
    /// Checks every value, naming the field (`hull.body_lift.aspect_ratio`).
    pub fn validate(&self, file: &str) -> Result<(), InputError> {
        let field = |name: &str| Field::new(file, format!("hull.{name}"));
        field("water_density_kg_m3").positive(self.water_density_kg_m3)?;
        for (i, k) in self.linear_damping_decay_s_m.iter().enumerate() {
            field("linear_damping_decay_s_m")
                .element(i)
                .non_negative(*k)?;
        }
        if let Some(b) = &self.body_lift {
            field("body_lift.reference_area_m2").positive(b.reference_area_m2)?;
            field("body_lift.zero_lift_drag_coefficient")
                .non_negative(b.zero_lift_drag_coefficient)?;
            field("body_lift.lift_slope_per_rad").non_negative(b.lift_slope_per_rad)?;
            field("body_lift.oswald_efficiency").require(
                b.oswald_efficiency > 0.0 && b.oswald_efficiency <= 1.0,
                || format!("{} must be in (0, 1]", b.oswald_efficiency),
            )?;
            field("body_lift.aspect_ratio").positive(b.aspect_ratio)?;
        }
        if let Some(c) = &self.cross_flow {
            field("cross_flow.length_m").positive(c.length_m)?;
            field("cross_flow.draft_m").positive(c.draft_m)?;
            field("cross_flow.drag_coefficient_2d").non_negative(c.drag_coefficient_2d)?;
            field("cross_flow.strips")
                .require((1..=MAX_CROSS_FLOW_STRIPS).contains(&c.strips), || {
                    format!("{} must be in 1..={MAX_CROSS_FLOW_STRIPS}", c.strips)
                })?;
        }
        Ok(())
    }

    /// The hull's forces on the relative velocity ν_r (the terms of the
    /// equations of motion beyond M, C_RB, C_A, the linear-and-quadratic
    /// D and g), to be added to τ: the body lift and drag plus the
    /// cross-flow drag. Zero at rest.
    pub fn forces(&self, nu_r: &Vector6<f64>) -> Vector6<f64> {
        let mut f = Vector6::zeros();
        if let Some(b) = &self.body_lift {
            f += body_lift_drag(b, self.water_density_kg_m3, nu_r);
        }
        if let Some(c) = &self.cross_flow {
            f += cross_flow_drag(c, self.water_density_kg_m3, nu_r);
        }
        f
    }

    /// The multiplier e^(−k_i U_r) of each DOF's linear damping.
    pub fn linear_decay(&self, nu_r: &Vector6<f64>) -> Vector6<f64> {
        let u_r = nu_r.fixed_rows::<3>(0).norm();
        Vector6::from_fn(|i, _| {
            let k = self.linear_damping_decay_s_m[i];
            if k == 0.0 { 1.0 } else { (-k * u_r).exp() }
        })
    }

    /// C_A(ν_r) with the terms [`AddedMassCoriolis`] keeps, from the
    /// skew-symmetric C_A (Fossen 2021 Eq. 6.43).
    pub fn added_mass_coriolis(&self, c_a: Matrix6<f64>) -> Matrix6<f64> {
        let mut c = c_a;
        if self.added_mass_coriolis == AddedMassCoriolis::WithoutMunkMoments {
            for (i, j) in [(4, 0), (4, 2), (5, 0), (5, 1)] {
                c[(i, j)] = 0.0;
                c[(j, i)] = 0.0;
            }
        }
        c
    }
}

/// The hull's lift and drag in the vertical plane (Fossen 2021 §8.4.2;
/// Beard & McLain 2012 Eq. 4.10–4.11), with α = atan2(w_r, u_r) and
/// U_r = ‖ν_r,1‖:
///
/// ```text
/// C_L = C_Lα α,  C_D = C_D0 + C_L² / (π e AR),  q = ½ ρ U_r² S
/// X = −cos α · q C_D + sin α · q C_L,   Z = −sin α · q C_D − cos α · q C_L
/// ```
///
/// the drag opposing the flow and the lift across it, turned from the
/// flow axes into the body axes.
pub fn body_lift_drag(b: &BodyLift, rho_kg_m3: f64, nu_r: &Vector6<f64>) -> Vector6<f64> {
    let (u, v, w) = (nu_r[0], nu_r[1], nu_r[2]);
    let alpha = w.atan2(u);
    let q_s = 0.5 * rho_kg_m3 * (u * u + v * v + w * w) * b.reference_area_m2;
    let c_l = b.lift_slope_per_rad * alpha;
    let c_d = b.zero_lift_drag_coefficient
        + c_l * c_l / (std::f64::consts::PI * b.oswald_efficiency * b.aspect_ratio);
    let (drag, lift) = (q_s * c_d, q_s * c_l);
    let (sa, ca) = alpha.sin_cos();
    Vector6::new(
        -ca * drag + sa * lift,
        0.0,
        -sa * drag - ca * lift,
        0.0,
        0.0,
        0.0,
    )
}

/// The cross-flow drag by strip theory (Fossen 2021 Eq. 6.102–6.103): at
/// x_i = −L/2 + i L/n, i = 0..n, the local cross flow v_i = v_r + x_i r_r
/// gives
///
/// ```text
/// Y = Σ −½ ρ T C_d,2D |v_i| v_i · L/n,   N = Σ x_i · (the same term)
/// ```
///
/// (sway and yaw only; the heave-pitch strips are not in the source).
pub fn cross_flow_drag(c: &CrossFlow, rho_kg_m3: f64, nu_r: &Vector6<f64>) -> Vector6<f64> {
    let n = c.strips;
    let dx = c.length_m / f64::from(n);
    let k = -0.5 * rho_kg_m3 * c.draft_m * c.drag_coefficient_2d * dx;
    let (mut y, mut yaw) = (0.0, 0.0);
    for i in 0..=n {
        let x = -0.5 * c.length_m + dx * f64::from(i);
        let v = nu_r[1] + x * nu_r[5];
        let f = k * v.abs() * v;
        y += f;
        yaw += x * f;
    }
    Vector6::new(0.0, y, 0.0, 0.0, 0.0, yaw)
}
