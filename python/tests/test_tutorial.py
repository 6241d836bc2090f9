"""docs/tutorial.md, run as it is written: in an empty folder, in order,
every ```toml file=NAME block written to NAME, every ```sh block run line
by line by bash with `hmauv` on the PATH (each line must succeed), every
```python block run by this interpreter. A tutorial step that no longer
works (a renamed flag, a key the files refuse, a Python call that moved)
fails here."""

import os
import re
import subprocess
import sys
from pathlib import Path

from conftest import REPO, cli_path

TUTORIAL = REPO / "docs" / "tutorial.md"
BLOCK = re.compile(r"^```([^\n]*)\n(.*?)^```\s*$", re.S | re.M)


def blocks():
    """The tutorial's code blocks, as (kind, file name or None, text)."""
    out = []
    for info, body in BLOCK.findall(TUTORIAL.read_text()):
        words = info.split()
        kind = words[0] if words else ""
        name = next((w[5:] for w in words[1:] if w.startswith("file=")), None)
        out.append((kind, name, body))
    return out


def test_the_tutorial_runs_as_written(tmp_path):
    found = blocks()
    kinds = [k for k, _, _ in found]
    # What the tutorial must hold for this test to mean anything: its
    # files, its commands and its Python.
    assert kinds.count("sh") >= 5 and kinds.count("python") >= 1, kinds
    assert sum(1 for k, n, _ in found if k == "toml" and n) >= 2, found
    unknown = [k for k in kinds if k not in ("sh", "toml", "python")]
    assert not unknown, f"a block the test cannot run: {unknown}"
    env = dict(os.environ)
    env["PATH"] = f"{cli_path().parent}{os.pathsep}{env['PATH']}"
    ran = 0
    for kind, name, text in found:
        if kind == "toml":
            assert name, f"a toml block without file=NAME:\n{text}"
            (tmp_path / name).write_text(text)
        elif kind == "sh":
            for line in text.splitlines():
                if not line.strip() or line.lstrip().startswith("#"):
                    continue
                p = subprocess.run(
                    ["bash", "-c", line], cwd=tmp_path, env=env, capture_output=True, text=True
                )
                assert p.returncode == 0, f"{line}\n{p.stdout}\n{p.stderr}"
                ran += 1
        elif kind == "python":
            p = subprocess.run(
                [sys.executable, "-c", text], cwd=tmp_path, env=env, capture_output=True, text=True
            )
            assert p.returncode == 0, f"{text}\n{p.stdout}\n{p.stderr}"
            ran += 1
    # The files the steps claim to write are there.
    for made in [
        "my_auv.toml",
        "run/summary.json",
        "run/rotation.png",
        "run.gif",
        "comparison/compare_errors.png",
        "sweep/summary.json",
        "sweep_smc/runs.csv",
        "python_runs.csv",
    ]:
        assert (tmp_path / made).is_file(), made
    assert ran >= 12, ran
