//! A complete vehicle from hull geometry (`hmauv vehicle spheroid`): the
//! rigid body, added mass and damping of `hmauv_model::from_spheroid`
//! and a thruster layout scaled to the hull, with every intermediate value
//! the file's comments quote. `vehicle_file` formats it.
//!
//! **The thrusters.** The default layout (`vehicles/hm_auv.toml`: on a
//! 1.0 m × 0.2 m hull, the side thrusters at x = 0.10 m, y = ±0.15 m, the
//! tail thruster at x = −0.45 m; ±40 N) scaled to the hull: x positions by
//! s_L = L / 1.0 m, y positions by s_D = D / 0.2 m, thrust limits by the
//! displaced mass, s_m = s_L s_D² (ρ / 1025 kg/m³) (the same acceleration
//! per thruster). Servo rate 2π rad/s and thrust time constant 0.1 s are
//! kept (stated assumptions: the paper gives no actuator data). For the
//! default hull every scale is exactly 1, so its numbers are the default's
//! bit for bit.

use core::f64::consts::{PI, TAU};

use hmauv_model::VehicleParams;
use hmauv_model::{LambFactors, SpheroidSpec, from_spheroid, lamb_factors};

/// The default hull's length, m (the reference of s_L).
pub const DEFAULT_LENGTH_M: f64 = 1.0;
/// The default hull's diameter, m (the reference of s_D).
pub const DEFAULT_DIAMETER_M: f64 = 0.2;
/// Sea water, kg/m³ (the default density and the reference of s_m).
pub const SEA_WATER_KG_M3: f64 = 1025.0;
/// The default thrust limit, N (±).
pub const DEFAULT_THRUST_N: f64 = 40.0;

/// What the command is given.
#[derive(Debug, Clone, PartialEq)]
pub struct SpheroidInputs {
    /// L, m.
    pub length_m: f64,
    /// D, m.
    pub diameter_m: f64,
    /// ρ, kg/m³.
    pub density_kg_m3: f64,
    /// `[vehicle] name`.
    pub name: String,
    /// `[vehicle] description` (a generated one when absent).
    pub description: Option<String>,
}

/// Why the geometry was refused (the option is named).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpheroidError {
    /// A value is not a positive finite number.
    #[error("--{option}: must be a positive finite number, got {value}")]
    NotPositive {
        /// The option.
        option: &'static str,
        /// Its value.
        value: f64,
    },
    /// A prolate spheroid is longer than it is wide.
    #[error("--length-m ({length_m}) must exceed --diameter-m ({diameter_m}): a prolate spheroid")]
    NotProlate {
        /// L, m.
        length_m: f64,
        /// D, m.
        diameter_m: f64,
    },
}

/// One thruster of the scaled layout.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterRow {
    /// Name (`right`, `left`, `tail`).
    pub name: &'static str,
    /// Position, m.
    pub position_m: [f64; 3],
    /// The servo's axis, body frame.
    pub tilt_axis: [f64; 3],
    /// The force direction at tilt 0, body frame.
    pub zero_direction: [f64; 3],
    /// N.
    pub thrust_max_n: f64,
    /// N.
    pub thrust_min_n: f64,
    /// rad/s.
    pub tilt_rate_max_rad_s: f64,
    /// s.
    pub thrust_time_constant_s: f64,
}

/// The vehicle and the values its comments quote.
#[derive(Debug, Clone, PartialEq)]
pub struct SpheroidDesign {
    /// The inputs.
    pub inputs: SpheroidInputs,
    /// The geometry and stated assumptions handed to `from_spheroid`.
    pub spec: SpheroidSpec,
    /// Rigid body, hydrostatics, added mass, damping (no thrusters).
    pub params: VehicleParams,
    /// Semi-axes a = L/2, b = D/2, m.
    pub semi_axes_m: [f64; 2],
    /// V = (4/3)π a b², m³.
    pub volume_m3: f64,
    /// Lamb's k-factors.
    pub lamb: LambFactors,
    /// πb² (surge drag), πab (sway and heave drag), m².
    pub areas_m2: [f64; 2],
    /// s_L, s_D, s_m (module docs).
    pub scales: [f64; 3],
    /// The scaled layout.
    pub thrusters: [ThrusterRow; 3],
}

fn positive(option: &'static str, value: f64) -> Result<f64, SpheroidError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SpheroidError::NotPositive { option, value })
    }
}

/// The vehicle of a hull (module docs; `from_spheroid` for the body).
pub fn design_spheroid(inputs: SpheroidInputs) -> Result<SpheroidDesign, SpheroidError> {
    let length_m = positive("length-m", inputs.length_m)?;
    let diameter_m = positive("diameter-m", inputs.diameter_m)?;
    let rho = positive("density-kg-m3", inputs.density_kg_m3)?;
    let (a, b) = (0.5 * length_m, 0.5 * diameter_m);
    let not_prolate = || SpheroidError::NotProlate {
        length_m,
        diameter_m,
    };
    let lamb = lamb_factors(a, b).ok_or_else(not_prolate)?;
    let spec = SpheroidSpec {
        length_m,
        diameter_m,
        rho_kg_m3: rho,
        ..SpheroidSpec::hm_auv()
    };
    let mut params = from_spheroid(&spec).ok_or_else(not_prolate)?;
    params.vehicle.name = inputs.name.clone();
    if let Some(d) = &inputs.description {
        params.vehicle.description = d.clone();
    }
    let s_l = length_m / DEFAULT_LENGTH_M;
    let s_d = diameter_m / DEFAULT_DIAMETER_M;
    let s_m = s_l * s_d * s_d * (rho / SEA_WATER_KG_M3);
    let thrust = DEFAULT_THRUST_N * s_m;
    // The paper's arrangement: the sides tilt about body y (tilt 0 pushes
    // forward, +π/2 down: axis −y), the tail about body x (tilt 0 to
    // starboard, +π/2 down).
    let side = ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]);
    let tail = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let row = |name, position_m, (tilt_axis, zero_direction)| ThrusterRow {
        name,
        position_m,
        tilt_axis,
        zero_direction,
        thrust_max_n: thrust,
        thrust_min_n: -thrust,
        tilt_rate_max_rad_s: TAU,
        thrust_time_constant_s: 0.1,
    };
    let thrusters = [
        row("right", [0.10 * s_l, 0.15 * s_d, 0.0], side),
        row("left", [0.10 * s_l, -0.15 * s_d, 0.0], side),
        row("tail", [-0.45 * s_l, 0.0, 0.0], tail),
    ];
    Ok(SpheroidDesign {
        inputs,
        spec,
        params,
        semi_axes_m: [a, b],
        volume_m3: 4.0 / 3.0 * PI * a * b * b,
        lamb,
        areas_m2: [PI * b * b, PI * a * b],
        scales: [s_l, s_d, s_m],
        thrusters,
    })
}
