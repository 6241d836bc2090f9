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
actuators, at the start of the next period. With ``observe="estimate"``
e, η and ν are the navigation filter's estimate instead (the scenario in
``navigation.mode = "estimated"``: its ``[sensors]``, or every sensor at
its datasheet defaults; the episode's sensors drawn at each reset), what a
vehicle's own autopilot would see; the default ``"truth"`` observes the
true state.

**Action** (float32 in [−1, 1], clipped): ``action="thrusters"``
(default, m + t entries, 6 on the HM-AUV) commands [f₁ … f_m, then the
tilt α of each tilting thruster in order]: f = a·thrust_max_n for a ≥ 0,
a·(−thrust_min_n) for a < 0; α = a·π for a continuous servo (else mapped
onto its tilt range). ``action="wrench"`` (6 entries): τ = a ⊙
``wrench_scale`` ([X Y Z K M N], default 40 N, 40 N, 40 N, 5, 10, 10 N·m)
through the scenario's allocator, or ``allocator=`` ``"exact"``,
``"constrained"``, and on the paper's layout ``"as_published"`` (Eq. 17-20
as printed), ``"paper_corrected"``.
``action="surfaces"`` flies a vehicle steered by fins and propellers
(``[control_surfaces]``, e.g. ``scenarios/remus100_depth_heading.toml``;
such a vehicle takes no other action): one entry per fin, its angle
a·``angle_max_rad``, then one per propeller, its revolutions a·``rpm_max``;
the observation's actuator part is then each fin's lift and each
propeller's thrust (N), then each fin's angle (rad; 0 for a propeller).

**Reward** r = −Σᵢ wᵢ eᵢ² − λ · Σⱼ aⱼ² / n_a, n_a the action's length, e the true error after the step (with ``observe="estimate"`` too)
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
``init_pose`` and ``init_nu`` are six values each, finite and ≥ 0, and
held to the observation space: |η_d(0)ᵢ| + ``init_pose[i]`` and |ν₀ᵢ| +
``init_nu[i]`` at most ``OBS_BOUND`` (else ``ValueError`` at construction,
naming the entry and its bound). ``reset`` takes no ``options`` (a key is
refused, not ignored); its ``seed`` is Gymnasium's: None or an int ≥ 0,
and for :class:`HmauvVectorEnv` also a list of ``num_envs`` ints or Nones,
one per vehicle.

**Batch size**: :class:`HmauvVectorEnv` holds 1 to ``MAX_NUM_ENVS`` =
65,536 vehicles (an int; each takes about 15 kB, so about 1 GB at the
cap), checked before anything is built.
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Mapping
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import PathLike, Scenario, Sweep, data_path, load_scenario, load_sweep
from ._hmauv import ACT_DIM, MAX_NUM_ENVS, OBS_BOUND, OBS_DIM, BatchSim, Sim

__all__ = [
    "HmauvEnv",
    "HmauvVectorEnv",
    "MAX_NUM_ENVS",
    "OBS_BOUND",
    "RESET_OPTIONS",
    "observation_space",
    "action_space",
]

_SEED_MAX = 2**63

# OBS_BOUND (from the extension, which holds init_pose and init_nu to it):
# the bound of every observation component, far beyond what a state within
# a scenario's divergence checks reaches (the checks stop a run first).
# MAX_NUM_ENVS: the most vehicles of a HmauvVectorEnv (module docs).

#: The keys ``reset(options=...)`` accepts: none. Every episode starts as
#: the constructor's arguments say; a key is refused rather than ignored,
#: so that a misspelt or unsupported option is not silently without effect.
RESET_OPTIONS: frozenset = frozenset()


def _check_options(options: Optional[Dict[str, Any]], env: str) -> None:
    """Refuses reset options other than ``RESET_OPTIONS`` (naming the key)."""
    if options is None:
        return
    if not isinstance(options, Mapping):
        raise TypeError(f"{env}.reset: options must be a dict or None, got {type(options).__name__}")
    for key in options:
        if key not in RESET_OPTIONS:
            accepted = ", ".join(sorted(map(repr, RESET_OPTIONS))) or "none"
            raise ValueError(f"{env}.reset: unknown option {key!r} (accepted options: {accepted})")


def _num_envs(num_envs: Any) -> int:
    """``num_envs`` as an int in 1..MAX_NUM_ENVS: a float (2.5), a bool or
    a string is refused, not truncated."""
    if isinstance(num_envs, bool) or not isinstance(num_envs, numbers.Integral):
        raise TypeError(f"num_envs must be an int, got {num_envs!r} ({type(num_envs).__name__})")
    n = int(num_envs)
    if not 1 <= n <= MAX_NUM_ENVS:
        raise ValueError(
            f"num_envs must be 1 to {MAX_NUM_ENVS:,} (MAX_NUM_ENVS: each vehicle takes about "
            f"15 kB, so about 1 GB at the cap), got {n:,}"
        )
    return n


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
    scenario: Union[Scenario, PathLike, None],
    control_period_s: Optional[float],
    duration_s: Optional[float],
    uncertainty: Union[Sweep, PathLike, None],
) -> Tuple[Scenario, Optional[Sweep]]:
    if scenario is None:
        # data_path says so when the bundled file is missing (a package
        # built from a checkout that has moved) and how to pass one.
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
    ``duration_s`` (override the file's), ``action`` (``"thrusters"``,
    ``"wrench"``, or ``"surfaces"`` for fins and propellers), ``wrench_scale``, ``weights``, ``effort_weight``,
    ``divergence_penalty``, ``init_pose``, ``init_nu``, ``uncertainty``
    (a sweep file), ``allocator`` (for ``action="wrench"``), ``observe``
    (``"truth"`` or ``"estimate"``).
    """

    #: ``render_fps`` is the simulated rate, 1/T_c (100 on the spiral); an
    #: instance's ``metadata`` says its own scenario's.
    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(
        self,
        scenario: Union[Scenario, PathLike, None] = None,
        *,
        control_period_s: Optional[float] = None,
        duration_s: Optional[float] = None,
        uncertainty: Union[Sweep, PathLike, None] = None,
        render_mode: Optional[str] = None,
        render_size: Tuple[int, int] = (480, 480),
        **options: Any,
    ) -> None:
        self.render_mode = _render_mode(render_mode)
        self.render_size = render_size
        sc, sw = _resolve(scenario, control_period_s, duration_s, uncertainty)
        self.scenario = sc
        self._sim = Sim(sc, uncertainty=sw, **options)
        self.metadata = dict(type(self).metadata, render_fps=1.0 / self._sim.control_period_s)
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
        _check_options(options, "HmauvEnv")
        super().reset(seed=seed)
        s = int(self.np_random.integers(0, _SEED_MAX))
        return self._sim.reset(s), {}

    def step(self, action):
        obs, reward, terminated, truncated = self._sim.step(action)
        if terminated:
            return obs, reward, terminated, truncated, {"error": self._sim.error}
        return obs, reward, terminated, truncated, {}

    def render(self) -> Optional[np.ndarray]:
        """With ``render_mode="rgb_array"``: the present state as a (H, W, 3)
        uint8 RGB array (``render_size`` = (W, H) px, default 480 × 480), a
        frame of ``hmauv plot``'s ``roll.gif`` drawn by the same code: the
        body axes x_b (red), y_b (green), z_b (blue) of the true attitude
        and, faint, the desired one, each thruster's force vector (orange,
        length ∝ thrust) at its mount, in a fixed view of the NED frame
        (north, east, up axes in m); caption t (s) and φ, θ, ψ (degrees).
        None without a render mode. About 10 ms a frame: render every k-th
        step for video."""
        if self.render_mode is None:
            return None
        w, h = self.render_size
        return self._sim.render(w, h)

    def sample_actions(self, n: int, seed: Optional[int] = None) -> np.ndarray:
        """``n`` random actions, (n, ``act_dim``) float32 uniform in [−1, 1)
        (each in ``action_space``), drawn in Rust (ChaCha8) in one call: the
        fast path for random-action loops, which ``action_space.sample()``
        (a Python call per action) would slow. The same
        ``seed`` gives the same array; None draws the seed from the
        environment's ``np_random`` (seeded by ``reset(seed=...)``).
        Use ``for a in env.sample_actions(n, seed): env.step(a)``."""
        if seed is None:
            seed = int(self.np_random.integers(0, _SEED_MAX))
        n, seed = _sample_args(n, seed)
        return self._sim.sample_actions(n, seed)

    @property
    def time_s(self) -> float:
        """The time of the next control instant, s."""
        return self._sim.time_s


class HmauvVectorEnv(VectorEnv):
    """``num_envs`` HM-AUVs stepped in Rust in one call (all cores, GIL
    released); each is an :class:`HmauvEnv` (same arguments). ``num_envs``
    is an int from 1 to ``MAX_NUM_ENVS`` (65,536; about 15 kB per vehicle).
    ``reset(seed=...)`` takes None, an int, or a list of ``num_envs`` ints
    or Nones (vehicle i then starts as vehicle i of a reset with
    ``seed[i]`` alone; None draws one). Autoreset in
    the same step (``AutoresetMode.SAME_STEP``): a vehicle whose episode
    ends starts its next one at once; its last observation is in
    ``infos["final_obs"]`` (masked by ``infos["_final_obs"]``), the run's
    error in ``infos["error"]``.
    """

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": 100,
        "autoreset_mode": AutoresetMode.SAME_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        scenario: Union[Scenario, PathLike, None] = None,
        *,
        control_period_s: Optional[float] = None,
        duration_s: Optional[float] = None,
        uncertainty: Union[Sweep, PathLike, None] = None,
        render_mode: Optional[str] = None,
        render_size: Tuple[int, int] = (480, 480),
        **options: Any,
    ) -> None:
        # First, before the scenario is even read: the cap is there to
        # refuse a batch before it takes the memory.
        n = _num_envs(num_envs)
        self.render_mode = _render_mode(render_mode)
        self.render_size = render_size
        sc, sw = _resolve(scenario, control_period_s, duration_s, uncertainty)
        self.scenario = sc
        self.num_envs = n
        self._sim = BatchSim(sc, self.num_envs, uncertainty=sw, **options)
        self.metadata = dict(type(self).metadata, render_fps=1.0 / self._sim.control_period_s)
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
        self,
        *,
        seed: Union[int, Sequence[Optional[int]], None] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        _check_options(options, "HmauvVectorEnv")
        np_random = gymnasium.utils.seeding.np_random
        if seed is None or isinstance(seed, int):
            if seed is not None or self._np_random is None:
                self._np_random, self._np_random_seed = np_random(seed)
            batch: Union[int, List[int]] = int(self._np_random.integers(0, _SEED_MAX))
        elif isinstance(seed, (list, tuple)):
            # As gymnasium.vector's SyncVectorEnv: one seed (or None) per
            # vehicle, each checked by Gymnasium's own np_random.
            if len(seed) != self.num_envs:
                raise ValueError(
                    "If seeds are passed as a list the length must match "
                    f"num_envs={self.num_envs} but got length={len(seed)}."
                )
            if self._np_random is None:
                self._np_random, self._np_random_seed = np_random(None)
            batch = []
            for i, k in enumerate(seed):
                if k is None:
                    batch.append(int(self._np_random.integers(0, _SEED_MAX)))
                    continue
                try:
                    rng, _ = np_random(k)
                except gymnasium.error.Error as e:
                    raise gymnasium.error.Error(f"seed[{i}]: {e}") from None
                batch.append(int(rng.integers(0, _SEED_MAX)))
        else:
            raise TypeError(
                "seed must be None, an int, or a list of num_envs ints or Nones, "
                f"got {type(seed).__name__}"
            )
        obs = self._sim.reset(batch).reshape(self.num_envs, self.obs_dim)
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


    def render(self) -> Optional[Tuple[np.ndarray, ...]]:
        """With ``render_mode="rgb_array"``: each vehicle's frame as
        :meth:`HmauvEnv.render` draws it, a tuple of ``num_envs`` (H, W, 3)
        uint8 arrays (about 10 ms each); None without a render mode.
        ``render_vehicle(i)`` draws one."""
        if self.render_mode is None:
            return None
        return tuple(self.render_vehicle(i) for i in range(self.num_envs))

    def render_vehicle(self, i: int) -> np.ndarray:
        """Vehicle ``i``'s frame (:meth:`HmauvEnv.render`), whatever the
        render mode."""
        w, h = self.render_size
        return self._sim.render(i, w, h)

    def sample_actions(self, n: int, seed: Optional[int] = None) -> np.ndarray:
        """``n`` steps of random actions for the whole batch, (n,
        ``num_envs``, ``act_dim``) float32 uniform in [−1, 1), drawn in Rust
        in one call (``actions[t]`` is in ``action_space``): the fast path
        for random-action loops. The same ``seed`` gives the same array;
        None draws it from the environment's generator (seeded by
        ``reset(seed=...)``)."""
        if seed is None:
            if self._np_random is None:
                self._np_random, self._np_random_seed = gymnasium.utils.seeding.np_random(None)
            seed = int(self._np_random.integers(0, _SEED_MAX))
        n, seed = _sample_args(n, seed)
        return self._sim.sample_actions(n, seed)


def _sample_args(n, seed):
    """``sample_actions``' arguments checked: ``n`` an int ≥ 0, ``seed`` an
    int in [0, 2**64) (a ValueError or TypeError naming the argument, not
    an OverflowError of the conversion)."""
    import numbers

    for name, value in (("n", n), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise TypeError(f"sample_actions: {name} must be an int, got {type(value).__name__}")
    if n < 0:
        raise ValueError(f"sample_actions: n must be >= 0, got {n}")
    if not 0 <= seed < 2**64:
        raise ValueError(f"sample_actions: seed must be in [0, 2**64), got {seed}")
    return int(n), int(seed)


def _render_mode(mode: Optional[str]) -> Optional[str]:
    """``render_mode``: None or ``"rgb_array"`` (another is refused, naming
    the accepted ones)."""
    if mode is not None and mode != "rgb_array":
        raise ValueError(f"render_mode must be None or 'rgb_array', got {mode!r}")
    return mode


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
