"""Shared fixtures: the workspace under test and the CLI built from it."""

import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def cli_path() -> Path:
    """The `hmauv` binary: $HMAUV_CLI, or target/release/hmauv (built if missing)."""
    env = os.environ.get("HMAUV_CLI")
    if env:
        return Path(env)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    exe = target / "release" / "hmauv"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-p", "hmauv-scenarios", "--bin", "hmauv"],
            cwd=REPO,
            check=True,
        )
    return exe


@pytest.fixture(scope="session")
def cli():
    exe = cli_path()

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], cwd=REPO, capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"hmauv {' '.join(map(str, args))} failed: {p.stderr}")
        return p

    return run


@pytest.fixture(scope="session")
def repo():
    return REPO


def scenario_text(repo: Path, name: str, **simulation) -> str:
    """A bundled scenario's text with its vehicle path made absolute and
    `[simulation]` keys added (for files written to a temporary folder)."""
    text = (repo / "scenarios" / name).read_text()
    text = text.replace('"../vehicles/', f'"{repo / "vehicles"}/')
    extra = "".join(f"{k} = {v}\n" for k, v in simulation.items())
    return text.replace("[simulation]\n", "[simulation]\n" + extra, 1)
