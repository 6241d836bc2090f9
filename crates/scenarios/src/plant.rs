//! The plant of the closed loop: the vehicle as it really is (rigid body,
//! hydrodynamics, hydrostatics), its thrusters as they really are, and the
//! water around it. The autopilot ([`crate::autopilot`]) is designed on the
//! nominal model; robustness studies perturb the plant only, through one
//! API: [`Plant::perturbed`].

use hmauv_alloc::{ActuatorModel, LayoutError, ThrusterLayout};
use hmauv_model::{ParamError, Vehicle};

use crate::current::CurrentSpec;

/// The vehicle, its thrusters and the current (module docs).
///
/// Each part keeps its own invariant ([`Vehicle`] and [`ThrusterLayout`]
/// exist only validated), so the plant is a plain composition; it is built
/// with [`Plant::new`] and changed only through [`Plant::perturbed`] and the
/// `with_*` methods, which re-validate what they touch.
#[derive(Debug, Clone)]
pub struct Plant {
    vehicle: Vehicle,
    thrusters: Option<ThrusterLayout>,
    actuators: ActuatorModel,
    current: CurrentSpec,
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
    /// Thruster time-constant multipliers (right, left, tail).
    pub time_constant_scale: [f64; 3],
    /// Tilt-rate-limit multipliers.
    pub tilt_rate_scale: [f64; 3],
    /// Thrust-limit multipliers (forward and reverse together).
    pub thrust_limit_scale: [f64; 3],
    /// A constant current replacing the plant's, NED, m/s.
    pub current_ned_m_s: Option<[f64; 3]>,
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
        time_constant_scale: [1.0; 3],
        tilt_rate_scale: [1.0; 3],
        thrust_limit_scale: [1.0; 3],
        current_ned_m_s: None,
    };

    /// Every thrust limit scaled by `scale`, nothing else.
    pub fn thrust_limits(scale: f64) -> Self {
        Self {
            thrust_limit_scale: [scale; 3],
            ..Self::NONE
        }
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
}

impl Plant {
    /// A vehicle with thrusters (`None`: the wrench is applied as
    /// commanded), their actuator model and the current.
    pub fn new(
        vehicle: Vehicle,
        thrusters: Option<ThrusterLayout>,
        actuators: ActuatorModel,
        current: CurrentSpec,
    ) -> Self {
        Self {
            vehicle,
            thrusters,
            actuators,
            current,
        }
    }

    /// The vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// The thrusters, if any.
    pub fn thrusters(&self) -> Option<&ThrusterLayout> {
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

    /// The plant with `p` applied: the vehicle's added mass, damping, CG and
    /// CB, the thrusters' time constants, rate and thrust limits, and the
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
        let cg0 = params.rigid_body.cg_m;
        let cb0 = params.cb_m();
        params.rigid_body.cg_m = std::array::from_fn(|i| cg0[i] + p.cg_offset_m[i]);
        params.hydrostatics.cb_m = Some(std::array::from_fn(|i| cb0[i] + p.cb_offset_m[i]));
        let vehicle = Vehicle::new(params, "<perturbed plant>")?
            .with_coriolis(self.vehicle.coriolis_model())
            .with_evaluation(self.vehicle.evaluation());
        let thrusters = match &self.thrusters {
            None => None,
            Some(layout) => {
                let mut specs = *layout.thrusters();
                for (k, s) in specs.iter_mut().enumerate() {
                    s.thrust_time_constant_s *= p.time_constant_scale[k];
                    s.tilt_rate_max_rad_s *= p.tilt_rate_scale[k];
                    s.thrust_max_n *= p.thrust_limit_scale[k];
                    s.thrust_min_n *= p.thrust_limit_scale[k];
                }
                Some(ThrusterLayout::new(specs, "<perturbed plant>")?)
            }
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
        })
    }
}
