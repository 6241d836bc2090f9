//! The plant of the closed loop: the vehicle as it really is (rigid body,
//! hydrodynamics, hydrostatics), its thrusters as they really are, and the
//! water around it. The autopilot ([`crate::sim::autopilot`]) is designed on the
//! nominal model; robustness studies perturb the plant only, through one
//! API: [`Plant::perturbed`].
//!
//! A perturbation's per-thruster multipliers ([`ThrusterScales`]: time
//! constant, servo rate limit, thrust limits) apply to any layout,
//! thruster by thruster in layout order (the HM-AUV's: right, left, tail). A list drawn for a layout of another size is
//! refused ([`PerturbError::ThrusterCount`]), as is a multiplier that
//! makes a limit or a time constant invalid ([`PerturbError::Invalid`]).
//! A fixed thruster has no servo: its tilt-rate multiplier is ignored.
//! Only the multiplied values change (`Layout::with_dynamics`,
//! `with_thrust_limits`): the geometry, hence B, keeps its bits, so the
//! nominal autopilot accepts the perturbed plant.

use hmauv_alloc::{ActuatorModel, Layout, LayoutError, Mount, Surfaces};
use hmauv_model::MAX_THRUSTERS;
use hmauv_model::{ParamError, Vehicle};

use crate::current::CurrentSpec;

/// The vehicle, its thrusters and the current (module docs).
///
/// Each part keeps its own invariant ([`Vehicle`] and [`Layout`]
/// exist only validated), so the plant is a plain composition; it is built
/// with [`Plant::new`] and changed only through [`Plant::perturbed`] and the
/// `with_*` methods, which re-validate what they touch.
#[derive(Debug, Clone)]
pub struct Plant {
    vehicle: Vehicle,
    thrusters: Option<Layout>,
    actuators: ActuatorModel,
    current: CurrentSpec,
    /// Fins and propellers (a torpedo AUV), if any.
    surfaces: Option<Surfaces>,
}

/// A change of the plant away from its nominal parameters (multipliers are 1
/// and offsets 0 at nominal; applying the identity gives the same bits).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlantPerturbation {
    /// M_A multiplier per DOF, applied to row and column as √(s_i s_j) so
    /// that M_A stays symmetric and its diagonal scales by s_i.
    pub added_mass_scale: [f64; 6],
    /// Damping multiplier per DOF (linear and quadratic together).
    pub damping_scale: [f64; 6],
    /// Added to the CG, body frame, m.
    pub cg_offset_m: [f64; 3],
    /// Added to the CB, body frame, m.
    pub cb_offset_m: [f64; 3],
    /// Thrust time-constant multiplier per thruster, in layout order
    /// (module docs).
    pub time_constant_scale: ThrusterScales,
    /// Servo rate-limit multiplier per thruster (tilting thrusters only;
    /// a fixed thruster's is ignored).
    pub tilt_rate_scale: ThrusterScales,
    /// Thrust-limit multiplier per thruster (forward and reverse together).
    pub thrust_limit_scale: ThrusterScales,
    /// A constant current replacing the plant's, NED, m/s.
    pub current_ned_m_s: Option<[f64; 3]>,
    /// Rigid-body mass multiplier: the mass and the inertia tensor scale
    /// together (a uniform change of density: shape and CG unchanged).
    pub mass_scale: f64,
    /// Multipliers of the mass distribution's second moments along body x,
    /// y, z (S = ∫ r rᵀ dm about CO, I = tr(S) 1 − S; [`rigid_body_change`]):
    /// the inertia tensor stays physical for any positive multipliers.
    pub inertia_scale: [f64; 3],
    /// A point payload added to the rigid body, kg (0: none).
    pub payload_mass_kg: f64,
    /// Its position, body frame, m: the CG moves to the combined centre of
    /// mass and its inertia about CO is added (CG-consistent).
    pub payload_position_m: [f64; 3],
}

impl Default for PlantPerturbation {
    fn default() -> Self {
        Self::NONE
    }
}

impl PlantPerturbation {
    /// The identity.
    pub const NONE: Self = Self {
        added_mass_scale: [1.0; 6],
        damping_scale: [1.0; 6],
        cg_offset_m: [0.0; 3],
        cb_offset_m: [0.0; 3],
        time_constant_scale: ThrusterScales::ONE,
        tilt_rate_scale: ThrusterScales::ONE,
        thrust_limit_scale: ThrusterScales::ONE,
        current_ned_m_s: None,
        mass_scale: 1.0,
        inertia_scale: [1.0; 3],
        payload_mass_kg: 0.0,
        payload_position_m: [0.0; 3],
    };

    /// Every thrust limit of any layout scaled by `scale`, nothing else.
    pub fn thrust_limits(scale: f64) -> Self {
        Self {
            thrust_limit_scale: ThrusterScales::uniform(scale),
            ..Self::NONE
        }
    }
}

/// One multiplier per thruster, in layout order, without heap allocation
/// (a fixed array of [`MAX_THRUSTERS`], so [`PlantPerturbation`] stays
/// `Copy`).
///
/// Either a list for a layout of a given size (a sweep's draw,
/// [`ThrusterScales::from_slice`]), which [`Plant::perturbed`] refuses on a
/// layout of another size, or a list for any layout
/// ([`ThrusterScales::uniform`], [`ThrusterScales::ONE`]): thruster k takes
/// entry k of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrusterScales {
    values: [f64; MAX_THRUSTERS],
    /// The layout size the list is for; `None`: any layout.
    thrusters: Option<usize>,
}

impl ThrusterScales {
    /// The identity, for any layout.
    pub const ONE: Self = Self::uniform(1.0);

    /// `scale` for every thruster of any layout.
    pub const fn uniform(scale: f64) -> Self {
        Self {
            values: [scale; MAX_THRUSTERS],
            thrusters: None,
        }
    }

    /// A list for a layout of `values.len()` thrusters; `None` when longer
    /// than [`MAX_THRUSTERS`].
    pub fn from_slice(values: &[f64]) -> Option<Self> {
        (values.len() <= MAX_THRUSTERS).then(|| {
            let mut v = [1.0; MAX_THRUSTERS];
            v[..values.len()].copy_from_slice(values);
            Self {
                values: v,
                thrusters: Some(values.len()),
            }
        })
    }

    /// A draw's list for a layout of `thrusters` thrusters: `values` as
    /// drawn (`draw` always draws three, so a smaller
    /// layout's list keeps entries it does not use; entries never drawn
    /// are 1).
    pub(crate) fn drawn(values: [f64; MAX_THRUSTERS], thrusters: usize) -> Self {
        Self {
            values,
            thrusters: Some(thrusters),
        }
    }

    /// The layout size the list is for (`None`: any).
    pub fn thrusters(&self) -> Option<usize> {
        self.thrusters
    }

    /// The list: the layout's multipliers, all [`MAX_THRUSTERS`] entries
    /// for a list for any layout; a draw for fewer than three thrusters
    /// keeps the three it drew.
    pub fn as_slice(&self) -> &[f64] {
        let n = self.thrusters.unwrap_or(MAX_THRUSTERS);
        &self.values[..n.clamp(3, MAX_THRUSTERS)]
    }

    /// Thruster `k`'s multiplier (`k` < [`MAX_THRUSTERS`]).
    pub fn get(&self, k: usize) -> f64 {
        self.values[k]
    }

    /// Sets thruster `k`'s multiplier (`k` < [`MAX_THRUSTERS`]).
    pub fn set(&mut self, k: usize, x: f64) {
        self.values[k] = x;
    }

    /// The multipliers of a layout's `m` thrusters, or the list's own size
    /// when it was made for another.
    fn for_layout(&self, m: usize) -> Result<&[f64], usize> {
        match self.thrusters {
            Some(n) if n != m => Err(n),
            _ => Ok(&self.values[..m]),
        }
    }

    /// Whether every multiplier of a layout's `m` thrusters is exactly 1.
    // Exact comparison with the identity's 1 on purpose: the identity keeps
    // every bit.
    #[allow(clippy::float_cmp)]
    fn is_identity(values: &[f64]) -> bool {
        values.iter().all(|&s| s == 1.0)
    }
}

impl serde::Serialize for ThrusterScales {
    /// [`ThrusterScales::as_slice`].
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.as_slice())
    }
}

/// A perturbed plant failed its validation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PerturbError {
    /// The perturbed vehicle is not physical (e.g. M not positive-definite).
    #[error("perturbed vehicle: {0}")]
    Vehicle(#[from] ParamError),
    /// The perturbed thrusters are invalid (e.g. a limit became negative).
    #[error("perturbed thrusters: {0}")]
    Thrusters(#[from] LayoutError),
    /// A per-thruster list made for a layout of another size.
    #[error(
        "perturbed thrusters: {field} has {given} multipliers, the layout has {thrusters} thrusters"
    )]
    ThrusterCount {
        /// The perturbation's field.
        field: &'static str,
        /// The list's size.
        given: usize,
        /// How many thrusters the layout has.
        thrusters: usize,
    },
    /// A multiplier that makes a thruster's limit or time constant invalid.
    #[error(
        "perturbed thrusters: {field}[{index}] = {scale} makes thruster `{thruster}`'s {quantity} {value}, {requirement}"
    )]
    Invalid {
        /// The perturbation's field.
        field: &'static str,
        /// The thruster's index in the layout.
        index: usize,
        /// The thruster's name.
        thruster: String,
        /// The multiplier.
        scale: f64,
        /// The quantity it scales (the vehicle file's key).
        quantity: &'static str,
        /// The result.
        value: f64,
        /// What the result must be.
        requirement: &'static str,
    },
}

impl Plant {
    /// A vehicle with its thrusters (`None`: the wrench is applied as
    /// commanded), their actuator model and the current.
    pub fn new(
        vehicle: Vehicle,
        thrusters: Option<Layout>,
        actuators: ActuatorModel,
        current: CurrentSpec,
    ) -> Self {
        Self {
            vehicle,
            thrusters,
            actuators,
            current,
            surfaces: None,
        }
    }

    /// The same plant steered by fins and propellers (`None`: none).
    pub fn with_surfaces(mut self, surfaces: Option<Surfaces>) -> Self {
        self.surfaces = surfaces;
        self
    }

    /// The fins and propellers, if any.
    pub fn surfaces(&self) -> Option<&Surfaces> {
        self.surfaces.as_ref()
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The thrusters, any layout, if any.
    pub fn layout(&self) -> Option<&Layout> {
        self.thrusters.as_ref()
    }

    /// The actuator model of the thrusters.
    pub fn actuators(&self) -> ActuatorModel {
        self.actuators
    }

    /// The current.
    pub fn current(&self) -> &CurrentSpec {
        &self.current
    }

    /// The same plant with another vehicle (e.g. evaluated on the textbook
    /// path, [`hmauv_model::Evaluation::Reference`]).
    pub fn with_vehicle(mut self, vehicle: Vehicle) -> Self {
        self.vehicle = vehicle;
        self
    }

    /// The same plant in another current.
    pub fn with_current(mut self, current: CurrentSpec) -> Self {
        self.current = current;
        self
    }

    /// The same plant with another actuator model.
    pub fn with_actuators(mut self, actuators: ActuatorModel) -> Self {
        self.actuators = actuators;
        self
    }

    /// The plant with `p` applied: the vehicle's rigid body (mass, inertia,
    /// payload; [`rigid_body_change`]), added mass, damping, CG and CB, the thrusters' time constants, rate and thrust limits, and the
    /// current (all documented on [`PlantPerturbation`]); re-validated.
    pub fn perturbed(&self, p: &PlantPerturbation) -> Result<Self, PerturbError> {
        let mut params = self.vehicle.params().clone();
        for i in 0..6 {
            for j in 0..6 {
                params.added_mass.derivatives[i][j] *=
                    (p.added_mass_scale[i] * p.added_mass_scale[j]).sqrt();
            }
            params.damping.linear[i] *= p.damping_scale[i];
            params.damping.quadratic[i] *= p.damping_scale[i];
        }
        rigid_body_change(&mut params, p);
        let cg0 = params.rigid_body.cg_m;
        let cb0 = params.cb_m();
        params.rigid_body.cg_m = std::array::from_fn(|i| cg0[i] + p.cg_offset_m[i]);
        params.hydrostatics.cb_m = Some(std::array::from_fn(|i| cb0[i] + p.cb_offset_m[i]));
        let vehicle = Vehicle::new(params, "<perturbed plant>")?
            .with_coriolis(self.vehicle.coriolis_model())
            .with_evaluation(self.vehicle.evaluation());
        let thrusters = match &self.thrusters {
            None => None,
            Some(general) => Some(perturbed_layout(general, p)?),
        };
        let current = match p.current_ned_m_s {
            Some(v) => CurrentSpec::Constant {
                velocity_ned_m_s: v,
            },
            None => self.current,
        };
        Ok(Self {
            vehicle,
            thrusters,
            actuators: self.actuators,
            current,
            surfaces: self.surfaces.clone(),
        })
    }
}

/// The thruster part of a perturbation (module docs): each thruster's time
/// constant, servo rate limit (tilting thrusters) and thrust limits times
/// its own multiplier. A layout keeps its thrusters unless a multiplier
/// differs from 1 (the identity keeps every bit), and then changes only
/// the values multiplied
/// ([`Layout::with_dynamics`], [`Layout::with_thrust_limits`]):
/// the geometry, hence B, keeps its bits.
fn perturbed_layout(general: &Layout, p: &PlantPerturbation) -> Result<Layout, PerturbError> {
    let m = general.len();
    let list = |field: &'static str, scales: &ThrusterScales| {
        scales
            .for_layout(m)
            .map(<[f64]>::to_vec)
            .map_err(|given| PerturbError::ThrusterCount {
                field,
                given,
                thrusters: m,
            })
    };
    let time_constant = list("time_constant_scale", &p.time_constant_scale)?;
    let tilt_rate = list("tilt_rate_scale", &p.tilt_rate_scale)?;
    let thrust_limit = list("thrust_limit_scale", &p.thrust_limit_scale)?;
    let invalid =
        |field, index: usize, scale, quantity, value, requirement| PerturbError::Invalid {
            field,
            index,
            thruster: general.thrusters()[index].name().to_owned(),
            scale,
            quantity,
            value,
            requirement,
        };
    // A fixed thruster has no servo: its tilt-rate multiplier is ignored.
    let tilting_rate = |i: usize| match general.thrusters()[i].mount() {
        Mount::Tilting {
            tilt_rate_max_rad_s,
            ..
        } => Some(*tilt_rate_max_rad_s),
        Mount::Fixed { .. } => None,
    };
    let rates_change = (0..m)
        .any(|i| tilting_rate(i).is_some() && !ThrusterScales::is_identity(&tilt_rate[i..=i]));
    let mut layout = general.clone();
    if !ThrusterScales::is_identity(&time_constant) || rates_change {
        for (i, t) in general.thrusters().iter().enumerate() {
            let tau = t.thrust_time_constant_s() * time_constant[i];
            if !(tau.is_finite() && tau >= 0.0) {
                return Err(invalid(
                    "time_constant_scale",
                    i,
                    time_constant[i],
                    "thrust_time_constant_s",
                    tau,
                    "which must be finite and ≥ 0",
                ));
            }
            // A fixed thruster's rate is not read (it has no servo).
            let rate = tilting_rate(i).map_or(f64::INFINITY, |r| r * tilt_rate[i]);
            if rate.is_nan() || rate <= 0.0 {
                return Err(invalid(
                    "tilt_rate_scale",
                    i,
                    tilt_rate[i],
                    "tilt_rate_max_rad_s",
                    rate,
                    "which must be > 0 (inf: ideal servo)",
                ));
            }
            layout = layout
                .with_dynamics(i, tau, rate)
                .expect("values checked above, index within the layout");
        }
    }
    if !ThrusterScales::is_identity(&thrust_limit) {
        for (i, t) in general.thrusters().iter().enumerate() {
            let s = thrust_limit[i];
            let (max, min) = (t.thrust_max_n() * s, t.thrust_min_n() * s);
            if !(max.is_finite() && max >= 0.0) {
                return Err(invalid(
                    "thrust_limit_scale",
                    i,
                    s,
                    "thrust_max_n",
                    max,
                    "which must be finite and ≥ 0",
                ));
            }
            if !(min.is_finite() && min <= 0.0) {
                return Err(invalid(
                    "thrust_limit_scale",
                    i,
                    s,
                    "thrust_min_n",
                    min,
                    "which must be finite and ≤ 0",
                ));
            }
            layout = layout
                .with_thrust_limits(i, max, min)
                .expect("limits checked above, index within the layout");
        }
    }
    Ok(layout)
}

/// The rigid-body part of a perturbation, applied before the CG and CB
/// offsets: the mass and inertia scaled (a uniform change of density), the
/// mass distribution stretched along the body axes, then a point payload
/// m_p at r_p added (Fossen 2021 §3.3, parallel-axis theorem about CO).
///
/// The stretch scales the second-moment tensor S = ∫ r rᵀ dm = ½ tr(I) 1 − I
/// as S′_ij = S_ij √(s_i s_j) and returns I′ = tr(S′) 1 − S′: S′ stays
/// positive semi-definite, so I′ keeps the triangle inequality for any
/// draw. Scaling the principal moments independently would not: on the
/// default's slender hull, I_y and I_z more than I_x/I_y ≈ 8 % apart
/// already break it. The payload:
///
/// ```text
/// m′ = m + m_p,   r_g′ = (m r_g + m_p r_p) / m′,
/// I_o′ = I_o + m_p (|r_p|² 1 − r_p r_pᵀ)
/// ```
///
/// (I_xy, I_xz, I_yz enter I_o with a minus sign, so they grow by
/// m_p x y, m_p x z, m_p y z). When the mass changes the buoyancy stays
/// the nominal one: the hull displaces the same water. With the identity
/// nothing is touched, so the nominal plant keeps its bits. A payload
/// leaves the CB where it was (the hull's), so the CG it moves makes a
/// hydrostatic moment.
// Exact comparisons with the identity's 1 and 0 on purpose: the nominal
// plant must keep its bits, and any other value is a change.
#[allow(clippy::float_cmp)]
pub fn rigid_body_change(params: &mut hmauv_model::VehicleParams, p: &PlantPerturbation) {
    let mass_changes = p.mass_scale != 1.0 || p.payload_mass_kg != 0.0;
    if mass_changes {
        params.hydrostatics.buoyancy_n = Some(params.buoyancy_n());
    }
    if p.payload_mass_kg != 0.0 {
        // The CB is the hull's: it stays where it was when the CG moves.
        params.hydrostatics.cb_m = Some(params.cb_m());
    }
    let rb = &mut params.rigid_body;
    let i = &mut rb.inertia_kg_m2;
    if p.mass_scale != 1.0 {
        rb.mass_kg *= p.mass_scale;
        for x in [
            &mut i.ixx, &mut i.iyy, &mut i.izz, &mut i.ixy, &mut i.ixz, &mut i.iyz,
        ] {
            *x *= p.mass_scale;
        }
    }
    let s = p.inertia_scale;
    if s != [1.0; 3] {
        // S = ½ tr(I) 1 − I, scaled entry by entry by √(s_i s_j)
        // (= diag(√s) S diag(√s), positive semi-definite as S is), then
        // I = tr(S) 1 − S.
        let im = i.matrix();
        let sm = nalgebra::Matrix3::identity() * (0.5 * im.trace()) - im;
        let sq = nalgebra::Vector3::from(s.map(f64::sqrt));
        let sm = nalgebra::Matrix3::from_fn(|r, c| sm[(r, c)] * sq[r] * sq[c]);
        let im = nalgebra::Matrix3::identity() * sm.trace() - sm;
        i.ixx = im[(0, 0)];
        i.iyy = im[(1, 1)];
        i.izz = im[(2, 2)];
        i.ixy = -im[(0, 1)];
        i.ixz = -im[(0, 2)];
        i.iyz = -im[(1, 2)];
    }
    let (mp, [x, y, z]) = (p.payload_mass_kg, p.payload_position_m);
    if mp != 0.0 {
        let m = rb.mass_kg + mp;
        rb.cg_m =
            std::array::from_fn(|k| (rb.mass_kg * rb.cg_m[k] + mp * p.payload_position_m[k]) / m);
        rb.mass_kg = m;
        i.ixx += mp * (y * y + z * z);
        i.iyy += mp * (x * x + z * z);
        i.izz += mp * (x * x + y * y);
        i.ixy += mp * x * y;
        i.ixz += mp * x * z;
        i.iyz += mp * y * z;
    }
}
