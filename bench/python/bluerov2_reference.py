#!/usr/bin/env python3
"""Open-loop thrust steps of the BlueROV2 Heavy, in numpy, from the published
model: an independent implementation to check the Rust one against.

    python3 bluerov2_reference.py --compare RUST.csv [--vehicle FILE] [--rtol 1e-9] [--out PY.csv]

Written from the sources' equations and tables, not from the Rust code:

* Parameters: von Benzon et al. (2022), "An Open-Source Benchmark Simulator:
  Control of a BlueROV2 Underwater Robot", J. Mar. Sci. Eng. 10(12) 1898,
  Table A1 (BlueROV2 Heavy; hydrodynamics from Wu 2018), in the table's own
  convention: added mass and damping as positive magnitudes. The citations
  for each number are in vehicles/bluerov2_heavy.toml; with --vehicle this
  script checks that file against the table below (converted to Fossen's
  signed derivatives), so a transcription slip on either side fails.
* Thruster geometry: von Benzon et al. (2022): thruster i at J(a_i) r and
  pushing along J(b_i) e, J(a) the rotation by a about body z; r = (0.156,
  0.111, 0.085) m, e = (1, -1, 0)/sqrt 2 for thrusters 1-4 and r = (0.12,
  0.218, 0) m, e = (0, 0, -1) for 5-8. The printed angles (0, 5.05, 1.91,
  pi; 0, 4.15, 1.01, pi) are the mirror images of r rounded to 0.01 rad;
  the exact mirror angles are used (see the vehicle file). b = 0, pi/2,
  3 pi/2, pi. Column i of the configuration matrix is [d_i; r_i x d_i]
  (Fossen 2021 Eq. 11.7-11.9).
* Equations of motion: Fossen (2021), M nu_dot + C(nu) nu + D(nu) nu + g(eta)
  = tau (Sec. 6.3), eta_dot = J(eta) nu with R(Theta) of Eq. 2.18 and
  T(Theta) of Eq. 2.41; M = M_RB + M_A diagonal (Eq. 3.44 with r_g = 0); C = C_RB + C_A
  written out for diagonal inertia and added mass (C_RB: Fossen Eq. 3.63 with
  r_g = 0; C_A: the skew-symmetric added-mass Coriolis matrix of a diagonal
  M_A, Fossen Sec. 6.3); D = diag(X_u + X_uu |u|, ...); g(eta) of Eq. 4.6.
  Classical fourth-order Runge-Kutta, h = 0.01 s, 20 s from rest at the
  origin, the state logged every 0.1 s.

The experiment (also in crates/alloc/tests/it/bluerov2_steps.rs): constant
thrust from t = 0 on the eight thrusters,

    surge: t1..t4 = ( 2,  2, -2, -2) N     (X = 4 * 2/sqrt 2 N; M = z X)
    heave: t5..t8 = ( 5,  5,  5,  5) N     (Z = -20 N: up)
    yaw:   t1..t4 = (-2,  2,  2, -2) N     (N = 4 * 2 * 0.267/sqrt 2 N m)

Comparison: per case and per group of columns (positions, angles, linear
and angular velocities), max |a - b| over the group's scale, its largest
|value| in either file or SCALE_FLOOR if that is larger; the worst over all
must be <= --rtol. The floor is for motions that are zero by symmetry (roll
and pitch in the heave step): there both implementations hold rounding
noise (~1e-15), which no relative measure of a zero signal can judge; 1e-3
(m, rad, m/s, rad/s) is far below every motion that is not zero (the
smallest, the yaw step's drift, is 0.026 m/s).

Exit status: 0 agreement (or numpy missing: prints SKIPPED), 1
disagreement, 2 bad input.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import tomllib
from pathlib import Path

# --- von Benzon et al. (2022), Table A1, in the table's convention --------
G = 9.82  # m/s^2
RHO = 1000.0  # kg/m^3
MASS = 13.5  # kg
VOLUME = 0.0134  # m^3
R_G = (0.0, 0.0, 0.0)  # m
R_B = (0.0, 0.0, -0.01)  # m
INERTIA = (0.26, 0.23, 0.37)  # I_x, I_y, I_z, kg m^2
ADDED = (6.36, 7.12, 18.68, 0.189, 0.135, 0.222)  # X_udot .. N_rdot magnitudes
LINEAR = (13.7, 0.0, 33.0, 0.0, 0.8, 0.0)  # X_u .. N_r magnitudes
QUADRATIC = (141.0, 217.0, 190.0, 1.19, 0.47, 1.5)  # X_u|u| .. N_r|r| magnitudes

H_S = 0.01
STEPS = 2000
LOG_EVERY = 10

CASES = {
    "surge": (2.0, 2.0, -2.0, -2.0, 0.0, 0.0, 0.0, 0.0),
    "heave": (0.0, 0.0, 0.0, 0.0, 5.0, 5.0, 5.0, 5.0),
    "yaw": (-2.0, 2.0, 2.0, -2.0, 0.0, 0.0, 0.0, 0.0),
}
COLUMNS = ["case", "t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
SCALE_FLOOR = 1e-3
GROUPS = [("x", "y", "z"), ("phi", "theta", "psi"), ("u", "v", "w"), ("p", "q", "r")]


def rot_z(a, v):
    c, s = math.cos(a), math.sin(a)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])


def thrusters():
    """(position, direction) of the eight thrusters (module docstring)."""
    r1 = (0.156, 0.111, 0.085)
    r5 = (0.12, 0.218, 0.0)
    e1 = (1.0 / math.sqrt(2.0), -1.0 / math.sqrt(2.0), 0.0)
    g1 = math.atan2(r1[1], r1[0])
    g5 = math.atan2(r5[1], r5[0])
    pos_angles_h = (0.0, 2.0 * math.pi - 2.0 * g1, math.pi - 2.0 * g1, math.pi)
    pos_angles_v = (0.0, 2.0 * math.pi - 2.0 * g5, math.pi - 2.0 * g5, math.pi)
    dir_angles_h = (0.0, math.pi / 2.0, 3.0 * math.pi / 2.0, math.pi)
    out = []
    for a, b in zip(pos_angles_h, dir_angles_h):
        out.append((rot_z(a, r1), rot_z(b, e1)))
    for a in pos_angles_v:
        out.append((rot_z(a, r5), (0.0, 0.0, -1.0)))
    return out


def configuration_matrix(np):
    cols = []
    for r, d in thrusters():
        m = np.cross(np.array(r), np.array(d))
        cols.append(np.concatenate([np.array(d), m]))
    return np.array(cols).T


def check_vehicle_file(path: Path, np) -> list[str]:
    """Differences between the vehicle file and the table (empty: none)."""
    doc = tomllib.loads(path.read_text())
    bad = []

    def same(name, got, want, tol=1e-12):
        if not math.isclose(got, want, rel_tol=tol, abs_tol=tol):
            bad.append(f"{name}: file {got!r}, published {want!r}")

    rb, hs = doc["rigid_body"], doc["hydrostatics"]
    same("rigid_body.mass_kg", rb["mass_kg"], MASS)
    for k, v in enumerate(rb.get("cg_m", [0.0, 0.0, 0.0])):
        same(f"rigid_body.cg_m[{k}]", v, R_G[k])
    for k, key in enumerate(["ixx", "iyy", "izz"]):
        same(f"rigid_body.inertia_kg_m2.{key}", rb["inertia_kg_m2"][key], INERTIA[k])
    same("hydrostatics.gravity_m_s2", hs["gravity_m_s2"], G)
    same("hydrostatics.buoyancy_n", hs["buoyancy_n"], RHO * G * VOLUME)
    for k, v in enumerate(hs["cb_m"]):
        same(f"hydrostatics.cb_m[{k}]", v, R_B[k])
    am = doc["added_mass"]["derivatives"]
    for i in range(6):
        for j in range(6):
            same(f"added_mass.derivatives[{i}][{j}]", am[i][j], -ADDED[i] if i == j else 0.0)
    for k in range(6):
        same(f"damping.linear[{k}]", doc["damping"]["linear"][k], -LINEAR[k])
        same(f"damping.quadratic[{k}]", doc["damping"]["quadratic"][k], -QUADRATIC[k])
    entries = doc["thrusters"]["thruster"]
    if len(entries) != 8:
        bad.append(f"thrusters.thruster: {len(entries)} entries, published 8")
        return bad
    for i, (e, (r, d)) in enumerate(zip(entries, thrusters())):
        if e.get("kind") != "fixed":
            bad.append(f"thrusters.thruster[{i}].kind: {e.get('kind')!r}, published fixed")
        for k in range(3):
            same(f"thrusters.thruster[{i}].position_m[{k}]", e["position_m"][k], r[k])
        n = math.sqrt(sum(x * x for x in e["direction"]))
        for k in range(3):
            same(f"thrusters.thruster[{i}].direction[{k}] (normalised)", e["direction"][k] / n, d[k])
    return bad


def simulate(np, thrust):
    """Rows (t, eta, nu) of one constant-thrust run (module docstring)."""
    m = MASS
    ix, iy, iz = INERTIA
    # Fossen's signed derivatives from the table's magnitudes.
    xu_d, yv_d, zw_d, kp_d, mq_d, nr_d = (-a for a in ADDED)
    mdiag = np.array([m - xu_d, m - yv_d, m - zw_d, ix - kp_d, iy - mq_d, iz - nr_d])
    lin = np.array(LINEAR)
    quad = np.array(QUADRATIC)
    w_n = m * G
    b_n = RHO * G * VOLUME
    xg, yg, zg = R_G
    xb, yb, zb = R_B
    tau = configuration_matrix(np) @ np.array(thrust)

    def f(x):
        _, _, _, phi, theta, psi = x[:6]
        u, v, w, p, q, r = x[6:]
        cf, sf = math.cos(phi), math.sin(phi)
        ct, st = math.cos(theta), math.sin(theta)
        cp, sp = math.cos(psi), math.sin(psi)
        # Fossen Eq. 2.18.
        rot = np.array([
            [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
            [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
            [-st, ct * sf, ct * cf],
        ])
        # Fossen Eq. 2.41.
        tmat = np.array([
            [1.0, sf * st / ct, cf * st / ct],
            [0.0, cf, -sf],
            [0.0, sf / ct, cf / ct],
        ])
        # C_RB, Fossen Eq. 3.63 with r_g = 0 and diagonal inertia.
        c_rb = np.array([
            [0.0, 0.0, 0.0, 0.0, m * w, -m * v],
            [0.0, 0.0, 0.0, -m * w, 0.0, m * u],
            [0.0, 0.0, 0.0, m * v, -m * u, 0.0],
            [0.0, m * w, -m * v, 0.0, iz * r, -iy * q],
            [-m * w, 0.0, m * u, -iz * r, 0.0, ix * p],
            [m * v, -m * u, 0.0, iy * q, -ix * p, 0.0],
        ])
        # C_A of a diagonal M_A (Fossen Sec. 6.3), signed derivatives.
        c_a = np.array([
            [0.0, 0.0, 0.0, 0.0, -zw_d * w, yv_d * v],
            [0.0, 0.0, 0.0, zw_d * w, 0.0, -xu_d * u],
            [0.0, 0.0, 0.0, -yv_d * v, xu_d * u, 0.0],
            [0.0, -zw_d * w, yv_d * v, 0.0, -nr_d * r, mq_d * q],
            [zw_d * w, 0.0, -xu_d * u, nr_d * r, 0.0, -kp_d * p],
            [-yv_d * v, xu_d * u, 0.0, -mq_d * q, kp_d * p, 0.0],
        ])
        nu = x[6:]
        damping = (lin + quad * np.abs(nu)) * nu
        # Fossen Eq. 4.6.
        g = np.array([
            (w_n - b_n) * st,
            -(w_n - b_n) * ct * sf,
            -(w_n - b_n) * ct * cf,
            -(yg * w_n - yb * b_n) * ct * cf + (zg * w_n - zb * b_n) * ct * sf,
            (zg * w_n - zb * b_n) * st + (xg * w_n - xb * b_n) * ct * cf,
            -(xg * w_n - xb * b_n) * ct * sf - (yg * w_n - yb * b_n) * st,
        ])
        nu_dot = (tau - (c_rb + c_a) @ nu - damping - g) / mdiag
        eta_dot = np.concatenate([rot @ nu[:3], tmat @ nu[3:]])
        return np.concatenate([eta_dot, nu_dot])

    x = np.zeros(12)
    rows = [[0.0, *x]]
    for k in range(STEPS):
        k1 = f(x)
        k2 = f(x + 0.5 * H_S * k1)
        k3 = f(x + 0.5 * H_S * k2)
        k4 = f(x + H_S * k3)
        x = x + (H_S / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if (k + 1) % LOG_EVERY == 0:
            rows.append([(k + 1) * H_S, *x])
    return rows


def read_rust(path: Path):
    with open(path, newline="") as fh:
        rd = csv.reader(fh)
        header = next(rd)
        if header != COLUMNS:
            raise ValueError(f"{path}: header {header}, expected {COLUMNS}")
        out = {}
        for row in rd:
            if row:
                out.setdefault(row[0], []).append([float(v) for v in row[1:]])
        return out


def compare(np, rust, ours):
    worst = (0.0, "", "")
    for case, rows in ours.items():
        a = np.array(rows)
        if case not in rust:
            raise ValueError(f"the Rust file has no case {case!r}")
        b = np.array(rust[case])
        if a.shape != b.shape:
            raise ValueError(f"case {case}: {b.shape[0]} Rust rows, {a.shape[0]} numpy rows")
        if np.any(a[:, 0] != b[:, 0]):
            raise ValueError(f"case {case}: the time columns differ")
        for group in GROUPS:
            idx = [COLUMNS.index(c) - 1 for c in group]
            scale = max(np.max(np.abs(a[:, idx])), np.max(np.abs(b[:, idx])), SCALE_FLOOR)
            diff = np.max(np.abs(a[:, idx] - b[:, idx]))
            rel = diff / scale
            print(f"{case:<6} {'/'.join(group):<16} scale {scale:10.4g}  max |diff| {diff:.3e}  rel {rel:.3e}")
            if rel > worst[0]:
                worst = (rel, case, "/".join(group))
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--compare", type=Path, help="the Rust CSV to compare against")
    ap.add_argument("--vehicle", type=Path, help="check this vehicle file against the published table")
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--out", type=Path, help="also write the numpy rows here")
    args = ap.parse_args(argv)
    try:
        import numpy as np
    except ImportError:
        print("SKIPPED: the BlueROV2 numpy reference needs python3 with numpy (pip install numpy)")
        return 0
    if args.vehicle:
        bad = check_vehicle_file(args.vehicle, np)
        if bad:
            print(f"FAILED: {args.vehicle} differs from the published table:", file=sys.stderr)
            for b in bad:
                print(f"  {b}", file=sys.stderr)
            return 1
        print(f"{args.vehicle}: every number equals the published table")
    ours = {case: simulate(np, thrust) for case, thrust in CASES.items()}
    if args.out:
        with open(args.out, "w", newline="") as fh:
            wr = csv.writer(fh)
            wr.writerow(COLUMNS)
            for case, rows in ours.items():
                for row in rows:
                    wr.writerow([case, *[repr(v) for v in row]])
    if args.compare is None:
        return 0
    try:
        rust = read_rust(args.compare)
        rel, case, group = compare(np, rust, ours)
    except (ValueError, OSError) as e:
        print(f"FAILED: {e}", file=sys.stderr)
        return 2
    ok = rel <= args.rtol
    print(f"worst relative difference {rel:.3e} ({case}, {group}); rtol {args.rtol:g}: {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
