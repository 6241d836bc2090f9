"""Gymnasium environments of the HM-AUV: an agent in place of the controller.

Importing this module registers

* ``hmauv/Spiral-v0``: the paper's logarithmic spiral (Eq. 22,
  ``scenarios/spiral.toml``): RK4 at h = 1 ms, dynamic actuators (thrust
  lag, servo rate limit), 100 Hz control — one step = one control period
  T_c = 10 ms = 10 integration steps; 8,000 steps to the 80 s duration.
* ``hmauv/Spiral1kHz-v0``: the same at 1 kHz control — one step = 1 ms =
  one integration step; 80,000 steps.

both with a vector entry point (``gymnasium.make_vec(id, num_envs=N,
vectorization_mode="vector_entry_point")`` gives :class:`HmauvVectorEnv`,
N vehicles stepped in Rust in one call). Any scenario with thrusters works:
``HmauvEnv(scenario="path.toml")``.

One step is one control period of the scenario, through the library's one
closed-loop sequence (``ClosedLoop::step_with``, Rust): reference η_d(t),
the agent's demand to the thruster stage (held over the period), T_c/h
integration steps with the actuators moving on and the state checks.

Any thruster layout: for a vehicle of m thrusters, t of them tilting (the
HM-AUV: m = t = 3; the BlueROV2 Heavy, ``scenarios/bluerov2_spiral.toml``:
m = 8, t = 0), the spaces' shapes are the environment's ``obs_dim`` and
``act_dim``.

**Observation** (18 + 2m float64, 24 on the HM-AUV, within ±1e6): e = η_d − η
(m, rad; angles wrapped to (−π, π]), η = [x y z φ θ ψ], ν = [u v w p q r],
thrusts f₁…f_m (N) and tilts α₁…α_m (rad; 0 for a fixed thruster) of the
actuators, at the start of the next period.

**Action** (float32 in [−1, 1], clipped): ``action="thrusters"``
(default, m + t entries, 6 on the HM-AUV) commands [f₁ … f_m, then the
tilt α of each tilting thruster in order]: f = a·thrust_max_n for a ≥ 0,
a·(−thrust_min_n) for a < 0; α = a·π for a continuous servo (else mapped
onto its tilt range). ``action="wrench"`` (6 entries): τ = a ⊙
``wrench_scale`` ([X Y Z K M N], default 40 N, 40 N, 40 N, 5, 10, 10 N·m)
through the scenario's allocator, or ``allocator=`` ``"exact"``,
``"constrained"``, and on the paper's layout ``"as_published"`` (Eq. 17-20
as printed), ``"paper_corrected"``.

**Reward** r = −Σᵢ wᵢ eᵢ² − λ · Σⱼ aⱼ² / n_a, n_a the action's length, e the error after the step
(``weights`` w, default all 1, m² and rad²; ``effort_weight`` λ, default
0.01), and r = −``divergence_penalty`` (default 100) on a diverging step.

**Terminated** when the run stops: a state beyond the scenario's bounds
(``max_position_error_m``, ``max_speed``), non-finite, a singularity
(``info["error"]`` holds the run's one-line message). **Truncated** at the
scenario's duration.

**Reset** (seeded through ``np_random``): η(0) = η_d(0) + U(±``init_pose``)
(default 0.1 m, 0.05 rad), ν(0) = ν₀ + U(±``init_nu``) (default 0.02);
with ``uncertainty=`` a sweep file (or :class:`hmauv.Sweep`), the plant is
perturbed at every reset by the sweep's draw (added mass, damping, CG/CB,
actuator time constants, rates and limits, current), as a sweep's run is.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Optional, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import Scenario, Sweep, data_path, load_scenario, load_sweep
from ._hmauv import ACT_DIM, OBS_DIM, BatchSim, Sim

__all__ = ["HmauvEnv", "HmauvVectorEnv", "observation_space", "action_space"]

_SEED_MAX = 2**63


#: Bound of every observation component: far beyond what a state within
#: a scenario's divergence checks reaches (the checks stop a run first).
OBS_BOUND = 1.0e6


def observation_space(dim: int = OBS_DIM) -> spaces.Box:
    """The observation space: ``dim`` float64 within ±``OBS_BOUND`` (module
    docs; the default 24 is the HM-AUV's, an environment's is its
    ``obs_dim``)."""
    return spaces.Box(-OBS_BOUND, OBS_BOUND, shape=(dim,), dtype=np.float64)


def action_space(dim: int = ACT_DIM) -> spaces.Box:
    """The action space: ``dim`` float32 in [−1, 1] (module docs; the
    default 6 is the HM-AUV's, an environment's is its ``act_dim``)."""
    return spaces.Box(-1.0, 1.0, shape=(dim,), dtype=np.float32)


def _resolve(
    scenario: Union[Scenario, str, "os.PathLike[str]", None],
    control_period_s: Optional[float],
    duration_s: Optional[float],
    uncertainty: Union[Sweep, str, "os.PathLike[str]", None],
) -> Tuple[Scenario, Optional[Sweep]]:
    if scenario is None:
        scenario = data_path("scenarios", "spiral.toml")
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    if control_period_s is not None or duration_s is not None:
        sc = sc.with_settings(control_period_s=control_period_s, duration_s=duration_s)
    sw = None
    if uncertainty is not None:
        sw = uncertainty if isinstance(uncertainty, Sweep) else load_sweep(uncertainty)
    return sc, sw


class HmauvEnv(gymnasium.Env):
    """One HM-AUV tracking a scenario's trajectory (module docs: observation,
    action, reward, termination, reset).

    Arguments: ``scenario`` (a :class:`hmauv.Scenario` or a path; default
    the bundled ``scenarios/spiral.toml``), ``control_period_s`` and
    ``duration_s`` (override the file's), ``action`` (``"thrusters"`` or
    ``"wrench"``), ``wrench_scale``, ``weights``, ``effort_weight``,
    ``divergence_penalty``, ``init_pose``, ``init_nu``, ``uncertainty``
    (a sweep file), ``allocator`` (for ``action="wrench"``).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        scenario: Union[Scenario, str, "os.PathLike[str]", None] = None,
        *,
        control_period_s: Optional[float] = None,
        duration_s: Optional[float] = None,
        uncertainty: Union[Sweep, str, "os.PathLike[str]", None] = None,
        render_mode: Optional[str] = None,
        **options: Any,
    ) -> None:
        if render_mode is not None:
            raise ValueError("hmauv environments do not render")
        sc, sw = _resolve(scenario, control_period_s, duration_s, uncertainty)
        self.scenario = sc
        self._sim = Sim(sc, uncertainty=sw, **options)
        self.obs_dim: int = self._sim.obs_dim
        self.act_dim: int = self._sim.act_dim
        self.observation_space = observation_space(self.obs_dim)
        self.action_space = action_space(self.act_dim)
        self.control_period_s: float = self._sim.control_period_s
        self.substeps: int = self._sim.substeps
        self.max_steps: int = self._sim.max_steps

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        s = int(self.np_random.integers(0, _SEED_MAX))
        return self._sim.reset(s), {}

    def step(self, action):
        obs, reward, terminated, truncated = self._sim.step(action)
        if terminated:
            return obs, reward, terminated, truncated, {"error": self._sim.error}
        return obs, reward, terminated, truncated, {}

    @property
    def time_s(self) -> float:
        """The time of the next control instant, s."""
        return self._sim.time_s


class HmauvVectorEnv(VectorEnv):
    """``num_envs`` HM-AUVs stepped in Rust in one call (all cores, GIL
    released); each is an :class:`HmauvEnv` (same arguments). Autoreset in
    the same step (``AutoresetMode.SAME_STEP``): a vehicle whose episode
    ends starts its next one at once; its last observation is in
    ``infos["final_obs"]`` (masked by ``infos["_final_obs"]``), the run's
    error in ``infos["error"]``.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        scenario: Union[Scenario, str, "os.PathLike[str]", None] = None,
        *,
        control_period_s: Optional[float] = None,
        duration_s: Optional[float] = None,
        uncertainty: Union[Sweep, str, "os.PathLike[str]", None] = None,
        render_mode: Optional[str] = None,
        **options: Any,
    ) -> None:
        if render_mode is not None:
            raise ValueError("hmauv environments do not render")
        sc, sw = _resolve(scenario, control_period_s, duration_s, uncertainty)
        self.scenario = sc
        self.num_envs = int(num_envs)
        self._sim = BatchSim(sc, self.num_envs, uncertainty=sw, **options)
        self.obs_dim: int = self._sim.obs_dim
        self.act_dim: int = self._sim.act_dim
        self.single_observation_space = observation_space(self.obs_dim)
        self.single_action_space = action_space(self.act_dim)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.control_period_s: float = self._sim.control_period_s
        self.substeps: int = self._sim.substeps
        self._np_random = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        if seed is not None or self._np_random is None:
            self._np_random, _ = gymnasium.utils.seeding.np_random(seed)
        s = int(self._np_random.integers(0, _SEED_MAX))
        obs = self._sim.reset(s).reshape(self.num_envs, self.obs_dim)
        return obs, {}

    def step(self, actions):
        obs, rew, term, trunc, final = self._sim.step(actions)
        n = self.num_envs
        obs = obs.reshape(n, self.obs_dim)
        infos: Dict[str, Any] = {}
        done = term | trunc
        if done.any():
            final = final.reshape(n, self.obs_dim)
            fo = np.full(n, None, dtype=object)
            for i in np.flatnonzero(done):
                fo[i] = final[i]
            infos["final_obs"] = fo
            infos["_final_obs"] = done
            if term.any():
                infos["error"] = np.array(self._sim.errors, dtype=object)
                infos["_error"] = term
        return obs, rew, term, trunc, infos


def _register() -> None:
    for env_id, kwargs in (
        ("hmauv/Spiral-v0", {}),
        ("hmauv/Spiral1kHz-v0", {"control_period_s": 0.001}),
    ):
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="hmauv.gym:HmauvEnv",
            vector_entry_point="hmauv.gym:HmauvVectorEnv",
            kwargs=kwargs,
            disable_env_checker=False,
        )


_register()
