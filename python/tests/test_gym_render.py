"""render_mode="rgb_array" and the Rust action sampler of the environments."""

import io
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import hmauv
import hmauv.gym

from conftest import REPO

AXIS_X = (210, 40, 40)  # x_b's colour in crates/plot/src/animation.rs
THRUST = (230, 140, 20)  # the thrust arrows'


def count_colour(frame, rgb):
    return int(np.all(frame == np.array(rgb, dtype=np.uint8), axis=-1).sum())


def test_check_env_with_rgb_array():
    """Gymnasium's checker (its warnings as failures) on an environment that
    renders: metadata's render modes and fps, render's return type. Catches
    a render mode declared and not honoured, or a missing render_fps."""
    env = gym.make("hmauv/Spiral-v0", render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    assert env.unwrapped.metadata["render_fps"] == pytest.approx(100.0)
    assert gym.make("hmauv/Spiral1kHz-v0").unwrapped.metadata["render_fps"] == pytest.approx(1000.0)


def test_render_draws_the_state():
    """render() is an (H, W, 3) uint8 frame that shows the state: the body
    axes always, the thrust arrows once the thrusters push, a changed
    attitude a changed picture. Catches a blank or constant frame, a frame
    of the wrong shape (W and H swapped), and thrusts not drawn."""
    env = hmauv.gym.HmauvEnv(render_mode="rgb_array", render_size=(400, 300), init_pose=[0.0] * 6,
                             init_nu=[0.0] * 6)
    env.reset(seed=1)
    f0 = env.render()
    assert f0.shape == (300, 400, 3) and f0.dtype == np.uint8
    # At rest no thrust yet: the thrust colour is the legend's alone.
    assert count_colour(f0, AXIS_X) > 100
    for _ in range(50):
        env.step(np.array([1.0, 1.0, 0.2, 0.5, -0.5, 0.5], dtype=np.float32))
    f1 = env.render()
    assert count_colour(f1, THRUST) > count_colour(f0, THRUST) + 100
    assert (f0 != f1).any(axis=-1).mean() > 0.01
    assert hmauv.gym.HmauvEnv().render() is None  # no render mode
    with pytest.raises(ValueError, match="render_mode must be None or 'rgb_array'"):
        hmauv.gym.HmauvEnv(render_mode="human")
    with pytest.raises(ValueError, match="width must be 100 to 4096 px, got 5"):
        env._sim.render(5, 300)
    with pytest.raises(RuntimeError, match="reset"):
        hmauv.gym.HmauvEnv(render_mode="rgb_array").render()


def test_vector_env_renders_each_vehicle():
    """The batch's frames are each vehicle's own (catches every vehicle drawn
    from vehicle 0's state)."""
    env = hmauv.gym.HmauvVectorEnv(2, render_mode="rgb_array", render_size=(200, 200))
    env.reset(seed=[1, 2])
    frames = env.render()
    assert len(frames) == 2 and frames[0].shape == (200, 200, 3)
    assert (frames[0] != frames[1]).any()
    one = hmauv.gym.HmauvEnv(render_mode="rgb_array", render_size=(200, 200))
    one._sim.reset(env._sim.seed_of(1))
    assert np.array_equal(one.render(), frames[1])


def test_render_is_the_animations_frame():
    """The frame at reset (no start offsets) is the first frame of `hmauv
    plot`'s roll.gif, up to the GIF's palette (each GIF pixel is the nearest
    palette colour of ours). Catches a second drawing that drifts from the
    animation's: another scale, view, caption or size."""
    from PIL import Image
    sc = hmauv.load_scenario(REPO / "scenarios" / "step_yaw.toml").with_settings(duration_s=1.0)
    gif = Image.open(io.BytesIO(hmauv.figures(sc, frame_step_s=0.5)["roll.gif"]))
    first = np.asarray(gif.convert("RGB"))
    env = hmauv.gym.HmauvEnv(scenario=sc, render_mode="rgb_array", init_pose=[0.0] * 6,
                             init_nu=[0.0] * 6)
    env.reset(seed=0)
    ours = env.render()
    assert ours.shape == first.shape
    far = np.abs(ours.astype(int) - first.astype(int)).max(axis=-1) > 40
    assert far.mean() < 1e-3, far.mean()


def test_sample_actions_bounds_and_determinism():
    """sample_actions draws in the action space (float32 in [−1, 1)), the
    same seed the same array, another seed another, and covers the box
    (catches a sampler that ignores its seed, returns float64, which
    action_space.contains refuses, or draws outside the bounds)."""
    env = hmauv.gym.HmauvEnv()
    a = env.sample_actions(20_000, seed=5)
    assert a.shape == (20_000, env.act_dim) and a.dtype == np.float32
    assert a.min() >= -1.0 and a.max() <= 1.0
    assert a.min() < -0.999 and a.max() > 0.999 and abs(a.mean()) < 0.02
    assert all(env.action_space.contains(x) for x in a[:100])
    assert np.array_equal(a, env.sample_actions(20_000, seed=5))
    assert not np.array_equal(a, env.sample_actions(20_000, seed=6))
    env.reset(seed=9)
    b = env.sample_actions(3)
    env.reset(seed=9)
    assert np.array_equal(b, env.sample_actions(3))
    with pytest.raises(ValueError, match="more than 268435456 numbers"):
        env.sample_actions(2**40, seed=1)

    venv = hmauv.gym.HmauvVectorEnv(3)
    c = venv.sample_actions(10, seed=5)
    assert c.shape == (10, 3, venv.act_dim) and c.dtype == np.float32
    assert venv.action_space.contains(c[0])
    # The batch's draws are the single environment's rows, reshaped.
    assert np.array_equal(c.reshape(30, -1), env.sample_actions(30, seed=5))
    venv.reset(seed=1)
    for t in range(3):
        venv.step(c[t])


def test_sample_actions_arguments_are_checked():
    """A negative n, a seed outside [0, 2**64) or a float is refused naming
    the argument, not an OverflowError of the conversion."""
    env = hmauv.gym.HmauvEnv()
    for n, seed, err, says in [
        (-1, 0, ValueError, "n must be"),
        (3, -1, ValueError, "seed must be"),
        (3, 2**64, ValueError, "seed must be"),
        (3.5, 0, TypeError, "n must be an int"),
    ]:
        with pytest.raises(err, match=says):
            env.sample_actions(n, seed=seed)
    assert env.sample_actions(2, seed=2**64 - 1).shape[0] == 2
