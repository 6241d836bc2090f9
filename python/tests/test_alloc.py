"""Allocators on arrays of wrenches."""

import numpy as np
import pytest

import hmauv

from conftest import REPO

RNG = np.random.default_rng(5)


@pytest.fixture(scope="module")
def vehicle():
    return hmauv.load_vehicle(REPO / "vehicles" / "hm_auv.toml")


@pytest.mark.parametrize("kind", ["exact", "constrained", "as_published", "paper_corrected"])
def test_batch_equals_single(vehicle, kind):
    tau = RNG.uniform(-10, 10, (40, 6))
    a = hmauv.Allocator(kind, vehicle)
    assert a.name == kind
    batch = a.allocate(tau)
    assert batch["thrust_n"].shape == (40, 3)
    assert batch["produced"].shape == (40, 6)
    assert len(batch["status"]) == 40
    b = hmauv.Allocator(kind, vehicle)
    for i in range(40):
        one = b.allocate(tau[i])
        assert one["thrust_n"].shape == (3,)
        for key in ("thrust_n", "tilt_rad", "produced"):
            assert np.array_equal(one[key], batch[key][i], equal_nan=True), key
        assert one["status"] == [batch["status"][i]]


def test_exact_reproduces_the_wrench(vehicle):
    tau = RNG.uniform(-10, 10, (100, 6))
    out = hmauv.Allocator("exact", vehicle).allocate(tau)
    assert np.allclose(out["produced"], tau, rtol=1e-10, atol=1e-10)
    b = hmauv.Allocator("exact", vehicle).matrix
    u = np.stack(
        [out["thrust_n"] * np.cos(out["tilt_rad"]), out["thrust_n"] * np.sin(out["tilt_rad"])], -1
    ).reshape(100, 6)
    assert np.allclose(u @ b.T, tau, rtol=1e-9, atol=1e-9)


def test_constrained_within_limits(vehicle):
    tau = RNG.uniform(-200, 200, (30, 6))
    out = hmauv.Allocator("constrained", vehicle, control_period_s=0.01).allocate(tau, np.zeros(3))
    assert np.all(np.abs(out["thrust_n"]) <= 40.0 + 1e-9)
    assert out["limited"].any()


def test_errors(vehicle):
    with pytest.raises(ValueError, match="unknown allocator"):
        hmauv.Allocator("magic", vehicle)
    with pytest.raises(hmauv.AllocationError, match="wrench 1: wrench component 2"):
        hmauv.Allocator("exact", vehicle).allocate([[0.0] * 6, [0, 0, np.nan, 0, 0, 0]])
