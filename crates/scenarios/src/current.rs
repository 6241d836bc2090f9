//! Ocean currents in NED (Fossen 2021 §10.3), sampled once per control period.
//!
//! The current is irrotational and horizontal-or-not as given; it enters the
//! dynamics through the relative velocity ν_r = ν − ν_c in damping and
//! added-mass Coriolis (see `hmauv_model::Vehicle::acceleration`).

use hmauv_model::{CurrentSample, Ned, Vec3};
use hmauv_model::{Field, InputError};
use serde::{Deserialize, Serialize};

use hmauv_random::Stream;

/// A scenario's current (`kind = "..."`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum CurrentSpec {
    /// Still water.
    #[default]
    None,
    /// V_c constant in NED, m/s.
    Constant {
        /// [north, east, down], m/s.
        velocity_ned_m_s: [f64; 3],
    },
    /// Slowly varying speed along a fixed horizontal direction: first-order
    /// Gauss–Markov V̇ + μV = w (Fossen 2021 §10.3.1), w white
    /// with intensity σ, discretised exactly at the control period:
    /// V_{k+1} = V̄ + e^{−μT}(V_k − V̄) + σ√((1 − e^{−2μT})/(2μ)) n_k,
    /// n_k ~ N(0, 1) from a seeded generator (ChaCha8 stream 0 of the seed, `hmauv_random::Stream::normal`),
    /// clamped to [0, max]. Over each control period the dynamics see the
    /// mean of the two samples and the finite-difference rate.
    GaussMarkov {
        /// Mean speed V̄, m/s.
        mean_speed_m_s: f64,
        /// Direction the current flows towards, rad from north (NED yaw).
        direction_rad: f64,
        /// μ = 1/time constant, 1/s (> 0).
        mu_per_s: f64,
        /// σ, m/s/√s.
        sigma: f64,
        /// Upper clamp on the speed, m/s.
        max_speed_m_s: f64,
        /// Generator seed.
        seed: u64,
    },
}

impl CurrentSpec {
    /// Checks the parameters; `file` names the scenario file in errors, the
    /// field is `current.…`.
    pub fn validate(&self, file: &str) -> Result<(), InputError> {
        let field = |name: &str| Field::new(file, format!("current.{name}"));
        match *self {
            CurrentSpec::None => Ok(()),
            CurrentSpec::Constant { velocity_ned_m_s } => {
                field("velocity_ned_m_s").all_finite(&velocity_ned_m_s)
            }
            CurrentSpec::GaussMarkov {
                mean_speed_m_s,
                direction_rad,
                mu_per_s,
                sigma,
                max_speed_m_s,
                ..
            } => {
                for (f, v) in [
                    ("mean_speed_m_s", mean_speed_m_s),
                    ("direction_rad", direction_rad),
                    ("sigma", sigma),
                    ("max_speed_m_s", max_speed_m_s),
                ] {
                    field(f).finite(v)?;
                }
                field("mu_per_s").positive(mu_per_s)?;
                field("sigma").require(
                    !(sigma < 0.0 || mean_speed_m_s < 0.0 || max_speed_m_s < mean_speed_m_s),
                    || "need sigma ≥ 0 and 0 ≤ mean_speed_m_s ≤ max_speed_m_s".into(),
                )
            }
        }
    }

    /// The mean current velocity in NED, m/s (what a sweep reports).
    pub fn mean_velocity_ned_m_s(&self) -> [f64; 3] {
        match *self {
            CurrentSpec::None => [0.0; 3],
            CurrentSpec::Constant { velocity_ned_m_s } => velocity_ned_m_s,
            CurrentSpec::GaussMarkov {
                mean_speed_m_s,
                direction_rad,
                ..
            } => [
                mean_speed_m_s * direction_rad.cos(),
                mean_speed_m_s * direction_rad.sin(),
                0.0,
            ],
        }
    }
}

/// The current's state during a run.
#[derive(Debug, Clone)]
pub struct CurrentProcess {
    spec: CurrentSpec,
    speed_m_s: f64,
    rng: Stream,
}

impl CurrentProcess {
    /// Starts at the mean.
    pub fn new(spec: CurrentSpec) -> Self {
        let (speed, seed) = match spec {
            CurrentSpec::GaussMarkov {
                mean_speed_m_s,
                seed,
                ..
            } => (mean_speed_m_s, seed),
            _ => (0.0, 0),
        };
        Self {
            spec,
            speed_m_s: speed,
            rng: Stream::new(seed, 0),
        }
    }

    /// The current over the next control period of length `period_s`, and
    /// advances the process. `None` for still water.
    pub fn next(&mut self, period_s: f64) -> Option<CurrentSample> {
        match self.spec {
            CurrentSpec::None => None,
            CurrentSpec::Constant {
                velocity_ned_m_s: v,
            } => Some(CurrentSample {
                velocity_ned_m_s: Vec3::<Ned>::new(v[0], v[1], v[2]),
                acceleration_ned_m_s2: Vec3::zeros(),
            }),
            CurrentSpec::GaussMarkov {
                mean_speed_m_s,
                direction_rad,
                mu_per_s,
                sigma,
                max_speed_m_s,
                ..
            } => {
                let v0 = self.speed_m_s;
                let phi = (-mu_per_s * period_s).exp();
                let sd = sigma * ((1.0 - phi * phi) / (2.0 * mu_per_s)).sqrt();
                let v1 = (mean_speed_m_s + phi * (v0 - mean_speed_m_s) + sd * self.rng.normal())
                    .clamp(0.0, max_speed_m_s);
                self.speed_m_s = v1;
                let (s, c) = direction_rad.sin_cos();
                // Over the period the speed is taken to move linearly from
                // v0 to v1: the dynamics see its mean (v0 + v1)/2 and its
                // slope (v1 − v0)/T, consistently.
                let rate = (v1 - v0) / period_s;
                let mid = 0.5 * (v0 + v1);
                Some(CurrentSample {
                    velocity_ned_m_s: Vec3::new(mid * c, mid * s, 0.0),
                    acceleration_ned_m_s2: Vec3::new(rate * c, rate * s, 0.0),
                })
            }
        }
    }
}
