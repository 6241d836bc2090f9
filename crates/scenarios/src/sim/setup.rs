//! A run's set-up: the plant, the autopilot, the reference trajectory and
//! the simulation settings, built from a scenario file (or by hand).

use hmauv_alloc::{ActuatorModel, BoxedAllocator, Layout, NanPolicy};
use hmauv_control::{
    DisturbanceBound, DisturbanceObserver, GainsFile, Nmpc, Pid, PidFeedforward, PidGains,
    PoleDesign, Reference, SlidingMode, SlidingModeGains, ThrusterModel,
};
use hmauv_model::Field;
use hmauv_model::{CoriolisModel, PerDof, Vehicle};

pub use crate::config::error::SetupError;
use crate::config::{
    ActuatorChoice, AllocatorChoice, ControllerSpec, CoriolisChoice, DEFAULT_UNCERTAINTY_ACCEL,
    GainsSpec, OpenLoopSpec, PidLawChoice, Scenario, ScenarioError, SimulationSpec,
    SwitchingBoundSpec, validate_run_settings,
};
use crate::sim::autopilot::{
    Autopilot, ControllerBox, Observer, anti_windup, make_allocator, pid_config,
};
use crate::sim::plant::Plant;
use crate::trajectory::{Entry, StationKeeping, Trajectory, TrajectorySpec};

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
}

/// The plant has thrusters exactly when the autopilot has an allocator, and
/// the allocator was designed for the same geometry (positions and tilt
/// axes; limits and time constants may differ: that is what robustness
/// studies perturb), so that B u means the same wrench on both sides.
fn check_thrusters(plant: &Plant, autopilot: &Autopilot) -> Result<(), SetupError> {
    let has = |b: bool| if b { "has" } else { "has no" };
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
    /// file's are checked) and a plant with thrusters with an autopilot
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
        check_thrusters(&plant, &autopilot)?;
        Ok(Self {
            plant,
            autopilot,
            trajectory,
            simulation,
            duration_s,
            transient_s,
        })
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
    /// reference, every control instant of the run).
    pub fn reference_authority(&self) -> Option<crate::sim::authority::AuthorityWarning> {
        crate::sim::authority::reference_authority(
            &self.plant,
            &crate::sim::authority::ReferenceRun {
                trajectory: &self.trajectory,
                entry_s: self.simulation.entry_s,
                control_period_s: self.simulation.control_period_s,
                duration_s: self.duration_s,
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
        let vehicle = Vehicle::load(&sc.vehicle_path())?.with_coriolis(coriolis);
        // The vehicle the autopilot believes: the plant's, or `model_vehicle`.
        let model = match &sc.spec.scenario.model_vehicle {
            None => vehicle.clone(),
            Some(_) => Vehicle::load(&sc.model_vehicle_path())?.with_coriolis(coriolis),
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
        let controller = build_controller(sc, &model, model_layout.as_ref(), &trajectory)?;
        let allocator = match &model_layout {
            None => None,
            Some(l) => make_allocator(alloc_choice, l, sc.spec.simulation.control_period_s)
                .map_err(|source| ScenarioError::Allocator {
                    file: sc.file.clone(),
                    source,
                })?,
        };
        let allocation = &sc.spec.allocation;
        let plant = Plant::new(
            vehicle,
            layout,
            match allocation.actuators {
                ActuatorChoice::Ideal => ActuatorModel::Ideal,
                ActuatorChoice::Dynamic => ActuatorModel::Dynamic,
            },
            sc.spec.current,
        );
        let mut autopilot = Autopilot::new(
            controller,
            allocator,
            match allocation.nan_policy {
                crate::config::NanPolicyChoice::Fail => NanPolicy::Fail,
                crate::config::NanPolicyChoice::HoldLast => NanPolicy::HoldLast,
            },
        );
        if let Some(o) = &sc.spec.observer {
            let observer =
                DisturbanceObserver::new(PerDof(o.bandwidth_rad_s)).map_err(|source| {
                    ScenarioError::Observer {
                        file: sc.file.clone(),
                        source,
                    }
                })?;
            autopilot =
                autopilot.with_observer(Observer::new(observer, model).with_input(o.wrench_input));
        }
        Self::new(
            plant,
            autopilot,
            trajectory,
            sc.spec.simulation.clone(),
            sc.spec.scenario.duration_s,
            sc.spec.scenario.transient_s,
        )
        .map_err(|source| ScenarioError::Setup {
            file: sc.file.clone(),
            source,
        })
    }
}

/// The PID gains a `[controller]` names: explicit, from a gains file, or by
/// pole placement on the nominal vehicle.
fn gains(sc: &Scenario, spec: &GainsSpec, vehicle: &Vehicle) -> Result<PidGains, ScenarioError> {
    match spec {
        GainsSpec::Explicit { kp, ki, kd } => {
            let g = PidGains {
                kp: *kp,
                ki: *ki,
                kd: *kd,
            };
            g.validate(&sc.file)?;
            Ok(g)
        }
        GainsSpec::File { path } => Ok(GainsFile::load(&sc.base_dir.join(path))?.pid),
        GainsSpec::PolePlacement {
            omega_n_rad_s,
            zeta,
            integral_ratio,
        } => PidGains::pole_placement(
            vehicle,
            &PoleDesign::uniform(*omega_n_rad_s, *zeta, *integral_ratio),
        )
        .map_err(|source| ScenarioError::Design {
            file: sc.file.clone(),
            source,
        }),
    }
}

/// The reference a run follows, sampled every control period over the
/// run (for designs that bound something along it).
fn reference_samples(sc: &Scenario, trajectory: &TrajectorySpec) -> Vec<Reference> {
    let sim = &sc.spec.simulation;
    let entry = Entry::new(trajectory, sim.entry_s);
    let n = (sc.spec.scenario.duration_s / sim.control_period_s).round() as u64;
    (0..=n)
        .map(|k| entry.reference(k as f64 * sim.control_period_s))
        .collect()
}

/// The sliding-mode gains of a `[controller]`: to the stated disturbance
/// bound along the run's reference (`switching_bound`), or the
/// acceleration-level rule (`uncertainty_accel`).
fn sliding_gains(
    sc: &Scenario,
    vehicle: &Vehicle,
    trajectory: &TrajectorySpec,
    lambda_rad_s: f64,
    uncertainty_accel: Option<f64>,
    boundary_layer: f64,
    switching_bound: Option<&SwitchingBoundSpec>,
) -> Result<SlidingModeGains, ScenarioError> {
    let accel = uncertainty_accel.unwrap_or(DEFAULT_UNCERTAINTY_ACCEL);
    let Some(b) = switching_bound else {
        return Ok(SlidingModeGains::design(
            vehicle,
            lambda_rad_s,
            accel,
            boundary_layer,
        ));
    };
    let bound = DisturbanceBound {
        cg_cb_offset_m: b.cg_cb_offset_m,
        coefficient_rel: b.coefficient_rel,
    }
    .wrench_bound(vehicle, &reference_samples(sc, trajectory));
    Ok(SlidingModeGains::design_to_bound(
        vehicle,
        lambda_rad_s,
        accel,
        &bound,
        b.margin,
        boundary_layer,
        sc.spec.simulation.control_period_s,
    ))
}

/// The controller a scenario's `[controller]` names, designed on `vehicle`
/// (the autopilot's model) with its thrusters `layout`, for `trajectory`.
fn build_controller(
    sc: &Scenario,
    vehicle: &Vehicle,
    layout: Option<&Layout>,
    trajectory: &TrajectorySpec,
) -> Result<ControllerBox, ScenarioError> {
    let refused = |source| ScenarioError::Controller {
        file: sc.file.clone(),
        source,
    };
    let windup = |choice, limit| {
        anti_windup(choice, limit, layout)
            .map_err(|(name, why)| Field::new(&sc.file, format!("controller.{name}")).invalid(why))
    };
    Ok(match &sc.spec.controller {
        ControllerSpec::None => ControllerBox::OpenLoop(
            sc.spec
                .open_loop
                .clone()
                .unwrap_or(OpenLoopSpec { schedule: vec![] }),
        ),
        ControllerSpec::Pid {
            gains: g,
            law,
            derivative,
            integral_limit,
            anti_windup: aw,
        } => ControllerBox::Pid(
            Pid::new(pid_config(
                gains(sc, g, vehicle)?,
                *law,
                *derivative,
                windup(*aw, *integral_limit)?,
            ))
            .map_err(refused)?,
        ),
        ControllerSpec::PidFeedforward {
            gains: g,
            derivative,
            integral_limit,
            anti_windup: aw,
        } => {
            let pid = Pid::new(pid_config(
                gains(sc, g, vehicle)?,
                PidLawChoice::Corrected,
                *derivative,
                windup(*aw, *integral_limit)?,
            ))
            .map_err(refused)?;
            ControllerBox::PidFeedforward(PidFeedforward::new(pid, vehicle.clone()))
        }
        ControllerSpec::SlidingMode {
            lambda_rad_s,
            uncertainty_accel,
            boundary_layer,
            switching_bound,
        } => {
            let g = sliding_gains(
                sc,
                vehicle,
                trajectory,
                *lambda_rad_s,
                *uncertainty_accel,
                *boundary_layer,
                switching_bound.as_ref(),
            )?;
            ControllerBox::SlidingMode(SlidingMode::new(g, vehicle.clone()).map_err(refused)?)
        }
        ControllerSpec::Nmpc { .. } => {
            let nmpc_err = |source| ScenarioError::Nmpc {
                file: sc.file.clone(),
                source,
            };
            // `validate` made sure there is an allocator, hence a layout.
            let layout = layout.ok_or_else(|| {
                nmpc_err(hmauv_control::NmpcError::Unsupported(
                    "the vehicle has no thrusters to command",
                ))
            })?;
            // Any layout; a thruster the prediction does not cover is
            // refused naming its field in the model vehicle's file.
            let model =
                ThrusterModel::from_layout(layout).map_err(|source| ScenarioError::Nmpc {
                    file: sc.model_vehicle_path().display().to_string(),
                    source,
                })?;
            let config = sc
                .spec
                .controller
                .nmpc_config()
                .expect("an nmpc controller has its settings");
            ControllerBox::Nmpc(Box::new(
                Nmpc::new(vehicle.clone(), model, config).map_err(nmpc_err)?,
            ))
        }
    })
}
