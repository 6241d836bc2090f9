//! The one place a scenario becomes an autopilot: the controller (its
//! gains by hand, from a file or by design; the anti-windup; the NMPC's
//! thruster model), the allocator and the disturbance observer, each
//! designed on the vehicle the autopilot believes (the plant's, or the
//! scenario's `model_vehicle`) and its thrusters. `[controller]`,
//! `[allocation]` and `[observer]` are read here and nowhere else.

use hmauv_alloc::{
    AllocError, AsPublished, BoxedAllocator, Constrained, Exact, Layout, NanPolicy, PaperCorrected,
    Surfaces,
};
use hmauv_control::{
    AntiWindup, DerivativeForm, DisturbanceBound, DisturbanceObserver, GainsFile, Nmpc, Pid,
    PidConfig, PidFeedforward, PidGains, PidLaw, PoleDesign, Reference, SlidingMode,
    SlidingModeGains, ThrusterModel, TorpedoAutopilot, TorpedoError, TorpedoSpec,
};
use hmauv_model::{Field, PerDof, Vehicle};

use crate::config::{
    AllocatorChoice, AntiWindupChoice, ControllerSpec, DEFAULT_UNCERTAINTY_ACCEL, DerivativeChoice,
    GainsSpec, NanPolicyChoice, OpenLoopSpec, PidLawChoice, Scenario, ScenarioError,
    SwitchingBoundSpec, WindupRule, windup_rule,
};
use crate::sim::authority::{authority_wrench_limit, axis_authority};
use crate::sim::autopilot::{Autopilot, ControllerBox, Observer};
use crate::sim::schedule::Schedule;
use crate::trajectory::{Entry, Trajectory, TrajectorySpec};

/// What the autopilot believes it flies: its vehicle model, and the
/// thrusters or the fins and propellers of that model's file.
pub(crate) struct ModelActuators<'a> {
    /// The thrusters (with an allocator).
    pub layout: Option<&'a Layout>,
    /// The fins and propellers.
    pub surfaces: Option<&'a Surfaces>,
}

/// The autopilot a scenario names, designed on `vehicle` (the autopilot's
/// model) with its actuators, for `trajectory`.
pub(crate) fn autopilot(
    sc: &Scenario,
    vehicle: Vehicle,
    actuators: &ModelActuators<'_>,
    trajectory: &TrajectorySpec,
) -> Result<Autopilot, ScenarioError> {
    let layout = actuators.layout;
    let controller = build_controller(sc, &vehicle, actuators, trajectory)?;
    let allocator = match layout {
        None => None,
        Some(l) => make_allocator(
            sc.spec.allocation.allocator,
            l,
            sc.spec.simulation.control_period_s,
        )
        .map_err(|source| ScenarioError::Allocator {
            file: sc.file.clone(),
            source,
        })?,
    };
    let nan_policy = match sc.spec.allocation.nan_policy {
        NanPolicyChoice::Fail => NanPolicy::Fail,
        NanPolicyChoice::HoldLast => NanPolicy::HoldLast,
    };
    let observer = match &sc.spec.observer {
        None => None,
        Some(o) => {
            let observer =
                DisturbanceObserver::new(PerDof(o.bandwidth_rad_s)).map_err(|source| {
                    ScenarioError::Observer {
                        file: sc.file.clone(),
                        source,
                    }
                })?;
            Some(Observer::new(observer, vehicle).with_input(o.wrench_input))
        }
    };
    let autopilot = Autopilot::new(controller, allocator, nan_policy);
    Ok(match observer {
        Some(o) => autopilot.with_observer(o),
        None => autopilot,
    })
}

/// Builds the allocator named by `choice` for `layout` (`None` for
/// [`AllocatorChoice::None`]): `exact` = [`Exact`], `constrained` =
/// [`Constrained`] for the control period, while `as_published` and
/// `paper_corrected` refuse every layout but the paper's arrangement
/// ([`AllocError::NotPaperLayout`]).
pub fn make_allocator(
    choice: AllocatorChoice,
    layout: &Layout,
    control_period_s: f64,
) -> Result<Option<BoxedAllocator>, AllocError> {
    Ok(match choice {
        AllocatorChoice::None => None,
        AllocatorChoice::AsPublished => Some(Box::new(AsPublished::new(layout)?)),
        AllocatorChoice::PaperCorrected => Some(Box::new(PaperCorrected::new(layout)?)),
        AllocatorChoice::Exact => Some(Box::new(Exact::new(layout.clone())?)),
        AllocatorChoice::Constrained => Some(Box::new(Constrained::new(
            layout.clone(),
            control_period_s,
        )?)),
    })
}

/// The PID configuration a scenario's `[controller]` names.
fn pid_config(
    gains: PidGains,
    law: PidLawChoice,
    derivative: DerivativeChoice,
    anti_windup: AntiWindup,
) -> PidConfig {
    PidConfig {
        gains,
        derivative: match derivative {
            DerivativeChoice::PaperEq15 => DerivativeForm::PaperEq15,
            DerivativeChoice::Tracking => DerivativeForm::Tracking,
        },
        law: match law {
            PidLawChoice::Corrected => PidLaw::Corrected,
            PidLawChoice::AsPublishedEq16 => PidLaw::AsPublishedEq16,
        },
        anti_windup,
    }
}

/// The anti-windup rule a `[controller]` names (`config::windup_rule`),
/// with the thrusters' `layout` for `"authority"` (`None` when the vehicle
/// has none: refused, naming the field and why).
pub(crate) fn anti_windup(
    choice: Option<AntiWindupChoice>,
    integral_limit: Option<[f64; 6]>,
    layout: Option<&Layout>,
) -> Result<AntiWindup, (&'static str, &'static str)> {
    Ok(match windup_rule(choice, integral_limit)? {
        WindupRule::None => AntiWindup::None,
        WindupRule::Clamp(l) => AntiWindup::Clamp { integral_limit: l },
        WindupRule::Authority => match layout {
            Some(l) => AntiWindup::Conditional {
                wrench_limit: authority_wrench_limit(&axis_authority(l)),
            },
            None => return Err(("anti_windup", "\"authority\" needs thrusters")),
        },
    })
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
        GainsSpec::File { path } => {
            Ok(GainsFile::load_from(&sc.files, &sc.base_dir.join(path))?.pid)
        }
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

/// The reference a run follows, sampled at every control instant of the
/// run, its end included (for designs that bound something along it).
fn reference_samples(sc: &Scenario, trajectory: &TrajectorySpec) -> Vec<Reference> {
    let sim = &sc.spec.simulation;
    let entry = Entry::new(trajectory, sim.entry_s);
    let schedule = Schedule::new(sim, sc.spec.scenario.duration_s);
    (0..=schedule.periods)
        .map(|k| entry.reference(schedule.time_s(k)))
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

/// The torpedo autopilot of `spec` for the model's fins and propellers, with
/// the trajectory's waypoints as its legs for ILOS; every refusal names the
/// scenario's key (or the vehicle file's `control_surfaces.controls`).
fn torpedo(
    sc: &Scenario,
    spec: &TorpedoSpec,
    vehicle: &Vehicle,
    surfaces: Option<&Surfaces>,
    trajectory: &TrajectorySpec,
) -> Result<ControllerBox, ScenarioError> {
    let Some(surfaces) = surfaces else {
        return Err(Field::new(&sc.file, "controller.kind")
            .invalid(format!(
                "\"torpedo\" steers fins and propellers, and {} has no [control_surfaces]",
                sc.model_vehicle_path().display()
            ))
            .into());
    };
    let legs = guidance_legs(sc, trajectory)?;
    let vehicle_file = sc.model_vehicle_path().display().to_string();
    TorpedoAutopilot::new(spec.clone(), surfaces, vehicle, legs)
        .map(|a| ControllerBox::Torpedo(Box::new(a)))
        .map_err(|e| {
            let (file, key) = match &e {
                TorpedoError::NoSuchFin { field, .. } => {
                    (sc.file.as_str(), format!("controller.{field}"))
                }
                TorpedoError::SameFin(_) => (sc.file.as_str(), "controller.stern_planes".into()),
                TorpedoError::NotControlled(_) => {
                    (vehicle_file.as_str(), "control_surfaces.controls".into())
                }
                TorpedoError::Setting { field, .. } => {
                    (sc.file.as_str(), format!("controller.{field}"))
                }
                TorpedoError::NoLegs => (sc.file.as_str(), "controller.guidance.kind".into()),
            };
            let why = match e {
                TorpedoError::Setting { why, .. } => why,
                other => other.to_string(),
            };
            Field::new(file, key).invalid(why).into()
        })
}

/// The straight legs of a waypoint trajectory, for a torpedo autopilot with
/// ILOS guidance (`None` for any other guidance); a leg of zero
/// horizontal length is refused naming its second waypoint.
pub(crate) fn guidance_legs(
    sc: &Scenario,
    trajectory: &TrajectorySpec,
) -> Result<Option<hmauv_control::Legs>, ScenarioError> {
    let ControllerSpec::Torpedo(spec) = &sc.spec.controller else {
        return Ok(None);
    };
    if spec.guidance == hmauv_control::GuidanceSpec::Reference {
        return Ok(None);
    }
    let TrajectorySpec::Waypoints(w) = trajectory else {
        return Err(Field::new(&sc.file, "controller.guidance.kind")
            .invalid("\"ilos\" follows the legs between waypoints: needs trajectory.kind = \"waypoints\"")
            .into());
    };
    let points: Vec<[f64; 3]> = w.waypoints.iter().map(|p| p.position_m).collect();
    hmauv_control::Legs::new(points).map(Some).map_err(|e| {
        let key = match e {
            hmauv_control::LegsError::ZeroLength { index } => {
                format!("trajectory.waypoints[{}].position_m", index + 1)
            }
            hmauv_control::LegsError::NonFinite { index, .. } => {
                format!("trajectory.waypoints[{index}].position_m")
            }
            hmauv_control::LegsError::TooFew(_) => "trajectory.waypoints".into(),
        };
        Field::new(&sc.file, key)
            .invalid(format!("{e}: ILOS needs every leg to have a direction"))
            .into()
    })
}

/// The controller a scenario's `[controller]` names, designed on `vehicle`
/// (the autopilot's model) with its thrusters `layout`, for `trajectory`.
fn build_controller(
    sc: &Scenario,
    vehicle: &Vehicle,
    actuators: &ModelActuators<'_>,
    trajectory: &TrajectorySpec,
) -> Result<ControllerBox, ScenarioError> {
    let layout = actuators.layout;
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
        ControllerSpec::Torpedo(spec) => {
            torpedo(sc, spec, vehicle, actuators.surfaces, trajectory)?
        }
    })
}
