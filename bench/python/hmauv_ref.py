#!/usr/bin/env python3
"""Reference implementation of ONE hmauv closed loop in Python + numpy.

Cross-implementation check: the same closed loop as the Rust
`hmauv run` (crates/scenarios/src/runner.rs), written again from the same
equations, reading the same vehicle and scenario TOML files, so that the two
trajectories can be compared (compare.py) and timed (speed.py).

Supported (anything else is refused with a message naming the file and field):

* trajectory  `log_spiral` (paper Eq. 22, with the Rust file's defaults)
* controller  `pid`: law `corrected` (Eq. 15-16 with the K_d term) or
  `as_published_eq16`; derivative `tracking` (e_dot = eta_d_dot - J nu) or
  `paper_eq15` (e_dot = -J nu); gains `pole_placement`
  (K_p = m w^2 (1 + 2 z/a), K_i = m w^3/a, K_d = m w (2 z + 1/a) - d),
  `explicit` or `file`; optional `integral_limit` clamp (forward-Euler
  integral I_{k+1} = clamp(I_k + e_k T_c), used from the next call on)
* allocation  `exact` (u = B^-1 tau, polar form f = sqrt(a^2 + b^2),
  alpha = atan2)
  or `none` (tau applied as commanded); actuators `ideal` (tau = B u(cmd))
  or `dynamic` (exact first-order thrust lag, saturation, rate-limited
  servo with wrapping)
* simulation  `rk4` or `euler`; `euler` (12-state, eta = [p; Theta]) or
  `quaternion` (13-state, renormalised after every step) attitude;
  `initial = "at_rest"`; `coriolis = "skew_symmetric"`; no current
* zero-order hold: the wrench is held over the control period T_c while
  T_c/h integration steps run; time is t = k h from an integer index.

Floating point: the Rust code is mirrored operation by operation where the
order matters, so that the two implementations agree to the last bit or
close to it:

* every matrix-vector product is summed column by column,
  y = ((A[:,0] x0 + A[:,1] x1) + A[:,2] x2) + ..., which is what nalgebra's
  gemv does for fixed-size matrices; numpy's `A @ x` (BLAS, other order and
  FMA) is NOT used. `np.add.reduce(A.T * x[:, None], axis=0)` reduces over
  the leading axis row by row in that order (checked by `_self_test`).
* M^-1 is computed with nalgebra's Cholesky algorithm and its two triangular
  solves, B^-1 with nalgebra's LU with partial pivoting and its solves, in
  pure Python, so both inverses are the same bits as in Rust.
* sin, cos, exp, atan2, asin, sqrt are libm's through the math module, as in
  Rust's std. (Should hypot come back: Python's math.hypot is not libm's and
  differs in ~0.2 % of last bits; `hypot` below calls libm through numpy.)
* f64::round (half away from zero) is emulated; Python's round() is
  half-to-even.

Run:  python3 hmauv_ref.py SCENARIO.toml --out DIR   (writes DIR/timeseries.csv)
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

TAU = math.tau
PI = math.pi

# Same header, same order as crates/scenarios/src/output.rs CSV_HEADER.
CSV_HEADER = [
    "t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r", "x_d", "y_d", "z_d",
    "phi_d", "theta_d", "psi_d", "tau_x", "tau_y", "tau_z", "tau_k", "tau_m", "tau_n",
    "thrust_1", "thrust_2", "thrust_3", "tilt_1", "tilt_2", "tilt_3", "tau_cmd_x", "tau_cmd_y",
    "tau_cmd_z", "tau_cmd_k", "tau_cmd_m", "tau_cmd_n", "e_phi", "e_theta", "e_psi",
]

# T(Theta) is refused when |cos theta| < sin(1 mrad) (crates/model/src/frames.rs).
PITCH_SINGULARITY_MARGIN_RAD = 1.0e-3
MAX_CONDITION_NUMBER = 1.0e10
THRUSTER_NAMES = ("right", "left", "tail")


class RefError(Exception):
    """Bad or unsupported input, or a run that stopped (message says why)."""


# --------------------------------------------------------------------------
# Scalar helpers mirroring Rust's f64 methods
# --------------------------------------------------------------------------

def rust_round(x: float) -> float:
    """f64::round: nearest integer, half-way cases away from zero."""
    if not math.isfinite(x):
        return x
    t = float(math.trunc(x))
    if abs(x - t) >= 0.5:
        t += math.copysign(1.0, x)
    return t


def wrap_angle(a: float) -> float:
    """frames::wrap_angle: a - 2 pi round(a / 2 pi), then -pi moved to +pi."""
    w = a - TAU * rust_round(a / TAU)
    if w <= -PI:
        w += TAU
    return w


def clamp(x: float, lo: float, hi: float) -> float:
    """f64::clamp (NaN stays NaN)."""
    if x < lo:
        return lo
    if x > hi:
        return hi
    return x


def mv3(a, v):
    """3x3 (row-major 9-tuple) times 3-vector, nalgebra's column order."""
    v0, v1, v2 = v
    return (
        a[0] * v0 + a[1] * v1 + a[2] * v2,
        a[3] * v0 + a[4] * v1 + a[5] * v2,
        a[6] * v0 + a[7] * v1 + a[8] * v2,
    )


def mv3t(a, v):
    """(3x3)^T times 3-vector: y_i = sum_j a[j][i] v_j, j in order."""
    v0, v1, v2 = v
    return (
        a[0] * v0 + a[3] * v1 + a[6] * v2,
        a[1] * v0 + a[4] * v1 + a[7] * v2,
        a[2] * v0 + a[5] * v1 + a[8] * v2,
    )


def cross3(a, b):
    """nalgebra cross: [ay bz - az by, az bx - ax bz, ax by - ay bx]."""
    ax, ay, az = a
    bx, by, bz = b
    return (ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx)


def mv(at: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A x with `at` = A^T (C-contiguous): y = sum_j A[:, j] x_j, summed in j
    order like nalgebra's gemv (np.add.reduce over axis 0 adds the rows of
    at * x[:, None] one after the other)."""
    return np.add.reduce(at * x[:, None], axis=0)


# Index arrays for the three cross products of C(nu) nu, (a x b) with
# (a, b) = (v2, p1), (v1, p1), (v2, p2), nu = [v1; v2], p = M nu = [p1; p2]:
# component i of a x b is a[i+1] b[i+2] - a[i+2] b[i+1] (indices mod 3).
_CA1 = np.array([4, 5, 3, 1, 2, 0, 4, 5, 3], dtype=np.intp)
_CB2 = np.array([2, 0, 1, 2, 0, 1, 5, 3, 4], dtype=np.intp)
_CA2 = np.array([5, 3, 4, 2, 0, 1, 5, 3, 4], dtype=np.intp)
_CB1 = np.array([1, 2, 0, 1, 2, 0, 4, 5, 3], dtype=np.intp)


# --------------------------------------------------------------------------
# nalgebra's Cholesky inverse and LU inverse, in pure Python (one-time)
# --------------------------------------------------------------------------

def na_cholesky_inverse(m_rows):
    """M^-1 exactly as `Matrix6::cholesky().inverse()` computes it
    (nalgebra 0.35 linalg/cholesky.rs and solve.rs); None if not PD."""
    n = len(m_rows)
    a = [list(map(float, r)) for r in m_rows]
    for j in range(n):
        for k in range(j):
            factor = -a[j][k]
            for r in range(j, n):
                a[r][j] = factor * a[r][k] + a[r][j]
        diag = a[j][j]
        if diag == 0.0 or not (diag > 0.0):
            return None
        denom = math.sqrt(diag)
        a[j][j] = denom
        for r in range(j + 1, n):
            a[r][j] = a[r][j] / denom
    inv = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for c in range(n):
        b = [inv[r][c] for r in range(n)]
        # L y = b (solve_lower_triangular_unchecked_mut)
        for i in range(n):
            coeff = b[i] / a[i][i]
            b[i] = coeff
            for r in range(i + 1, n):
                b[r] = (-coeff) * a[r][i] + b[r]
        # L^T x = y (ad_solve_lower_triangular_unchecked_mut, dot from 0)
        for i in reversed(range(n)):
            dot = 0.0
            for r in range(i + 1, n):
                dot += a[r][i] * b[r]
            b[i] = (b[i] - dot) / a[i][i]
        for r in range(n):
            inv[r][c] = b[r]
    return inv


def na_lu_inverse(b_rows):
    """B^-1 exactly as `Matrix6::lu().try_inverse()` (partial pivoting,
    nalgebra 0.35 linalg/lu.rs); None if singular."""
    n = len(b_rows)
    m = [list(map(float, r)) for r in b_rows]
    perms = []
    for i in range(n):
        piv, best = i, abs(m[i][i])
        for r in range(i + 1, n):
            if abs(m[r][i]) > best:
                piv, best = r, abs(m[r][i])
        diag = m[piv][i]
        if diag == 0.0:
            continue
        if piv != i:
            perms.append((i, piv))
            for c in range(i):
                m[i][c], m[piv][c] = m[piv][c], m[i][c]
            # gauss_step_swap
            inv_diag = 1.0 / diag
            m[i][i], m[piv][i] = m[piv][i], m[i][i]
            for r in range(i + 1, n):
                m[r][i] = m[r][i] * inv_diag
            for k in range(i + 1, n):
                m[i][k], m[piv][k] = m[piv][k], m[i][k]
                pr = m[i][k]
                for r in range(i + 1, n):
                    m[r][k] = (-pr) * m[r][i] + m[r][k]
        else:
            inv_diag = 1.0 / diag
            for r in range(i + 1, n):
                m[r][i] = m[r][i] * inv_diag
            for k in range(i + 1, n):
                pr = m[i][k]
                for r in range(i + 1, n):
                    m[r][k] = (-pr) * m[r][i] + m[r][k]
    out = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for (i1, i2) in perms:
        out[i1], out[i2] = out[i2], out[i1]
    for c in range(n):
        b = [out[r][c] for r in range(n)]
        for i in range(n - 1):  # unit lower (diag = 1)
            coeff = b[i] / 1.0
            for r in range(i + 1, n):
                b[r] = (-coeff) * m[r][i] + b[r]
        for i in reversed(range(n)):  # upper
            d = m[i][i]
            if d == 0.0:
                return None
            coeff = b[i] / d
            b[i] = coeff
            for r in range(i):
                b[r] = (-coeff) * m[r][i] + b[r]
        for r in range(n):
            out[r][c] = b[r]
    return out


# --------------------------------------------------------------------------
# Inputs
# --------------------------------------------------------------------------

def _load_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except OSError as e:
        raise RefError(f"{path}: cannot read: {e}") from e
    except tomllib.TOMLDecodeError as e:
        raise RefError(f"{path}: {e}") from e


def _keys(file, table: dict, prefix: str, allowed):
    for k in table:
        if k not in allowed:
            raise RefError(f"{file}: {prefix}{k}: unknown field, expected one of {', '.join(allowed)}")


def _req(file, table: dict, key: str, prefix: str):
    if key not in table:
        raise RefError(f"{file}: {prefix}{key}: missing field")
    return table[key]


def _num(file, field_name, x) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise RefError(f"{file}: {field_name}: must be a number, got {x!r}")
    x = float(x)
    return x


def _vec(file, field_name, x, n) -> list:
    if not isinstance(x, list) or len(x) != n:
        raise RefError(f"{file}: {field_name}: must be an array of {n} numbers, got {x!r}")
    return [_num(file, f"{field_name}[{i}]", v) for i, v in enumerate(x)]


def _unsupported(file, field_name, value, supported):
    raise RefError(
        f"{file}: {field_name} = {value!r} is not supported by the numpy reference "
        f"(supported: {supported})"
    )


@dataclass
class Vehicle:
    """Vehicle file (crates/model/src/params.rs) with M, M^-1, damping, g."""
    file: str
    m: np.ndarray  # M = M_RB + M_A (6x6)
    m_t: np.ndarray  # M^T (for column-order products)
    m_inv_t: np.ndarray  # (M^-1)^T
    lin: np.ndarray  # positive linear damping magnitudes
    quad: np.ndarray  # positive quadratic damping magnitudes
    weight_n: float
    buoyancy_n: float
    cg: tuple
    cb: tuple
    g_vanishes: bool
    thrusters: dict | None
    linear_file: list = field(default_factory=list)


def load_vehicle(path: Path) -> Vehicle:
    file = str(path)
    doc = _load_toml(path)
    _keys(file, doc, "", ["vehicle", "rigid_body", "hydrostatics", "added_mass", "damping", "thrusters"])
    vinfo = _req(file, doc, "vehicle", "")
    _keys(file, vinfo, "vehicle.", ["name", "description"])
    rb = _req(file, doc, "rigid_body", "")
    _keys(file, rb, "rigid_body.", ["mass_kg", "cg_m", "inertia_kg_m2"])
    mass = _num(file, "rigid_body.mass_kg", _req(file, rb, "mass_kg", "rigid_body."))
    if not (math.isfinite(mass) and mass > 0.0):
        raise RefError(f"{file}: rigid_body.mass_kg: must be finite and positive, got {mass}")
    cg = _vec(file, "rigid_body.cg_m", rb.get("cg_m", [0.0, 0.0, 0.0]), 3)
    inr = _req(file, rb, "inertia_kg_m2", "rigid_body.")
    _keys(file, inr, "rigid_body.inertia_kg_m2.", ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"])
    ixx, iyy, izz = (_num(file, f"rigid_body.inertia_kg_m2.{k}", _req(file, inr, k, "rigid_body.inertia_kg_m2."))
                     for k in ("ixx", "iyy", "izz"))
    ixy, ixz, iyz = (_num(file, f"rigid_body.inertia_kg_m2.{k}", inr.get(k, 0.0)) for k in ("ixy", "ixz", "iyz"))
    for k, v in (("ixx", ixx), ("iyy", iyy), ("izz", izz)):
        if not (math.isfinite(v) and v > 0.0):
            raise RefError(f"{file}: rigid_body.inertia_kg_m2.{k}: principal moment must be positive, got {v}")
    hs = doc.get("hydrostatics", {})
    _keys(file, hs, "hydrostatics.", ["gravity_m_s2", "buoyancy_n", "cb_m"])
    g = _num(file, "hydrostatics.gravity_m_s2", hs.get("gravity_m_s2", 9.81))
    weight = mass * g
    buoy = _num(file, "hydrostatics.buoyancy_n", hs["buoyancy_n"]) if "buoyancy_n" in hs else weight
    cb = _vec(file, "hydrostatics.cb_m", hs["cb_m"], 3) if "cb_m" in hs else list(cg)
    am = _req(file, doc, "added_mass", "")
    _keys(file, am, "added_mass.", ["derivatives"])
    der = _req(file, am, "derivatives", "added_mass.")
    if not isinstance(der, list) or len(der) != 6:
        raise RefError(f"{file}: added_mass.derivatives: must be 6 rows of 6 numbers")
    d = [_vec(file, f"added_mass.derivatives[{i}]", row, 6) for i, row in enumerate(der)]
    scale = max(max(abs(v) for v in row) for row in d) or 2.2250738585072014e-308
    for i in range(6):
        for j in range(i + 1, 6):
            if abs(d[i][j] - d[j][i]) > 1e-9 * scale:
                raise RefError(f"{file}: added_mass.derivatives[{i}][{j}]: added mass must be symmetric")
    dmp = _req(file, doc, "damping", "")
    _keys(file, dmp, "damping.", ["linear", "quadratic"])
    lin_f = _vec(file, "damping.linear", _req(file, dmp, "linear", "damping."), 6)
    quad_f = _vec(file, "damping.quadratic", _req(file, dmp, "quadratic", "damping."), 6)
    for name, arr in (("damping.linear", lin_f), ("damping.quadratic", quad_f)):
        for i, x in enumerate(arr):
            if x > 0.0 or not math.isfinite(x):
                raise RefError(f"{file}: {name}[{i}]: hydrodynamic damping derivative must be <= 0, got {x}")

    # M_RB (mass.rs m_rb): [[m I, -m S(r_g)], [m S(r_g), I_b]]; S(l) * m
    xg, yg, zg = cg
    skew = [[0.0, -zg, yg], [zg, 0.0, -xg], [-yg, xg, 0.0]]
    s = [[skew[i][j] * mass for j in range(3)] for i in range(3)]
    ib = [[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]]
    m_rb = [[0.0] * 6 for _ in range(6)]
    for i in range(3):
        m_rb[i][i] = 1.0 * mass
        for j in range(3):
            m_rb[i][3 + j] = -s[i][j]
            m_rb[3 + i][j] = s[i][j]
            m_rb[3 + i][3 + j] = ib[i][j]
    m_a = [[-d[i][j] for j in range(6)] for i in range(6)]
    m_rows = [[m_rb[i][j] + m_a[i][j] for j in range(6)] for i in range(6)]
    m_inv = na_cholesky_inverse(m_rows)
    if m_inv is None:
        raise RefError(f"{file}: added_mass.derivatives: M = M_RB + M_A is not positive-definite")
    m_np = np.array(m_rows)
    return Vehicle(
        file=file,
        m=m_np,
        m_t=np.ascontiguousarray(m_np.T),
        m_inv_t=np.ascontiguousarray(np.array(m_inv).T),
        lin=-np.array(lin_f),
        quad=-np.array(quad_f),
        weight_n=weight,
        buoyancy_n=buoy,
        cg=tuple(cg),
        cb=tuple(cb),
        # restoring.rs vanishes(): exact comparison on purpose
        g_vanishes=(weight == buoy and tuple(cg) == tuple(cb)),
        thrusters=doc.get("thrusters"),
        linear_file=lin_f,
    )


@dataclass
class Thruster:
    position: tuple
    basis: tuple
    thrust_max_n: float
    thrust_min_n: float
    tilt_range: tuple | None
    tilt_rate_max: float
    time_constant: float


@dataclass
class Layout:
    thrusters: list
    b: np.ndarray
    b_t: np.ndarray
    b_inv_t: np.ndarray


_BASIS = {
    "x": ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0)),
    "y": ((1.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "z": ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
}
_THRUSTER_KEYS = ["position_m", "tilt_axis", "thrust_max_n", "thrust_min_n", "tilt_range_rad",
                  "tilt_rate_max_rad_s", "thrust_time_constant_s"]


_LIST_KEYS = ["name", "kind", "position_m", "tilt_axis", "zero_direction", "thrust_max_n", "thrust_min_n",
              "tilt_range_rad", "tilt_rate_max_rad_s", "thrust_time_constant_s"]


def _unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n + 0.0 for x in v)


def _entries(file, t):
    """(prefix, table, basis) of each of the three tilting thrusters: the
    [[thrusters.thruster]] list (e_a = zero_direction, e_b = tilt_axis x
    e_a, both normalised; layout/file.rs) or the first files' named tables
    (the basis of their tilt_axis letter)."""
    if "thruster" in t:
        _keys(file, t, "thrusters.", ["thruster"])
        entries = t["thruster"]
        if not isinstance(entries, list) or len(entries) != 3:
            raise RefError(f"{file}: thrusters.thruster: the reference covers three tilting thrusters")
        out = []
        for i, s in enumerate(entries):
            pre = f"thrusters.thruster[{i}]."
            _keys(file, s, pre, _LIST_KEYS)
            if s.get("kind") != "tilting":
                raise RefError(f"{file}: {pre}kind: the reference covers tilting thrusters only")
            k = _unit(_vec(file, pre + "tilt_axis", _req(file, s, "tilt_axis", pre), 3))
            ea = _unit(_vec(file, pre + "zero_direction", _req(file, s, "zero_direction", pre), 3))
            eb = tuple(x + 0.0 for x in cross3(k, ea))
            out.append((pre, s, (ea, eb)))
        return out
    _keys(file, t, "thrusters.", list(THRUSTER_NAMES))
    out = []
    for name in THRUSTER_NAMES:
        pre = f"thrusters.{name}."
        s = _req(file, t, name, "thrusters.")
        _keys(file, s, pre, _THRUSTER_KEYS)
        axis = _req(file, s, "tilt_axis", pre)
        if axis not in _BASIS:
            raise RefError(f"{file}: {pre}tilt_axis: must be \"x\", \"y\" or \"z\", got {axis!r}")
        out.append((pre, s, _BASIS[axis]))
    return out


def load_layout(veh: Vehicle) -> Layout:
    file = veh.file
    t = veh.thrusters
    if t is None:
        raise RefError(f"{file}: thrusters: missing [thrusters] table")
    specs = []
    for pre, s, basis in _entries(file, t):
        pos = tuple(_vec(file, pre + "position_m", _req(file, s, "position_m", pre), 3))
        fmax = _num(file, pre + "thrust_max_n", _req(file, s, "thrust_max_n", pre))
        fmin = _num(file, pre + "thrust_min_n", _req(file, s, "thrust_min_n", pre))
        rate = _num(file, pre + "tilt_rate_max_rad_s", _req(file, s, "tilt_rate_max_rad_s", pre))
        tc = _num(file, pre + "thrust_time_constant_s", _req(file, s, "thrust_time_constant_s", pre))
        rng = None
        if "tilt_range_rad" in s:
            lo, hi = _vec(file, pre + "tilt_range_rad", s["tilt_range_rad"], 2)
            if not (lo < hi and hi - lo < TAU):
                raise RefError(f"{file}: {pre}tilt_range_rad: needs lo < hi and hi - lo < 2 pi, got [{lo}, {hi}]")
            rng = (lo, hi)
        if not (math.isfinite(fmax) and fmax > 0.0):
            raise RefError(f"{file}: {pre}thrust_max_n: must be finite and positive, got {fmax}")
        if not (math.isfinite(fmin) and fmin <= 0.0):
            raise RefError(f"{file}: {pre}thrust_min_n: must be finite and <= 0, got {fmin}")
        if not (rate > 0.0):
            raise RefError(f"{file}: {pre}tilt_rate_max_rad_s: must be positive, got {rate}")
        if not (math.isfinite(tc) and tc >= 0.0):
            raise RefError(f"{file}: {pre}thrust_time_constant_s: must be finite and >= 0, got {tc}")
        specs.append(Thruster(pos, basis, fmax, fmin, rng, rate, tc))
    # Fossen 2021 Eq. 11.7: B[:, 2i+k] = [e; r x e]
    b = [[0.0] * 6 for _ in range(6)]
    for i, sp in enumerate(specs):
        for k, e in enumerate(sp.basis):
            mom = cross3(sp.position, e)
            col = 2 * i + k
            for j in range(3):
                b[j][col] = e[j]
                b[j + 3][col] = mom[j]
    b_np = np.array(b)
    sv = np.linalg.svd(b_np, compute_uv=False)
    cond = sv.max() / sv.min() if sv.min() > 0.0 else math.inf
    if not (cond <= MAX_CONDITION_NUMBER):
        raise RefError(f"{file}: thrusters: configuration matrix B is singular (condition number {cond:.3e})")
    b_inv = na_lu_inverse(b)
    if b_inv is None:
        raise RefError(f"{file}: thrusters: configuration matrix B is singular")
    return Layout(specs, b_np, np.ascontiguousarray(b_np.T), np.ascontiguousarray(np.array(b_inv).T))


@dataclass
class Config:
    file: str
    vehicle: Vehicle
    layout: Layout | None
    # trajectory (log spiral)
    omega: float
    decay: float
    dive: float
    roll_amp: float
    pitch_amp: float
    yaw_rate: float
    # simulation
    integrator: str
    dt_s: float
    control_period_s: float
    attitude: str
    max_position_error_m: float
    max_speed: float
    duration_s: float
    # controller
    kp: list
    ki: list
    kd: list
    law: str
    derivative: str
    integral_limit: list | None
    # allocation
    allocator: str
    actuators: str


def pole_placement(file, veh: Vehicle, w: float, z: float, a: float):
    """gains.rs PidGains::pole_placement, same operation order."""
    for name, v in (("omega_n_rad_s", w), ("zeta", z), ("integral_ratio", a)):
        if not (math.isfinite(v) and v > 0.0):
            raise RefError(f"{file}: controller.gains.{name} = {v} must be finite and > 0")
    kp, ki, kd = [0.0] * 6, [0.0] * 6, [0.0] * 6
    for i in range(6):
        mi = float(veh.m[i, i])
        di = float(veh.lin[i])
        wanted = mi * w * (2.0 * z + 1.0 / a)
        k_d = wanted - di
        if k_d < 0.0:
            raise RefError(f"{file}: pole placement: DOF {i}: K_d = {k_d} < 0 (linear damping {di} exceeds {wanted})")
        kp[i] = mi * w * w * (1.0 + 2.0 * z / a)
        ki[i] = mi * w * w * w / a
        kd[i] = k_d
    return kp, ki, kd


def load_scenario(path: Path) -> Config:
    path = Path(path)
    file = str(path)
    doc = _load_toml(path)
    _keys(file, doc, "", ["scenario", "trajectory", "simulation", "controller", "allocation", "current", "open_loop"])
    if "open_loop" in doc:
        _unsupported(file, "open_loop", "[open_loop]", "closed loop with controller.kind = \"pid\"")
    cur = doc.get("current", {"kind": "none"})
    if cur.get("kind", "none") != "none":
        _unsupported(file, "current.kind", cur.get("kind"), "\"none\"")
    sc = _req(file, doc, "scenario", "")
    _keys(file, sc, "scenario.", ["name", "description", "vehicle", "duration_s", "transient_s"])
    duration = _num(file, "scenario.duration_s", _req(file, sc, "duration_s", "scenario."))
    if not (math.isfinite(duration) and duration > 0.0):
        raise RefError(f"{file}: scenario.duration_s: must be finite and > 0, got {duration}")
    vpath = path.parent / _req(file, sc, "vehicle", "scenario.")
    veh = load_vehicle(vpath)

    tr = _req(file, doc, "trajectory", "")
    if tr.get("kind") != "log_spiral":
        _unsupported(file, "trajectory.kind", tr.get("kind"), "\"log_spiral\"")
    _keys(file, tr, "trajectory.", ["kind", "omega_rad_s", "decay_per_s", "dive_rate_m_s", "roll_amplitude_rad",
                                    "pitch_amplitude_rad", "yaw_rate_rad_s"])
    tnum = lambda k, d: _num(file, f"trajectory.{k}", tr.get(k, d) if d is not None else _req(file, tr, k, "trajectory."))
    omega = tnum("omega_rad_s", None)
    decay = tnum("decay_per_s", 0.01)
    dive = tnum("dive_rate_m_s", 0.25)
    roll_amp = tnum("roll_amplitude_rad", PI)
    pitch_amp = tnum("pitch_amplitude_rad", PI / 3.0)
    yaw_rate = tnum("yaw_rate_rad_s", 0.25)
    for k, v in (("omega_rad_s", omega), ("decay_per_s", decay), ("dive_rate_m_s", dive),
                 ("roll_amplitude_rad", roll_amp), ("pitch_amplitude_rad", pitch_amp), ("yaw_rate_rad_s", yaw_rate)):
        if not math.isfinite(v):
            raise RefError(f"{file}: trajectory.{k}: must be finite, got {v}")

    sim = doc.get("simulation", {})
    _keys(file, sim, "simulation.", ["integrator", "dt_s", "control_period_s", "attitude", "initial", "coriolis",
                                     "max_position_error_m", "max_speed"])
    integrator = sim.get("integrator", "rk4")
    if integrator not in ("rk4", "euler"):
        _unsupported(file, "simulation.integrator", integrator, "\"rk4\", \"euler\"")
    attitude = sim.get("attitude", "euler")
    if attitude not in ("euler", "quaternion"):
        _unsupported(file, "simulation.attitude", attitude, "\"euler\", \"quaternion\"")
    if sim.get("initial", "at_rest") != "at_rest":
        _unsupported(file, "simulation.initial", sim.get("initial"), "\"at_rest\"")
    if sim.get("coriolis", "skew_symmetric") != "skew_symmetric":
        _unsupported(file, "simulation.coriolis", sim.get("coriolis"), "\"skew_symmetric\"")
    dt = _num(file, "simulation.dt_s", sim.get("dt_s", 0.001))
    tc = _num(file, "simulation.control_period_s", sim.get("control_period_s", 0.01))
    maxpos = _num(file, "simulation.max_position_error_m", sim.get("max_position_error_m", 1000.0))
    maxspd = _num(file, "simulation.max_speed", sim.get("max_speed", 100.0))
    for k, v in (("dt_s", dt), ("control_period_s", tc), ("max_position_error_m", maxpos), ("max_speed", maxspd)):
        if not (math.isfinite(v) and v > 0.0):
            raise RefError(f"{file}: simulation.{k}: must be finite and > 0, got {v}")
    ratio = tc / dt
    if abs(ratio - rust_round(ratio)) > 1e-9 * ratio or rust_round(ratio) < 1.0:
        raise RefError(f"{file}: simulation.control_period_s: must be a whole multiple of dt_s = {dt} s, got {tc} s")

    ctl = _req(file, doc, "controller", "")
    if ctl.get("kind") != "pid":
        _unsupported(file, "controller.kind", ctl.get("kind"), "\"pid\"")
    _keys(file, ctl, "controller.", ["kind", "gains", "law", "derivative", "integral_limit"])
    law = ctl.get("law", "corrected")
    if law not in ("corrected", "as_published_eq16"):
        _unsupported(file, "controller.law", law, "\"corrected\", \"as_published_eq16\"")
    derivative = ctl.get("derivative", "tracking")
    if derivative not in ("tracking", "paper_eq15"):
        _unsupported(file, "controller.derivative", derivative, "\"tracking\", \"paper_eq15\"")
    lim = None
    if "integral_limit" in ctl:
        lim = _vec(file, "controller.integral_limit", ctl["integral_limit"], 6)
        for i, v in enumerate(lim):
            if math.isnan(v) or v < 0.0:
                raise RefError(f"{file}: controller.integral_limit[{i}] = {v}: must be >= 0")
    g = _req(file, ctl, "gains", "controller.")
    src = g.get("source")
    if src == "pole_placement":
        _keys(file, g, "controller.gains.", ["source", "omega_n_rad_s", "zeta", "integral_ratio"])
        kp, ki, kd = pole_placement(
            file, veh,
            _num(file, "controller.gains.omega_n_rad_s", _req(file, g, "omega_n_rad_s", "controller.gains.")),
            _num(file, "controller.gains.zeta", g.get("zeta", 1.0)),
            _num(file, "controller.gains.integral_ratio", g.get("integral_ratio", 5.0)),
        )
    elif src in ("explicit", "file"):
        if src == "explicit":
            _keys(file, g, "controller.gains.", ["source", "kp", "ki", "kd"])
            gt, gfile = g, file
        else:
            _keys(file, g, "controller.gains.", ["source", "path"])
            gpath = path.parent / _req(file, g, "path", "controller.gains.")
            gfile = str(gpath)
            gdoc = _load_toml(gpath)
            _keys(gfile, gdoc, "", ["produced_by", "note", "pid"])
            gt = _req(gfile, gdoc, "pid", "")
            _keys(gfile, gt, "pid.", ["kp", "ki", "kd"])
        kp, ki, kd = (_vec(gfile, f"pid.{k}", _req(gfile, gt, k, "pid."), 6) for k in ("kp", "ki", "kd"))
        for name, arr in (("kp", kp), ("ki", ki), ("kd", kd)):
            for i, v in enumerate(arr):
                if not (math.isfinite(v) and v >= 0.0):
                    raise RefError(f"{gfile}: pid.{name}[{i}] = {v}: gains must be finite and >= 0")
    else:
        _unsupported(file, "controller.gains.source", src, "\"pole_placement\", \"explicit\", \"file\"")

    al = doc.get("allocation", {})
    _keys(file, al, "allocation.", ["allocator", "actuators", "nan_policy"])
    allocator = al.get("allocator", "exact")
    if allocator not in ("exact", "none"):
        _unsupported(file, "allocation.allocator", allocator, "\"exact\", \"none\"")
    actuators = al.get("actuators", "ideal")
    if actuators not in ("ideal", "dynamic"):
        _unsupported(file, "allocation.actuators", actuators, "\"ideal\", \"dynamic\"")
    if al.get("nan_policy", "fail") not in ("fail", "hold_last"):
        _unsupported(file, "allocation.nan_policy", al.get("nan_policy"), "\"fail\", \"hold_last\"")
    layout = None if allocator == "none" else load_layout(veh)
    return Config(file, veh, layout, omega, decay, dive, roll_amp, pitch_amp, yaw_rate, integrator, dt, tc,
                  attitude, maxpos, maxspd, duration, kp, ki, kd, law, derivative, lim, allocator, actuators)


# --------------------------------------------------------------------------
# Kinematics, dynamics, integration
# --------------------------------------------------------------------------

def rotation_from_trig(sphi, cphi, sth, cth, spsi, cpsi):
    """R(Theta) = Rz Ry Rx, row-major, frames.rs rotation_from_trig."""
    return (
        cpsi * cth,
        -spsi * cphi + cpsi * sth * sphi,
        spsi * sphi + cpsi * cphi * sth,
        spsi * cth,
        cpsi * cphi + sphi * sth * spsi,
        -cpsi * sphi + sth * spsi * cphi,
        -sth,
        cth * sphi,
        cth * cphi,
    )


_SIN_MARGIN = math.sin(PITCH_SINGULARITY_MARGIN_RAD)


def t_from_trig(sphi, cphi, sth, cth, pitch, t):
    """T(Theta) (Fossen Eq. 2.41), refused near theta = +-90 deg."""
    if not (abs(cth) >= _SIN_MARGIN):
        raise RefError(
            f"at t = {t} s: Euler-angle kinematics singular: pitch {pitch} rad is within "
            f"{PITCH_SINGULARITY_MARGIN_RAD} rad of +-90 deg; set simulation.attitude = \"quaternion\""
        )
    tth = sth / cth
    return (1.0, sphi * tth, cphi * tth, 0.0, cphi, -sphi, 0.0, sphi / cth, cphi / cth)


def quat_rotation(w, x, y, z):
    """R(q) (Fossen Eq. 2.72) written out, attitude.rs."""
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return (
        1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),
        2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),
        2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy),
    )


def quat_from_euler(roll, pitch, yaw):
    sr, cr = math.sin(0.5 * roll), math.cos(0.5 * roll)
    sp, cp = math.sin(0.5 * pitch), math.cos(0.5 * pitch)
    sy, cy = math.sin(0.5 * yaw), math.cos(0.5 * yaw)
    return (
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def quat_to_euler(w, x, y, z):
    r = quat_rotation(w, x, y, z)
    return (math.atan2(r[7], r[8]), -math.asin(clamp(r[6], -1.0, 1.0)), math.atan2(r[3], r[0]))


class Plant:
    """The vehicle's equations of motion (vehicle.rs, dynamics.rs)."""

    def __init__(self, veh: Vehicle):
        self.v = veh
        self.lever = None
        if not veh.g_vanishes:
            w, b = veh.weight_n, veh.buoyancy_n
            self.lever = tuple(veh.cg[i] * w - veh.cb[i] * b for i in range(3))

    def acceleration(self, nu: np.ndarray, r, tau: np.ndarray) -> np.ndarray:
        """nu_dot = M^-1 (tau - (C(nu) nu + D(nu) nu) - g(eta))."""
        v = self.v
        p = mv(v.m_t, nu)
        # coriolis.rs coriolis_times: [v2 x p1 ; v1 x p1 + v2 x p2], the three
        # cross products as one 9-vector a_y b_z - a_z b_y, ... (same operations)
        cr = nu[_CA1] * p[_CB2] - nu[_CA2] * p[_CB1]
        c = np.concatenate((cr[:3], cr[3:6] + cr[6:]))
        d = (v.lin + v.quad * np.abs(nu)) * nu
        rhs = tau - (c + d)
        if self.lever is not None:
            k = (r[6], r[7], r[8])
            dw = v.weight_n - v.buoyancy_n
            f = (k[0] * dw, k[1] * dw, k[2] * dw)
            mo = cross3(self.lever, k)
            rhs = rhs - (-np.array(f + mo))
        return mv(v.m_inv_t, rhs)

    def deriv_euler(self, t: float, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        phi, th, psi = float(x[3]), float(x[4]), float(x[5])
        sphi, cphi = math.sin(phi), math.cos(phi)
        sth, cth = math.sin(th), math.cos(th)
        spsi, cpsi = math.sin(psi), math.cos(psi)
        r = rotation_from_trig(sphi, cphi, sth, cth, spsi, cpsi)
        tm = t_from_trig(sphi, cphi, sth, cth, th, t)
        nu = x[6:12]
        u, vv, w, p, q, rr = nu.tolist()
        lin = mv3(r, (u, vv, w))
        ang = mv3(tm, (p, q, rr))
        nu_dot = self.acceleration(nu, r, tau)
        out = np.empty(12)
        out[:3] = lin
        out[3:6] = ang
        out[6:] = nu_dot
        return out

    def deriv_quat(self, t: float, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        qw, qx, qy, qz = float(x[3]), float(x[4]), float(x[5]), float(x[6])
        r = quat_rotation(qw, qx, qy, qz)
        nu = x[7:13]
        u, vv, w, o0, o1, o2 = nu.tolist()
        p_dot = mv3(r, (u, vv, w))
        q_dot = (
            0.5 * (-qx * o0 - qy * o1 - qz * o2),
            0.5 * (qw * o0 + qy * o2 - qz * o1),
            0.5 * (qw * o1 + qz * o0 - qx * o2),
            0.5 * (qw * o2 + qx * o1 - qy * o0),
        )
        nu_dot = self.acceleration(nu, r, tau)
        out = np.empty(13)
        out[:3] = p_dot
        out[3:7] = q_dot
        out[7:] = nu_dot
        return out


def renormalize_quat(x: np.ndarray) -> None:
    """dynamics.rs renormalize_quat_in_state."""
    a, b, c, d = float(x[3]), float(x[4]), float(x[5]), float(x[6])
    n = math.sqrt(a * a + b * b + c * c + d * d)
    if n > 0.0 and math.isfinite(n):
        x[3:7] = x[3:7] / n


def make_stepper(integrator: str, f, project):
    """integrate.rs FixedStep::step."""
    if integrator == "euler":
        def step(t, h, x, tau):
            nxt = x + f(t, x, tau) * h
            if project is not None:
                project(nxt)
            return nxt
    else:
        def step(t, h, x, tau):
            hh = 0.5 * h
            k1 = f(t, x, tau)
            k2 = f(t + hh, x + k1 * hh, tau)
            k3 = f(t + hh, x + k2 * hh, tau)
            k4 = f(t + h, x + k3 * h, tau)
            nxt = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
            if project is not None:
                project(nxt)
            return nxt
    return step


# --------------------------------------------------------------------------
# Trajectory, controller, allocation, actuators
# --------------------------------------------------------------------------

def spiral_reference(c: Config, t: float):
    """trajectory.rs LogSpiral::reference: (eta_d, eta_d_dot) as tuples."""
    a, w = c.decay, c.omega
    e = math.exp(-a * t)
    wt = w * t
    s, co = math.sin(wt), math.cos(wt)
    ar, ap = c.roll_amp, c.pitch_amp
    eta_d = (e * co, e * s, c.dive * t, ar * s, ap * co, c.yaw_rate * t)
    eta_d_dot = (
        e * (-a * co - w * s),
        e * (-a * s + w * co),
        c.dive,
        ar * w * co,
        -ap * w * s,
        c.yaw_rate,
    )
    return eta_d, eta_d_dot


class PidController:
    """pid.rs Pid::eval (Eq. 15-16)."""

    def __init__(self, c: Config):
        self.kp = np.array(c.kp)
        self.ki = np.array(c.ki)
        self.kd = np.array(c.kd)
        self.law = c.law
        self.tracking = c.derivative == "tracking"
        self.lim = None if c.integral_limit is None else np.array(c.integral_limit)
        self.neg_lim = None if self.lim is None else -self.lim
        self.integral = np.zeros(6)

    def update(self, t: float, dt: float, eta_d, eta_d_dot, eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
        for q, arr in (("eta_d", eta_d), ("eta_d_dot", eta_d_dot), ("eta", eta.tolist()), ("nu", nu.tolist())):
            for i, v in enumerate(arr):
                if not math.isfinite(v):
                    raise RefError(f"control at t = {t} s: {q}[{i}] = {v} is not finite")
        phi, th, psi = float(eta[3]), float(eta[4]), float(eta[5])
        sphi, cphi = math.sin(phi), math.cos(phi)
        sth, cth = math.sin(th), math.cos(th)
        spsi, cpsi = math.sin(psi), math.cos(psi)
        r = rotation_from_trig(sphi, cphi, sth, cth, spsi, cpsi)
        tm = t_from_trig(sphi, cphi, sth, cth, th, t)
        e = np.array(eta_d) - eta
        e[3] = wrap_angle(float(e[3]))
        e[4] = wrap_angle(float(e[4]))
        e[5] = wrap_angle(float(e[5]))
        p = self.kp * e
        i = self.ki * self.integral
        if self.law == "as_published_eq16":
            tau_eta = p + i + p
        else:
            nl = nu.tolist()
            eta_dot = np.array(mv3(r, nl[:3]) + mv3(tm, nl[3:]))
            e_dot = (np.array(eta_d_dot) - eta_dot) if self.tracking else -eta_dot
            tau_eta = p + i + self.kd * e_dot
        te = tau_eta.tolist()
        tau = np.array(mv3t(r, te[:3]) + mv3t(tm, te[3:]))
        for k, v in enumerate(tau.tolist()):
            if not math.isfinite(v):
                raise RefError(f"control at t = {t} s: tau[{k}] = {v} is not finite")
        nxt = self.integral + e * dt
        if self.lim is not None:
            # f64::clamp per component (x < -l -> -l, x > l -> l)
            nxt = np.where(nxt < self.neg_lim, self.neg_lim, np.where(nxt > self.lim, self.lim, nxt))
        self.integral = nxt
        return tau


def from_polar(thrust, tilt) -> np.ndarray:
    u = np.empty(6)
    for i in range(3):
        s, c = math.sin(tilt[i]), math.cos(tilt[i])
        u[2 * i] = thrust[i] * c
        u[2 * i + 1] = thrust[i] * s
    return u


def exact_allocate(lay: Layout, tau: np.ndarray, t: float):
    """exact.rs Exact::solve: u = B^-1 tau; f = sqrt(a^2 + b^2), alpha = atan2
    (matrix.rs to_polar; it used hypot before commit 7e520dc)."""
    for i, v in enumerate(tau.tolist()):
        if not math.isfinite(v):
            raise RefError(f"allocation at t = {t} s: wrench component {i} is not finite: {v}")
    u = mv(lay.b_inv_t, tau).tolist()
    f = [math.sqrt(u[2 * i] * u[2 * i] + u[2 * i + 1] * u[2 * i + 1]) for i in range(3)]
    a = [math.atan2(u[2 * i + 1], u[2 * i]) for i in range(3)]
    return f, a


class DynamicActuators:
    """crates/alloc/src/stage/actuators.rs Actuators::step (exact lag, saturation, rate-limited servo)."""

    def __init__(self, lay: Layout):
        self.lay = lay
        self.thrust = [0.0, 0.0, 0.0]
        self.tilt = [0.0, 0.0, 0.0]
        for i, s in enumerate(lay.thrusters):
            if s.tilt_range is not None:
                self.tilt[i] = clamp(self.tilt[i], s.tilt_range[0], s.tilt_range[1])

    def step(self, thrust_cmd, tilt_cmd, dt: float, t: float):
        for i in range(3):
            for q, v in (("thrust_n", thrust_cmd[i]), ("tilt_rad", tilt_cmd[i])):
                if not math.isfinite(v):
                    raise RefError(f"diverged at t = {t} s: thruster {i}: {q} command is not finite: {v}")
        for i, s in enumerate(self.lay.thrusters):
            f_cmd = clamp(thrust_cmd[i], s.thrust_min_n, s.thrust_max_n)
            tc = s.time_constant
            f = self.thrust[i]
            self.thrust[i] = f_cmd + (f - f_cmd) * math.exp(-dt / tc) if tc > 0.0 else f_cmd
            max_move = s.tilt_rate_max * dt
            a = self.tilt[i]
            if s.tilt_range is None:
                err = wrap_angle(tilt_cmd[i] - a)
                self.tilt[i] = wrap_angle(a + clamp(err, -max_move, max_move))
            else:
                lo, hi = s.tilt_range
                err = clamp(tilt_cmd[i], lo, hi) - a
                self.tilt[i] = clamp(a + clamp(err, -max_move, max_move), lo, hi)


# --------------------------------------------------------------------------
# The closed loop (runner.rs run_with)
# --------------------------------------------------------------------------

@dataclass
class RunResult:
    rows: list
    control_steps: int
    integration_steps: int
    wall_s: float
    cpu_s: float = 0.0


def simulate(c: Config, log: bool = True) -> RunResult:
    h = c.dt_s
    substeps = int(rust_round(c.control_period_s / h))
    tc = h * float(substeps)
    n_control = int(rust_round(c.duration_s / tc))
    plant = Plant(c.vehicle)
    pid = PidController(c)
    euler = c.attitude == "euler"
    f = plant.deriv_euler if euler else plant.deriv_quat
    step = make_stepper(c.integrator, f, None if euler else renormalize_quat)
    nst = 12 if euler else 13
    lay = c.layout
    act = DynamicActuators(lay) if (lay is not None and c.actuators == "dynamic") else None
    maxpos, maxspd = c.max_position_error_m, c.max_speed

    eta0, _ = spiral_reference(c, 0.0)
    x = np.zeros(nst)
    if euler:
        x[:6] = eta0
    else:
        x[:3] = eta0[:3]
        x[3:7] = quat_from_euler(eta0[3], eta0[4], eta0[5])
    rows = [] if log else None
    # record.rs ContinuousAngles: the logged angles, continuous in time.
    last_angles = [float(v) for v in eta0[3:6]]
    k_int = 0
    t0 = time.perf_counter()
    c0 = time.process_time()
    for k in range(n_control):
        t = 0.0 + float(k) * tc
        eta_d, eta_d_dot = spiral_reference(c, t)
        if euler:
            eta = x[:6].copy()
            nu = x[6:12].copy()
        else:
            xl = x.tolist()
            eta = np.array(xl[:3] + list(quat_to_euler(xl[3], xl[4], xl[5], xl[6])))
            nu = x[7:13].copy()
        tau_cmd = pid.update(t, tc, eta_d, eta_d_dot, eta, nu)
        if lay is None:
            tau_app, thrust, tilt = tau_cmd, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
        else:
            f_cmd, a_cmd = exact_allocate(lay, tau_cmd, t)
            if act is None:
                tau_app = mv(lay.b_t, from_polar(f_cmd, a_cmd))
                thrust, tilt = f_cmd, a_cmd
            else:
                # general_thrusters.rs: the commands are held over the period; the
                # actuators move on with the integration steps, each step
                # under the wrench of the states at its start.
                tau_app = mv(lay.b_t, from_polar(act.thrust, act.tilt))
                thrust, tilt = list(act.thrust), list(act.tilt)
        for i, v in enumerate(tau_app.tolist()):
            if not math.isfinite(v):
                raise RefError(f"at t = {t} s: applied wrench component {i} is {v}")
        if log:
            eta_log = eta.tolist()
            for j in range(3):
                turns = rust_round((last_angles[j] - eta_log[3 + j]) / TAU)
                if turns != 0.0:
                    eta_log[3 + j] = eta_log[3 + j] + TAU * turns
                last_angles[j] = eta_log[3 + j]
            errors = [wrap_angle(float(eta_d[3 + j]) - eta_log[3 + j]) for j in range(3)]
            rows.append([t] + eta_log + nu.tolist() + list(eta_d) + tau_app.tolist()
                        + list(thrust) + list(tilt) + tau_cmd.tolist() + errors)
        for _ in range(substeps):
            ti = 0.0 + float(k_int) * h
            if act is not None:
                tau_app = mv(lay.b_t, from_polar(act.thrust, act.tilt))
            x = step(ti, h, x, tau_app)
            if act is not None:
                act.step(f_cmd, a_cmd, h, ti)
            k_int += 1
            # runner.rs check_state
            xl = x.tolist()
            tn = 0.0 + float(k_int) * h
            for i, v in enumerate(xl):
                if not math.isfinite(v):
                    raise RefError(f"diverged at t = {tn} s: state[{i}] = {v}")
            for i in range(3):
                if abs(xl[i] - eta_d[i]) > maxpos:
                    raise RefError(f"diverged at t = {tn} s: position error {i} exceeds simulation.max_position_error_m")
            for i in range(nst - 6, nst):
                if abs(xl[i]) > maxspd:
                    raise RefError(f"diverged at t = {tn} s: nu[{i + 6 - nst}] = {xl[i]} exceeds simulation.max_speed")
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    return RunResult(rows, n_control, k_int, wall, cpu)


def write_csv(path: Path, rows) -> None:
    tmp = Path(f"{path}.tmp-{os.getpid()}")
    with open(tmp, "w", newline="") as fh:
        fh.write(",".join(CSV_HEADER) + "\n")
        for r in rows:
            fh.write(",".join(repr(float(v)) for v in r) + "\n")
    os.replace(tmp, path)


def _self_test() -> None:
    """The column-order product `mv` equals nalgebra's sequential gemv."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        a = rng.normal(size=(6, 6)) * 10.0 ** rng.uniform(-3, 3, size=(6, 6))
        x = rng.normal(size=6) * 10.0 ** rng.uniform(-3, 3, size=6)
        want = []
        for i in range(6):
            s = float(a[i, 0]) * float(x[0])
            for j in range(1, 6):
                s = float(a[i, j]) * float(x[j]) + s
            want.append(s)
        if mv(np.ascontiguousarray(a.T), x).tolist() != want:
            raise RefError("self-test: numpy's reduction order differs from nalgebra's gemv on this numpy build")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario", type=Path, help="scenario TOML file")
    ap.add_argument("--out", type=Path, required=True, help="output folder (DIR/timeseries.csv)")
    args = ap.parse_args(argv)
    try:
        _self_test()
        cfg = load_scenario(args.scenario)
        res = simulate(cfg, log=True)
    except RefError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    write_csv(args.out / "timeseries.csv", res.rows)
    print(f"{args.scenario}: {res.control_steps} control steps, {res.integration_steps} integration steps "
          f"in {res.wall_s:.2f} s -> {args.out / 'timeseries.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
