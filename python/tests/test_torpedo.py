"""A finned vehicle in Python: the REMUS 100 flown by `hmauv.run` and by
the Gymnasium environment with its fin-and-propeller action space."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hmauv
import hmauv.gym

from conftest import REPO

LAWNMOWER = REPO / "scenarios" / "remus100_lawnmower_ilos.toml"
STEPS = REPO / "scenarios" / "remus100_depth_heading.toml"


def test_run_reports_the_torpedo_metrics():
    # The same run as `hmauv run`: the summary's torpedo block names the
    # uncontrolled DOFs and holds the path metrics.
    r = hmauv.run(hmauv.load_scenario(LAWNMOWER))
    t = r.summary["torpedo"]
    assert t["uncontrolled"] == ["sway", "heave", "roll"]
    assert t["path"]["progress_m"] == pytest.approx(t["path"]["path_length_m"], rel=1e-12)
    assert [f["name"] for f in t["fins"]] == ["rudder", "stern_planes"]


def test_surfaces_action_space_matches_the_layout():
    env = gym.make("hmauv/Spiral-v0", scenario=STEPS, action="surfaces", duration_s=20.0).unwrapped
    # Two fins and one propeller: three entries; the observation adds the
    # three actuators' force and angle to the 18 of the state.
    assert env.act_dim == 3
    assert env.obs_dim == 18 + 2 * 3
    assert env.action_space.shape == (3,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def test_full_propeller_drives_the_vehicle_ahead_and_fins_steer():
    env = hmauv.gym.HmauvEnv(STEPS, action="surfaces", duration_s=40.0, init_pose=[0.0] * 6, init_nu=[0.0] * 6)
    obs, _ = env.reset(seed=0)
    # Full rpm, rudder +1 (15 deg: a turn to starboard), stern planes 0.
    a = np.array([1.0, 0.0, 1.0], dtype=np.float32)
    for _ in range(int(40.0 / env.control_period_s) - 1):
        obs, _, term, trunc, info = env.step(a)
        assert not term, info
    u, r = obs[12], obs[17]
    assert u > 1.5, u  # the propeller at 1525 rpm: about 2.5 m/s
    assert r > 0.05, r  # positive rudder, positive yaw rate
    # The observed rudder angle is the commanded 15 degrees.
    assert obs[18 + 3] == pytest.approx(np.deg2rad(15.0), rel=1e-9)


def test_wrong_action_for_the_vehicle_is_refused():
    with pytest.raises(ValueError, match='use action="surfaces"'):
        hmauv.gym.HmauvEnv(STEPS)
    with pytest.raises(ValueError, match="needs a vehicle with fins"):
        hmauv.gym.HmauvEnv(action="surfaces")
    with pytest.raises(ValueError, match="nothing to allocate"):
        hmauv.gym.HmauvEnv(STEPS, action="surfaces", allocator="exact")


def test_render_draws_a_finned_vehicle():
    # The frame draws the fins' lift and the propeller's thrust as arrows
    # (a stand-in layout); the same state gives the same bytes.
    env = hmauv.gym.HmauvEnv(STEPS, action="surfaces", duration_s=10.0, render_mode="rgb_array")
    env.reset(seed=3)
    for _ in range(100):
        env.step(np.array([0.5, -0.5, 1.0], dtype=np.float32))
    a = env.render()
    b = env.render()
    assert a.shape == (480, 480, 3) and a.dtype == np.uint8
    assert np.array_equal(a, b)
    assert a.std() > 0  # something is drawn


def test_vector_env_flies_finned_vehicles():
    # The batch shares the single environment's action map: two vehicles,
    # one step, the shapes of the surfaces action and observation.
    env = hmauv.gym.HmauvVectorEnv(2, scenario=STEPS, action="surfaces", duration_s=5.0)
    obs, _ = env.reset(seed=[1, 2])
    assert obs.shape == (2, 24)
    obs, r, term, trunc, _ = env.step(np.zeros((2, 3), dtype=np.float32))
    assert obs.shape == (2, 24) and not term.any()
