//! Control surfaces and propellers: the actuators of a torpedo-shaped AUV,
//! read from a vehicle file's `[control_surfaces]`.
//!
//! ```toml
//! [control_surfaces]
//! water_density_kg_m3 = 1026.0
//! controls = ["surge", "pitch", "yaw"]   # the directions the autopilot steers
//!
//! [[control_surfaces.fin]]
//! name = "rudder"
//! position_m = [-0.8, 0.0, 0.0]      # body frame, about CO, m (its centre of pressure)
//! lift_direction = [0.0, -1.0, 0.0]  # the lift of a positive angle, ⟂ body x (the chord)
//! area_m2 = 0.0133
//! lift_slope_per_rad = 0.5           # C_Lδ > 0
//! drag_coefficient_per_rad2 = 0.5    # C_Dδ ≥ 0: drag C_Dδ δ²
//! angle_max_rad = 0.2618             # |δ| ≤ δ_max
//! rate_max_rad_s = 1.0               # optional: |δ̇| ≤ this (absent: no limit)
//! time_constant_s = 0.1              # first-order response, ≥ 0
//!
//! [[control_surfaces.propeller]]
//! name = "propeller"
//! position_m = [-0.8, 0.0, 0.0]
//! direction = [1.0, 0.0, 0.0]        # thrust of positive revolutions
//! diameter_m = 0.14
//! kt_at_zero_advance = 0.4566        # the open-water K_T(J), K_Q(J), linear in J
//! kt_at_max_advance = 0.1798
//! kq_at_zero_advance = 0.0700
//! kq_at_max_advance = 0.0312
//! max_advance_ratio = 0.6632
//! thrust_deduction = 0.1
//! wake_fraction = 0.056
//! torque_scale = 0.1
//! rpm_max = 1525.0
//! time_constant_s = 1.0
//! advance_speed = "over_ground"      # or "through_water" (default)
//! ```
//!
//! **A fin's force grows with the square of the speed and vanishes at
//! rest**: a torpedo steers only while it moves. The propeller's thrust is
//! there at rest (the bollard thrust, K_T at J = 0).
//!
//! The autopilot commands each fin's angle and each propeller's
//! revolutions directly ([`SurfaceCommand`]); nothing is allocated, and a
//! wrench in the directions the layout does not list in `controls` is never
//! demanded.

mod fin;
mod propeller;
mod stage;

use hmauv_model::{Field, InputError, MAX_THRUSTERS, parse_value};
use serde::{Deserialize, Serialize};

pub use fin::{Fin, fin_force};
pub use propeller::{AdvanceSpeed, Propeller, open_water};
pub use stage::{SurfaceCommand, SurfaceError, SurfaceStage, SurfaceState};

/// A direction of the body the autopilot steers, by the names a file uses.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Force along body x.
    Surge,
    /// Force along body y.
    Sway,
    /// Force along body z.
    Heave,
    /// Moment about body x.
    Roll,
    /// Moment about body y.
    Pitch,
    /// Moment about body z.
    Yaw,
}

impl Direction {
    /// All six, in wrench order [X Y Z K M N].
    pub const ALL: [Direction; 6] = [
        Direction::Surge,
        Direction::Sway,
        Direction::Heave,
        Direction::Roll,
        Direction::Pitch,
        Direction::Yaw,
    ];

    /// The index into a body wrench (0..6).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The name a file uses.
    pub const fn name(self) -> &'static str {
        ["surge", "sway", "heave", "roll", "pitch", "yaw"][self as usize]
    }
}

/// The fins and propellers of a vehicle (module docs), validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Surfaces {
    fins: Vec<Fin>,
    propellers: Vec<Propeller>,
    water_density_kg_m3: f64,
    controls: Vec<Direction>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SurfacesFile {
    /// ρ, kg/m³, of the fins' dynamic pressure and the propellers' law.
    water_density_kg_m3: f64,
    /// The directions the autopilot steers (each at most once).
    controls: Vec<Direction>,
    /// The fins, in command order.
    #[serde(default)]
    fin: Vec<toml::Value>,
    /// The propellers, in command order after the fins.
    #[serde(default)]
    propeller: Vec<toml::Value>,
}

/// `[control_surfaces]`: the fins and propellers of a torpedo AUV,
/// commanded directly (angles and rpm, nothing allocated). A fin's force
/// grows with the square of the speed and vanishes at rest.
#[derive(schemars::JsonSchema)]
#[allow(dead_code)]
struct SurfacesSchema {
    /// ρ, kg/m³, of the fins' dynamic pressure and the propellers' law.
    water_density_kg_m3: f64,
    /// The directions the autopilot steers (each at most once).
    controls: Vec<Direction>,
    /// The fins, in command order.
    fin: Vec<Fin>,
    /// The propellers, in command order after the fins.
    propeller: Vec<Propeller>,
}

/// The JSON Schema of `[control_surfaces]`.
pub fn surfaces_schema(generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
    generator.subschema_for::<SurfacesSchema>()
}

impl Surfaces {
    /// Reads `[control_surfaces]` (`table`) of `file`: every field checked,
    /// every error naming the file and the key
    /// (`control_surfaces.fin[0].area_m2`).
    pub fn from_table(table: &toml::Table, file: &str) -> Result<Self, InputError> {
        let raw: SurfacesFile =
            parse_value(toml::Value::Table(table.clone()), file, "control_surfaces")?;
        let field = |name: &str| Field::new(file, format!("control_surfaces.{name}"));
        field("water_density_kg_m3").positive(raw.water_density_kg_m3)?;
        let mut fins = Vec::with_capacity(raw.fin.len());
        for (i, v) in raw.fin.into_iter().enumerate() {
            let prefix = format!("control_surfaces.fin[{i}]");
            let fin: Fin = parse_value(v, file, &prefix)?;
            fins.push(fin.checked(file, &prefix)?);
        }
        let mut propellers = Vec::with_capacity(raw.propeller.len());
        for (i, v) in raw.propeller.into_iter().enumerate() {
            let prefix = format!("control_surfaces.propeller[{i}]");
            let p: Propeller = parse_value(v, file, &prefix)?;
            propellers.push(p.checked(file, &prefix)?);
        }
        let count = fins.len() + propellers.len();
        field("fin").require(count > 0, || {
            "lists no fin and no propeller: a vehicle needs an actuator".into()
        })?;
        field("fin").require(count <= MAX_THRUSTERS, || {
            format!("{count} fins and propellers, at most {MAX_THRUSTERS}")
        })?;
        let mut names: Vec<&str> = fins
            .iter()
            .map(|f| f.name.as_str())
            .chain(propellers.iter().map(|p| p.name.as_str()))
            .collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            return Err(field("fin").invalid(format!("the name `{}` is used twice", w[0])));
        }
        let mut controls = raw.controls.clone();
        controls.sort_unstable();
        controls.dedup();
        field("controls").require(controls.len() == raw.controls.len(), || {
            "names a direction twice".into()
        })?;
        field("controls").require(!controls.is_empty(), || {
            "names no direction: the autopilot would steer nothing".into()
        })?;
        Ok(Self {
            fins,
            propellers,
            water_density_kg_m3: raw.water_density_kg_m3,
            controls,
        })
    }

    /// The `[control_surfaces]` of a vehicle file's parameters, if any.
    pub fn from_vehicle(
        params: &hmauv_model::VehicleParams,
        file: &str,
    ) -> Result<Option<Self>, InputError> {
        params
            .control_surfaces
            .as_ref()
            .map(|t| Self::from_table(t, file))
            .transpose()
    }

    /// The fins, in command order.
    pub fn fins(&self) -> &[Fin] {
        &self.fins
    }

    /// The propellers, in command order after the fins.
    pub fn propellers(&self) -> &[Propeller] {
        &self.propellers
    }

    /// How many actuators (fins, then propellers).
    pub fn len(&self) -> usize {
        self.fins.len() + self.propellers.len()
    }

    /// Never true for a validated layout (it has an actuator).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The actuators' names, fins then propellers.
    pub fn names(&self) -> Vec<String> {
        self.fins
            .iter()
            .map(|f| f.name.clone())
            .chain(self.propellers.iter().map(|p| p.name.clone()))
            .collect()
    }

    /// ρ, kg/m³.
    pub fn water_density_kg_m3(&self) -> f64 {
        self.water_density_kg_m3
    }

    /// The directions the autopilot steers, in wrench order.
    pub fn controls(&self) -> &[Direction] {
        &self.controls
    }

    /// The directions it does not steer, in wrench order.
    pub fn uncontrolled(&self) -> Vec<Direction> {
        Direction::ALL
            .into_iter()
            .filter(|d| !self.controls.contains(d))
            .collect()
    }

    /// Each actuator's wrench per unit command straight ahead at
    /// `speed_m_s` (fins, then propellers): a fin's ∂τ/∂δ (the central
    /// difference of [`fin_force`] at ±1 rad, exact: the lift is linear and
    /// the drag even in δ), a propeller's wrench at its full rpm. The
    /// columns of a finned vehicle's effective B at that speed.
    pub fn columns(&self, speed_m_s: f64) -> Vec<[f64; 6]> {
        let rho = self.water_density_kg_m3;
        let flow = nalgebra::Vector6::new(speed_m_s, 0.0, 0.0, 0.0, 0.0, 0.0);
        let fins = self.fins.iter().map(|f| {
            let d = 0.5 * (fin_force(f, 1.0, rho, &flow) - fin_force(f, -1.0, rho, &flow));
            std::array::from_fn(|i| d[i])
        });
        let props = self.propellers.iter().map(|p| {
            let w = p.wrench(p.rpm_max, speed_m_s, rho);
            std::array::from_fn(|i| w[i])
        });
        fins.chain(props).collect()
    }

    /// The directions the layout steers ([`Surfaces::controls`]) that no
    /// actuator but `lost` acts on, at `speed_m_s` straight ahead: what the
    /// vehicle can no longer steer when that fin or propeller fails. A
    /// direction is acted on where a column's entry exceeds 1e-9 of the
    /// largest entry of all columns (rounding is far below; any physical
    /// coupling far above).
    pub fn lost_on_failure(&self, lost: usize, speed_m_s: f64) -> Vec<Direction> {
        let cols = self.columns(speed_m_s);
        let scale = cols
            .iter()
            .flatten()
            .fold(0.0_f64, |a, x| a.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        self.controls
            .iter()
            .copied()
            .filter(|d| {
                !cols
                    .iter()
                    .enumerate()
                    .any(|(k, c)| k != lost && c[d.index()].abs() > 1e-9 * scale)
            })
            .collect()
    }

    /// A stand-in layout for drawing only (`hmauv_plot`'s animation frame):
    /// a fixed "thruster" per fin at its position along its lift direction,
    /// and per propeller along its thrust, all with the propellers'
    /// bollard thrust at full rpm as their limit (the arrows' scale), so the
    /// log's actuator columns (a fin's lift, a propeller's thrust) draw as
    /// force vectors. Never flown.
    pub fn drawing_layout(&self) -> crate::Layout {
        let rho = self.water_density_kg_m3;
        let reach = self
            .propellers
            .iter()
            .map(|p| open_water(p, p.rpm_max, 0.0, rho).0)
            .fold(0.0, f64::max);
        let limits = crate::ThrustLimits {
            thrust_max_n: if reach > 0.0 { reach } else { 1.0 },
            thrust_min_n: -(if reach > 0.0 { reach } else { 1.0 }),
            thrust_time_constant_s: 0.0,
        };
        let stand_in = |name: &str, position_m: [f64; 3], direction: [f64; 3]| {
            crate::Thruster::fixed(
                name,
                &crate::FixedSpec {
                    position_m,
                    direction,
                    limits,
                },
                "<drawing>",
                "control_surfaces",
            )
            .expect("a validated fin or propeller has a finite position and a unit direction")
        };
        let thrusters = self
            .fins
            .iter()
            .map(|f| stand_in(&f.name, f.position_m, f.lift_direction))
            .chain(
                self.propellers
                    .iter()
                    .map(|p| stand_in(&p.name, p.position_m, p.direction)),
            )
            .collect();
        crate::Layout::new(thrusters, "<drawing>")
            .expect("unique names, one or more actuators: a validated layout")
    }

    /// The index of the fin named `name`.
    pub fn fin_index(&self, name: &str) -> Option<usize> {
        self.fins.iter().position(|f| f.name == name)
    }
}

/// A unit vector from a file's `v`, or the error naming `field`.
pub(crate) fn unit(v: [f64; 3], field: &Field<'_>) -> Result<[f64; 3], InputError> {
    field.all_finite(&v)?;
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    field.require(n > 0.0, || "must not be the zero vector".into())?;
    Ok([v[0] / n, v[1] / n, v[2] / n])
}
