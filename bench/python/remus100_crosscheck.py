#!/usr/bin/env python3
"""Cross-check of remus100_reference.py against PythonVehicleSimulator.

Runs each open-loop case (rpm_step, rudder_step, stern_plane_step; each once
without and once with an ocean current, plus commands beyond the fin and rpm
limits and a reverse-rpm step; see RUNS) through

  * the independent numpy reference `remus100_reference.py` (this folder), and
  * PythonVehicleSimulator's `remus100` class (vendored unchanged under
    `bench/PythonVehicleSimulator/`), stepped exactly as its
    `mainLoop.simulate` does: `vehicle.dynamics(...)` then `attitudeEuler(...)`,

from the same initial state, with the same commands, the same step
(h = 0.02 s, the source's main.py sample time) and the same integrator (the
source's: forward Euler for nu and the actuators, then the attitude with the
updated nu; the reference's method "source").

It prints, per case, the largest absolute difference of each state over the
run and that difference relative to the state's scale (max |x| over the run),
and exits 1 if any state is outside the tolerance, 0 otherwise.

Tolerance: |a - b| <= RTOL * scale + ATOL per state, RTOL = 1e-9,
ATOL = 1e-12 (in the state's SI unit, rpm for n). Why: both programs
evaluate the same formulas in double precision but in a different order
(closed-form M_RB against H^T M H, cross products against the Coriolis
matrix with entries zeroed, a vectorised strip sum against an accumulating
loop, atanh against log), so each step differs by a few ulp (~1e-16
relative). Every velocity DOF of the model is damped and the positions and
heading only integrate them, so such differences grow at most linearly over
the 3,000 steps of a case: ~1e-16 x 3e3 x the model's amplification
(~1e2) ~ 1e-11 relative. 1e-9 leaves two orders of margin for that, while a
modelling difference is far above it: the sensitivity lines printed at the
end show that changing one parameter by one part in a million (1e-6
relative) moves the result by >~1e-7 relative, and a wrong sign or a missing
term by O(1). ATOL covers states that stay at rounding level (e.g. w in a
pure rudder step, where the scale itself is ~1e-16).

Also printed (information, not checked): the reference with RK4 against the
source scheme (the discretisation error of h = 0.02 s, to know what an RK4
implementation should expect), and the mean time of one step of each
(source: dynamics + attitudeEuler; reference: step(..., "source")).

Usage: python3 bench/python/remus100_crosscheck.py [--json]
"""

import argparse
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PVS_SRC = os.path.join(HERE, "..", "PythonVehicleSimulator", "src")
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.abspath(PVS_SRC))

import remus100_reference as ref  # noqa: E402
# The vendored copy has no lib/__init__.py or vehicles/__init__.py (they
# import the plotting module and so matplotlib); both folders are namespace
# packages and these imports load only gnc, control, guidance and remus100.
from python_vehicle_simulator.vehicles.remus100 import remus100  # noqa: E402
from python_vehicle_simulator.lib.gnc import attitudeEuler  # noqa: E402

RTOL = 1e-9
ATOL = 1e-12
H = 0.02
STATE = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
         "delta_r", "delta_s", "n"]
ANGLES = {3, 4, 5}

# (name, case, current speed m/s, current direction deg, case options)
RUNS = [
    ("rpm_step", "rpm_step", 0.0, 0.0, {}),
    ("rudder_step", "rudder_step", 0.0, 0.0, {}),
    ("stern_plane_step", "stern_plane_step", 0.0, 0.0, {}),
    ("rpm_step+current", "rpm_step", 0.5, 30.0, {}),
    ("rudder_step+current", "rudder_step", 0.5, 30.0, {}),
    ("stern_plane_step+current", "stern_plane_step", 0.5, 30.0, {}),
    # the limits: commands beyond 15 deg and 1525 rpm, and the reverse
    # (braking) branch of the propeller law
    ("rudder_step-20deg-limits", "rudder_step", 0.0, 0.0, {"deg": -20.0}),
    # (10 s: held at 15 deg the vehicle pitches to -67 deg by 10 s and
    # through -88 deg by 20 s, at the Euler-angle singularity)
    ("stern_plane_step+20deg-limits", "stern_plane_step", 0.0, 0.0,
     {"deg": 20.0, "duration": 10.0}),
    ("rpm_step-1600rpm-limit", "rpm_step", 0.0, 0.0, {"rpm": 1600.0}),
    ("rpm_step-reverse-800rpm", "rpm_step", 0.0, 0.0, {"rpm": -800.0}),
]


def run_pvs(x0, inp, N, V_c, beta_deg, h=H):
    veh = remus100("stepInput", 0, 0, 0, V_c, beta_deg)
    eta = np.array(x0[0:6], float)
    nu = np.array(x0[6:12], float)
    ua = np.array(x0[12:15], float)
    X = np.empty((N + 1, 15))
    for k in range(N + 1):
        X[k, 0:6], X[k, 6:12], X[k, 12:15] = eta, nu, ua
        if k < N:
            uc = inp(k * h)
            nu, ua = veh.dynamics(eta, nu, ua, uc, h)
            eta = attitudeEuler(eta, nu, h)
    return X


def run_ref(x0, inp, N, p, method="source", h=H):
    X = np.empty((N + 1, 15))
    x = np.array(x0, float)
    for k in range(N + 1):
        X[k] = x
        if k < N:
            x = ref.step(x, inp(k * h), h, p, method)
    return X


def differences(A, B):
    out = []
    for j, name in enumerate(STATE):
        d = A[:, j] - B[:, j]
        if j in ANGLES:
            d = (d + math.pi) % (2 * math.pi) - math.pi
        ad = float(np.max(np.abs(d)))
        scale = float(max(np.max(np.abs(A[:, j])), np.max(np.abs(B[:, j]))))
        out.append((name, ad, ad / scale if scale > 0 else 0.0, scale,
                    ad <= RTOL * scale + ATOL))
    return out


def time_steps(fn, n):
    fn(50)                           # warm-up
    t0 = time.perf_counter()
    fn(n)
    return (time.perf_counter() - t0) / n


def main(argv=None):
    ap = argparse.ArgumentParser(description="REMUS 100 cross-check")
    ap.add_argument("--json", action="store_true", help="also print one JSON line")
    ap.add_argument("--timing-steps", type=int, default=20000)
    a = ap.parse_args(argv)

    ok = True
    summary = {"rtol": RTOL, "atol": ATOL, "h": H, "cases": {}}
    for name, case, V_c, beta_deg, opts in RUNS:
        p = ref.make_params(V_c=V_c, beta_c=beta_deg * ref.D2R)
        opts = dict(opts)
        duration = opts.pop("duration", None)
        T, x0, inp = ref.case_setup(case, p, **opts)
        T = T if duration is None else duration
        N = int(round(T / H))
        Xr = run_ref(x0, inp, N, p)
        Xs = run_pvs(x0, inp, N, V_c, beta_deg)
        Xk = run_ref(x0, inp, N, p, "rk4")
        diffs = differences(Xr, Xs)
        case_ok = all(d[4] for d in diffs)
        ok &= case_ok
        worst = max(diffs, key=lambda d: d[2])
        print("== %s (V_c = %g m/s, beta_c = %g deg, %s%d steps of %g s): %s"
              % (name, V_c, beta_deg,
                 "".join("%s = %g, " % kv for kv in opts.items()), N, H,
                 "ok" if case_ok else "FAIL"))
        print("   %-8s %12s %12s %12s" % ("state", "max|diff|", "rel", "scale"))
        for nm, ad, rd, sc, good in diffs:
            print("   %-8s %12.3e %12.3e %12.4g%s" % (nm, ad, rd, sc, "" if good else "  <-- over"))
        rk = differences(Xk, Xr)
        wrk = max(rk, key=lambda d: d[2])
        print("   worst: %s rel %.3e (abs %.3e); final u = %.6f m/s, psi = %.4f rad, "
              "theta = %.4f rad, z = %.3f m"
              % (worst[0], worst[2], worst[1], Xr[-1, 6], Xr[-1, 5], Xr[-1, 4], Xr[-1, 2]))
        print("   (info) reference RK4 vs source Euler at h = %g s: worst %s rel %.3e"
              % (H, wrk[0], wrk[2]))
        summary["cases"][name] = {
            "ok": case_ok, "worst_state": worst[0], "worst_rel": worst[2],
            "worst_abs": worst[1],
            "per_state_abs": {d[0]: d[1] for d in diffs},
            "per_state_rel": {d[0]: d[2] for d in diffs},
            "rk4_vs_euler_worst_rel": wrk[2],
        }

    # Sensitivity: what a real model difference looks like at this tolerance.
    print("== sensitivity (reference vs reference with one parameter x (1 + 1e-6))")
    for case, key in [("rpm_step", "KT_0"), ("rudder_step", "CL_delta_r"),
                      ("stern_plane_step", "CL_delta_s"), ("rudder_step", "Cd_2D")]:
        p = ref.make_params()
        T, x0, inp = ref.case_setup(case, p)
        N = int(round(T / H))
        Xa = run_ref(x0, inp, N, p)
        q = dict(p)
        q[key] = p[key] * (1 + 1e-6)
        Xb = run_ref(x0, inp, N, q)
        w = max(differences(Xa, Xb), key=lambda d: d[2])
        print("   %-16s %-11s worst %s rel %.3e" % (case, key, w[0], w[2]))

    # Timing of one step (rpm_step's first steps from rest, then cruise).
    n = a.timing_steps
    p = ref.make_params()
    T, x0, inp = ref.case_setup("rpm_step", p)
    u_c = np.array([0.0, 0.0, 1525.0])

    def pvs_steps(k):
        veh = remus100("stepInput", 0, 0, 0, 0.0, 0.0)
        eta, nu, ua = np.zeros(6), np.zeros(6), np.zeros(3)
        for _ in range(k):
            nu, ua = veh.dynamics(eta, nu, ua, u_c, H)
            eta = attitudeEuler(eta, nu, H)

    def ref_steps(k, method="source"):
        x = np.zeros(15)
        for _ in range(k):
            x = ref.step(x, u_c, H, p, method)

    t_pvs = min(time_steps(pvs_steps, n) for _ in range(3))
    t_ref = min(time_steps(ref_steps, n) for _ in range(3))
    t_rk4 = min(time_steps(lambda k: ref_steps(k, "rk4"), n // 4) for _ in range(3))
    print("== timing (best of 3 runs, each the mean of %d steps; Python %s, numpy %s)"
          % (n, sys.version.split()[0], np.__version__))
    print("   PythonVehicleSimulator remus100 (dynamics + attitudeEuler): %9.1f us/step"
          % (t_pvs * 1e6))
    print("   reference step, source Euler scheme:                        %9.1f us/step"
          % (t_ref * 1e6))
    print("   reference step, RK4 (4 derivatives):                        %9.1f us/step"
          % (t_rk4 * 1e6))
    summary["timing_ns_per_step"] = {"pvs_remus100": t_pvs * 1e9,
                                     "reference_source_euler": t_ref * 1e9,
                                     "reference_rk4": t_rk4 * 1e9}
    summary["ok"] = ok
    print("RESULT: %s (rtol %g, atol %g)" % ("PASS" if ok else "FAIL", RTOL, ATOL))
    if a.json:
        print(json.dumps(summary))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
