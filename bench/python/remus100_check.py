#!/usr/bin/env python3
"""The Rust REMUS 100 held to the independent numpy reference.

Two checks, each run by a Rust test (crates/scenarios/tests/it/torpedo.rs):

  --vehicle vehicles/remus100.toml
      Every number of the vehicle file equals the one the reference
      computes from its own parameter table (remus100_reference.TABLE and
      make_params): mass, inertia about CO, hydrostatics, added mass, linear
      damping, hull lift and cross-flow, fins, propeller, limits and time
      constants. Relative tolerance 1e-12: the file holds the reference's
      numbers printed with repr(), so they agree to the last bit or to one
      ulp where the file's formula and the reference's differ in order
      (e.g. 1 - 0.944 against 0.056).

  --compare RUST.csv [--rtol R]
      The CSV is an open-loop run of the Rust closed loop (the `hmauv`
      plant driven through ClosedLoop::step_with): columns t, the 12 states
      (x y z phi theta psi u v w p q r), the actuator states (delta_r,
      delta_s, n) and the commands held over the control period that starts
      at the row (delta_r_c, delta_s_c, n_c); the integration step h and the
      substeps per control period are given with --h and --substeps. The
      reference flies the same commands from the CSV's first state with
      `step_held` (the actuators' wrench held over each integration step,
      RK4 on eta and nu, the actuators' exact first-order step), and every
      column must agree within R times that column's range (max |x| over
      the run) plus 1e-12 (the unit of the column).

      Why R = 1e-12 (the test's): the two codes evaluate the same formulas
      in double precision in different orders (nalgebra's products and the
      Rust fin and strip sums against numpy's), a few ulp (~1e-16) per
      step; every velocity DOF is damped and the positions integrate them,
      so the differences stay near rounding: measured 1.9e-14 at worst (v in
      the stern-plane step) over the four cases' 6,000 steps each, so 1e-12
      leaves a factor 50. A modelling difference is far above it: the
      reference's sensitivity lines (remus100_crosscheck.py) move the results
      by ~1e-6 relative for a change of one part in a million in one
      coefficient.

      Also printed (information, not checked): the largest difference of
      the same run by the source's own scheme (forward Euler for nu and the
      actuators, then eta with the new nu; PythonVehicleSimulator's
      main loop) at the same h, the discretisation effect of the schemes.

Exit 0 when the check passes, 1 when it fails, 2 on bad input.
"""

import argparse
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

try:
    import numpy as np
except ImportError:  # pragma: no cover - the Rust test reports the skip
    print("SKIPPED: numpy is not installed")
    sys.exit(0)

import remus100_reference as ref  # noqa: E402

STATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
          "delta_r", "delta_s", "n"]
COMMANDS = ["delta_r_c", "delta_s_c", "n_c"]


def _close(a, b, rtol=1e-12):
    return abs(a - b) <= rtol * max(abs(a), abs(b), 1e-300)


def check_vehicle(path):
    """The file's numbers against make_params (module docs)."""
    import tomllib

    with open(path, "rb") as fh:
        v = tomllib.load(fh)
    p = ref.make_params()
    m = p["m"]
    zg = p["r_g"][2]
    pairs = [
        ("rigid_body.mass_kg", v["rigid_body"]["mass_kg"], m),
        ("rigid_body.cg_m[2]", v["rigid_body"]["cg_m"][2], zg),
        ("rigid_body.inertia_kg_m2.ixx", v["rigid_body"]["inertia_kg_m2"]["ixx"],
         p["Ix"] + m * zg * zg),
        ("rigid_body.inertia_kg_m2.iyy", v["rigid_body"]["inertia_kg_m2"]["iyy"],
         p["Iy"] + m * zg * zg),
        ("rigid_body.inertia_kg_m2.izz", v["rigid_body"]["inertia_kg_m2"]["izz"], p["Iz"]),
        ("hydrostatics.gravity_m_s2", v["hydrostatics"]["gravity_m_s2"], p["g"]),
        ("hull.water_density_kg_m3", v["hull"]["water_density_kg_m3"], p["rho"]),
        ("hull.linear_damping_decay_s_m[0]", v["hull"]["linear_damping_decay_s_m"][0],
         p["lin_decay"]),
        ("hull.linear_damping_decay_s_m[1]", v["hull"]["linear_damping_decay_s_m"][1],
         p["lin_decay"]),
        ("hull.body_lift.reference_area_m2", v["hull"]["body_lift"]["reference_area_m2"],
         p["S_ref"]),
        ("hull.body_lift.zero_lift_drag_coefficient",
         v["hull"]["body_lift"]["zero_lift_drag_coefficient"], p["CD_0"]),
        ("hull.body_lift.lift_slope_per_rad", v["hull"]["body_lift"]["lift_slope_per_rad"],
         p["CL_alpha"]),
        ("hull.body_lift.oswald_efficiency", v["hull"]["body_lift"]["oswald_efficiency"],
         p["oswald_e"]),
        ("hull.body_lift.aspect_ratio", v["hull"]["body_lift"]["aspect_ratio"], p["AR"]),
        ("hull.cross_flow.length_m", v["hull"]["cross_flow"]["length_m"], p["L"]),
        ("hull.cross_flow.draft_m", v["hull"]["cross_flow"]["draft_m"], p["cf_T"]),
        ("hull.cross_flow.drag_coefficient_2d",
         v["hull"]["cross_flow"]["drag_coefficient_2d"], p["Cd_2D"]),
        ("hull.cross_flow.strips", v["hull"]["cross_flow"]["strips"], p["cf_strips"]),
        ("control_surfaces.water_density_kg_m3",
         v["control_surfaces"]["water_density_kg_m3"], p["rho"]),
    ]
    for i in range(6):
        pairs.append(("added_mass.derivatives[%d][%d]" % (i, i),
                      -v["added_mass"]["derivatives"][i][i], p["A"][i]))
        pairs.append(("damping.linear[%d]" % i, -v["damping"]["linear"][i], p["D_lin"][i]))
        pairs.append(("damping.quadratic[%d]" % i, v["damping"]["quadratic"][i], 0.0))
        for j in range(6):
            if i != j:
                pairs.append(("added_mass.derivatives[%d][%d]" % (i, j),
                              v["added_mass"]["derivatives"][i][j], 0.0))
    fins = {f["name"]: f for f in v["control_surfaces"]["fin"]}
    for name, area, cl, x, lift in (("rudder", p["A_r"], p["CL_delta_r"], p["x_r"], [0, -1, 0]),
                                    ("stern_planes", p["A_s"], p["CL_delta_s"], p["x_s"],
                                     [0, 0, -1])):
        f = fins[name]
        key = "control_surfaces.fin[%s]." % name
        pairs += [
            (key + "area_m2", f["area_m2"], area),
            (key + "lift_slope_per_rad", f["lift_slope_per_rad"], cl),
            (key + "drag_coefficient_per_rad2", f["drag_coefficient_per_rad2"], cl),
            (key + "position_m[0]", f["position_m"][0], x),
            (key + "angle_max_rad", f["angle_max_rad"], p["delta_max"]),
            (key + "time_constant_s", f["time_constant_s"], p["T_delta"]),
        ]
        for k in range(3):
            pairs.append((key + "lift_direction[%d]" % k, f["lift_direction"][k], lift[k]))
    pr = v["control_surfaces"]["propeller"][0]
    key = "control_surfaces.propeller[0]."
    pairs += [
        (key + "diameter_m", pr["diameter_m"], p["D_prop"]),
        (key + "kt_at_zero_advance", pr["kt_at_zero_advance"], p["KT_0"]),
        (key + "kt_at_max_advance", pr["kt_at_max_advance"], p["KT_max"]),
        (key + "kq_at_zero_advance", pr["kq_at_zero_advance"], p["KQ_0"]),
        (key + "kq_at_max_advance", pr["kq_at_max_advance"], p["KQ_max"]),
        (key + "max_advance_ratio", pr["max_advance_ratio"], p["Ja_max"]),
        (key + "thrust_deduction", pr["thrust_deduction"], p["t_prop"]),
        (key + "1 - wake_fraction", 1.0 - pr["wake_fraction"], p["wake_1mw"]),
        (key + "torque_scale", pr["torque_scale"], p["K_prop_scale"]),
        (key + "rpm_max", pr["rpm_max"], p["n_max"]),
        (key + "time_constant_s", pr["time_constant_s"], p["T_n"]),
        ("fin rate limit (absent: none)",
         min(f.get("rate_max_rad_s", math.inf) for f in fins.values()), p["delta_rate_max"]),
    ]
    bad = [(k, a, b) for k, a, b in pairs if not (a == b or _close(a, b))]
    for k, a, b in bad:
        print("MISMATCH %s: file %r, reference %r" % (k, a, b))
    print("%s: %d numbers checked against the reference, %d mismatched"
          % (path, len(pairs), len(bad)))
    return 0 if not bad else 1


def read_rust(path):
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows:
        raise ValueError("%s: no rows" % path)
    for c in ["t"] + STATES + COMMANDS:
        if c not in rows[0]:
            raise ValueError("%s: no column %r" % (path, c))
    t = np.array([float(r["t"]) for r in rows])
    X = np.array([[float(r[c]) for c in STATES] for r in rows])
    U = np.array([[float(r[c]) for c in COMMANDS] for r in rows])
    return t, X, U


def fly(x0, U, h, substeps, method, p):
    """The reference over the rows' commands, each held for one control
    period of `substeps` steps of h."""
    X = np.empty((len(U), 15))
    x = np.array(x0, float)
    for k in range(len(U)):
        X[k] = x
        for _ in range(substeps):
            x = ref.step(x, U[k], h, p, method)
    return X


def compare(path, h, substeps, rtol, atol=1e-12):
    t, X_rust, U = read_rust(path)
    p = ref.make_params()
    X_ref = fly(X_rust[0], U, h, substeps, "held", p)
    X_src = fly(X_rust[0], U, h * substeps, 1, "source", p)
    worst = (0.0, None)
    failed = []
    print("%-8s %12s %12s %10s %12s" % ("column", "scale", "max |diff|", "rel", "vs source"))
    for i, name in enumerate(STATES):
        scale = float(np.max(np.abs(X_ref[:, i])))
        d = float(np.max(np.abs(X_rust[:, i] - X_ref[:, i])))
        ds = float(np.max(np.abs(X_rust[:, i] - X_src[:, i])))
        rel = d / scale if scale > 0 else 0.0
        print("%-8s %12.5g %12.3e %10.2e %12.3e" % (name, scale, d, rel, ds))
        if d > rtol * scale + atol:
            failed.append(name)
        if rel > worst[0]:
            worst = (rel, name)
    print("%s: %d rows, h = %g s x %d substeps; worst relative difference %.3e (%s)"
          % (path, len(t), h, substeps, worst[0], worst[1]))
    if failed:
        print("RESULT: FAIL (rtol %g): %s" % (rtol, ", ".join(failed)))
        return 1
    print("RESULT: PASS (rtol %g, atol %g)" % (rtol, atol))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vehicle", help="vehicle TOML to check against the parameter table")
    ap.add_argument("--compare", help="Rust open-loop CSV to re-fly")
    ap.add_argument("--h", type=float, default=0.01, help="integration step, s")
    ap.add_argument("--substeps", type=int, default=2, help="steps per control period")
    ap.add_argument("--rtol", type=float, default=1e-12)
    a = ap.parse_args(argv)
    if not (a.vehicle or a.compare):
        ap.error("give --vehicle or --compare")
    if not (a.h > 0 and math.isfinite(a.h)) or a.substeps < 1:
        ap.error("--h must be > 0 and --substeps >= 1")
    rc = 0
    try:
        if a.vehicle:
            rc |= check_vehicle(a.vehicle)
        if a.compare:
            rc |= compare(a.compare, a.h, a.substeps, a.rtol)
    except (OSError, ValueError, KeyError) as e:
        print("error: %s" % e, file=sys.stderr)
        return 2
    return rc


if __name__ == "__main__":
    sys.exit(main())
