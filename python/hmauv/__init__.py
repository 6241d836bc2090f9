"""hmauv: the HM-AUV simulator (a Rust workspace) from Python.

The paper *Advancing the Control for a Highly Maneuverable Autonomous
Underwater Vehicle (HM-AUV)*: a 6-DOF vehicle M ν̇ + C(ν)ν + D(ν)ν + g(η) = τ
(paper Eq. 7-14, 21) with three tilting thrusters (allocation Eq. 17-20),
controlled by PID loops mapped through J(η)ᵀ (Eq. 15-16). Everything here
calls the Rust code the ``hmauv`` command runs; nothing is re-implemented.

* :class:`Vehicle`: M, M⁻¹, C(ν), D(ν), g(η), ν̇ on numpy arrays with a
  leading batch axis.
* :class:`Allocator`: ``exact``, ``constrained``, ``as_published``,
  ``paper_corrected`` on arrays of wrenches.
* :func:`load_scenario`, :func:`run`: a whole closed-loop run, the columns of
  the CLI's ``timeseries.csv`` as numpy arrays (bit for bit), the summary as a
  dict, a pandas DataFrame when pandas is installed.
* :func:`load_sweep`, :func:`sweep`: a seeded Monte Carlo sweep (or a shard
  of it) exactly as ``hmauv sweep`` runs it.
* :meth:`Vehicle.from_dict`, :meth:`Scenario.from_dict`,
  :meth:`Sweep.from_dict`: a study built in memory from dicts (the files'
  tables and keys, checked by the files' code), run by :func:`run` and
  :func:`sweep` and the environments as files are; ``to_toml()`` gives the
  text, ``save(dir)`` writes it and every file it holds for the CLI.
* :mod:`hmauv.gym`: Gymnasium environments (``hmauv/Spiral-v0``).

Errors are :class:`HmauvError` subclasses carrying the CLI's one-line
message: :class:`InputError` (a file), :class:`SetupError`,
:class:`AllocationError`, :class:`RunError`.
"""

from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np

from . import _hmauv
from ._hmauv import (
    ACT_DIM,
    CSV_HEADER,
    ESTIMATE_COLUMNS,
    OBS_DIM,
    AllocationError,
    Allocator,
    HmauvError,
    InputError,
    RunError,
    Scenario,
    SetupError,
    Sweep,
    Vehicle,
    dict_to_toml,
)

__all__ = [
    "ACT_DIM",
    "CSV_HEADER",
    "ESTIMATE_COLUMNS",
    "OBS_DIM",
    "AllocationError",
    "Allocator",
    "HmauvError",
    "InputError",
    "RunError",
    "RunResult",
    "Scenario",
    "SetupError",
    "Sweep",
    "SweepResult",
    "Vehicle",
    "data_path",
    "dict_to_toml",
    "figures",
    "load_scenario",
    "load_sweep",
    "load_vehicle",
    "run",
    "sweep",
]

#: A path argument: what Python's ``os`` functions take (``str``, ``bytes``
#: or an ``os.PathLike`` of either), for every function and class here.
PathLike = Union[str, bytes, "os.PathLike[str]", "os.PathLike[bytes]"]


def data_path(*parts: str) -> Path:
    """A path in the workspace the package was built from (its ``scenarios/``,
    ``vehicles/``, ``sweeps/``), e.g. ``data_path("scenarios", "spiral.toml")``.

    The environment variable ``HMAUV_HOME`` overrides the folder. The
    package knows its checkout only by the path it was built from: when
    the file is not there (the checkout moved or was removed since the
    package was built), :class:`InputError` says so and how to go on.
    """
    home = os.environ.get("HMAUV_HOME")
    root = Path(home or _hmauv.WORKSPACE_DIR)
    path = root.joinpath(*parts)
    if path.exists():
        return path
    instead = (
        "pass a file of your own instead (hmauv.load_scenario(\"path/to/spiral.toml\"), "
        "HmauvEnv(scenario=\"path/to/spiral.toml\")) or set HMAUV_HOME to a checkout of hmauv"
    )
    if home:
        where = f"HMAUV_HOME = {home} has no {Path(*parts)}"
    elif not root.is_dir():
        where = (
            f"this hmauv package was built from the checkout at {root}, which is no longer there"
        )
    else:
        where = (
            f"the checkout at {root} this hmauv package was built from has no {Path(*parts)} "
            "(moved or removed since?)"
        )
    raise InputError(f"{path}: bundled file not found: {where}; {instead}")


def load_vehicle(path: PathLike) -> Vehicle:
    """Loads and validates a vehicle file (a :data:`PathLike`); raises
    :class:`InputError`, or ``TypeError`` for another type of path."""
    return Vehicle.load(os.fspath(path))


def load_scenario(path: PathLike) -> Scenario:
    """Loads and validates a scenario file (a :data:`PathLike`); raises
    :class:`InputError`, or ``TypeError`` for another type of path."""
    return Scenario.load(os.fspath(path))


def load_sweep(path: PathLike) -> Sweep:
    """Loads and validates a sweep file and its scenario (a :data:`PathLike`);
    raises :class:`InputError`, or ``TypeError`` for another type of path."""
    return Sweep.load(os.fspath(path))


def _pandas():
    try:
        import pandas  # noqa: F401
    except ImportError:
        return None
    return pandas


class RunResult:
    """One run's output: what ``hmauv run`` writes, in memory.

    * ``columns``: dict of 1-D float64 arrays named as the CLI's
      ``timeseries.csv`` header (``t``, ``x`` … ``psi``, ``u`` … ``r``,
      ``x_d`` … ``psi_d``, ``tau_x`` … ``tau_n`` (applied), ``thrust_1..m``,
      ``tilt_1..m`` (m thrusters; ``CSV_HEADER`` is the three-thruster
      header), ``tau_cmd_x`` … ``tau_cmd_n``, ``e_phi``, ``e_theta``,
      ``e_psi``, and on the estimate ``x_hat`` … ``r_hat``, ``sigma_x`` …
      ``sigma_att_z``), one value per control period, SI units and
      radians; the same floats bit for bit. In every attitude mode the angles of η and
      η_d are continuous in time and ``e_*`` are the wrapped errors
      wrap(η_d − η).
    * ``summary``: ``summary.json`` as a dict (NaN as None, as in the file).
    * ``frame``: a pandas DataFrame of the columns, or None without pandas.
    """

    def __init__(self, data: np.ndarray, header: List[str], summary_json: str) -> None:
        self.data = data
        self.columns: Dict[str, np.ndarray] = {name: data[i] for i, name in enumerate(header)}
        self.summary: Dict[str, Any] = json.loads(summary_json)
        self.summary_json = summary_json

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def __len__(self) -> int:
        return self.data.shape[1]

    @property
    def frame(self):
        pd = _pandas()
        if pd is None:
            return None
        return pd.DataFrame(self.columns)

    def __repr__(self) -> str:
        return f"RunResult({self.summary.get('scenario')!r}, {len(self)} rows)"


def _scenario(s: Union[Scenario, PathLike]) -> Scenario:
    return s if isinstance(s, Scenario) else load_scenario(s)


def run(scenario: Union[Scenario, PathLike]) -> RunResult:
    """Runs a scenario (a :class:`Scenario` or a path) to its duration, as
    ``hmauv run FILE`` does, with the GIL released. Raises
    :class:`InputError` for files and :class:`RunError` when the run stops
    early (the CLI's message: file, time, state)."""
    data, header, summary = _hmauv.run_scenario(_scenario(scenario))
    return RunResult(data, header, summary)


def figures(scenario: Union[Scenario, PathLike], frame_step_s: float = 0.4) -> Dict[str, bytes]:
    """Runs a scenario and draws it as ``hmauv plot FILE`` does (GIL
    released): a dict from file name (``trajectory.png``, ``translation.svg``,
    ``actuators.png``, ``roll.gif``, ...) to its bytes, drawn by the same
    code as the report's figures. ``frame_step_s``: simulated seconds
    between the animation's frames (at most 1000 frames). Raises
    :class:`InputError`, :class:`RunError`, or ``ValueError`` for a bad
    frame step."""
    return dict(_hmauv.scenario_figures(_scenario(scenario), frame_step_s))


class SweepResult:
    """A sweep's (or shard's) output: what ``hmauv sweep`` writes, in memory.

    * ``csv``: the text of ``runs.csv`` (of ``runs-IIII-of-NNNN.csv`` for a
      shard: the header only in shard 0), byte for byte the CLI's.
    * ``columns``: that table by column (``run`` int, ``status`` and
      ``error`` str arrays, ``pass`` and each criterion's ``pass_NAME`` bool, the rest float64 with NaN where
      empty); empty for a shard other than 0 (no header), see ``rows``.
    * ``rows``: the CSV's records as lists of strings (no header).
    * ``summary``: ``summary.json`` as a dict; ``elapsed_s``: wall time.
    """

    def __init__(self, text: str, summary_json: str, elapsed_s: float) -> None:
        self.csv = text
        records = list(csv.reader(io.StringIO(text)))
        if records and records[0] and records[0][0] == "run":
            header, self.rows = records[0], records[1:]
        else:
            header, self.rows = [], records
        self.header: List[str] = header
        self.columns: Dict[str, np.ndarray] = {}
        if header:
            self.columns = _sweep_columns(header, self.rows)
        self.summary: Dict[str, Any] = json.loads(summary_json)
        self.elapsed_s = elapsed_s

    def __repr__(self) -> str:
        return f"SweepResult({self.summary.get('name')!r}, {len(self.rows)} runs)"


def _sweep_columns(header: List[str], rows: List[List[str]]) -> Dict[str, np.ndarray]:
    cols: Dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        vals = [r[j] for r in rows]
        if name == "run":
            cols[name] = np.array([int(v) for v in vals], dtype=np.int64)
        elif name in ("status", "error"):
            cols[name] = np.array(vals, dtype=object)
        elif name == "pass" or name.startswith("pass_"):
            # The joint verdict and each criterion's (`pass_NAME`).
            cols[name] = np.array([v == "true" for v in vals], dtype=bool)
        else:
            cols[name] = np.array([float(v) if v else np.nan for v in vals])
    return cols


def sweep(
    sweep: Union[Sweep, PathLike], shard: Optional[Tuple[int, int]] = None
) -> SweepResult:
    """Runs a sweep file (a :class:`Sweep` or a path), or shard ``(i, n)`` of
    it, as ``hmauv sweep FILE [--shard i/n]`` does: run k's draws depend only
    on (seed, k), shard i runs k = ⌊i·N/n⌋ … ⌊(i+1)·N/n⌋ − 1, in parallel on
    every core with the GIL released."""
    s = sweep if isinstance(sweep, Sweep) else load_sweep(sweep)
    text, summary, elapsed = _hmauv.run_sweep(s, shard)
    return SweepResult(text, summary, elapsed)
