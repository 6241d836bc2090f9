"""README's Python example runs as printed (with a stand-in for matplotlib
when it is not installed: the example's plotting calls are recorded)."""

import re
import sys
import types

import numpy as np

from conftest import REPO


def example() -> str:
    text = (REPO / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1
    return blocks[0]


def test_readme_example(monkeypatch):
    calls = []
    plt = types.ModuleType("matplotlib.pyplot")
    for name in ("plot", "xlabel", "ylabel", "legend", "show"):
        setattr(plt, name, lambda *a, _n=name, **k: calls.append((_n, a)))
    mpl = types.ModuleType("matplotlib")
    mpl.pyplot = plt
    monkeypatch.setitem(sys.modules, "matplotlib", mpl)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", plt)
    code = example()
    assert len(code.strip().splitlines()) <= 10
    ns: dict = {}
    exec(compile(code, "README.md", "exec"), ns)
    r = ns["r"]
    plots = [a for n, a in calls if n == "plot"]
    assert np.array_equal(plots[0][1], r["phi_d"]) and np.array_equal(plots[1][1], r["phi"])
    assert r.summary["scenario"] == "spiral"
