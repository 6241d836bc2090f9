#!/usr/bin/env python3
"""Time the numpy reference loop and print ONE JSON line.

    python3 speed.py [SCENARIO.toml] [--repeats N] [--log]

Default scenario: spiral_check.toml next to this file (the 80 s Eq. 22
spiral, RK4 at 1 kHz, 100 Hz control: 80,000 integration steps). The timed
region is the closed loop only (hmauv_ref.simulate): parsing, gains and the
matrix inverses are set up before the clock starts; CSV rows are collected
only with --log (the file is never written). With --repeats N the fastest
of N runs is reported (the usual estimator on a shared, noisy machine).

Fields:
  ns_per_step      wall time of the loop / integration steps (so a step
                   includes 1/(T_c/h) of a control update: PID, allocation)
  steps_per_s      integration steps per second
  real_time_factor simulated seconds per wall-clock second
  cpu_s, cpu_ns_per_step  the same from the process CPU time (less sensitive
                   to other jobs on a shared machine)
  control_steps, integration_steps, wall_s, wall_s_all (every repeat)

A Rust xtask can run this and the Rust loop on the same scenario and print
the ratio of the two ns_per_step.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import hmauv_ref  # noqa: E402


def main(argv=None) -> int:
    here = Path(__file__).resolve().parent
    ap = argparse.ArgumentParser(description="Time the numpy reference closed loop; one JSON line.")
    ap.add_argument("scenario", nargs="?", type=Path, default=here / "spiral_check.toml")
    ap.add_argument("--repeats", type=int, default=1, help="runs; the fastest is reported (default 1)")
    ap.add_argument("--log", action="store_true", help="collect the CSV rows in memory while timing")
    args = ap.parse_args(argv)
    if args.repeats < 1:
        print("error: --repeats must be >= 1", file=sys.stderr)
        return 2
    try:
        cfg = hmauv_ref.load_scenario(args.scenario)
        walls, cpus = [], []
        res = None
        for _ in range(args.repeats):
            res = hmauv_ref.simulate(cfg, log=args.log)
            walls.append(res.wall_s)
            cpus.append(res.cpu_s)
    except hmauv_ref.RefError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    best = min(walls)
    steps = res.integration_steps
    sim_s = steps * cfg.dt_s
    print(json.dumps({
        "impl": "python-numpy",
        "scenario": str(args.scenario),
        "attitude": cfg.attitude,
        "integrator": cfg.integrator,
        "logging": args.log,
        "control_steps": res.control_steps,
        "integration_steps": steps,
        "simulated_s": sim_s,
        "wall_s": best,
        "wall_s_all": walls,
        "cpu_s": min(cpus),
        "cpu_ns_per_step": min(cpus) / steps * 1e9,
        "ns_per_step": best / steps * 1e9,
        "steps_per_s": steps / best,
        "real_time_factor": sim_s / best,
        "python": platform.python_version(),
        "numpy": np.__version__,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
