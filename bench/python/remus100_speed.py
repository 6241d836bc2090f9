#!/usr/bin/env python3
"""Time one closed-loop step of PythonVehicleSimulator's REMUS 100.

One step is what the source's `mainLoop.simulate` does per sample with the
depth and heading autopilot (`remus100("depthHeadingAutopilot", ...)`):

    u_control = vehicle.depthHeadingAutopilot(eta, nu, h)
    nu, u_actual = vehicle.dynamics(eta, nu, u_actual, u_control, h)
    eta = attitudeEuler(eta, nu, h)

at h = 0.02 s (the source's main.py sample time), from rest at 5 m toward
15 m depth and 45 degrees at 1525 rpm in a 0.3 m/s current, the vendored
copy unchanged (bench/PythonVehicleSimulator/, MIT). The source's plotting
and simulation-table code is not run. Prints one JSON line: the fastest of
`--repeats` runs of `--steps` steps, ns per step, and the versions.

`cargo xtask bench` runs it beside the Rust REMUS 100 closed-loop step in
the same invocation.
"""

import argparse
import json
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.abspath(os.path.join(HERE, "..", "PythonVehicleSimulator", "src")))

import numpy as np  # noqa: E402
# Namespace packages: only gnc, control, guidance and remus100 are loaded
# (the vendored copy has no __init__.py that would import matplotlib).
from python_vehicle_simulator.vehicles.remus100 import remus100  # noqa: E402
from python_vehicle_simulator.lib.gnc import attitudeEuler  # noqa: E402

H = 0.02


def run(steps):
    veh = remus100("depthHeadingAutopilot", 15.0, 45.0, 1525, 0.3, 90.0)
    eta = np.array([0.0, 0.0, 5.0, 0.0, 0.0, 0.0])
    nu = np.zeros(6)
    ua = np.zeros(3)
    t0 = time.perf_counter()
    for _ in range(steps):
        uc = veh.depthHeadingAutopilot(eta, nu, H)
        nu, ua = veh.dynamics(eta, nu, ua, uc, H)
        eta = attitudeEuler(eta, nu, H)
    return time.perf_counter() - t0, eta


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    if a.steps < 1 or a.repeats < 1:
        ap.error("--steps and --repeats must be >= 1")
    run(100)  # warm-up
    best = min(run(a.steps)[0] for _ in range(a.repeats))
    print(json.dumps({
        "what": "PythonVehicleSimulator remus100: depthHeadingAutopilot + dynamics + attitudeEuler",
        "h_s": H,
        "steps": a.steps,
        "repeats": a.repeats,
        "ns_per_step": 1e9 * best / a.steps,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
