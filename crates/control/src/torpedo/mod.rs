//! The autopilot of a torpedo-shaped AUV: depth (through pitch) and heading
//! laws at a commanded propeller speed, steering the fins and the propeller
//! directly, with the heading and depth from the reference or from
//! integral line-of-sight guidance along straight legs.
//!
//! The autopilot sees its own vehicle model (for the pitch sliding mode),
//! its fins' names and the measurement; it controls depth and heading
//! only: x, y (but along legs), roll and the speed are not held.

mod guidance;
mod laws;

use hmauv_alloc::{Direction, SurfaceCommand, Surfaces, fin_force};
use hmauv_model::{PerThruster, Vehicle};
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

pub use guidance::{Ilos, IlosSettings, LegPosition, Legs, LegsError};
pub use laws::{DepthLoop, HeadingLaw, HeadingReference, PitchLaw};
use laws::{DepthState, HeadingState, PitchInput, PitchModel};

use crate::interface::{ControlError, Measurement, Reference};

/// Where the desired depth and heading come from.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum GuidanceSpec {
    /// z_d and ψ_d of the reference trajectory η_d(t) (its x, y and the
    /// other angles are not followed).
    #[default]
    Reference,
    /// ILOS along the straight legs between the waypoints of the
    /// trajectory (`kind = "waypoints"`), each leg at its end's depth.
    Ilos {
        /// Δ > 0, m.
        lookahead_m: f64,
        /// κ ≥ 0 (0: plain LOS).
        #[serde(default)]
        integral_gain: f64,
        /// R > 0, m.
        acceptance_radius_m: f64,
    },
}

/// `[controller]` with `kind = "torpedo"`: the fins and propeller by name,
/// the propeller speed, the depth and heading laws, the guidance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TorpedoSpec {
    /// The propeller command, rpm (every propeller).
    pub rpm: f64,
    /// The fin that steers heading.
    #[serde(default = "d_rudder")]
    pub rudder: String,
    /// The fin that steers pitch.
    #[serde(default = "d_stern")]
    pub stern_planes: String,
    /// The outer depth loop.
    #[serde(default)]
    pub depth: DepthLoop,
    /// The stern-plane law.
    pub pitch: PitchLaw,
    /// The heading reference model.
    #[serde(default)]
    pub heading_reference: HeadingReference,
    /// The rudder law.
    pub heading: HeadingLaw,
    /// The guidance.
    #[serde(default)]
    pub guidance: GuidanceSpec,
}

fn d_rudder() -> String {
    "rudder".into()
}
fn d_stern() -> String {
    "stern_planes".into()
}

/// A torpedo autopilot the vehicle cannot fly.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TorpedoError {
    /// A fin the settings name is not in the layout.
    #[error("`{field}` names the fin `{name}`, which the vehicle does not have (its fins: {fins})")]
    NoSuchFin {
        /// `rudder` or `stern_planes`.
        field: &'static str,
        /// The name given.
        name: String,
        /// The layout's fins.
        fins: String,
    },
    /// The same fin for both.
    #[error("`rudder` and `stern_planes` name the same fin `{0}`")]
    SameFin(String),
    /// The layout does not list a direction the autopilot steers.
    #[error(
        "the autopilot steers {0}, which the vehicle's control_surfaces.controls does not list"
    )]
    NotControlled(&'static str),
    /// A setting out of range.
    #[error("{field}: {why}")]
    Setting {
        /// The dotted key under `controller`.
        field: &'static str,
        /// Why.
        why: String,
    },
    /// ILOS without legs.
    #[error("guidance kind = \"ilos\" needs the trajectory's waypoints")]
    NoLegs,
}

/// The depth-and-heading autopilot (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TorpedoAutopilot {
    spec: TorpedoSpec,
    rudder: usize,
    stern: usize,
    fins: usize,
    propellers: usize,
    pitch_model: PitchModel,
    ilos: Option<Ilos>,
    depth: DepthState,
    heading: HeadingState,
}

impl TorpedoAutopilot {
    /// The autopilot `spec` for the fins and propellers `surfaces` of the
    /// autopilot's `vehicle`, with the legs for ILOS (`None` without).
    pub fn new(
        spec: TorpedoSpec,
        surfaces: &Surfaces,
        vehicle: &Vehicle,
        legs: Option<Legs>,
    ) -> Result<Self, TorpedoError> {
        let find = |field: &'static str, name: &str| {
            surfaces
                .fin_index(name)
                .ok_or_else(|| TorpedoError::NoSuchFin {
                    field,
                    name: name.to_owned(),
                    fins: surfaces
                        .fins()
                        .iter()
                        .map(|f| format!("`{}`", f.name))
                        .collect::<Vec<_>>()
                        .join(", "),
                })
        };
        let rudder = find("rudder", &spec.rudder)?;
        let stern = find("stern_planes", &spec.stern_planes)?;
        if rudder == stern {
            return Err(TorpedoError::SameFin(spec.rudder.clone()));
        }
        for d in [Direction::Pitch, Direction::Yaw] {
            if !surfaces.controls().contains(&d) {
                return Err(TorpedoError::NotControlled(d.name()));
            }
        }
        validate(&spec)?;
        let ilos = match spec.guidance {
            GuidanceSpec::Reference => None,
            GuidanceSpec::Ilos {
                lookahead_m,
                integral_gain,
                acceptance_radius_m,
            } => Some(Ilos::new(
                legs.ok_or(TorpedoError::NoLegs)?,
                IlosSettings {
                    lookahead_m,
                    integral_gain,
                    acceptance_radius_m,
                },
            )),
        };
        Ok(Self {
            pitch_model: pitch_model(vehicle, surfaces, stern),
            rudder,
            stern,
            fins: surfaces.fins().len(),
            propellers: surfaces.propellers().len(),
            ilos,
            depth: DepthState::new(),
            heading: HeadingState::new(),
            spec,
        })
    }

    /// The settings.
    pub fn spec(&self) -> &TorpedoSpec {
        &self.spec
    }

    /// The ILOS guidance, if it steers.
    pub fn ilos(&self) -> Option<&Ilos> {
        self.ilos.as_ref()
    }

    /// ψ_d of the heading reference model now, rad (NaN before the first
    /// update).
    pub fn heading_reference_rad(&self) -> f64 {
        self.heading.psi_d()
    }

    /// Restores the freshly built state.
    pub fn reset(&mut self) {
        self.depth = DepthState::new();
        self.heading = HeadingState::new();
        if let Some(g) = &mut self.ilos {
            g.reset();
        }
    }

    /// The fins' and propellers' command for the period of `dt_s` starting
    /// at `t_s`: the rudder from the heading law, the stern planes from the
    /// depth law, other fins at 0, every propeller at `rpm`.
    pub fn update(
        &mut self,
        t_s: f64,
        dt_s: f64,
        reference: &Reference,
        measured: &Measurement,
    ) -> Result<SurfaceCommand, ControlError> {
        let eta = measured.eta().0;
        let nu = measured.nu().0;
        for (quantity, v) in [("eta", &eta), ("nu", &nu)] {
            if let Some((index, &value)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(ControlError::NonFinite {
                    t_s,
                    quantity,
                    index,
                    value,
                });
            }
        }
        let (psi_ref, z_ref) = match &mut self.ilos {
            Some(g) => g.update(eta[0], eta[1], dt_s),
            None => (reference.eta_d.0[5], reference.eta_d.0[2]),
        };
        let stern = self.depth.update(
            &self.spec.depth,
            &self.spec.pitch,
            &self.pitch_model,
            &PitchInput {
                z_ref_m: z_ref,
                z_m: eta[2],
                theta_rad: eta[4],
                u_m_s: nu[0],
                w_m_s: nu[2],
                q_rad_s: nu[4],
            },
            dt_s,
        );
        let rudder = self.heading.update(
            &self.spec.heading_reference,
            &self.spec.heading,
            psi_ref,
            eta[5],
            nu[5],
            dt_s,
        );
        let mut angle = PerThruster::filled(self.fins).expect("the layout's count fits");
        angle[self.rudder] = rudder;
        angle[self.stern] = stern;
        let rpm = PerThruster::from_fn(self.propellers, |_| self.spec.rpm)
            .expect("the layout's count fits");
        for (index, &value) in angle.iter().enumerate() {
            if !value.is_finite() {
                return Err(ControlError::NonFinite {
                    t_s,
                    quantity: "fin angle",
                    index,
                    value,
                });
            }
        }
        Ok(SurfaceCommand {
            angle_rad: angle,
            rpm,
        })
    }
}

/// Every setting in range, naming its key.
fn validate(spec: &TorpedoSpec) -> Result<(), TorpedoError> {
    let bad = |field: &'static str, why: String| Err(TorpedoError::Setting { field, why });
    let positive = |field: &'static str, x: f64| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            bad(field, format!("must be finite and > 0, got {x}"))
        }
    };
    let non_negative = |field: &'static str, x: f64| {
        if x.is_finite() && x >= 0.0 {
            Ok(())
        } else {
            bad(field, format!("must be finite and ≥ 0, got {x}"))
        }
    };
    if !spec.rpm.is_finite() {
        return bad("rpm", format!("must be finite, got {}", spec.rpm));
    }
    let d = &spec.depth;
    positive(
        "depth.reference_bandwidth_rad_s",
        d.reference_bandwidth_rad_s,
    )?;
    non_negative("depth.proportional_gain_rad_m", d.proportional_gain_rad_m)?;
    positive("depth.integral_time_s", d.integral_time_s)?;
    positive("depth.pitch_max_rad", d.pitch_max_rad)?;
    match spec.pitch {
        PitchLaw::Pid {
            kp,
            kd_s,
            ki_per_s,
            heave_gain_s_m,
        } => {
            non_negative("pitch.kp", kp)?;
            non_negative("pitch.kd_s", kd_s)?;
            non_negative("pitch.ki_per_s", ki_per_s)?;
            non_negative("pitch.heave_gain_s_m", heave_gain_s_m)?;
        }
        PitchLaw::SlidingMode {
            lambda_rad_s,
            kd_per_s,
            switching_gain,
            boundary_layer,
            min_speed_m_s,
        } => {
            positive("pitch.lambda_rad_s", lambda_rad_s)?;
            non_negative("pitch.kd_per_s", kd_per_s)?;
            non_negative("pitch.switching_gain", switching_gain)?;
            positive("pitch.boundary_layer", boundary_layer)?;
            positive("pitch.min_speed_m_s", min_speed_m_s)?;
        }
    }
    let r = &spec.heading_reference;
    positive("heading_reference.bandwidth_rad_s", r.bandwidth_rad_s)?;
    positive("heading_reference.damping_ratio", r.damping_ratio)?;
    positive("heading_reference.rate_max_rad_s", r.rate_max_rad_s)?;
    match spec.heading {
        HeadingLaw::Pid {
            nomoto_gain_per_s,
            nomoto_time_constant_s,
            natural_frequency_rad_s,
            damping_ratio,
        } => {
            positive("heading.nomoto_gain_per_s", nomoto_gain_per_s)?;
            positive("heading.nomoto_time_constant_s", nomoto_time_constant_s)?;
            positive("heading.natural_frequency_rad_s", natural_frequency_rad_s)?;
            positive("heading.damping_ratio", damping_ratio)?;
            let kd = 2.0 * damping_ratio * natural_frequency_rad_s * nomoto_time_constant_s - 1.0;
            if kd < 0.0 {
                return bad(
                    "heading.natural_frequency_rad_s",
                    format!(
                        "{natural_frequency_rad_s} gives a negative derivative gain: ω_n must be at least 1/(2ζT) = {}",
                        1.0 / (2.0 * damping_ratio * nomoto_time_constant_s)
                    ),
                );
            }
        }
        HeadingLaw::SlidingMode {
            nomoto_gain_per_s,
            nomoto_time_constant_s,
            lambda_rad_s,
            kd_per_s,
            switching_gain,
            boundary_layer,
        } => {
            positive("heading.nomoto_gain_per_s", nomoto_gain_per_s)?;
            positive("heading.nomoto_time_constant_s", nomoto_time_constant_s)?;
            positive("heading.lambda_rad_s", lambda_rad_s)?;
            non_negative("heading.kd_per_s", kd_per_s)?;
            non_negative("heading.switching_gain", switching_gain)?;
            positive("heading.boundary_layer", boundary_layer)?;
        }
    }
    if let GuidanceSpec::Ilos {
        lookahead_m,
        integral_gain,
        acceptance_radius_m,
    } = spec.guidance
    {
        positive("guidance.lookahead_m", lookahead_m)?;
        non_negative("guidance.integral_gain", integral_gain)?;
        positive("guidance.acceptance_radius_m", acceptance_radius_m)?;
    }
    Ok(())
}

/// The pitch model of the sliding mode from the autopilot's vehicle: m₅₅,
/// the linear pitch damping, z_g W − z_b B, and the stern planes' pitch
/// moment per radian per (m/s)² (the central difference of
/// [`fin_force`] at ±1 rad and 1 m/s: exact, the lift being linear and the
/// drag even in the angle).
fn pitch_model(vehicle: &Vehicle, surfaces: &Surfaces, stern: usize) -> PitchModel {
    let h = vehicle.hydrostatic();
    let unit_flow = Vector6::new(1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let rho = surfaces.water_density_kg_m3();
    let fin = &surfaces.fins()[stern];
    let m_delta =
        0.5 * (fin_force(fin, 1.0, rho, &unit_flow)[4] - fin_force(fin, -1.0, rho, &unit_flow)[4]);
    PitchModel {
        inertia: vehicle.mass_matrix()[(4, 4)],
        damping: vehicle.damping().linear[4],
        restoring: h.cg_m.xyz[2] * h.weight_n - h.cb_m.xyz[2] * h.buoyancy_n,
        control_per_speed2: m_delta,
    }
}
