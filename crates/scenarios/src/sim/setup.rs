//! A run's set-up: the plant, the autopilot, the reference trajectory and
//! the simulation settings, built from a scenario file (or by hand).

use hmauv_alloc::{ActuatorModel, BoxedAllocator, Layout, Surfaces};
use hmauv_model::{CoriolisModel, Field, ParamError, Vehicle};

pub use crate::config::error::SetupError;
use crate::config::{
    ActuatorChoice, AllocatorChoice, CoriolisChoice, MonitorSpec, Scenario, ScenarioError,
    ScheduledFault, SimulationSpec, validate_run_settings,
};
use crate::sim::autopilot::{Autopilot, ControllerBox};
use crate::sim::build;
use crate::sim::navigation::NavigationSetup;
use crate::sim::plant::Plant;
use crate::sim::schedule::Schedule;
use crate::trajectory::{StationKeeping, TrajectorySpec};

/// Everything a run needs. The plant and autopilot agree on whether there
/// are thrusters, and the settings are in range ([`Setup::new`] checks
/// both), so the fields are private.
#[derive(Debug, Clone)]
pub struct Setup {
    plant: Plant,
    autopilot: Autopilot,
    trajectory: TrajectorySpec,
    simulation: SimulationSpec,
    duration_s: f64,
    transient_s: f64,
    navigation: Option<NavigationSetup>,
    faults: Vec<ScheduledFault>,
    monitor: MonitorSpec,
}

/// The plant has thrusters exactly when the autopilot has an allocator, and
/// the allocator was designed for the same geometry (positions and tilt
/// axes; limits and time constants may differ: that is what robustness
/// studies perturb), so that B u means the same wrench on both sides.
fn check_thrusters(plant: &Plant, autopilot: &Autopilot) -> Result<(), SetupError> {
    let has = |b: bool| if b { "has" } else { "has no" };
    let torpedo = matches!(autopilot.controller(), ControllerBox::Torpedo(_));
    let agree = match (
        plant.surfaces().is_some(),
        torpedo,
        autopilot.allocator().is_some(),
    ) {
        (true, true, false) | (false, false, _) => true,
        // A user's controller or an open loop may command the fins through
        // `ClosedLoop::step_with`; an allocator never can.
        (true, false, false) => !matches!(
            autopilot.controller(),
            ControllerBox::Pid(_)
                | ControllerBox::PidFeedforward(_)
                | ControllerBox::SlidingMode(_)
                | ControllerBox::Nmpc(_)
        ),
        _ => false,
    };
    if !agree {
        return Err(SetupError::SurfacesMismatch {
            plant: has(plant.surfaces().is_some()),
            autopilot: match (torpedo, autopilot.allocator().is_some()) {
                (true, _) => "is a torpedo autopilot",
                (false, true) => "has an allocator",
                (false, false) => "commands a wrench",
            },
        });
    }
    match (plant.layout(), autopilot.allocator()) {
        (None, None) => Ok(()),
        (Some(p), Some(a)) => {
            if p.same_geometry(a.layout()) {
                Ok(())
            } else {
                Err(SetupError::GeometryMismatch)
            }
        }
        (p, a) => Err(SetupError::ThrustersMismatch {
            plant: has(p.is_some()),
            autopilot: has(a.is_some()),
        }),
    }
}

impl Setup {
    /// A set-up from its parts: the plant, the autopilot, the reference η_d(t),
    /// the simulation settings, the simulated time and the start of the
    /// metrics window (s). Refuses settings out of range (as a scenario
    /// file's are checked), a CSV table that does not cover the run
    /// ([`TrajectorySpec::check_tables_cover`]) and a plant with thrusters with an autopilot
    /// without allocator (or the reverse).
    pub fn new(
        plant: Plant,
        autopilot: Autopilot,
        trajectory: TrajectorySpec,
        simulation: SimulationSpec,
        duration_s: f64,
        transient_s: f64,
    ) -> Result<Self, SetupError> {
        const SOURCE: &str = "<set-up>";
        validate_run_settings(SOURCE, &simulation, duration_s, transient_s)?;
        trajectory.validate(SOURCE)?;
        trajectory.check_tables_cover(SOURCE, duration_s)?;
        check_thrusters(&plant, &autopilot)?;
        Ok(Self {
            plant,
            autopilot,
            trajectory,
            simulation,
            duration_s,
            transient_s,
            navigation: None,
            faults: Vec::new(),
            monitor: MonitorSpec::default(),
        })
    }

    /// The faults of the run, in the order given.
    pub fn faults(&self) -> &[ScheduledFault] {
        &self.faults
    }

    /// The same set-up with the plant's thrusters suffering `faults`
    /// (replacing any before). Refuses a fault on a plant without
    /// thrusters, one its thrusters cannot suffer
    /// ([`hmauv_alloc::Fault::check`]), a time outside the run, and a
    /// reported fault the allocator cannot take out.
    pub fn with_faults(mut self, faults: Vec<ScheduledFault>) -> Result<Self, SetupError> {
        for (index, f) in faults.iter().enumerate() {
            let why = |why: String| SetupError::Fault { index, why };
            let Some(layout) = self.plant.layout() else {
                return Err(why("the plant has no thrusters to fail".into()));
            };
            f.fault.check(layout).map_err(|e| why(e.to_string()))?;
            if !(f.t_s >= 0.0 && f.t_s < self.duration_s) {
                return Err(why(format!(
                    "t_s = {} is outside the run [0, {}) s",
                    f.t_s, self.duration_s
                )));
            }
            if let Some(r) = f.reported_s {
                if !(r >= f.t_s && r.is_finite()) {
                    return Err(why(format!("reported at {r} s, before it struck")));
                }
                if let Some(a) = self.autopilot.allocator()
                    && let Err(e) = a.reconfigured(a.layout().clone())
                {
                    return Err(why(e.to_string()));
                }
            }
        }
        self.faults = faults;
        Ok(self)
    }

    /// The loss-of-control monitor's settings.
    pub fn monitor(&self) -> &MonitorSpec {
        &self.monitor
    }

    /// The same set-up with the monitor's settings `monitor`.
    pub fn with_monitor(mut self, monitor: MonitorSpec) -> Self {
        self.monitor = monitor;
        self
    }

    /// The navigation of an estimated-state run (`None`: the autopilot sees
    /// the truth).
    pub fn navigation(&self) -> Option<&NavigationSetup> {
        self.navigation.as_ref()
    }

    /// The same set-up with the autopilot seeing `navigation`'s estimate
    /// (`None`: the truth). The navigation is validated already
    /// ([`NavigationSetup::new`]), against the integration step given
    /// there; a different step here is refused.
    pub fn with_navigation(
        mut self,
        navigation: Option<NavigationSetup>,
    ) -> Result<Self, SetupError> {
        if let Some(n) = &navigation {
            n.check_step(self.simulation.dt_s)?;
        }
        self.navigation = navigation;
        Ok(self)
    }

    /// η_d(t).
    pub fn trajectory(&self) -> &TrajectorySpec {
        &self.trajectory
    }

    /// Simulation settings (integrator, steps, attitude state, bounds).
    pub fn simulation(&self) -> &SimulationSpec {
        &self.simulation
    }

    /// Simulated time, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// Start of the metrics window, s.
    pub fn transient_s(&self) -> f64 {
        self.transient_s
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The autopilot.
    pub fn autopilot(&self) -> &Autopilot {
        &self.autopilot
    }

    /// Whether the reference asks the plant's thrusters for more than they
    /// have ([`crate::sim::authority::reference_authority`] along this set-up's
    /// reference, every control instant of the run and between them inside
    /// short knot segments).
    pub fn reference_authority(&self) -> Option<crate::sim::authority::AuthorityWarning> {
        crate::sim::authority::reference_authority(
            &self.plant,
            &crate::sim::authority::ReferenceRun {
                trajectory: &self.trajectory,
                entry_s: self.simulation.entry_s,
                schedule: Schedule::new(&self.simulation, self.duration_s),
            },
        )
    }

    /// The controller, to change its gains (tuning).
    pub fn controller_mut(&mut self) -> &mut ControllerBox {
        self.autopilot.controller_mut()
    }

    /// The same set-up on another plant (a perturbed one); refuses a plant
    /// that differs in having thrusters.
    pub fn with_plant(mut self, plant: Plant) -> Result<Self, SetupError> {
        check_thrusters(&plant, &self.autopilot)?;
        self.plant = plant;
        Ok(self)
    }

    /// The same set-up with another allocator (one the scenario files cannot
    /// name; the controller and NaN policy kept, the observer dropped);
    /// refuses it for a plant without thrusters or of another geometry.
    pub fn with_allocator(mut self, allocator: BoxedAllocator) -> Result<Self, SetupError> {
        let autopilot = Autopilot::new(
            self.autopilot.controller().clone(),
            Some(allocator),
            self.autopilot.nan_policy(),
        );
        check_thrusters(&self.plant, &autopilot)?;
        self.autopilot = autopilot;
        Ok(self)
    }

    /// Loads the vehicle (and gains file) and builds every component the
    /// scenario names.
    pub fn from_scenario(sc: &Scenario) -> Result<Self, ScenarioError> {
        // The file's own checks first, so that errors name it and its field
        // (a scenario changed in code since it was loaded is checked too).
        sc.validate()?;
        let coriolis = match sc.spec.simulation.coriolis {
            CoriolisChoice::SkewSymmetric => CoriolisModel::SkewSymmetric,
            CoriolisChoice::AsPublishedEq10 => CoriolisModel::AsPublishedEq10,
        };
        let vehicle = Vehicle::load_from(&sc.files, &sc.vehicle_path())?.with_coriolis(coriolis);
        // The vehicle the autopilot believes: the plant's, or `model_vehicle`.
        let model = match &sc.spec.scenario.model_vehicle {
            None => vehicle.clone(),
            Some(_) => {
                Vehicle::load_from(&sc.files, &sc.model_vehicle_path())?.with_coriolis(coriolis)
            }
        };
        let alloc_choice = sc.spec.allocation.allocator;
        let layouts = if alloc_choice == AllocatorChoice::None {
            None
        } else {
            let of = |v: &Vehicle, path: std::path::PathBuf| {
                Layout::from_vehicle(v.params(), &path.display().to_string())
            };
            Some((
                of(&vehicle, sc.vehicle_path())?,
                of(&model, sc.model_vehicle_path())?,
            ))
        };
        let (layout, model_layout) = match layouts {
            Some((p, m)) => (Some(p), Some(m)),
            None => (None, None),
        };
        let trajectory = sc
            .spec
            .trajectory
            .clone()
            .unwrap_or(TrajectorySpec::StationKeeping(StationKeeping {
                pose: [0.0; 6],
            }));
        let surfaces_of = |v: &Vehicle, path: std::path::PathBuf| {
            let file = path.display().to_string();
            let s = Surfaces::from_vehicle(v.params(), &file)?;
            // One kind of actuator per vehicle: fins and thrusters together
            // would need an allocator that knows the fins' speed.
            Field::new(&file, "control_surfaces").require(
                s.is_none() || v.params().thrusters.is_none(),
                || {
                    "a vehicle with both [thrusters] and [control_surfaces] is not supported: give one of them"
                        .into()
                },
            )?;
            Ok::<_, ParamError>(s)
        };
        let surfaces = surfaces_of(&vehicle, sc.vehicle_path())?;
        let model_surfaces = surfaces_of(&model, sc.model_vehicle_path())?;
        if surfaces.is_some() || model_surfaces.is_some() {
            Field::new(&sc.file, "allocation.allocator").require(
                alloc_choice == AllocatorChoice::None,
                || {
                    "the vehicle steers with fins and propellers ([control_surfaces]): nothing \
                     is allocated, set it to \"none\""
                        .into()
                },
            )?;
            Field::new(&sc.file, "scenario.model_vehicle")
                .require(surfaces.is_some() == model_surfaces.is_some(), || {
                    "the plant and the model must both have [control_surfaces], or neither".into()
                })?;
        }
        let autopilot = build::autopilot(
            sc,
            model,
            &build::ModelActuators {
                layout: model_layout.as_ref(),
                surfaces: model_surfaces.as_ref(),
            },
            &trajectory,
        )?;
        let plant = Plant::new(
            vehicle,
            layout,
            match sc.spec.allocation.actuators {
                ActuatorChoice::Ideal => ActuatorModel::Ideal,
                ActuatorChoice::Dynamic => ActuatorModel::Dynamic,
            },
            sc.spec.current,
        )
        .with_surfaces(surfaces);
        let navigation = NavigationSetup::new(
            sc.spec.navigation,
            sc.spec.sensors(),
            &sc.file,
            sc.spec.simulation.dt_s,
        )?;
        // `validate` made sure that a scenario with faults has thrusters.
        let faults = match plant.layout() {
            Some(layout) => sc
                .spec
                .faults
                .iter()
                .enumerate()
                .map(|(i, f)| f.schedule(&sc.file, &format!("faults[{i}]"), "thruster", layout))
                .collect::<Result<Vec<_>, _>>()?,
            None => Vec::new(),
        };
        Self::new(
            plant,
            autopilot,
            trajectory,
            sc.spec.simulation.clone(),
            sc.spec.scenario.duration_s,
            sc.spec.scenario.transient_s,
        )
        .and_then(|s| s.with_navigation(navigation))
        .and_then(|s| s.with_faults(faults))
        .map(|s| s.with_monitor(sc.spec.monitor))
        .map_err(|source| ScenarioError::Setup {
            file: sc.file.clone(),
            source,
        })
    }
}
