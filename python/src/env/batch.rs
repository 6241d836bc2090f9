//! The batched environment: N vehicles stepped in Rust in one call (rayon),
//! each with its own seeded episodes; finished episodes reset in the same
//! step. The single environment and what both share are in the parent
//! module.

use super::*;

/// One vehicle of a batch and its last results.
struct Slot {
    cell: Option<Cell>,
    episode: u64,
    obs: Obs,
    final_obs: Obs,
    out: Outcome,
    error: Option<String>,
}

/// Vehicle i's seed of episode e of a batch reset with `seed`: the first
/// number of ChaCha8 stream (e·2³² + i) of `seed`, so that no two (vehicle,
/// episode) pairs share a stream (for i and e below 2³²; the low 32 bits of
/// each are used).
fn slot_seed(seed: u64, i: usize, episode: u64) -> u64 {
    let id = (episode << 32) | (i as u64 & 0xFFFF_FFFF);
    Stream::new(seed, id).next_u64()
}

/// The most vehicles a batch holds (`hmauv.MAX_NUM_ENVS`). Each takes
/// about 15 kB once reset (its closed loop, buffers and results; 14.6 GB
/// for a million), so the cap is about 1 GB: beyond it a batch stops being
/// a fast environment on one machine and becomes a way to exhaust its
/// memory by a typo. (The seeds would allow 2³² vehicles.)
pub(crate) const MAX_ENVS: usize = 65_536;

/// The batch seed of `BatchSim.reset`: one for every vehicle, or one each.
#[derive(FromPyObject)]
pub(crate) enum Seeds {
    /// Every vehicle from the same seed (and its index).
    One(u64),
    /// Vehicle i from `seeds[i]` (and its index).
    Each(Vec<u64>),
}

/// N vehicles stepped in one call (rayon over the cores, GIL released): the
/// core of `hmauv.gym.HmauvVectorEnv`. Each vehicle is `Sim`'s episode;
/// a vehicle whose episode ends is reset at once (its next episode's seed
/// from the batch seed, its index and its episode count), its last
/// observation kept in `final_obs`.
#[pyclass(module = "hmauv._hmauv")]
pub(crate) struct BatchSim {
    core: Core,
    slots: Vec<Slot>,
    /// Each vehicle's batch seed (all equal after a reset with one seed).
    seeds: Vec<u64>,
}

#[pymethods]
impl BatchSim {
    #[new]
    #[pyo3(signature = (scenario, n, *, action="thrusters", wrench_scale=DEFAULT_WRENCH_SCALE, weights=[1.0; 6], effort_weight=0.01, divergence_penalty=100.0, init_pose=DEFAULT_INIT_POSE, init_nu=DEFAULT_INIT_NU, uncertainty=None, allocator=None, observe="truth"))]
    // A Python constructor's keyword arguments (the signature above).
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Scenario,
        n: usize,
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
        // Before anything is built: the cap is there to refuse the batch
        // before it takes the memory.
        if n == 0 || n > MAX_ENVS {
            return Err(errors::value(format!(
                "n must be 1 to {MAX_ENVS} (MAX_NUM_ENVS: about 15 kB per vehicle, 1 GB at the cap), got {n}"
            )));
        }
        let core = Core::new(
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
        )?;
        let slots = (0..n)
            .map(|_| Slot {
                cell: None,
                episode: 0,
                obs: [0.0; OBS_CAP],
                final_obs: [0.0; OBS_CAP],
                out: Outcome {
                    reward: 0.0,
                    terminated: false,
                    truncated: false,
                },
                error: None,
            })
            .collect();
        Ok(Self {
            core,
            slots,
            seeds: vec![0; n],
        })
    }

    /// Vehicles in the batch.
    #[getter]
    fn n(&self) -> usize {
        self.slots.len()
    }

    /// The control period T_c, s: one step.
    #[getter]
    fn control_period_s(&self) -> f64 {
        self.core.period_s()
    }

    /// Integration steps per step (T_c / h).
    #[getter]
    fn substeps(&self) -> u64 {
        self.core.substeps()
    }

    /// Observation length of one vehicle (as `Sim.obs_dim`).
    #[getter]
    fn obs_dim(&self) -> usize {
        self.core.cfg.obs_dim
    }

    /// Action length of one vehicle (as `Sim.act_dim`).
    #[getter]
    fn act_dim(&self) -> usize {
        self.core.cfg.act_dim
    }

    /// Resets every vehicle (vehicle i's first episode from (seed, i), or
    /// with a list of n seeds from (seeds[i], i): the vehicle i of a reset
    /// with seeds[i] alone); returns the observations (n·obs_dim,), flat.
    fn reset<'py>(&mut self, py: Python<'py>, seed: Seeds) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.slots.len();
        self.seeds = match seed {
            Seeds::One(s) => vec![s; n],
            Seeds::Each(seeds) if seeds.len() == n => seeds,
            Seeds::Each(seeds) => {
                return Err(errors::value(format!(
                    "seed: a list of {n} seeds (one per vehicle), got {}",
                    seeds.len()
                )));
            }
        };
        let core = &self.core;
        let slots = &mut self.slots;
        let seeds = &self.seeds;
        py.detach(|| {
            slots.par_iter_mut().enumerate().try_for_each(|(i, s)| {
                s.episode = 0;
                s.error = None;
                s.cell =
                    Some(core.cell(slot_seed(seeds[i], i, 0), &mut s.obs[..core.cfg.obs_dim])?);
                Ok::<_, PyErr>(())
            })
        })?;
        let obs: Vec<f64> = self
            .slots
            .iter()
            .flat_map(|s| self.core.obs(&s.obs).iter().copied())
            .collect();
        Ok(PyArray1::from_vec(py, obs))
    }

    /// One control period for every vehicle, `actions` (n, act_dim).
    /// Returns (observations (n·obs_dim,), rewards (n,), terminated (n,),
    /// truncated (n,), final observations (n·obs_dim,) valid where an
    /// episode ended — the
    /// observations are then the next episode's first — or (0,) when none
    /// did). The flat arrays
    /// are reshaped by `hmauv.gym`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyArrayLike2<'py, f64, AllowTypeChange>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<f64>>,
    )> {
        let a = actions.as_array();
        let n_a = self.core.cfg.act_dim;
        let n_o = self.core.cfg.obs_dim;
        if a.shape() != [self.slots.len(), n_a] {
            return Err(errors::value(format!(
                "actions must have shape ({}, {n_a}), got {:?}",
                self.slots.len(),
                a.shape()
            )));
        }
        let acts: Vec<Act> = a
            .rows()
            .into_iter()
            .map(|r| {
                let mut act: Act = [0.0; ACT_CAP];
                for (x, v) in act.iter_mut().zip(r.iter()) {
                    *x = *v;
                }
                act
            })
            .collect();
        for (i, x) in acts.iter().enumerate() {
            finite_action(&x[..n_a], Some(i))?;
        }
        if self.slots.iter().any(|s| s.cell.is_none()) {
            return Err(pyo3::exceptions::PyRuntimeError::new_err(
                "call reset() first",
            ));
        }
        let core = &self.core;
        let seeds = &self.seeds;
        let slots = &mut self.slots;
        py.detach(|| {
            slots
                .par_iter_mut()
                .zip(acts.par_iter())
                .enumerate()
                .with_min_len(16)
                .try_for_each(|(i, (s, act))| {
                    let cell = s.cell.as_mut().expect("reset");
                    s.error = None;
                    s.out = cell.step(&core.cfg, &act[..n_a], &mut s.obs[..n_o], &mut s.error);
                    if s.out.terminated || s.out.truncated {
                        s.final_obs = s.obs;
                        s.episode += 1;
                        s.cell =
                            Some(core.cell(slot_seed(seeds[i], i, s.episode), &mut s.obs[..n_o])?);
                    }
                    Ok::<_, PyErr>(())
                })
        })?;
        let n = self.slots.len();
        let mut obs = Vec::with_capacity(n * n_o);
        let any_done = self
            .slots
            .iter()
            .any(|s| s.out.terminated || s.out.truncated);
        let mut final_obs = Vec::with_capacity(if any_done { n * n_o } else { 0 });
        let mut rewards = Vec::with_capacity(n);
        let mut term = Vec::with_capacity(n);
        let mut trunc = Vec::with_capacity(n);
        for s in &self.slots {
            obs.extend_from_slice(&s.obs[..n_o]);
            if any_done {
                final_obs.extend_from_slice(&s.final_obs[..n_o]);
            }
            rewards.push(s.out.reward);
            term.push(s.out.terminated);
            trunc.push(s.out.truncated);
        }
        Ok((
            PyArray1::from_vec(py, obs),
            PyArray1::from_vec(py, rewards),
            PyArray1::from_vec(py, term),
            PyArray1::from_vec(py, trunc),
            PyArray1::from_vec(py, final_obs),
        ))
    }

    /// The seed vehicle `i`'s present episode started from: `Sim.reset`
    /// with it gives the same episode.
    fn seed_of(&self, i: usize) -> PyResult<u64> {
        let s = self
            .slots
            .get(i)
            .ok_or_else(|| errors::value(format!("vehicle {i} of {}", self.slots.len())))?;
        Ok(slot_seed(self.seeds[i], i, s.episode))
    }

    /// `n` random steps' actions for the whole batch, shape (n, num_envs,
    /// act_dim) float32, each entry uniform in [−1, 1), drawn in Rust from
    /// ChaCha8 stream 2⁶³ of `seed` (`Sim.sample_actions` of n·num_envs
    /// rows, reshaped). `actions[t]` is step t's argument to `step`.
    fn sample_actions<'py>(
        &self,
        py: Python<'py>,
        n: usize,
        seed: u64,
    ) -> PyResult<Bound<'py, numpy::PyArray3<f32>>> {
        use numpy::PyArrayMethods;
        let (m, k) = (self.slots.len(), self.core.cfg.act_dim);
        let rows = n
            .checked_mul(m)
            .ok_or_else(|| errors::value(format!("n = {n} steps of {m} vehicles overflows")))?;
        let v = sample_actions(seed, rows, k)?;
        PyArray1::from_vec(py, v).reshape([n, m, k])
    }

    /// Vehicle `i`'s state now drawn as `Sim.render` draws it: (height,
    /// width, 3) uint8 RGB.
    #[pyo3(signature = (i, width=480, height=480))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        i: usize,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
        let s = self
            .slots
            .get(i)
            .ok_or_else(|| errors::value(format!("vehicle {i} of {}", self.slots.len())))?;
        render_cell(py, s.cell.as_ref(), &self.core.title, width, height)
    }

    /// The errors of the vehicles whose episode terminated in the last step
    /// (None elsewhere).
    #[getter]
    fn errors(&self) -> Vec<Option<String>> {
        self.slots.iter().map(|s| s.error.clone()).collect()
    }
}
