#!/usr/bin/env python3
"""Run the Rust `hmauv run` and the numpy reference on one scenario and
compare the two time series (cross-implementation check).

    python3 crosscheck.py [SCENARIO.toml] [--hmauv PATH] [--rtol 1e-9] [--keep DIR]

* SCENARIO defaults to spiral_check.toml next to this file.
* The Rust binary: --hmauv PATH, else $HMAUV_BIN, else
  `cargo run --release -q -p hmauv-scenarios --` from the workspace root
  (honouring $CARGO_TARGET_DIR).
* Without numpy it prints `SKIPPED: ...` and exits 0, so a caller (test or
  xtask) can report the skip plainly instead of failing.

Exit status: 0 agreement within --rtol (or skipped), 1 disagreement,
2 a run failed.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Rust vs numpy cross-check of one hmauv scenario.")
    ap.add_argument("scenario", nargs="?", type=Path, default=HERE / "spiral_check.toml")
    ap.add_argument("--hmauv", help="path to the Rust `hmauv` binary")
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--keep", type=Path, help="write rs/ and py/ outputs here instead of a temporary folder")
    args = ap.parse_args(argv)
    try:
        import numpy  # noqa: F401
    except ImportError:
        print("SKIPPED: the numpy cross-check needs python3 with numpy (pip install numpy)")
        return 0

    hmauv = args.hmauv or os.environ.get("HMAUV_BIN")
    rust_cmd = [hmauv] if hmauv else ["cargo", "run", "--release", "-q", "-p", "hmauv-scenarios", "--"]
    with tempfile.TemporaryDirectory(prefix="hmauv-crosscheck-") as tmp:
        out = args.keep or Path(tmp)
        rs, py = out / "rs", out / "py"
        scen = str(args.scenario.resolve())
        r = subprocess.run(rust_cmd + ["run", scen, "--out", str(rs)], cwd=ROOT)
        if r.returncode != 0:
            print(f"FAILED: the Rust run exited with {r.returncode}", file=sys.stderr)
            return 2
        r = subprocess.run([sys.executable, str(HERE / "hmauv_ref.py"), scen, "--out", str(py)])
        if r.returncode != 0:
            print(f"FAILED: the numpy reference exited with {r.returncode}", file=sys.stderr)
            return 2
        r = subprocess.run([sys.executable, str(HERE / "compare.py"), str(rs / "timeseries.csv"),
                            str(py / "timeseries.csv"), "--rtol", repr(args.rtol), "--windows", "8"])
        return r.returncode


if __name__ == "__main__":
    sys.exit(main())
