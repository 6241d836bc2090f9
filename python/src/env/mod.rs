//! The cores of the Gymnasium environments (`hmauv.gym`): a scenario's
//! closed loop with the agent in place of the controller.
//!
//! One environment step is one control period T_c of the scenario
//! (`ClosedLoop::step_with`: the reference, the metrics, the thruster
//! stage with the agent's demand, T_c/h integration steps with the state
//! checks), the very sequence `hmauv run` drives.
//!
//! Any thruster layout: for a vehicle of m thrusters, t of them tilting
//! (the HM-AUV: m = t = 3; the BlueROV2 Heavy: m = 8, t = 0):
//!
//! * Observation (18 + 2m floats; 24 for the HM-AUV): e = η_d − η (angles
//!   wrapped to (−π, π]), η, ν, then the thrusters' state (thrust N × m,
//!   tilt rad × m, 0 for a fixed thruster), all at the start of the next
//!   period.
//! * Action (m + t floats in [−1, 1], clipped; 6 for the HM-AUV): thruster
//!   commands [f₁ … f_m, then α of each tilting thruster in order], thrust
//!   f = a·thrust_max_n (a ≥ 0) or −a·thrust_min_n (a < 0), tilt α = a·π
//!   for a continuous servo, else mapped linearly onto its
//!   `tilt_range_rad`; or, with `action = "wrench"` (6 floats), τ = a ⊙
//!   `wrench_scale` through the scenario's allocator (or `allocator`:
//!   `exact`, `constrained`, and on the paper's layout `as_published`,
//!   `paper_corrected`); or, for a vehicle with fins and propellers
//!   (`[control_surfaces]`, e.g. the REMUS 100), `action = "surfaces"`
//!   (n_f + n_p floats): each fin's angle a·angle_max_rad, then each
//!   propeller's revolutions a·rpm_max (its observation: the fins' lift and
//!   the propellers' thrust, N, then the fins' angles, rad, and 0 per
//!   propeller, in place of the thrusts and tilts).
//! * `observe = "estimate"`: the observation's e, η and ν are those of the
//!   navigation filter's estimate (`navigation.mode = "estimated"`: the
//!   scenario's `[sensors]`, or every sensor at its datasheet defaults),
//!   e = η_d − η̂, what a vehicle's own autopilot would see; the default
//!   `"truth"` observes the true state.
//! * Reward: r = −Σᵢ wᵢ eᵢ² − λ·(Σⱼ aⱼ²)/n_a with e the true error after
//!   the step (with `observe = "estimate"` too: the simulator judges the
//!   vehicle, the agent sees the estimate), n_a the action's length
//!   (w = `weights`, λ = `effort_weight`); − `divergence_penalty` on the
//!   step that diverges.
//! * Terminated: the run stopped (divergence bounds of the scenario, a
//!   singularity, the thruster stage refused). Truncated: the scenario's
//!   duration is reached.
//! * Reset(seed): stream 0 of `seed` (`hmauv_random::Stream`,
//!   ChaCha8) draws first a plant seed (with
//!   `uncertainty`: the plant perturbed by `hmauv_scenarios::draw`,
//!   as a sweep's run), then the initial state η(0) = η_d(0) + U(±init_pose),
//!   ν(0) = ν₀ + U(±init_nu) (ν₀ per the scenario's `initial`); with
//!   `observe = "estimate"`, stream 1 of `seed` draws the seed of the
//!   episode's sensors.

use hmauv_alloc::{Command, Demand, Mount, SurfaceCommand};
use hmauv_model::{BodyVelocity, BodyWrench, NedPose};
use hmauv_model::{MAX_COMPONENTS, MAX_THRUSTERS, PerThruster};
use hmauv_random::Stream;
use hmauv_scenarios::AttitudeMode;
use hmauv_scenarios::MetricsAccumulator;
use hmauv_scenarios::StateRep;
use hmauv_scenarios::Trajectory;
use hmauv_scenarios::make_allocator;
use hmauv_scenarios::{ClosedLoop, EulerLoop, QuatLoop, Schedule, Setup};
use hmauv_scenarios::{Uncertainty, draw};
use nalgebra::Vector6;
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use rayon::prelude::*;
use self_cell::self_cell;
use std::sync::Arc;

use crate::errors;
use crate::run::{Scenario, Sweep};

mod batch;
pub(crate) use batch::{BatchSim, MAX_ENVS};

/// Observation length on the HM-AUV's three tilting thrusters (18 + 2·3).
pub(crate) const OBS_DIM: usize = 24;
/// Bound of every observation component (`hmauv.gym.OBS_BOUND`, the
/// observation space's ±): far beyond what a state within a scenario's
/// divergence checks reaches. The start offsets are held to it.
pub(crate) const OBS_BOUND: f64 = 1.0e6;
/// Action length on the HM-AUV's three tilting thrusters (3 + 3).
pub(crate) const ACT_DIM: usize = 6;
/// Room for the longest observation (18 + 2·[`MAX_THRUSTERS`]): the
/// buffers are arrays of this length, the first `obs_dim` entries used.
const OBS_CAP: usize = 18 + 2 * MAX_THRUSTERS;
/// Room for the longest action (every thruster tilting: 2·[`MAX_THRUSTERS`]).
const ACT_CAP: usize = MAX_COMPONENTS;
/// An observation buffer.
type Obs = [f64; OBS_CAP];
/// An action buffer.
type Act = [f64; ACT_CAP];

type EulerDep<'a> = EulerLoop<'a>;
type QuatDep<'a> = QuatLoop<'a>;

self_cell!(
    /// A set-up and the closed loop over it (Euler-angle state). The set-up
    /// is shared by every vehicle of a batch on the nominal plant: one copy
    /// of the vehicle and trajectory in the cache for all of them.
    struct EulerCell {
        owner: Arc<Setup>,
        #[covariant]
        dependent: EulerDep,
    }
);

self_cell!(
    /// A set-up and the closed loop over it (quaternion state).
    struct QuatCell {
        owner: Arc<Setup>,
        #[covariant]
        dependent: QuatDep,
    }
);

/// One episode's closed loop.
enum Cell {
    Euler(EulerCell),
    Quat(QuatCell),
}

/// What one step gives.
#[derive(Clone, Copy)]
struct Outcome {
    reward: f64,
    terminated: bool,
    truncated: bool,
}

/// The environment's settings (module docs).
#[derive(Clone)]
struct Config {
    wrench: bool,
    wrench_scale: [f64; 6],
    weights: [f64; 6],
    effort_weight: f64,
    divergence_penalty: f64,
    init_pose: [f64; 6],
    init_nu: [f64; 6],
    /// Per thruster, how an action entry maps to its commands.
    thrusters: Vec<ThrusterAction>,
    /// For `action = "surfaces"`: each fin's angle limit (rad) and each
    /// propeller's rpm limit, the scale of its action entry.
    surfaces: Option<SurfaceAction>,
    /// Observation length, 18 + 2m.
    obs_dim: usize,
    /// Action length: 6 for a wrench, m + t for thruster commands.
    act_dim: usize,
    /// The observation is the navigation filter's estimate.
    estimate: bool,
}

/// How the action drives the fins and propellers: entry k scales the
/// k-th limit.
#[derive(Clone)]
struct SurfaceAction {
    angle_max_rad: Vec<f64>,
    rpm_max: Vec<f64>,
}

/// How the action drives one thruster.
#[derive(Clone, Copy)]
struct ThrusterAction {
    /// (thrust_max_n, −thrust_min_n).
    reach: (f64, f64),
    /// For a tilting thruster: the index of its tilt in the action and
    /// (tilt centre, half width) of the map a ↦ α; `None` when fixed.
    tilt: Option<(usize, f64, f64)>,
}

impl Config {
    /// The demand an action stands for (clipped to [−1, 1]).
    fn demand(&self, action: &[f64]) -> Demand {
        let a = |i: usize| action[i].clamp(-1.0, 1.0);
        if let Some(s) = &self.surfaces {
            let f = s.angle_max_rad.len();
            return Demand::Surfaces(SurfaceCommand {
                angle_rad: PerThruster::from_fn(f, |i| a(i) * s.angle_max_rad[i])
                    .expect("the layout's size fits"),
                rpm: PerThruster::from_fn(s.rpm_max.len(), |i| a(f + i) * s.rpm_max[i])
                    .expect("the layout's size fits"),
            });
        }
        if self.wrench {
            return Demand::Wrench(BodyWrench(Vector6::from_fn(|i, _| {
                a(i) * self.wrench_scale[i]
            })));
        }
        let m = self.thrusters.len();
        let t = &self.thrusters;
        Demand::Commands(Command {
            thrust_n: PerThruster::from_fn(m, |i| {
                let (fwd, rev) = t[i].reach;
                let x = a(i);
                if x >= 0.0 { x * fwd } else { x * rev }
            })
            .expect("the layout's size fits"),
            tilt_rad: PerThruster::from_fn(m, |i| match t[i].tilt {
                Some((k, c, w)) => c + a(k) * w,
                None => 0.0,
            })
            .expect("the layout's size fits"),
        })
    }

    /// The effort term Σ aⱼ²/n_a of the clipped action (`action` holds
    /// exactly the action's n_a entries).
    fn effort(action: &[f64]) -> f64 {
        action
            .iter()
            .map(|a| {
                let a = a.clamp(-1.0, 1.0);
                a * a
            })
            .sum::<f64>()
            / action.len() as f64
    }
}

/// Writes the observation of the loop now into `out` (non-finite values,
/// possible only after a divergence, become 0).
fn observe<const N: usize, R: StateRep<N>>(
    cl: &ClosedLoop<'_, N, R>,
    setup: &Setup,
    cfg: &Config,
    out: &mut [f64],
) {
    let reference = setup.trajectory().reference(cl.time_s());
    let m = if cfg.estimate {
        cl.autopilot_view()
    } else {
        cl.measurement()
    };
    let e = MetricsAccumulator::pose_error(&reference.eta_d, m.eta());
    let act = cl.actuator_state();
    let vals =
        e.0.iter()
            .chain(m.eta().0.iter())
            .chain(m.nu().0.iter())
            .chain(act.thrust_n.iter())
            .chain(act.tilt_rad.iter());
    for (o, v) in out.iter_mut().zip(vals) {
        *o = if v.is_finite() { *v } else { 0.0 };
    }
}

/// One control period with the agent's action; the observation after it
/// goes to `obs`, the error (if the run stopped) to `error`.
fn step_loop<const N: usize, R: StateRep<N>>(
    cl: &mut ClosedLoop<'_, N, R>,
    setup: &Setup,
    cfg: &Config,
    action: &[f64],
    obs: &mut [f64],
    error: &mut Option<String>,
) -> Outcome {
    let result = cl.step_with(&cfg.demand(action));
    observe(cl, setup, cfg, obs);
    match result {
        Ok(_) => {
            let reference = setup.trajectory().reference(cl.time_s());
            let e = MetricsAccumulator::pose_error(&reference.eta_d, cl.measurement().eta());
            let tracking: f64 = (0..6)
                .map(|i| {
                    let x = if e.0[i].is_finite() { e.0[i] } else { 0.0 };
                    cfg.weights[i] * x * x
                })
                .sum();
            Outcome {
                reward: -tracking - cfg.effort_weight * Config::effort(&action[..cfg.act_dim]),
                terminated: false,
                truncated: cl.is_done(),
            }
        }
        Err(e) => {
            *error = Some(e.to_string());
            Outcome {
                reward: -cfg.divergence_penalty,
                terminated: true,
                truncated: false,
            }
        }
    }
}

/// Sets the randomised initial state (module docs) and writes the first
/// observation.
fn start<const N: usize, R: StateRep<N>>(
    cl: &mut ClosedLoop<'_, N, R>,
    setup: &Setup,
    cfg: &Config,
    rng: &mut Stream,
    obs: &mut [f64],
) -> Result<(), hmauv_scenarios::RunError> {
    let m = cl.measurement();
    let eta = NedPose(Vector6::from_fn(|i, _| {
        m.eta().0[i] + rng.symmetric(cfg.init_pose[i])
    }));
    let nu = BodyVelocity(Vector6::from_fn(|i, _| {
        m.nu().0[i] + rng.symmetric(cfg.init_nu[i])
    }));
    cl.set_state(&eta, &nu)?;
    observe(cl, setup, cfg, obs);
    Ok(())
}

impl Cell {
    /// A new episode from `seed`: the (perturbed) set-up, the loop, the
    /// initial state; the first observation goes to `obs`.
    fn new(
        nominal: &Arc<Setup>,
        uncertainty: Option<&Uncertainty>,
        cfg: &Config,
        seed: u64,
        obs: &mut [f64],
    ) -> Result<Self, PyErr> {
        let mut rng = Stream::new(seed, 0);
        let plant_seed = rng.next_u64();
        let mut setup = match uncertainty {
            None => Arc::clone(nominal),
            Some(u) => {
                let thrusters = nominal.plant().layout().map_or(0, |l| l.len());
                let d = draw(u, plant_seed, 0, thrusters);
                let plant = nominal.plant().perturbed(&d.plant).map_err(errors::setup)?;
                Arc::new(
                    Setup::clone(nominal)
                        .with_plant(plant)
                        .map_err(errors::setup)?,
                )
            }
        };
        // The episode's own sensors, from stream 1 of the seed: the plant
        // and the start (stream 0) are a truth episode's.
        if let (true, Some(nav)) = (cfg.estimate, nominal.navigation()) {
            let sensors = nav.for_sweep_run(Stream::new(seed, 1).next_u64(), 0, 1.0, 1.0);
            setup = Arc::new(
                Setup::clone(&setup)
                    .with_navigation(Some(sensors))
                    .map_err(errors::setup)?,
            );
        }
        Ok(match setup.simulation().attitude {
            AttitudeMode::Euler => {
                let mut c =
                    EulerCell::try_new(setup, |s| EulerLoop::new(s)).map_err(errors::run)?;
                c.with_dependent_mut(|s, cl| start(cl, s, cfg, &mut rng, obs))
                    .map_err(errors::run)?;
                Cell::Euler(c)
            }
            AttitudeMode::Quaternion => {
                let mut c = QuatCell::try_new(setup, |s| QuatLoop::new(s)).map_err(errors::run)?;
                c.with_dependent_mut(|s, cl| start(cl, s, cfg, &mut rng, obs))
                    .map_err(errors::run)?;
                Cell::Quat(c)
            }
        })
    }

    fn step(
        &mut self,
        cfg: &Config,
        action: &[f64],
        obs: &mut [f64],
        error: &mut Option<String>,
    ) -> Outcome {
        match self {
            Cell::Euler(c) => {
                c.with_dependent_mut(|s, cl| step_loop(cl, s, cfg, action, obs, error))
            }
            Cell::Quat(c) => {
                c.with_dependent_mut(|s, cl| step_loop(cl, s, cfg, action, obs, error))
            }
        }
    }

    fn time_s(&self) -> f64 {
        match self {
            Cell::Euler(c) => c.borrow_dependent().time_s(),
            Cell::Quat(c) => c.borrow_dependent().time_s(),
        }
    }

    /// The episode's state now as the animation draws it, and its set-up
    /// (the episode's own plant: its thrusters' limits scale the arrows).
    fn frame(&self) -> (FrameSample, &Setup) {
        match self {
            Cell::Euler(c) => (
                frame_of(c.borrow_dependent(), c.borrow_owner()),
                c.borrow_owner(),
            ),
            Cell::Quat(c) => (
                frame_of(c.borrow_dependent(), c.borrow_owner()),
                c.borrow_owner(),
            ),
        }
    }
}

/// One state for `hmauv_plot`'s animation frame: time, true η, η_d and the
/// thrusters' state.
struct FrameSample {
    t_s: f64,
    eta: NedPose,
    eta_d: NedPose,
    actuators: hmauv_alloc::ActuatorState,
}

impl hmauv_plot::Sample for FrameSample {
    fn t_s(&self) -> f64 {
        self.t_s
    }
    fn eta(&self) -> &NedPose {
        &self.eta
    }
    fn eta_d(&self) -> &NedPose {
        &self.eta_d
    }
    fn actuators(&self) -> &hmauv_alloc::ActuatorState {
        &self.actuators
    }
}

fn frame_of<const N: usize, R: StateRep<N>>(
    cl: &ClosedLoop<'_, N, R>,
    setup: &Setup,
) -> FrameSample {
    let t_s = cl.time_s();
    FrameSample {
        t_s,
        eta: *cl.measurement().eta(),
        eta_d: setup.trajectory().reference(t_s).eta_d,
        actuators: cl.actuator_state(),
    }
}

/// The sides a rendered frame may have, px: below, the caption and axes
/// do not fit; above, a frame is a typo (4096² · 3 bytes = 50 MB).
const RENDER_PX: [u32; 2] = [100, 4096];

/// The episode's state drawn as a frame of `hmauv plot`'s `roll.gif`
/// (`hmauv_plot::render_frame_rgb`: body axes x_b, y_b, z_b of the true
/// attitude, the desired attitude's faint, each thruster's force vector,
/// in a fixed NED view), (height, width, 3) uint8 RGB.
fn render_cell<'py>(
    py: Python<'py>,
    cell: Option<&Cell>,
    title: &str,
    width: u32,
    height: u32,
) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
    use numpy::PyArrayMethods;
    for (name, v) in [("width", width), ("height", height)] {
        if !(RENDER_PX[0]..=RENDER_PX[1]).contains(&v) {
            return Err(errors::value(format!(
                "{name} must be {} to {} px, got {v}",
                RENDER_PX[0], RENDER_PX[1]
            )));
        }
    }
    let Some(cell) = cell else {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(
            "call reset() first",
        ));
    };
    let (sample, setup) = cell.frame();
    // A finned vehicle draws its fins' lift and its propeller's thrust as
    // the arrows (`Surfaces::drawing_layout`).
    let layout = match (setup.plant().layout(), setup.plant().surfaces()) {
        (Some(l), _) => std::borrow::Cow::Borrowed(l),
        (None, Some(s)) => std::borrow::Cow::Owned(s.drawing_layout()),
        (None, None) => return Err(errors::value("the vehicle has no thrusters to draw")),
    };
    let rgb = py
        .detach(|| hmauv_plot::render_frame_rgb(&sample, &layout, title, (width, height)))
        .map_err(errors::value_of)?;
    PyArray1::from_vec(py, rgb).reshape([height as usize, width as usize, 3])
}

/// The ChaCha8 stream of a seed that `sample_actions` draws from (the
/// episodes use streams 0 and 1, a batch's vehicles e·2³² + i for
/// episodes e < 2³¹).
const ACTION_STREAM: u64 = 1 << 63;

/// The most numbers one `sample_actions` call returns (2²⁸ float32: 1 GB).
const MAX_SAMPLES: usize = 1 << 28;

/// `rows` actions of `act_dim` entries, uniform in [−1, 1) (float32, so
/// that each is in the action space), from stream [`ACTION_STREAM`] of
/// `seed`.
fn sample_actions(seed: u64, rows: usize, act_dim: usize) -> PyResult<Vec<f32>> {
    let total = rows.checked_mul(act_dim).filter(|t| *t <= MAX_SAMPLES);
    let Some(total) = total else {
        return Err(errors::value(format!(
            "n = {rows} actions of {act_dim} entries is more than {MAX_SAMPLES} numbers (1 GB): draw them in chunks"
        )));
    };
    let mut rng = Stream::new(seed, ACTION_STREAM);
    Ok((0..total).map(|_| rng.symmetric(1.0) as f32).collect())
}

/// How an action maps onto each thruster of a layout: thrust entries
/// first, in thruster order, then one tilt entry per tilting thruster.
fn thruster_actions(defs: &[hmauv_alloc::Thruster]) -> Vec<ThrusterAction> {
    let mut next_tilt = defs.len();
    defs.iter()
        .map(|d| {
            let tilt = match *d.mount() {
                Mount::Fixed { .. } => None,
                Mount::Tilting { tilt_range_rad, .. } => {
                    let k = next_tilt;
                    next_tilt += 1;
                    Some(match tilt_range_rad {
                        None => (k, 0.0, std::f64::consts::PI),
                        Some([lo, hi]) => (k, 0.5 * (lo + hi), 0.5 * (hi - lo)),
                    })
                }
            };
            ThrusterAction {
                reach: (d.thrust_max_n(), -d.thrust_min_n()),
                tilt,
            }
        })
        .collect()
}

/// The nominal set-up, the uncertainty and the settings shared by both
/// environments.
struct Core {
    nominal: Arc<Setup>,
    uncertainty: Option<Uncertainty>,
    cfg: Config,
    /// The caption of `render`'s frames (the animation's).
    title: String,
}

/// The keyword arguments both environments take (their Python docs).
struct Options<'a> {
    action: &'a str,
    wrench_scale: [f64; 6],
    weights: [f64; 6],
    effort_weight: f64,
    divergence_penalty: f64,
    init_pose: [f64; 6],
    init_nu: [f64; 6],
    uncertainty: Option<&'a Sweep>,
    allocator: Option<&'a str>,
    observe: &'a str,
}

/// Refuses start offsets that could put an episode's first observation
/// outside the observation space: η(0)ᵢ ± init_poseᵢ and ν(0)ᵢ ± init_nuᵢ
/// (the loop's own start, before the offsets) must stay within
/// ±[`OBS_BOUND`], so that `reset` never returns a value the space does
/// not hold. (The start depends on the trajectory only, not on a perturbed
/// plant: the nominal set-up's holds for every episode.)
fn check_start_bounds(setup: &Setup, init_pose: &[f64; 6], init_nu: &[f64; 6]) -> PyResult<()> {
    let m = match setup.simulation().attitude {
        AttitudeMode::Euler => EulerLoop::new(setup).map(|cl| cl.measurement()),
        AttitudeMode::Quaternion => QuatLoop::new(setup).map(|cl| cl.measurement()),
    }
    .map_err(errors::run)?;
    const POSE: [&str; 6] = ["x", "y", "z", "φ", "θ", "ψ"];
    const NU: [&str; 6] = ["u", "v", "w", "p", "q", "r"];
    for (name, symbols, start, offset) in [
        ("init_pose", POSE, &m.eta().0, init_pose),
        ("init_nu", NU, &m.nu().0, init_nu),
    ] {
        for i in 0..6 {
            let bound = OBS_BOUND - start[i].abs();
            if offset[i] > bound {
                return Err(errors::value(format!(
                    "{name}[{i}] = {:?} is above its bound {:?}: the start {}(0) = {:?} ± {name}[{i}] must stay within the observation space's ±{OBS_BOUND:e}",
                    offset[i],
                    bound.max(0.0),
                    symbols[i],
                    start[i]
                )));
            }
        }
    }
    Ok(())
}

impl Core {
    fn new(scenario: &Scenario, options: Options<'_>) -> PyResult<Self> {
        let Options {
            action,
            wrench_scale,
            weights,
            effort_weight,
            divergence_penalty,
            init_pose,
            init_nu,
            uncertainty,
            allocator,
            observe,
        } = options;
        let estimate = match observe {
            "truth" => false,
            "estimate" => true,
            other => {
                return Err(errors::value(format!(
                    "observe must be \"truth\" or \"estimate\", got {other:?}"
                )));
            }
        };
        let mut sc = scenario.inner.clone();
        if estimate {
            sc.spec.navigation.mode = hmauv_scenarios::NavigationMode::Estimated;
        }
        let mut nominal = Setup::from_scenario(&sc).map_err(errors::input)?;
        if allocator.is_some() && nominal.plant().surfaces().is_some() {
            return Err(errors::value(format!(
                "{}: allocator= has nothing to allocate: the vehicle steers with fins and propellers",
                scenario.inner.file
            )));
        }
        if let (Some(kind), Some(layout)) = (allocator, nominal.plant().layout()) {
            let a = make_allocator(
                crate::alloc::choice(kind)?,
                layout,
                nominal.simulation().control_period_s,
            )
            .map_err(errors::allocation)?
            .ok_or_else(|| errors::value("no allocator"))?;
            nominal = nominal.with_allocator(a).map_err(errors::setup)?;
        }
        let nominal = Arc::new(nominal);
        let (wrench, surfaces) = match action {
            "thrusters" => (false, false),
            "wrench" => (true, false),
            "surfaces" => (false, true),
            other => {
                return Err(errors::value(format!(
                    "action must be \"thrusters\", \"wrench\" or \"surfaces\", got {other:?}"
                )));
            }
        };
        let (thrusters, surface_action, m, act_dim) = match (nominal.plant().surfaces(), surfaces) {
            (Some(s), true) => (
                Vec::new(),
                Some(SurfaceAction {
                    angle_max_rad: s.fins().iter().map(|f| f.angle_max_rad).collect(),
                    rpm_max: s.propellers().iter().map(|p| p.rpm_max).collect(),
                }),
                s.len(),
                s.len(),
            ),
            (Some(_), false) => {
                return Err(errors::value(format!(
                    "{}: the vehicle steers with fins and propellers ([control_surfaces]): use action=\"surfaces\"",
                    scenario.inner.file
                )));
            }
            (None, true) => {
                return Err(errors::value(format!(
                    "{}: action=\"surfaces\" needs a vehicle with fins and propellers ([control_surfaces])",
                    scenario.inner.file
                )));
            }
            (None, false) => {
                let Some(layout) = nominal.plant().layout() else {
                    return Err(errors::value(format!(
                        "{}: the environment needs a vehicle with thrusters and an allocator (allocation.allocator != \"none\"), or fins and propellers",
                        scenario.inner.file
                    )));
                };
                let thrusters = thruster_actions(layout.thrusters());
                let m = thrusters.len();
                let act_dim = if wrench {
                    6
                } else {
                    m + thrusters.iter().filter(|t| t.tilt.is_some()).count()
                };
                (thrusters, None, m, act_dim)
            }
        };
        for (name, v) in [
            ("wrench_scale", &wrench_scale),
            ("weights", &weights),
            ("init_pose", &init_pose),
            ("init_nu", &init_nu),
        ] {
            if let Some((i, x)) = v
                .iter()
                .enumerate()
                .find(|(_, x)| !x.is_finite() || **x < 0.0)
            {
                return Err(errors::value(format!(
                    "{name}[{i}] must be finite and ≥ 0, got {x:?}"
                )));
            }
        }
        for (name, v) in [
            ("effort_weight", effort_weight),
            ("divergence_penalty", divergence_penalty),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(errors::value(format!(
                    "{name} must be finite and ≥ 0, got {v:?}"
                )));
            }
        }
        check_start_bounds(&nominal, &init_pose, &init_nu)?;
        Ok(Self {
            // `hmauv plot`'s caption of `roll.gif`.
            title: format!(
                "Body axes and thrusts — {}",
                scenario.inner.spec.scenario.name
            ),
            nominal,
            uncertainty: uncertainty.map(|s| s.inner.spec().uncertainty),
            cfg: Config {
                wrench,
                wrench_scale,
                weights,
                effort_weight,
                divergence_penalty,
                init_pose,
                init_nu,
                thrusters,
                surfaces: surface_action,
                obs_dim: 18 + 2 * m,
                act_dim,
                estimate,
            },
        })
    }

    fn cell(&self, seed: u64, obs: &mut [f64]) -> PyResult<Cell> {
        Cell::new(
            &self.nominal,
            self.uncertainty.as_ref(),
            &self.cfg,
            seed,
            obs,
        )
    }

    /// The nominal run's clock (the closed loop's own).
    fn schedule(&self) -> Schedule {
        Schedule::new(self.nominal.simulation(), self.nominal.duration_s())
    }

    fn period_s(&self) -> f64 {
        self.schedule().period_s
    }

    fn substeps(&self) -> u64 {
        self.schedule().substeps
    }

    /// The used part of an observation buffer.
    fn obs<'a>(&self, buf: &'a Obs) -> &'a [f64] {
        &buf[..self.cfg.obs_dim]
    }

    fn control_steps(&self) -> u64 {
        self.schedule().periods
    }
}

/// Refuses a non-finite action, naming the first bad component (and, in
/// a batch, the environment: `env` is its index). NaN is refused rather
/// than clipped: it says the agent has failed, and a clipped NaN is no
/// command.
fn finite_action(a: &[f64], env: Option<usize>) -> PyResult<()> {
    match a.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(j) => Err(errors::value(match env {
            None => format!("action[{j}] must be finite, got {:?}", a[j]),
            Some(i) => format!(
                "actions[{i}, {j}] (environment {i}, action component {j}) must be finite, got {:?}",
                a[j]
            ),
        })),
    }
}

const DEFAULT_WRENCH_SCALE: [f64; 6] = [40.0, 40.0, 40.0, 5.0, 10.0, 10.0];
const DEFAULT_INIT_POSE: [f64; 6] = [0.1, 0.1, 0.1, 0.05, 0.05, 0.05];
const DEFAULT_INIT_NU: [f64; 6] = [0.02, 0.02, 0.02, 0.02, 0.02, 0.02];

/// One simulated vehicle: the core of `hmauv.gym.HmauvEnv` (module docs of
/// `hmauv.gym` for observation, action, reward, termination).
#[pyclass(module = "hmauv._hmauv")]
pub(crate) struct Sim {
    core: Core,
    cell: Option<Cell>,
    obs: Obs,
    error: Option<String>,
    finished: bool,
}

#[pymethods]
impl Sim {
    #[new]
    #[pyo3(signature = (scenario, *, action="thrusters", wrench_scale=DEFAULT_WRENCH_SCALE, weights=[1.0; 6], effort_weight=0.01, divergence_penalty=100.0, init_pose=DEFAULT_INIT_POSE, init_nu=DEFAULT_INIT_NU, uncertainty=None, allocator=None, observe="truth"))]
    // A Python constructor's keyword arguments (the signature above).
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Scenario,
        action: &str,
        wrench_scale: [f64; 6],
        weights: [f64; 6],
        effort_weight: f64,
        divergence_penalty: f64,
        init_pose: [f64; 6],
        init_nu: [f64; 6],
        uncertainty: Option<PyRef<'_, Sweep>>,
        allocator: Option<&str>,
        observe: &str,
    ) -> PyResult<Self> {
        Ok(Self {
            core: Core::new(
                scenario,
                Options {
                    action,
                    wrench_scale,
                    weights,
                    effort_weight,
                    divergence_penalty,
                    init_pose,
                    init_nu,
                    uncertainty: uncertainty.as_deref(),
                    allocator,
                    observe,
                },
            )?,
            cell: None,
            obs: [0.0; OBS_CAP],
            error: None,
            finished: false,
        })
    }

    /// Starts an episode from `seed` (module docs); returns the first
    /// observation (`obs_dim`,).
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut obs = [0.0; OBS_CAP];
        self.cell = Some(self.core.cell(seed, &mut obs[..self.core.cfg.obs_dim])?);
        self.obs = obs;
        self.error = None;
        self.finished = false;
        Ok(PyArray1::from_slice(py, self.core.obs(&self.obs)))
    }

    /// One control period with `action` (`act_dim`,); returns (observation,
    /// reward, terminated, truncated). Raises `ValueError` for a
    /// non-finite action, `RuntimeError` before `reset` or after the
    /// episode ended.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool)> {
        let a = action.as_array();
        let n_a = self.core.cfg.act_dim;
        if a.len() != n_a {
            return Err(errors::value(format!(
                "action must have shape ({n_a},), got {:?}",
                a.shape()
            )));
        }
        let mut act: Act = [0.0; ACT_CAP];
        for (x, v) in act.iter_mut().zip(a.iter()) {
            *x = *v;
        }
        let a = &act[..n_a];
        finite_action(a, None)?;
        if self.finished {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "the episode has ended: call reset()",
            ));
        }
        let Some(cell) = self.cell.as_mut() else {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "call reset() first",
            ));
        };
        let n_o = self.core.cfg.obs_dim;
        let out = cell.step(&self.core.cfg, a, &mut self.obs[..n_o], &mut self.error);
        self.finished = out.terminated || out.truncated;
        Ok((
            PyArray1::from_slice(py, self.core.obs(&self.obs)),
            out.reward,
            out.terminated,
            out.truncated,
        ))
    }

    /// Why the episode terminated (the run's one-line error), or None.
    #[getter]
    fn error(&self) -> Option<String> {
        self.error.clone()
    }

    /// The time of the next control instant, s (0 before `reset`).
    #[getter]
    fn time_s(&self) -> f64 {
        self.cell.as_ref().map_or(0.0, Cell::time_s)
    }

    /// The control period T_c, s: one environment step.
    #[getter]
    fn control_period_s(&self) -> f64 {
        self.core.period_s()
    }

    /// Integration steps per environment step (T_c / h).
    #[getter]
    fn substeps(&self) -> u64 {
        self.core.substeps()
    }

    /// Steps in an episode that is not terminated (duration / T_c).
    #[getter]
    fn max_steps(&self) -> u64 {
        self.core.control_steps()
    }

    /// Observation length, 18 + 2m for m thrusters (24 on the HM-AUV).
    #[getter]
    fn obs_dim(&self) -> usize {
        self.core.cfg.obs_dim
    }

    /// Action length: m + t (thrusts, then the tilting thrusters' tilts),
    /// or 6 with `action="wrench"`.
    #[getter]
    fn act_dim(&self) -> usize {
        self.core.cfg.act_dim
    }

    /// `n` random actions, shape (n, act_dim) float32, each entry uniform
    /// in [−1, 1) (dimensionless: the action's scale, module docs), drawn
    /// in Rust from ChaCha8 stream 2⁶³ of `seed`: the same seed, the same
    /// array. One call for a whole loop's actions costs about a
    /// nanosecond per number, where `action_space.sample()` costs
    /// microseconds per step. Raises `ValueError` past 2²⁸ numbers.
    fn sample_actions<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, numpy::PyArray2<f32>>> {
        use numpy::PyArrayMethods;
        let k = self.core.cfg.act_dim;
        let v = sample_actions(seed, n, k)?;
        PyArray1::from_vec(py, v).reshape([n, k])
    }

    /// The episode's state now drawn as a frame of `hmauv plot`'s
    /// `roll.gif` (the same drawing: body axes of the true and, faint, the
    /// desired attitude, each thruster's force vector scaled by its
    /// thrust limit, fixed NED view; caption t, φ, θ, ψ): a (height,
    /// width, 3) uint8 RGB array, sides 100 to 4096 px. Raises
    /// `RuntimeError` before `reset`, `ValueError` for a bad size.
    #[pyo3(signature = (width=480, height=480))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        render_cell(py, self.cell.as_ref(), &self.core.title, width, height)
    }
}
