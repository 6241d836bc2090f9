"""The Gymnasium environments."""

import tomllib
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hmauv
import hmauv.gym
from hmauv._hmauv import Sim

from conftest import REPO, scenario_text


@pytest.mark.parametrize("env_id", ["hmauv/Spiral-v0", "hmauv/Spiral1kHz-v0"])
def test_check_env(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the checker's warnings count as failures
        check_env(env.unwrapped)
    env.close()


def test_check_env_wrench_action_and_uncertainty():
    env = gym.make(
        "hmauv/Spiral-v0", action="wrench", uncertainty=REPO / "sweeps" / "pid_coef_20pct_cgcb_10mm.toml"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def episode(env, seed, steps, actions_seed=0):
    rng = np.random.default_rng(actions_seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, 6).astype(np.float32))
        out.append(np.append(obs, [r, term, trunc]))
        if term or trunc:
            break
    return np.concatenate(out)


def test_episode_is_deterministic_under_a_seed():
    a = episode(gym.make("hmauv/Spiral-v0"), seed=11, steps=300)
    b = episode(gym.make("hmauv/Spiral-v0"), seed=11, steps=300)
    c = episode(gym.make("hmauv/Spiral-v0"), seed=12, steps=300)
    assert np.array_equal(a.view(np.uint64), b.view(np.uint64))
    assert not np.array_equal(a, c)


def test_observation_layout_and_randomised_start():
    env = hmauv.gym.HmauvEnv()
    obs, _ = env.reset(seed=1)
    sc = env.scenario
    r = hmauv.run(sc)
    eta_d0 = np.array([r[k][0] for k in ("x_d", "y_d", "z_d", "phi_d", "theta_d", "psi_d")])
    e, eta, nu, act = obs[:6], obs[6:12], obs[12:18], obs[18:]
    assert np.allclose(e, eta_d0 - eta, atol=1e-12)
    assert 0 < np.max(np.abs(eta - eta_d0)) <= 0.1
    assert 0 < np.max(np.abs(nu)) <= 0.02
    assert np.array_equal(act, np.zeros(6))


def test_truncation_at_duration():
    env = hmauv.gym.HmauvEnv(duration_s=0.1)
    assert env.max_steps == 10 and env.substeps == 10 and env.control_period_s == 0.01
    env.reset(seed=0)
    for k in range(10):
        _, _, term, trunc, _ = env.step(np.zeros(6, dtype=np.float32))
        assert not term
        assert trunc == (k == 9)
    assert env.time_s == pytest.approx(0.1)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(6))


def test_termination_on_divergence(tmp_path):
    f = tmp_path / "tight.toml"
    f.write_text(scenario_text(REPO, "spiral.toml", max_position_error_m=0.5))
    env = hmauv.gym.HmauvEnv(f, action="wrench")
    env.reset(seed=0)
    full = np.array([1, 0, 0, 0, 0, 0], dtype=np.float32)
    for _ in range(2000):
        obs, r, term, trunc, info = env.step(full)
        if term:
            break
    assert term and not trunc
    assert r == -100.0
    assert "diverged" in info["error"] and "max_position_error_m" in info["error"]
    assert np.all(np.isfinite(obs))


def test_bad_action_and_arguments():
    env = hmauv.gym.HmauvEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([np.nan, 0, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(5))
    with pytest.raises(ValueError, match="action must be"):
        hmauv.gym.HmauvEnv(action="torque")
    with pytest.raises(hmauv.InputError):
        hmauv.gym.HmauvEnv(control_period_s=0.0015)
    with pytest.raises(ValueError, match="thrusters"):
        hmauv.gym.HmauvEnv(REPO / "scenarios" / "open_loop_model_check.toml")


def test_vector_env_equals_single_envs():
    n = 8
    venv = gym.make_vec("hmauv/Spiral-v0", num_envs=n, vectorization_mode="vector_entry_point",
                        duration_s=0.5)
    assert isinstance(venv.unwrapped, hmauv.gym.HmauvVectorEnv)
    obs, _ = venv.reset(seed=5)
    assert obs.shape == (n, hmauv.OBS_DIM)
    core = venv.unwrapped._sim
    sc = venv.unwrapped.scenario
    singles = []
    for i in range(n):
        s = Sim(sc)
        o = s.reset(core.seed_of(i))
        assert np.array_equal(o, obs[i])
        singles.append(s)
    rng = np.random.default_rng(0)
    for k in range(60):
        acts = rng.uniform(-1, 1, (n, 6)).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(acts)
        for i, s in enumerate(singles):
            o, r, t, tr = s.step(acts[i])
            assert (t, tr) == (term[i], trunc[i])
            assert r == rew[i]
            if t or tr:
                assert np.array_equal(info["final_obs"][i], o)
                singles[i] = Sim(sc)
                assert np.array_equal(singles[i].reset(core.seed_of(i)), obs[i])
            else:
                assert np.array_equal(o, obs[i])
    assert trunc.any() or k == 59


def test_uncertainty_perturbs_the_plant_like_a_sweep():
    sweep = REPO / "sweeps" / "pid_coef_20pct_cgcb_10mm.toml"
    nominal = hmauv.gym.HmauvEnv()
    perturbed = hmauv.gym.HmauvEnv(uncertainty=sweep)
    a = episode(nominal, seed=3, steps=50)
    b = episode(perturbed, seed=3, steps=50)
    c = episode(hmauv.gym.HmauvEnv(uncertainty=hmauv.load_sweep(sweep)), seed=3, steps=50)
    # The same initial state (the plant's seed is drawn first either way),
    # another plant, the same plant again under the same seed.
    assert np.array_equal(a[: hmauv.OBS_DIM], b[: hmauv.OBS_DIM])
    assert not np.array_equal(a, b)
    assert np.array_equal(b, c)


@pytest.mark.parametrize("kind", ["exact", "constrained", "as_published", "paper_corrected"])
def test_wrench_action_through_each_allocator(kind):
    env = hmauv.gym.HmauvEnv(action="wrench", allocator=kind)
    obs, _ = env.reset(seed=2)
    for _ in range(20):
        obs, r, term, trunc, info = env.step(np.array([0.2, 0, 0.1, 0, 0.05, 0], dtype=np.float32))
        assert not trunc
        if term:  # as published: Eq. 19's NaN stops the run under nan_policy = "fail"
            assert kind == "as_published" and "NaN" in info["error"]
            break
    assert np.all(np.isfinite(obs))
    with pytest.raises(ValueError, match="unknown allocator"):
        hmauv.gym.HmauvEnv(action="wrench", allocator="magic")


BLUEROV2 = REPO / "scenarios" / "bluerov2_spiral.toml"


def test_bluerov2_spaces_and_check_env():
    # Eight fixed thrusters: 18 + 2·8 observations, one thrust per thruster.
    env = gym.make("hmauv/Spiral-v0", scenario=BLUEROV2).unwrapped
    assert (env.obs_dim, env.act_dim) == (34, 8)
    assert env.observation_space.shape == (34,) and env.action_space.shape == (8,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)
    wrench = hmauv.gym.HmauvEnv(BLUEROV2, action="wrench")
    assert (wrench.obs_dim, wrench.act_dim) == (34, 6)


def test_bluerov2_thrust_action_maps_onto_each_thrusters_limits():
    # a = +1 commands thrust_max_n, a = -1 -thrust_min_n's reverse limit, a
    # = 0.5 half the forward limit. After 1 s (35 time constants of the
    # T200's 28.7 ms lag) each thrust equals its command to far below
    # 1e-9 N; a fixed thruster's tilt stays 0.
    with open(REPO / "vehicles" / "bluerov2_heavy.toml", "rb") as f:
        vehicle = tomllib.load(f)
    limits = [(t["thrust_max_n"], t["thrust_min_n"]) for t in vehicle["thrusters"]["thruster"]]
    a = np.array([1, -1, 0.5, -0.5, 1, -1, 0.25, 0], dtype=np.float64)
    want = [x * (hi if x >= 0 else -lo) for x, (hi, lo) in zip(a, limits)]
    s = Sim(hmauv.load_scenario(BLUEROV2), init_pose=[0.0] * 6, init_nu=[0.0] * 6)
    s.reset(0)
    for _ in range(100):
        obs, _, term, _ = s.step(a)
        assert not term
    assert np.allclose(obs[18:26], want, rtol=0, atol=1e-9)
    assert np.array_equal(obs[26:34], np.zeros(8))
    with pytest.raises(ValueError, match=r"shape \(8,\)"):
        s.step(np.zeros(6))


def test_bluerov2_vector_env_equals_single_envs():
    n = 3
    venv = hmauv.gym.HmauvVectorEnv(n, BLUEROV2, duration_s=0.2)
    obs, _ = venv.reset(seed=9)
    assert obs.shape == (n, 34)
    singles = [Sim(venv.scenario) for _ in range(n)]
    for i, s in enumerate(singles):
        assert np.array_equal(s.reset(venv._sim.seed_of(i)), obs[i])
    rng = np.random.default_rng(1)
    for _ in range(10):
        acts = rng.uniform(-1, 1, (n, 8))
        obs, rew, term, trunc, _ = venv.step(acts)
        for i, s in enumerate(singles):
            o, r, _, _ = s.step(acts[i])
            assert np.array_equal(o, obs[i]) and r == rew[i]


def test_bluerov2_refuses_the_papers_allocators():
    with pytest.raises(hmauv.AllocationError):
        hmauv.gym.HmauvEnv(BLUEROV2, action="wrench", allocator="as_published")
