"""Vehicle: the batch axis, and the model's identities."""

import numpy as np
import pytest

import hmauv

from conftest import REPO

RNG = np.random.default_rng(3)


@pytest.fixture(scope="module")
def vehicle():
    return hmauv.load_vehicle(REPO / "vehicles" / "hm_auv.toml")


def test_matrices(vehicle):
    m = vehicle.mass_matrix
    assert m.shape == (6, 6)
    assert np.array_equal(m, vehicle.m_rb + vehicle.m_a)
    assert np.allclose(m @ vehicle.mass_matrix_inverse, np.eye(6), atol=1e-12)
    assert vehicle.mass_kg == pytest.approx(21.47, abs=0.01)


def test_vectorised_acceleration_equals_single_calls(vehicle):
    nu = RNG.uniform(-1, 1, (50, 6))
    tau = RNG.uniform(-20, 20, (50, 6))
    eta = RNG.uniform(-1, 1, (50, 6))
    batch = vehicle.acceleration(nu, tau, eta)
    assert batch.shape == (50, 6)
    for i in range(50):
        single = vehicle.acceleration(nu[i], tau[i], eta[i])
        assert single.shape == (6,)
        assert np.array_equal(single, batch[i])
    # Any leading shape; one row broadcasts.
    nd = vehicle.acceleration(nu.reshape(5, 10, 6), tau[0], eta[0])
    assert nd.shape == (5, 10, 6)
    assert np.array_equal(nd.reshape(50, 6)[7], vehicle.acceleration(nu[7], tau[0], eta[0]))


def test_equations_of_motion(vehicle):
    """M ν̇ = τ − C(ν)ν − D(ν)ν − g(η) (paper Eq. 14), term by term."""
    nu = RNG.uniform(-1, 1, (20, 6))
    tau = RNG.uniform(-20, 20, (20, 6))
    eta = RNG.uniform(-1, 1, (20, 6))
    acc = vehicle.acceleration(nu, tau, eta)
    c = vehicle.coriolis(nu)
    d = vehicle.damping(nu)
    g = vehicle.restoring(eta)
    assert c.shape == d.shape == (20, 6, 6)
    # C(ν) skew-symmetric (Fossen 2021 Thm 3.2).
    assert np.allclose(c, -np.swapaxes(c, 1, 2), atol=1e-12)
    n = np.einsum("nij,nj->ni", c + d, nu) + g
    assert np.allclose(vehicle.forcing(nu, eta), n, rtol=1e-12, atol=1e-12)
    assert np.allclose(acc @ vehicle.mass_matrix.T, tau - n, rtol=1e-10, atol=1e-10)


def test_bad_shapes(vehicle):
    with pytest.raises(ValueError, match=r"nu: expected an array of shape \(\.\.\., 6\)"):
        vehicle.acceleration(np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError, match="leading"):
        vehicle.acceleration(np.zeros((3, 6)), np.zeros((4, 6)))
