//! What a sweep draws: the spreads of a sweep file (`[uncertainty]`), the
//! parameters drawn for one run ([`Draw`], by [`draw`]), and each drawn
//! parameter by name ([`Parameter`]) for the attribution of results to
//! parameters (rank correlations, one-at-a-time bounds).
//!
//! The per-thruster spreads (`thrust_time_constant_rel`, `tilt_rate_rel`,
//! `thrust_limit_rel`) give one multiplier per thruster of the layout, in
//! layout order (right, left, tail on the three-thruster layout). The
//! stream keeps its order whatever the layout: three multipliers per field
//! where they always were, then every other draw, then, only on a layout
//! of more than three thrusters, those of thrusters 3..m (time constants,
//! tilt rates, thrust limits), so that a three-thruster sweep draws what it
//! always drew. A fixed thruster has no servo: its tilt-rate multiplier is
//! drawn (the stream does not depend on which thrusters tilt) and unused.

use hmauv_model::MAX_THRUSTERS;
use serde::{Deserialize, Serialize};

use crate::sim::plant::{PlantPerturbation, ThrusterScales};
use hmauv_random::Stream;

/// `[uncertainty]`: half-widths of uniform distributions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// Relative spread of every added-mass derivative.
    #[serde(default)]
    pub added_mass_rel: f64,
    /// Relative spread of every damping derivative.
    #[serde(default)]
    pub damping_rel: f64,
    /// CG offset spread per axis, m.
    #[serde(default)]
    pub cg_offset_m: f64,
    /// CB offset spread per axis, m.
    #[serde(default)]
    pub cb_offset_m: f64,
    /// Which sign of the metacentric change δBG = δz_G − δz_B (z down) the
    /// vertical offsets keep ([`draw`]); needs `cg_offset_m = cb_offset_m`
    /// unless `any`.
    #[serde(default)]
    pub cg_cb_stability: Stability,
    /// Relative spread of each thruster's time constant.
    #[serde(default)]
    pub thrust_time_constant_rel: f64,
    /// Relative spread of each servo's rate limit.
    #[serde(default)]
    pub tilt_rate_rel: f64,
    /// Relative spread of each thrust limit (both directions together).
    #[serde(default)]
    pub thrust_limit_rel: f64,
    /// Current speed range [lo, hi], m/s.
    #[serde(default)]
    pub current_speed_m_s: [f64; 2],
    /// Current direction range [lo, hi], rad from north.
    #[serde(default)]
    pub current_direction_rad: [f64; 2],
    /// Relative spread of the rigid-body mass (mass and inertia together,
    /// CG unchanged; the buoyancy stays nominal).
    #[serde(default)]
    pub mass_rel: f64,
    /// Relative spread of the mass distribution's second moment along each
    /// body axis (the inertia stays physical; `plant::rigid_body_change`).
    #[serde(default)]
    pub inertia_rel: f64,
    /// Payload mass range [lo, hi], kg: a point mass that moves the CG and
    /// adds its inertia (CG-consistent).
    #[serde(default)]
    pub payload_mass_kg: [f64; 2],
    /// Payload position spread per body axis, m.
    #[serde(default)]
    pub payload_offset_m: f64,
    /// Range [lo, hi] of the factor on every sensor's white noise (IMU
    /// densities, DVL, depth, heading, USBL) of an estimated-state run; the
    /// filter keeps assuming the file's sensors. Default [1, 1]: not drawn.
    #[serde(default = "unit_range")]
    pub sensor_noise_scale: [f64; 2],
    /// Range [lo, hi] of the factor on every sensor bias (turn-on spreads
    /// and the IMU's bias random walks), as `sensor_noise_scale`.
    #[serde(default = "unit_range")]
    pub sensor_bias_scale: [f64; 2],
}

fn unit_range() -> [f64; 2] {
    [1.0, 1.0]
}

impl Default for Uncertainty {
    /// Nothing drawn: every spread 0, the sensor factors 1.
    fn default() -> Self {
        Self {
            added_mass_rel: 0.0,
            damping_rel: 0.0,
            cg_offset_m: 0.0,
            cb_offset_m: 0.0,
            cg_cb_stability: Stability::Any,
            thrust_time_constant_rel: 0.0,
            tilt_rate_rel: 0.0,
            thrust_limit_rel: 0.0,
            current_speed_m_s: [0.0; 2],
            current_direction_rad: [0.0; 2],
            mass_rel: 0.0,
            inertia_rel: 0.0,
            payload_mass_kg: [0.0; 2],
            payload_offset_m: 0.0,
            sensor_noise_scale: unit_range(),
            sensor_bias_scale: unit_range(),
        }
    }
}

/// Which sign of δBG = δz_G − δz_B (NED, z down) a sweep's CG/CB draws
/// keep. A positive BG puts the centre of gravity below the centre of
/// buoyancy: the hydrostatic moment restores roll and pitch.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// No condition: both offsets uniform and independent.
    #[default]
    Any,
    /// δBG ≥ 0: the draw lowers the CG relative to the CB.
    BottomHeavy,
    /// δBG ≤ 0: the draw raises the CG relative to the CB.
    TopHeavy,
}

impl Stability {
    /// The file's spelling.
    pub fn name(self) -> &'static str {
        match self {
            Stability::Any => "any",
            Stability::BottomHeavy => "bottom_heavy",
            Stability::TopHeavy => "top_heavy",
        }
    }
}

/// The parameters drawn for one run: the plant perturbation (multipliers
/// are 1 at nominal) and the current as drawn, speed and direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Draw {
    /// Run index.
    pub run: usize,
    /// The perturbation of the plant; its current is the drawn one (none
    /// when the drawn speed is 0).
    pub plant: PlantPerturbation,
    /// Current speed, m/s.
    pub current_speed_m_s: f64,
    /// Current direction, rad from north.
    pub current_direction_rad: f64,
    /// Factor on the sensors' white noise (1: the file's sensors).
    pub sensor_noise_scale: f64,
    /// Factor on the sensors' biases (1: the file's sensors).
    pub sensor_bias_scale: f64,
    /// The run's drawn fault (a sweep with a `[fault]` table), on top of
    /// the base scenario's own.
    pub fault: Option<FaultDraw>,
}

/// The fault a sweep run drew: which thruster (its index in the layout)
/// and when ([`crate::study::sweep::SweepFault::draw`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FaultDraw {
    /// The thruster's index in the layout.
    pub thruster: usize,
    /// When it strikes, s.
    pub t_s: f64,
}

/// Draws run `run`'s parameters from stream `run` of `seed`
/// ([`hmauv_random::Stream`]) for a plant of `thrusters` thrusters (0:
/// none; at most [`MAX_THRUSTERS`], more is clamped): they depend on
/// (seed, run, thrusters) alone, so a shard or a rerun draws the same
/// values, and no two runs share a stream. Thrusters 0..3 draw the same
/// values on every layout (module docs); a layout of fewer than three
/// thrusters still draws three per field (the CSV's columns) and uses its
/// own.
///
/// Every spread is uniform: a relative spread a gives 1 + U(−a, a), an
/// offset spread c gives U(−c, c) per axis, a range [lo, hi] gives
/// U(lo, hi) (the payload mass too). With `cg_cb_stability` other than `any`, the vertical CG and
/// CB offsets are the two draws of U(−c, c) ordered so that
/// δBG = δz_G − δz_B has the asked sign (z down: δBG > 0 lowers the CG
/// below the CB, bottom-heavy): (δz_G, δz_B) is then uniform on that half
/// of the square, and δz_G is distributed as the larger (bottom-heavy) or
/// the smaller (top-heavy) of two uniforms.
pub fn draw(u: &Uncertainty, seed: u64, run: usize, thrusters: usize) -> Draw {
    let thrusters = thrusters.min(MAX_THRUSTERS);
    let mut rng = Stream::new(seed, run as u64);
    let mut sym = |a: f64| rng.symmetric(a);
    let added_mass_scale = std::array::from_fn(|_| 1.0 + sym(u.added_mass_rel));
    let damping_scale = std::array::from_fn(|_| 1.0 + sym(u.damping_rel));
    let mut cg_offset_m: [f64; 3] = std::array::from_fn(|_| sym(u.cg_offset_m));
    let mut cb_offset_m: [f64; 3] = std::array::from_fn(|_| sym(u.cb_offset_m));
    order_vertical_offsets(u.cg_cb_stability, &mut cg_offset_m[2], &mut cb_offset_m[2]);
    // Thrusters 0..3 of each field here, the rest at the end.
    let mut time_constant = [1.0; MAX_THRUSTERS];
    let mut tilt_rate = [1.0; MAX_THRUSTERS];
    let mut thrust_limit = [1.0; MAX_THRUSTERS];
    for (values, a) in [
        (&mut time_constant, u.thrust_time_constant_rel),
        (&mut tilt_rate, u.tilt_rate_rel),
        (&mut thrust_limit, u.thrust_limit_rel),
    ] {
        for v in &mut values[..3] {
            *v = 1.0 + sym(a);
        }
    }
    let [s_lo, s_hi] = u.current_speed_m_s;
    let [d_lo, d_hi] = u.current_direction_rad;
    let speed = rng.uniform(s_lo, s_hi);
    let direction = rng.uniform(d_lo, d_hi);
    // The rigid-body draws come after every earlier one, so a sweep
    // without them draws what it always drew.
    let mut sym = |a: f64| rng.symmetric(a);
    let mass_scale = 1.0 + sym(u.mass_rel);
    let inertia_scale = std::array::from_fn(|_| 1.0 + sym(u.inertia_rel));
    let payload_position_m = std::array::from_fn(|_| sym(u.payload_offset_m));
    let [p_lo, p_hi] = u.payload_mass_kg;
    let payload_mass_kg = rng.uniform(p_lo, p_hi);
    // Thrusters beyond the three, after everything else: a three-thruster
    // sweep draws what it always drew.
    for (values, a) in [
        (&mut time_constant, u.thrust_time_constant_rel),
        (&mut tilt_rate, u.tilt_rate_rel),
        (&mut thrust_limit, u.thrust_limit_rel),
    ] {
        for v in values.iter_mut().take(thrusters).skip(3) {
            *v = 1.0 + rng.symmetric(a);
        }
    }
    // The sensor factors after everything else, for the same reason.
    let [n_lo, n_hi] = u.sensor_noise_scale;
    let [b_lo, b_hi] = u.sensor_bias_scale;
    let sensor_noise_scale = rng.uniform(n_lo, n_hi);
    let sensor_bias_scale = rng.uniform(b_lo, b_hi);
    let time_constant_scale = ThrusterScales::drawn(time_constant, thrusters);
    let tilt_rate_scale = ThrusterScales::drawn(tilt_rate, thrusters);
    let thrust_limit_scale = ThrusterScales::drawn(thrust_limit, thrusters);
    let plant = PlantPerturbation {
        added_mass_scale,
        damping_scale,
        cg_offset_m,
        cb_offset_m,
        time_constant_scale,
        tilt_rate_scale,
        thrust_limit_scale,
        current_ned_m_s: None,
        mass_scale,
        inertia_scale,
        payload_mass_kg,
        payload_position_m,
    };
    Draw {
        sensor_noise_scale,
        sensor_bias_scale,
        ..Draw::new(run, plant, speed, direction)
    }
}

impl Draw {
    /// A draw of `plant` (its current is replaced) with a constant
    /// horizontal current of `speed_m_s` flowing towards `direction_rad`
    /// (from north, NED): none when the speed is 0.
    pub fn new(run: usize, plant: PlantPerturbation, speed_m_s: f64, direction_rad: f64) -> Self {
        let current_ned_m_s = (speed_m_s > 0.0).then(|| {
            let (s, c) = direction_rad.sin_cos();
            [speed_m_s * c, speed_m_s * s, 0.0]
        });
        Self {
            run,
            plant: PlantPerturbation {
                current_ned_m_s,
                ..plant
            },
            current_speed_m_s: speed_m_s,
            current_direction_rad: direction_rad,
            sensor_noise_scale: 1.0,
            sensor_bias_scale: 1.0,
            fault: None,
        }
    }

    /// The centre of the spreads `u`: multipliers 1, offsets 0, the current
    /// at the middle of its speed and direction ranges. The reference point
    /// of one-at-a-time studies.
    pub fn midpoint(u: &Uncertainty, run: usize) -> Self {
        let mid = |r: [f64; 2]| 0.5 * (r[0] + r[1]);
        Self {
            sensor_noise_scale: mid(u.sensor_noise_scale),
            sensor_bias_scale: mid(u.sensor_bias_scale),
            ..Self::new(
                run,
                PlantPerturbation::NONE,
                mid(u.current_speed_m_s),
                mid(u.current_direction_rad),
            )
        }
    }
}

/// Orders the vertical CG and CB offsets so that δz_G − δz_B has the sign
/// `stability` asks for ([`draw`]).
fn order_vertical_offsets(stability: Stability, dz_g: &mut f64, dz_b: &mut f64) {
    let swap = match stability {
        Stability::Any => false,
        Stability::BottomHeavy => *dz_g < *dz_b,
        Stability::TopHeavy => *dz_g > *dz_b,
    };
    if swap {
        std::mem::swap(dz_g, dz_b);
    }
}

/// Thruster names in thruster order, for labels.
const THRUSTERS: [&str; 3] = ["right", "left", "tail"];
/// Body axes, for labels.
const AXES: [&str; 3] = ["x", "y", "z"];

/// One drawn parameter of a sweep, by name. Indices are DOFs (0..6, in the
/// order X Y Z K M N), body axes (0..3) or thrusters (0..m, in layout
/// order; right, left, tail on the three-thruster layout).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// Added-mass multiplier of a DOF.
    AddedMass(usize),
    /// Damping multiplier of a DOF.
    Damping(usize),
    /// CG offset along a body axis, m.
    CgOffset(usize),
    /// CB offset along a body axis, m.
    CbOffset(usize),
    /// Time-constant multiplier of a thruster.
    TimeConstant(usize),
    /// Servo rate-limit multiplier of a thruster.
    TiltRate(usize),
    /// Thrust-limit multiplier of a thruster.
    ThrustLimit(usize),
    /// Current speed, m/s.
    CurrentSpeed,
    /// Current direction, rad from north.
    CurrentDirection,
    /// Rigid-body mass multiplier.
    Mass,
    /// Second-moment multiplier of the mass distribution along a body axis.
    Inertia(usize),
    /// Payload mass, kg.
    PayloadMass,
    /// Payload position along a body axis, m.
    PayloadPosition(usize),
    /// Factor on the sensors' white noise.
    SensorNoise,
    /// Factor on the sensors' biases.
    SensorBias,
    /// The drawn fault's thruster (layout index).
    FaultThruster,
    /// The drawn fault's time, s.
    FaultTime,
}

impl Parameter {
    /// Every drawn parameter, in the order of a sweep's CSV columns.
    pub fn all() -> Vec<Parameter> {
        let mut v: Vec<Parameter> = (0..6).map(Parameter::AddedMass).collect();
        v.extend((0..6).map(Parameter::Damping));
        v.extend((0..3).map(Parameter::CgOffset));
        v.extend((0..3).map(Parameter::CbOffset));
        v.extend((0..3).map(Parameter::TimeConstant));
        v.extend((0..3).map(Parameter::TiltRate));
        v.extend((0..3).map(Parameter::ThrustLimit));
        v.push(Parameter::CurrentSpeed);
        v.push(Parameter::CurrentDirection);
        v
    }

    /// The per-thruster parameters of thrusters 3..`thrusters`, in CSV
    /// column order (time constants, tilt rates, thrust limits): a sweep of
    /// a layout of more than three thrusters has them after
    /// [`Parameter::all`]'s ([`Parameter::columns`]), so three-thruster
    /// sweeps keep their bytes.
    pub fn beyond_three_thrusters(thrusters: usize) -> Vec<Parameter> {
        let k = 3..thrusters.clamp(3, MAX_THRUSTERS);
        let mut v: Vec<Parameter> = k.clone().map(Parameter::TimeConstant).collect();
        v.extend(k.clone().map(Parameter::TiltRate));
        v.extend(k.map(Parameter::ThrustLimit));
        v
    }

    /// The rigid-body parameters, in CSV column order: a sweep's CSV has
    /// them (after [`Parameter::all`]'s and those of thrusters beyond
    /// three) only when it draws them ([`Parameter::columns`]), so earlier
    /// sweeps keep their bytes.
    pub fn rigid_body() -> Vec<Parameter> {
        let mut v = vec![Parameter::Mass];
        v.extend((0..3).map(Parameter::Inertia));
        v.push(Parameter::PayloadMass);
        v.extend((0..3).map(Parameter::PayloadPosition));
        v
    }

    /// The sensor factors, in CSV column order: after the rigid-body
    /// parameters, only when drawn ([`Parameter::columns`]).
    pub fn sensors() -> Vec<Parameter> {
        vec![Parameter::SensorNoise, Parameter::SensorBias]
    }

    /// The drawn fault's thruster and time, in CSV column order: last,
    /// only in a sweep with a `[fault]` table ([`Parameter::columns`]).
    pub fn fault() -> Vec<Parameter> {
        vec![Parameter::FaultThruster, Parameter::FaultTime]
    }

    /// The parameters of a sweep's CSV under `u` on a layout of
    /// `thrusters` thrusters: [`Parameter::all`], the per-thruster ones of
    /// thrusters 3..m ([`Parameter::beyond_three_thrusters`]), the
    /// rigid-body and sensor parameters that `u` draws, then, with `fault`
    /// (a `[fault]` table), the drawn fault's ([`Parameter::fault`]).
    pub fn columns(u: &Uncertainty, thrusters: usize, fault: bool) -> Vec<Parameter> {
        let mut v = Parameter::all();
        v.extend(Parameter::beyond_three_thrusters(thrusters));
        v.extend(
            Parameter::rigid_body()
                .into_iter()
                .chain(Parameter::sensors())
                .filter(|p| p.support(u).is_some()),
        );
        if fault {
            v.extend(Parameter::fault());
        }
        v
    }

    /// The rigid-body parameter of a CSV column name.
    pub fn rigid_body_by_name(name: &str) -> Option<Parameter> {
        Parameter::rigid_body()
            .into_iter()
            .find(|p| p.name() == name)
    }

    /// The parameter of a CSV column after [`Parameter::all`]'s (a
    /// thruster's beyond the three, or a rigid-body one), by name.
    pub fn extra_by_name(name: &str) -> Option<Parameter> {
        Parameter::beyond_three_thrusters(MAX_THRUSTERS)
            .into_iter()
            .chain(Parameter::rigid_body())
            .chain(Parameter::sensors())
            .chain(Parameter::fault())
            .find(|p| p.name() == name)
    }

    /// The CSV column name.
    pub fn name(self) -> String {
        match self {
            Parameter::AddedMass(k) => format!("added_mass_scale_{k}"),
            Parameter::Damping(k) => format!("damping_scale_{k}"),
            Parameter::CgOffset(k) => format!("cg_offset_m_{k}"),
            Parameter::CbOffset(k) => format!("cb_offset_m_{k}"),
            Parameter::TimeConstant(k) => format!("time_constant_scale_{k}"),
            Parameter::TiltRate(k) => format!("tilt_rate_scale_{k}"),
            Parameter::ThrustLimit(k) => format!("thrust_limit_scale_{k}"),
            Parameter::CurrentSpeed => "current_speed_m_s".into(),
            Parameter::CurrentDirection => "current_direction_rad".into(),
            Parameter::Mass => "mass_scale".into(),
            Parameter::Inertia(k) => format!("inertia_scale_{k}"),
            Parameter::PayloadMass => "payload_mass_kg".into(),
            Parameter::PayloadPosition(k) => format!("payload_position_m_{k}"),
            Parameter::SensorNoise => "sensor_noise_scale".into(),
            Parameter::SensorBias => "sensor_bias_scale".into(),
            Parameter::FaultThruster => "fault_thruster".into(),
            Parameter::FaultTime => "fault_t_s".into(),
        }
    }

    /// A label for tables and figures (e.g. "damping K", "CG z"; thrusters
    /// 0..3 by the HM-AUV's names, right, left, tail; the others by index).
    pub fn label(self) -> String {
        let dof = |k: usize| hmauv_model::Dof::ALL[k].name();
        let thruster = |k: usize| {
            THRUSTERS
                .get(k)
                .map_or_else(|| format!("thruster {k}"), |s| (*s).to_owned())
        };
        match self {
            Parameter::AddedMass(k) => format!("added mass {}", dof(k)),
            Parameter::Damping(k) => format!("damping {}", dof(k)),
            Parameter::CgOffset(k) => format!("CG {}", AXES[k]),
            Parameter::CbOffset(k) => format!("CB {}", AXES[k]),
            Parameter::TimeConstant(k) => format!("time constant {}", thruster(k)),
            Parameter::TiltRate(k) => format!("tilt rate {}", thruster(k)),
            Parameter::ThrustLimit(k) => format!("thrust limit {}", thruster(k)),
            Parameter::CurrentSpeed => "current speed".into(),
            Parameter::CurrentDirection => "current direction".into(),
            Parameter::Mass => "mass".into(),
            Parameter::Inertia(k) => format!("mass extent {}", AXES[k]),
            Parameter::PayloadMass => "payload mass".into(),
            Parameter::PayloadPosition(k) => format!("payload {}", AXES[k]),
            Parameter::SensorNoise => "sensor noise".into(),
            Parameter::SensorBias => "sensor bias".into(),
            Parameter::FaultThruster => "failed thruster".into(),
            Parameter::FaultTime => "fault time".into(),
        }
    }

    /// Its value in a draw.
    pub fn value(self, d: &Draw) -> f64 {
        let p = &d.plant;
        match self {
            Parameter::AddedMass(k) => p.added_mass_scale[k],
            Parameter::Damping(k) => p.damping_scale[k],
            Parameter::CgOffset(k) => p.cg_offset_m[k],
            Parameter::CbOffset(k) => p.cb_offset_m[k],
            Parameter::TimeConstant(k) => p.time_constant_scale.get(k),
            Parameter::TiltRate(k) => p.tilt_rate_scale.get(k),
            Parameter::ThrustLimit(k) => p.thrust_limit_scale.get(k),
            Parameter::CurrentSpeed => d.current_speed_m_s,
            Parameter::CurrentDirection => d.current_direction_rad,
            Parameter::Mass => p.mass_scale,
            Parameter::Inertia(k) => p.inertia_scale[k],
            Parameter::PayloadMass => p.payload_mass_kg,
            Parameter::PayloadPosition(k) => p.payload_position_m[k],
            Parameter::SensorNoise => d.sensor_noise_scale,
            Parameter::SensorBias => d.sensor_bias_scale,
            // NaN without a drawn fault: the column is written only with
            // one.
            Parameter::FaultThruster => d.fault.map_or(f64::NAN, |f| f.thruster as f64),
            Parameter::FaultTime => d.fault.map_or(f64::NAN, |f| f.t_s),
        }
    }

    /// The draw `d` with this parameter set to `x` (the current's vector
    /// follows its speed and direction).
    pub fn set(self, d: &Draw, x: f64) -> Draw {
        let mut p = d.plant;
        let (mut speed, mut direction) = (d.current_speed_m_s, d.current_direction_rad);
        let (mut noise, mut bias) = (d.sensor_noise_scale, d.sensor_bias_scale);
        let mut fault = d.fault;
        match self {
            Parameter::AddedMass(k) => p.added_mass_scale[k] = x,
            Parameter::Damping(k) => p.damping_scale[k] = x,
            Parameter::CgOffset(k) => p.cg_offset_m[k] = x,
            Parameter::CbOffset(k) => p.cb_offset_m[k] = x,
            Parameter::TimeConstant(k) => p.time_constant_scale.set(k, x),
            Parameter::TiltRate(k) => p.tilt_rate_scale.set(k, x),
            Parameter::ThrustLimit(k) => p.thrust_limit_scale.set(k, x),
            Parameter::CurrentSpeed => speed = x,
            Parameter::CurrentDirection => direction = x,
            Parameter::Mass => p.mass_scale = x,
            Parameter::Inertia(k) => p.inertia_scale[k] = x,
            Parameter::PayloadMass => p.payload_mass_kg = x,
            Parameter::PayloadPosition(k) => p.payload_position_m[k] = x,
            Parameter::SensorNoise => noise = x,
            Parameter::SensorBias => bias = x,
            Parameter::FaultThruster => {
                if let Some(f) = &mut fault {
                    f.thruster = x as usize;
                }
            }
            Parameter::FaultTime => {
                if let Some(f) = &mut fault {
                    f.t_s = x;
                }
            }
        }
        Draw {
            sensor_noise_scale: noise,
            sensor_bias_scale: bias,
            fault,
            ..Draw::new(d.run, p, speed, direction)
        }
    }

    /// The range this parameter takes under `u`, `None` when it is not
    /// drawn (zero spread, or an empty range).
    pub fn support(self, u: &Uncertainty) -> Option<[f64; 2]> {
        let rel = |a: f64| (a > 0.0).then_some([1.0 - a, 1.0 + a]);
        let off = |c: f64| (c > 0.0).then_some([-c, c]);
        let range = |r: [f64; 2]| (r[1] > r[0]).then_some(r);
        match self {
            Parameter::AddedMass(_) => rel(u.added_mass_rel),
            Parameter::Damping(_) => rel(u.damping_rel),
            Parameter::CgOffset(_) => off(u.cg_offset_m),
            Parameter::CbOffset(_) => off(u.cb_offset_m),
            Parameter::TimeConstant(_) => rel(u.thrust_time_constant_rel),
            Parameter::TiltRate(_) => rel(u.tilt_rate_rel),
            Parameter::ThrustLimit(_) => rel(u.thrust_limit_rel),
            Parameter::CurrentSpeed => range(u.current_speed_m_s),
            Parameter::CurrentDirection => range(u.current_direction_rad),
            Parameter::Mass => rel(u.mass_rel),
            Parameter::Inertia(_) => rel(u.inertia_rel),
            Parameter::PayloadMass => range(u.payload_mass_kg),
            Parameter::PayloadPosition(_) => off(u.payload_offset_m),
            Parameter::SensorNoise => range(u.sensor_noise_scale),
            Parameter::SensorBias => range(u.sensor_bias_scale),
            // Drawn from the sweep's `[fault]`, not from `u`: no range
            // for the one-at-a-time studies (a thruster index is not a
            // scale).
            Parameter::FaultThruster | Parameter::FaultTime => None,
        }
    }

    /// The bounds of a one-at-a-time study: the values this parameter can
    /// take under `u` while every other stays at [`Draw::midpoint`]. That
    /// is its [`support`](Self::support), except for the vertical offsets
    /// of a stability-conditioned sweep (with the other offset at 0, the
    /// ordering leaves only one sign), and except for a full turn of
    /// direction, whose two ends are one direction (`None`: no bar).
    pub fn one_at_a_time_bounds(self, u: &Uncertainty) -> Option<[f64; 2]> {
        let [lo, hi] = self.support(u)?;
        let half = |lower: bool| if lower { [lo, 0.0] } else { [0.0, hi] };
        match (self, u.cg_cb_stability) {
            (Parameter::CgOffset(2), Stability::BottomHeavy) => Some(half(false)),
            (Parameter::CbOffset(2), Stability::BottomHeavy) => Some(half(true)),
            (Parameter::CgOffset(2), Stability::TopHeavy) => Some(half(true)),
            (Parameter::CbOffset(2), Stability::TopHeavy) => Some(half(false)),
            (Parameter::CurrentDirection, _) if (hi - lo - std::f64::consts::TAU).abs() < 1e-9 => {
                None
            }
            _ => Some([lo, hi]),
        }
    }
}
