"""Type stubs of the Rust extension ``hmauv._hmauv`` (PyO3).

Arrays: ν = [u v w p q r] (m/s, rad/s, body), τ = [X Y Z K M N] (N, N·m,
body), η = [x y z φ θ ψ] (m NED, rad zyx Euler). Methods that take them
accept any leading (batch) axes and broadcast a single row.
"""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

# What Python's `os` functions take; any other type raises their TypeError.
_Path = Union[str, bytes, PathLike[str], PathLike[bytes]]
_Arr = npt.ArrayLike
_F64 = npt.NDArray[np.float64]

CSV_HEADER: List[str]
"""The columns of ``timeseries.csv`` (``hmauv_scenarios::CSV_HEADER``)."""
ESTIMATE_COLUMNS: List[str]
"""The columns an estimated-state run appends (``hmauv_scenarios::ESTIMATE_COLUMNS``)."""
WORKSPACE_DIR: str
"""The workspace the extension was built from (compiled in: an installed
package keeps it after the checkout has moved; ``hmauv.data_path`` says so
when a bundled file is missing there, ``HMAUV_HOME`` overrides it)."""
OBS_BOUND: float
"""Bound of every observation component (1e6): the observation space is
±OBS_BOUND, and ``init_pose`` / ``init_nu`` are held to it."""
MAX_NUM_ENVS: int
"""The most vehicles of a ``BatchSim`` / ``HmauvVectorEnv``: 65,536. Each
takes about 15 kB once reset, so about 1 GB at the cap."""
OBS_DIM: int
"""Observation length of the environments on the HM-AUV's three tilting
thrusters (24); an environment's own is its ``obs_dim`` (18 + 2m)."""
ACT_DIM: int
"""Action length on the HM-AUV's three tilting thrusters (6); an
environment's own is its ``act_dim``."""

class HmauvError(Exception):
    """Base class of every error raised by hmauv."""

class InputError(HmauvError):
    """A vehicle, scenario, sweep or gains file was refused; the CLI's one-line message."""

class SetupError(HmauvError):
    """Parts of a set-up that do not fit together."""

class AllocationError(HmauvError):
    """An allocator refused its input or cannot be built."""

class RunError(HmauvError):
    """A closed-loop run stopped early (divergence, singularity, thruster stage)."""

class Vehicle:
    """A validated vehicle file with M = M_RB + M_A and M⁻¹ precomputed."""

    @staticmethod
    def load(path: _Path) -> Vehicle:
        """Loads and validates a vehicle TOML file; raises InputError."""
    @staticmethod
    def from_dict(d: Optional[Dict[str, Any]] = None, *, name: Optional[str] = None, **tables: Any) -> Vehicle:
        """A vehicle from a dict of the vehicle file's tables (or keyword
        tables), checked as the file ``<name>.toml``; InputError naming the
        key, TypeError for a value with no TOML form."""
    def to_toml(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def mass_kg(self) -> float: ...
    @property
    def m_rb(self) -> _F64:
        """M_RB (paper Eq. 8), 6×6."""
    @property
    def m_a(self) -> _F64:
        """M_A (paper Eq. 9), 6×6."""
    @property
    def mass_matrix(self) -> _F64:
        """M = M_RB + M_A (paper Eq. 7, 14), 6×6."""
    @property
    def mass_matrix_inverse(self) -> _F64:
        """M⁻¹, 6×6."""
    def acceleration(self, nu: _Arr, tau: _Arr, eta: Optional[_Arr] = None) -> _F64:
        """ν̇ = M⁻¹(τ − C(ν)ν − D(ν)ν − g(η)) (paper Eq. 14, 21; g Eq. 7), (..., 6)."""
    def coriolis(self, nu: _Arr) -> _F64:
        """C(ν) = C_RB(ν) + C_A(ν), skew-symmetric (Fossen 2021 Thm 3.2), (..., 6, 6)."""
    def damping(self, nu: _Arr) -> _F64:
        """D(ν) (paper Eq. 11-12), (..., 6, 6)."""
    def restoring(self, eta: _Arr) -> _F64:
        """g(η) (paper Eq. 7, Fossen 2021 Eq. 4.6), (..., 6)."""
    def forcing(self, nu: _Arr, eta: _Arr) -> _F64:
        """n(ν, η) = C(ν)ν + D(ν)ν + g(η) (paper Eq. 14), (..., 6)."""

class Allocator:
    """A thrust allocator (τ = B u): ``exact``, ``constrained``, ``as_published`` (Eq. 17-20
    as printed), ``paper_corrected``."""

    def __init__(self, kind: str, vehicle: Vehicle, control_period_s: float = 0.01) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def matrix(self) -> _F64:
        """The thrust configuration matrix B, 6×6."""
    def allocate(
        self, tau: _Arr, current_tilt: Optional[_Arr] = None
    ) -> Dict[str, Union[_F64, npt.NDArray[np.bool_], List[str]]]:
        """Allocates each wrench (..., 6): ``thrust_n`` (..., 3), ``tilt_rad`` (..., 3),
        ``produced`` (..., 6), ``status`` (list), ``limited`` (..., 3)."""

class Scenario:
    """A validated scenario file."""

    @staticmethod
    def load(path: _Path) -> Scenario: ...
    @staticmethod
    def from_dict(
        d: Dict[str, Any],
        files: Optional[Dict[str, Union[str, Vehicle]]] = None,
        base_dir: Optional[_Path] = None,
    ) -> Scenario:
        """A scenario from a dict of the scenario file's tables; the vehicle a
        path or a Vehicle (held as ``<vehicle name>.toml``); checked as the
        file ``<scenario name>.toml`` in ``base_dir``."""
    def to_toml(self) -> str: ...
    def save(self, dir: _Path, overwrite: bool = False) -> str:
        """Writes the scenario file and every file it holds; returns its path."""
    @property
    def held_files(self) -> List[Tuple[str, str]]: ...
    @property
    def base_dir(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def vehicle_file(self) -> str: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def control_period_s(self) -> float: ...
    @property
    def attitude(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def allocator(self) -> str: ...
    @property
    def actuators(self) -> str: ...
    def with_settings(
        self, *, duration_s: Optional[float] = None, control_period_s: Optional[float] = None
    ) -> Scenario:
        """The same scenario with another duration and/or control period (each
        finite and > 0 s; the period a whole multiple of ``dt_s``, the duration
        within ``max_integration_steps``). Raises ValueError naming the
        argument and its value when one is refused, InputError for anything
        else the file's checks refuse."""

class Sweep:
    """A validated sweep file and its base scenario."""

    @staticmethod
    def load(path: _Path) -> Sweep: ...
    @staticmethod
    def from_dict(
        d: Dict[str, Any],
        scenario: Union[Scenario, _Path, None] = None,
        files: Optional[Dict[str, Union[str, Vehicle]]] = None,
        base_dir: Optional[_Path] = None,
    ) -> Sweep:
        """A sweep from a dict of the sweep file's tables; its scenario a
        Scenario (held as ``<scenario name>.toml``) or a path."""
    def to_toml(self) -> str: ...
    def save(self, dir: _Path, overwrite: bool = False) -> str:
        """Writes the sweep file and every file its scenario holds; returns its path."""
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def runs(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def scenario(self) -> Scenario: ...

def dict_to_toml(d: Dict[str, Any]) -> str:
    """The TOML text a dict of tables stands for (TypeError naming the key path
    of a value with no TOML form)."""

def scenario_figures(scenario: Scenario, frame_step_s: float = ...) -> List[Tuple[str, bytes]]: ...
def run_scenario(scenario: Scenario) -> Tuple[_F64, List[str], str]:
    """The time series (columns, rows), its header (CSV_HEADER for three
    thrusters on the truth; m thrusters' columns, and on the estimate the
    18 estimate columns after them, otherwise) and summary.json's text."""

def run_sweep(sweep: Sweep, shard: Optional[Tuple[int, int]] = None) -> Tuple[str, str, float]:
    """runs.csv's text, summary.json's text and the wall time, s."""

class Sim:
    """One vehicle of the environment (see hmauv.gym). ``wrench_scale``,
    ``weights``, ``init_pose``, ``init_nu``: six values each, finite and ≥ 0
    (ValueError naming the entry); ``init_pose`` / ``init_nu`` also held to
    the observation space, |η_d(0)ᵢ| + init_pose[i] ≤ OBS_BOUND and |ν₀ᵢ| +
    init_nu[i] ≤ OBS_BOUND (ValueError naming the entry and its bound)."""

    def __init__(
        self,
        scenario: Scenario,
        *,
        action: str = "thrusters",
        wrench_scale: Sequence[float] = ...,
        weights: Sequence[float] = ...,
        effort_weight: float = 0.01,
        divergence_penalty: float = 100.0,
        init_pose: Sequence[float] = ...,
        init_nu: Sequence[float] = ...,
        uncertainty: Optional[Sweep] = None,
        allocator: Optional[str] = None,
        observe: str = "truth",
    ) -> None: ...
    def reset(self, seed: int) -> _F64: ...
    def step(self, action: _Arr) -> Tuple[_F64, float, bool, bool]:
        """One control period; ValueError for a wrong shape or a non-finite
        entry (naming its index)."""
    @property
    def error(self) -> Optional[str]: ...
    @property
    def time_s(self) -> float: ...
    @property
    def control_period_s(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def act_dim(self) -> int: ...
    def sample_actions(self, n: int, seed: int) -> npt.NDArray[np.float32]:
        """(n, act_dim) float32 uniform in [−1, 1), ChaCha8 stream 2⁶³ of seed."""
    def render(self, width: int = 480, height: int = 480) -> npt.NDArray[np.uint8]:
        """The present state as a frame of roll.gif, (height, width, 3) uint8."""

class BatchSim:
    """N vehicles stepped in one call (see hmauv.gym.HmauvVectorEnv): 1 ≤ n ≤
    MAX_NUM_ENVS (ValueError before anything is built); the other arguments
    as ``Sim``'s."""

    def __init__(
        self,
        scenario: Scenario,
        n: int,
        *,
        action: str = "thrusters",
        wrench_scale: Sequence[float] = ...,
        weights: Sequence[float] = ...,
        effort_weight: float = 0.01,
        divergence_penalty: float = 100.0,
        init_pose: Sequence[float] = ...,
        init_nu: Sequence[float] = ...,
        uncertainty: Optional[Sweep] = None,
        allocator: Optional[str] = None,
        observe: str = "truth",
    ) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def control_period_s(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def act_dim(self) -> int: ...
    def reset(self, seed: Union[int, Sequence[int]]) -> _F64:
        """Vehicle i's first episode from (seed, i), or from (seed[i], i) with
        a list of n seeds."""
    def step(
        self, actions: _Arr
    ) -> Tuple[_F64, _F64, npt.NDArray[np.bool_], npt.NDArray[np.bool_], _F64]:
        """One control period for each vehicle, ``actions`` (n, act_dim);
        ValueError for a wrong shape or a non-finite entry (naming the
        environment and the action component)."""
    def seed_of(self, i: int) -> int: ...
    def sample_actions(self, n: int, seed: int) -> npt.NDArray[np.float32]:
        """(n, num_envs, act_dim) float32 uniform in [−1, 1)."""
    def render(self, i: int, width: int = 480, height: int = 480) -> npt.NDArray[np.uint8]:
        """Vehicle i's present state as a frame of roll.gif, (height, width, 3) uint8."""
    @property
    def errors(self) -> List[Optional[str]]: ...
