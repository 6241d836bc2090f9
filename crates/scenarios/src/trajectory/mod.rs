//! Desired trajectories η_d(t) with analytic η̇_d and η̈_d.

mod guards;
pub(crate) mod path;

use core::f64::consts::{PI, TAU};
use std::path::Path;

use hmauv_control::Reference;
use hmauv_model::{Field, InputError, num, sig6};
use hmauv_model::{NedPose, NedPoseAccel, NedPoseRate};
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use crate::trajectory::path::{CsvPath, Knots, Waypoints};

/// A desired motion: η_d(t), η̇_d(t), η̈_d(t), all analytic.
pub trait Trajectory: Send + Sync {
    /// The reference at time t (s).
    fn reference(&self, t_s: f64) -> Reference;
}

fn reference(p: [f64; 6], v: [f64; 6], a: [f64; 6]) -> Reference {
    Reference {
        eta_d: NedPose(Vector6::from_column_slice(&p)),
        eta_d_dot: NedPoseRate(Vector6::from_column_slice(&v)),
        eta_d_ddot: NedPoseAccel(Vector6::from_column_slice(&a)),
    }
}

/// The logarithmic spiral of paper Eq. 22:
///
/// ```text
/// x = e^(−a t) cos ωt,  y = e^(−a t) sin ωt,  z = c t,
/// φ = A_φ sin ωt,       θ = A_θ cos ωt,       ψ = r_ψ t
/// ```
///
/// with the paper's a = 0.01 s⁻¹, c = 0.25 m/s, A_φ = π, A_θ = π/3,
/// r_ψ = 0.25 rad/s. The printed ω is garbled between π/16 and π/10, so
/// ω is a parameter. Derivatives, with E = e^(−a t), C = cos ωt, S = sin ωt:
/// ẋ = E(−aC − ωS), ẍ = E((a² − ω²)C + 2aωS); ẏ = E(−aS + ωC),
/// ÿ = E((a² − ω²)S − 2aωC).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LogSpiral {
    /// ω, rad/s.
    pub omega_rad_s: f64,
    /// a, 1/s.
    #[serde(default = "LogSpiral::default_decay")]
    pub decay_per_s: f64,
    /// c, m/s (positive = diving).
    #[serde(default = "LogSpiral::default_dive")]
    pub dive_rate_m_s: f64,
    /// A_φ, rad.
    #[serde(default = "LogSpiral::default_roll")]
    pub roll_amplitude_rad: f64,
    /// A_θ, rad.
    #[serde(default = "LogSpiral::default_pitch")]
    pub pitch_amplitude_rad: f64,
    /// r_ψ, rad/s.
    #[serde(default = "LogSpiral::default_yaw_rate")]
    pub yaw_rate_rad_s: f64,
}

impl LogSpiral {
    fn default_decay() -> f64 {
        0.01
    }
    fn default_dive() -> f64 {
        0.25
    }
    fn default_roll() -> f64 {
        PI
    }
    fn default_pitch() -> f64 {
        PI / 3.0
    }
    fn default_yaw_rate() -> f64 {
        0.25
    }
    /// Paper Eq. 22 with the given ω.
    pub fn paper(omega_rad_s: f64) -> Self {
        Self {
            omega_rad_s,
            decay_per_s: 0.01,
            dive_rate_m_s: 0.25,
            roll_amplitude_rad: PI,
            pitch_amplitude_rad: PI / 3.0,
            yaw_rate_rad_s: 0.25,
        }
    }
}

impl Trajectory for LogSpiral {
    fn reference(&self, t: f64) -> Reference {
        let (a, w) = (self.decay_per_s, self.omega_rad_s);
        let e = (-a * t).exp();
        let (s, c) = (w * t).sin_cos();
        let (ar, ap) = (self.roll_amplitude_rad, self.pitch_amplitude_rad);
        reference(
            [
                e * c,
                e * s,
                self.dive_rate_m_s * t,
                ar * s,
                ap * c,
                self.yaw_rate_rad_s * t,
            ],
            [
                e * (-a * c - w * s),
                e * (-a * s + w * c),
                self.dive_rate_m_s,
                ar * w * c,
                -ap * w * s,
                self.yaw_rate_rad_s,
            ],
            [
                e * ((a * a - w * w) * c + 2.0 * a * w * s),
                e * ((a * a - w * w) * s - 2.0 * a * w * c),
                0.0,
                -ar * w * w * s,
                -ap * w * w * c,
                0.0,
            ],
        )
    }
}

/// Hold a fixed pose.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StationKeeping {
    /// η_d = [x y z φ θ ψ], m and rad.
    pub pose: [f64; 6],
}

impl Trajectory for StationKeeping {
    fn reference(&self, _t: f64) -> Reference {
        reference(self.pose, [0.0; 6], [0.0; 6])
    }
}

/// A helix about the NED z axis with the heading along the tangent:
/// x = R cos ωt, y = R sin ωt, z = c t, ψ = ωt + π/2, φ = θ = 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Helix {
    /// R, m.
    pub radius_m: f64,
    /// ω, rad/s.
    pub omega_rad_s: f64,
    /// c, m/s (positive = diving).
    pub dive_rate_m_s: f64,
}

impl Trajectory for Helix {
    fn reference(&self, t: f64) -> Reference {
        let (r, w) = (self.radius_m, self.omega_rad_s);
        let (s, c) = (w * t).sin_cos();
        reference(
            [
                r * c,
                r * s,
                self.dive_rate_m_s * t,
                0.0,
                0.0,
                w * t + PI / 2.0,
            ],
            [-r * w * s, r * w * c, self.dive_rate_m_s, 0.0, 0.0, w],
            [-r * w * w * c, -r * w * w * s, 0.0, 0.0, 0.0, 0.0],
        )
    }
}

/// A smoothed step of one DOF: from 0 to `amplitude` between `start_s` and
/// `start_s + rise_s` along the quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero
/// velocity and acceleration at both ends, so η̈_d stays bounded).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// 0..6: x, y, z, φ, θ, ψ.
    pub dof: usize,
    /// Step size, m or rad.
    pub amplitude: f64,
    /// Start time, s.
    #[serde(default)]
    pub start_s: f64,
    /// Rise time, s (> 0).
    pub rise_s: f64,
}

/// Quintic blend s(τ), ds/dτ, d²s/dτ² on τ ∈ [0, 1], constant outside.
fn quintic(tau: f64) -> (f64, f64, f64) {
    if tau <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if tau >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let t2 = tau * tau;
        let t3 = t2 * tau;
        (
            t3 * (10.0 - 15.0 * tau + 6.0 * t2),
            30.0 * t2 * (1.0 - tau) * (1.0 - tau),
            60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau),
        )
    }
}

impl Trajectory for Step {
    fn reference(&self, t: f64) -> Reference {
        let (s, ds, dds) = quintic((t - self.start_s) / self.rise_s);
        let mut p = [0.0; 6];
        let mut v = [0.0; 6];
        let mut a = [0.0; 6];
        let i = self.dof.min(5);
        p[i] = self.amplitude * s;
        v[i] = self.amplitude * ds / self.rise_s;
        a[i] = self.amplitude * dds / (self.rise_s * self.rise_s);
        reference(p, v, a)
    }
}

/// An acrobatic vertical loop: the vehicle pitches through a full turn
/// (θ_d from 0 to 2π, through ±90°) while its CO flies a circle of radius R
/// in the NED x–z plane, nose along the path:
/// x = R sin θ_d, z = −R(1 − cos θ_d), θ_d = 2π s((t − t₀)/T) with the
/// quintic blend s. Only the quaternion attitude state can follow it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AcrobaticLoop {
    /// R, m.
    pub radius_m: f64,
    /// Start time t₀, s.
    #[serde(default)]
    pub start_s: f64,
    /// Duration T of the loop, s.
    pub loop_s: f64,
}

impl Trajectory for AcrobaticLoop {
    fn reference(&self, t: f64) -> Reference {
        let (s, ds, dds) = quintic((t - self.start_s) / self.loop_s);
        let th = TAU * s;
        let thd = TAU * ds / self.loop_s;
        let thdd = TAU * dds / (self.loop_s * self.loop_s);
        let r = self.radius_m;
        let (st, ct) = th.sin_cos();
        reference(
            [r * st, 0.0, -r * (1.0 - ct), 0.0, th, 0.0],
            [r * ct * thd, 0.0, -r * st * thd, 0.0, thd, 0.0],
            [
                r * (ct * thdd - st * thd * thd),
                0.0,
                -r * (st * thdd + ct * thd * thd),
                0.0,
                thdd,
                0.0,
            ],
        )
    }
}

/// `kind = "chain"`: trajectories one after another. Segment k runs from
/// `switch_s[k − 1]` (0 for the first) on its own clock (its t = 0 at its
/// start); with `continuous` (the default) each segment is shifted (all
/// six DOFs) so that it starts at the pose where the one before it was at
/// the switch, so η_d is continuous (η̇_d and η̈_d are the segments' own:
/// continuous where the segments meet at equal rates, e.g. a waypoint
/// path, which ends at rest, before a station keeping or a step).
///
/// With `blend_s = T` each switch is smooth in η̇_d and η̈_d too: over
/// [t_k, t_k + T) the reference goes from the previous segment a (still
/// on its own clock, past its end) to the next one b along the quintic
/// smoothstep σ(τ), τ = (t − t_k)/T (σ, σ′, σ″ = 0 at τ = 0; 1, 0, 0 at 1):
///
/// ```text
/// η = a + σ (b − a)
/// η̇ = ȧ + σ (ḃ − ȧ) + σ′/T (b − a)
/// η̈ = ä + σ (b̈ − ä) + 2σ′/T (ḃ − ȧ) + σ″/T² (b − a)
/// ```
///
/// (`scenarios/spiral_chained_entry.toml`: a pitch-up in place, then the
/// spiral entered smoothly).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Chain {
    /// The segments, in order (any trajectory, chains included).
    pub segments: Vec<TrajectorySpec>,
    /// When each segment after the first starts, s (strictly increasing;
    /// one fewer than the segments).
    pub switch_s: Vec<f64>,
    /// Shift each segment to start where the previous one is at the switch.
    #[serde(default = "Chain::default_continuous")]
    pub continuous: bool,
    /// Blend time at each switch, s (absent: the segments switch at once).
    #[serde(default)]
    pub blend_s: Option<f64>,
    /// Per segment, the pose added to its η_d (computed by
    /// [`TrajectorySpec::resolve`]).
    #[serde(skip)]
    offsets: Vec<[f64; 6]>,
}

impl Chain {
    fn default_continuous() -> bool {
        true
    }

    /// The offsets of the segments (zeros without `continuous`).
    fn compute_offsets(&mut self) {
        let mut offsets = vec![[0.0; 6]; self.segments.len()];
        if self.continuous {
            for k in 1..self.segments.len() {
                let start_k = if k == 1 { 0.0 } else { self.switch_s[k - 2] };
                let prev = self.segments[k - 1]
                    .reference(self.switch_s[k - 1] - start_k)
                    .eta_d;
                let own = self.segments[k].reference(0.0).eta_d;
                offsets[k] = core::array::from_fn(|j| prev.0[j] + offsets[k - 1][j] - own.0[j]);
            }
        }
        self.offsets = offsets;
    }
}

impl Chain {
    /// Segment k's reference at chain time t (its own clock, its offset).
    fn segment_reference(&self, k: usize, t: f64) -> Reference {
        let start = if k == 0 { 0.0 } else { self.switch_s[k - 1] };
        let mut r = self.segments[k].reference(t - start);
        if let Some(off) = self.offsets.get(k) {
            for (j, o) in off.iter().enumerate() {
                r.eta_d.0[j] += o;
            }
        }
        r
    }
}

impl Trajectory for Chain {
    fn reference(&self, t: f64) -> Reference {
        let k = self.switch_s.partition_point(|&s| s <= t);
        let b = self.segment_reference(k, t);
        let Some(big_t) = self.blend_s else {
            return b;
        };
        if k == 0 || t >= self.switch_s[k - 1] + big_t {
            return b;
        }
        let a = self.segment_reference(k - 1, t);
        let (s, s1, s2) = quintic((t - self.switch_s[k - 1]) / big_t);
        let (s1, s2) = (s1 / big_t, s2 / (big_t * big_t));
        let d = b.eta_d.0 - a.eta_d.0;
        let dd = b.eta_d_dot.0 - a.eta_d_dot.0;
        Reference {
            eta_d: NedPose(a.eta_d.0 + s * d),
            eta_d_dot: NedPoseRate(a.eta_d_dot.0 + s * dd + s1 * d),
            eta_d_ddot: NedPoseAccel(
                a.eta_d_ddot.0 + s * (b.eta_d_ddot.0 - a.eta_d_ddot.0) + 2.0 * s1 * dd + s2 * d,
            ),
        }
    }
}

/// Every trajectory a scenario file can name (`kind = "..."`).
/// `waypoints`, `csv` and `chain` hold data that
/// [`TrajectorySpec::resolve`] builds (a scenario file's loading does it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum TrajectorySpec {
    /// [`LogSpiral`].
    LogSpiral(LogSpiral),
    /// [`StationKeeping`].
    StationKeeping(StationKeeping),
    /// [`Helix`].
    Helix(Helix),
    /// [`Step`].
    Step(Step),
    /// [`AcrobaticLoop`].
    AcrobaticLoop(AcrobaticLoop),
    /// [`Waypoints`] (crate::trajectory::path).
    Waypoints(Waypoints),
    /// [`CsvPath`] (crate::trajectory::path): poses from a CSV file.
    Csv(CsvPath),
    /// [`Chain`]: segments one after another.
    Chain(Chain),
    /// Any [`Trajectory`] of a library user ([`TrajectorySpec::custom`]);
    /// not in scenario files.
    #[serde(skip)]
    Custom(CustomTrajectory),
}

/// A user's trajectory in a [`TrajectorySpec`]: shared, so a set-up stays
/// cheap to clone and sweeps share it across threads.
#[derive(Clone)]
pub struct CustomTrajectory(std::sync::Arc<dyn Trajectory>);

impl core::fmt::Debug for CustomTrajectory {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("CustomTrajectory(..)")
    }
}

/// The same trajectory object (a user's type has no equality of its own).
impl PartialEq for CustomTrajectory {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl TrajectorySpec {
    /// A user's trajectory: anything that implements [`Trajectory`] (η_d,
    /// η̇_d, η̈_d at t) flies in the closed loop as the bundled ones do.
    pub fn custom(trajectory: impl Trajectory + 'static) -> Self {
        TrajectorySpec::Custom(CustomTrajectory(std::sync::Arc::new(trajectory)))
    }
}

impl Trajectory for TrajectorySpec {
    fn reference(&self, t: f64) -> Reference {
        match self {
            TrajectorySpec::LogSpiral(x) => x.reference(t),
            TrajectorySpec::StationKeeping(x) => x.reference(t),
            TrajectorySpec::Helix(x) => x.reference(t),
            TrajectorySpec::Step(x) => x.reference(t),
            TrajectorySpec::AcrobaticLoop(x) => x.reference(t),
            // `validate` refuses an unbuilt one; the first pose is never
            // invented, so an unbuilt path would hold zeros.
            TrajectorySpec::Waypoints(x) => x.knots().map_or_else(
                || reference([0.0; 6], [0.0; 6], [0.0; 6]),
                |k| k.reference(t),
            ),
            TrajectorySpec::Csv(x) => x.knots().map_or_else(
                || reference([0.0; 6], [0.0; 6], [0.0; 6]),
                |k| k.reference(t),
            ),
            TrajectorySpec::Chain(x) => x.reference(t),
            TrajectorySpec::Custom(x) => x.0.reference(t),
        }
    }
}

/// The reference a run follows: a trajectory, optionally entered smoothly.
///
/// With an entry time T the reference starts at rest at η_d(0) and blends
/// onto the trajectory with the quintic smoothstep
/// σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (σ(0) = 0, σ(1) = 1, σ′ and σ″ zero at both
/// ends): for t < T, with τ = t/T, Δ = η_d(t) − η_d(0),
///
/// ```text
/// η_r = η_d(0) + σ Δ
/// η̇_r = σ′/T Δ + σ η̇_d
/// η̈_r = σ″/T² Δ + 2σ′/T η̇_d + σ η̈_d
/// ```
///
/// and η_r = η_d from T on; η_r, η̇_r and η̈_r are continuous at T. A run
/// can so start at rest without a step in the reference's velocity.
#[derive(Debug, Clone, Copy)]
pub struct Entry<'a> {
    inner: &'a TrajectorySpec,
    blend: Option<(f64, NedPose)>,
}

impl<'a> Entry<'a> {
    /// `inner`, entered over `entry_s` seconds when given.
    pub fn new(inner: &'a TrajectorySpec, entry_s: Option<f64>) -> Self {
        Self {
            inner,
            blend: entry_s.map(|t| (t, inner.reference(0.0).eta_d)),
        }
    }
}

impl Trajectory for Entry<'_> {
    fn reference(&self, t: f64) -> Reference {
        let r = self.inner.reference(t);
        let Some((big_t, start)) = self.blend else {
            return r;
        };
        if t >= big_t {
            return r;
        }
        let tau = (t / big_t).max(0.0);
        let s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
        let s1 = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / big_t;
        let s2 = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (big_t * big_t);
        let delta = r.eta_d.0 - start.0;
        Reference {
            eta_d: NedPose(start.0 + s * delta),
            eta_d_dot: NedPoseRate(s1 * delta + s * r.eta_d_dot.0),
            eta_d_ddot: NedPoseAccel(s2 * delta + 2.0 * s1 * r.eta_d_dot.0 + s * r.eta_d_ddot.0),
        }
    }
}

impl hmauv_control::ReferencePreview for Entry<'_> {
    fn reference_at(&self, t_s: f64) -> Reference {
        self.reference(t_s)
    }
}

/// The trajectory is the NMPC's preview of the reference ahead.
impl hmauv_control::ReferencePreview for TrajectorySpec {
    fn reference_at(&self, t_s: f64) -> Reference {
        self.reference(t_s)
    }
}

impl TrajectorySpec {
    /// The data files the trajectory reads (a `csv` kind's, a chain's
    /// segments'), as written in the scenario file (relative to it).
    pub fn data_files(&self) -> Vec<&str> {
        match self {
            TrajectorySpec::Csv(c) => vec![c.file.as_str()],
            TrajectorySpec::Chain(c) => c
                .segments
                .iter()
                .flat_map(TrajectorySpec::data_files)
                .collect(),
            _ => Vec::new(),
        }
    }

    /// Builds what the data trajectories need: the waypoints' interpolant,
    /// the CSV file's (read relative to `base_dir`), a chain's segments and
    /// offsets. `file` names the scenario file in errors. The analytic
    /// kinds need nothing.
    pub fn resolve(
        &mut self,
        file: &str,
        base_dir: &Path,
        files: &hmauv_model::Files,
    ) -> Result<(), InputError> {
        match self {
            TrajectorySpec::Waypoints(w) => w.build(file),
            TrajectorySpec::Csv(c) => c.load(base_dir, files),
            TrajectorySpec::Chain(c) => {
                let field = Field::new(file, "trajectory.switch_s");
                field.require(!c.segments.is_empty(), || "a chain needs segments".into())?;
                field.require(c.switch_s.len() + 1 == c.segments.len(), || {
                    format!(
                        "needs one switch time fewer than segments: {} segments, {} switch times",
                        c.segments.len(),
                        c.switch_s.len()
                    )
                })?;
                for (i, s) in c.switch_s.iter().enumerate() {
                    field.element(i).positive(*s)?;
                    field
                        .element(i)
                        .require(i == 0 || *s > c.switch_s[i - 1], || {
                            "must increase strictly".into()
                        })?;
                }
                if let Some(t) = c.blend_s {
                    let f = Field::new(file, "trajectory.blend_s");
                    f.positive(t)?;
                    // Blends must not overlap the next switch.
                    for w in c.switch_s.windows(2) {
                        f.require(t <= w[1] - w[0], || {
                            format!(
                                "{t} s is longer than the segment from {} s to {} s",
                                w[0], w[1]
                            )
                        })?;
                    }
                }
                for seg in &mut c.segments {
                    seg.resolve(file, base_dir, files)?;
                }
                c.compute_offsets();
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// Checks the parameters; `file` names the scenario file in errors, the
    /// field is `trajectory.…`.
    pub fn validate(&self, file: &str) -> Result<(), InputError> {
        let field = |name: &str| Field::new(file, format!("trajectory.{name}"));
        let pos = |name: &str, x: f64| field(name).positive(x).map(drop);
        let fin = |name: &str, x: f64| field(name).finite(x).map(drop);
        let unbuilt =
            || field("kind").invalid("the path is not built: call TrajectorySpec::resolve first");
        match self {
            TrajectorySpec::LogSpiral(s) => {
                fin("omega_rad_s", s.omega_rad_s)?;
                fin("decay_per_s", s.decay_per_s)?;
                fin("dive_rate_m_s", s.dive_rate_m_s)?;
                fin("roll_amplitude_rad", s.roll_amplitude_rad)?;
                fin("pitch_amplitude_rad", s.pitch_amplitude_rad)?;
                fin("yaw_rate_rad_s", s.yaw_rate_rad_s)
            }
            TrajectorySpec::StationKeeping(s) => field("pose").all_finite(&s.pose),
            TrajectorySpec::Helix(h) => {
                pos("radius_m", h.radius_m)?;
                fin("omega_rad_s", h.omega_rad_s)?;
                fin("dive_rate_m_s", h.dive_rate_m_s)
            }
            TrajectorySpec::Step(s) => {
                field("dof").require(s.dof <= 5, || {
                    format!("must be 0..=5 (x y z φ θ ψ), got {}", s.dof)
                })?;
                fin("amplitude", s.amplitude)?;
                fin("start_s", s.start_s)?;
                pos("rise_s", s.rise_s)
            }
            TrajectorySpec::AcrobaticLoop(l) => {
                pos("radius_m", l.radius_m)?;
                fin("start_s", l.start_s)?;
                pos("loop_s", l.loop_s)
            }
            TrajectorySpec::Waypoints(w) => w.knots().map(drop).ok_or_else(unbuilt),
            TrajectorySpec::Csv(c) => c.knots().map(drop).ok_or_else(unbuilt),
            TrajectorySpec::Chain(c) => {
                if c.offsets.len() != c.segments.len() {
                    return Err(unbuilt());
                }
                c.segments.iter().try_for_each(|s| s.validate(file))
            }
            // A user's trajectory is checked by the state checks of the run.
            TrajectorySpec::Custom(_) => Ok(()),
        }
    }
}

/// A knot interpolant (a `waypoints` or `csv` trajectory, alone or a
/// chain's segment) as a run uses it: on its own clock from 0 to
/// `span_s`, which is the run's time `offset_s` to `offset_s + span_s`.
///
/// A chain evaluates its segment k (on the segment's clock, t − t_k) from
/// its switch t_k until the next switch t_{k+1}, and with `blend_s = T`
/// also over the blend after it, to t_{k+1} + T, where it still weighs in
/// (1 − σ); its last segment until the chain's own end. So a segment's
/// slot is [0, t_{k+1} + T − t_k] on its own clock, cut at the end of the
/// chain's (the run's, or the enclosing slot's); a segment whose switch is
/// after that end is not used.
#[derive(Debug, Clone)]
pub(crate) struct KnotUse<'a> {
    /// Where it is in the scenario file: `trajectory`, or a chain's
    /// segment, `trajectory.segments[1]`.
    pub field: String,
    /// The table, for a `csv` trajectory.
    pub csv: Option<&'a CsvPath>,
    /// The interpolant.
    pub knots: &'a Knots,
    /// The run's time at its clock's 0, s.
    pub offset_s: f64,
    /// The end of its slot on its own clock, s (its start is 0).
    pub span_s: f64,
}

/// A table's last row may fall short of its slot's end by this much
/// relative to the run's time there (16 ulps): a chain's slot on the
/// segment's clock is a difference of run times (t_{k+1} + T − t_k, one
/// rounding a level, each time read from decimal text with another), so a
/// table written to end exactly at its slot can read a few ulps short. A
/// slot's start needs none: it is exactly 0 on every clock (t − t_k at
/// t = t_k; the run's own clock starts at 0), a written 0 reads as exactly
/// 0, and a tolerance relative to 0 is 0 — a first row after 0, however
/// little, is a table that starts after the run.
const END_TOLERANCE: f64 = 16.0 * f64::EPSILON;

impl KnotUse<'_> {
    /// The spans of the run, s on its clock, in which the reference holds
    /// the table's first pose (before its first row) or its last (after
    /// its last row); empty when the table covers its slot.
    pub(crate) fn held_spans_s(&self) -> Vec<[f64; 2]> {
        let (first, last, end) = (self.knots.start_s(), self.knots.end_s(), self.span_s);
        let run = |a: f64, b: f64| [self.offset_s + a, self.offset_s + b];
        let mut held = Vec::new();
        if first > 0.0 {
            held.push(run(0.0, first.min(end)));
        }
        if last < end - END_TOLERANCE * (self.offset_s + end).abs() {
            held.push(run(last.max(0.0), end));
        }
        held
    }
}

/// A CSV table whose end poses a run held (`hold_outside = true` and the
/// run goes beyond its rows), as `summary.json` lists it
/// (`trajectory_held_outside`). Times on the run's clock, s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeldOutside {
    /// The trajectory in the scenario file: `trajectory`, or a chain's
    /// segment, `trajectory.segments[1]`.
    pub trajectory: String,
    /// The CSV file as the scenario file names it.
    pub file: String,
    /// The table's first and last row.
    pub table_s: [f64; 2],
    /// When the run follows it: [0, duration_s], or a chain segment's slot
    /// (the blend after it included).
    pub used_s: [f64; 2],
    /// The spans in which the reference held the first pose (before the
    /// first row) or the last (after the last row), [from, to].
    pub held_s: Vec<[f64; 2]>,
}

impl TrajectorySpec {
    /// The knot interpolants a run of `duration_s` seconds uses, with their
    /// slots ([`KnotUse`]); empty for the analytic kinds.
    pub(crate) fn knot_uses(&self, duration_s: f64) -> Vec<KnotUse<'_>> {
        let mut out = Vec::new();
        self.collect_knot_uses("trajectory".to_owned(), 0.0, duration_s, &mut out);
        out
    }

    fn collect_knot_uses<'a>(
        &'a self,
        field: String,
        offset_s: f64,
        span_s: f64,
        out: &mut Vec<KnotUse<'a>>,
    ) {
        let mut push = |csv, knots| {
            out.push(KnotUse {
                field: field.clone(),
                csv,
                knots,
                offset_s,
                span_s,
            });
        };
        match self {
            TrajectorySpec::Waypoints(w) => w.knots().into_iter().for_each(|k| push(None, k)),
            TrajectorySpec::Csv(c) => c.knots().into_iter().for_each(|k| push(Some(c), k)),
            TrajectorySpec::Chain(c) => {
                for (k, seg) in c.segments.iter().enumerate() {
                    let start = if k == 0 { 0.0 } else { c.switch_s[k - 1] };
                    if start > span_s {
                        break;
                    }
                    let stop = c
                        .switch_s
                        .get(k)
                        .map_or(span_s, |s| (s + c.blend_s.unwrap_or(0.0)).min(span_s));
                    seg.collect_knot_uses(
                        format!("{field}.segments[{k}]"),
                        offset_s + start,
                        stop - start,
                        out,
                    );
                }
            }
            _ => {}
        }
    }

    /// Refuses a CSV table that does not cover the run's time range,
    /// [0, `duration_s`] — where the reference would silently hold the
    /// table's first pose before its first row and its last after its last
    /// (a table from t = 100 s in a 5 s run holds one pose throughout, and
    /// tracks it perfectly) — unless it says `hold_outside = true`. A
    /// chain's CSV segment must cover its slot, on its own clock: from its
    /// switch (its t = 0) to the next switch, the blend after it included
    /// (it still weighs in there), or to the chain's end for the last
    /// segment; a segment that starts after the run is not checked. The
    /// first row must be at or before the slot's start exactly (0 is exact
    /// on every clock, and a tolerance relative to 0 is 0: a table that
    /// starts after 0, however little, starts after the run), the last at
    /// or after its end to 16 ulps of the run's time there (a chain's slot
    /// is a difference of run times, rounded). The entry blend
    /// (`simulation.entry_s`) changes nothing: it evaluates the trajectory
    /// over the same range. `file` names the scenario file; the field is
    /// the table's `file` (`trajectory.file`,
    /// `trajectory.segments[k].file`).
    pub fn check_tables_cover(&self, file: &str, duration_s: f64) -> Result<(), InputError> {
        for u in self.knot_uses(duration_s) {
            let Some(csv) = u.csv.filter(|c| !c.hold_outside) else {
                continue;
            };
            if u.held_spans_s().is_empty() {
                continue;
            }
            let (first, last) = (u.knots.start_s(), u.knots.end_s());
            let slot = if u.field == "trajectory" {
                format!("the run's t = 0 s to {} s", num(duration_s))
            } else {
                format!(
                    "its slot in the chain, its own t = 0 s to {} s (the run's t = {} s to {} s)",
                    sig6(&u.span_s),
                    sig6(&u.offset_s),
                    sig6(&(u.offset_s + u.span_s))
                )
            };
            return Err(Field::new(file, format!("{}.file", u.field)).invalid(format!(
                "{} covers t = {} s to {} s, not {slot}: the reference would hold its first pose \
                 before its first row and its last after its last; give rows over that range, or \
                 set {}.hold_outside = true to hold the end poses (summary.json then lists the \
                 spans held)",
                csv.file,
                num(first),
                num(last),
                u.field
            )));
        }
        Ok(())
    }

    /// The CSV tables with `hold_outside = true` whose end poses a run of
    /// `duration_s` seconds holds, and when ([`HeldOutside`]); empty when
    /// none.
    pub fn held_outside(&self, duration_s: f64) -> Vec<HeldOutside> {
        self.knot_uses(duration_s)
            .into_iter()
            .filter_map(|u| {
                let csv = u.csv.filter(|c| c.hold_outside)?;
                let held_s = u.held_spans_s();
                (!held_s.is_empty()).then(|| HeldOutside {
                    file: csv.file.clone(),
                    table_s: [u.offset_s + u.knots.start_s(), u.offset_s + u.knots.end_s()],
                    used_s: [u.offset_s, u.offset_s + u.span_s],
                    held_s,
                    trajectory: u.field,
                })
            })
            .collect()
    }
}
