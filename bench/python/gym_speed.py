"""Speed of the Gymnasium environments from Python (not a test: prints numbers).

    python3 bench/python/gym_speed.py [--steps N] [--batch 1024]

* single: ``HmauvEnv.step`` called from a Python loop (the environment
  itself, ``env.unwrapped``; and through ``gymnasium.make``'s wrappers),
  steps/s;
* batch: ``HmauvVectorEnv.step`` on ``--batch`` vehicles (Rust, all cores,
  GIL released), vehicle-steps/s.

One step is one control period of the scenario: ``hmauv/Spiral-v0`` 10 ms =
10 RK4 steps of 1 ms (dynamic actuators), ``hmauv/Spiral1kHz-v0`` 1 ms = one
RK4 step. Actions are fixed (zero thrust commands, an episode runs to its
truncation and autoresets: resets are included). Best of 3 repeats.
"""

import argparse
import os
import time

# numpy's BLAS threads would compete with the vehicles for the cores.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import hmauv.gym  # noqa: E402, F401  (registers the environments)


def best(f, repeats=3):
    return min(f() for _ in range(repeats))


def single(env_id, steps, wrapped):
    env = gym.make(env_id)
    e = env if wrapped else env.unwrapped
    a = np.zeros(6, dtype=np.float32)

    def once():
        e.reset(seed=0)
        t = time.perf_counter()
        for _ in range(steps):
            _, _, term, trunc, _ = e.step(a)
            if term or trunc:
                e.reset()
        return time.perf_counter() - t

    return steps / best(once)


def batch(env_id, n, steps):
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    a = np.zeros((n, 6), dtype=np.float32)

    def once():
        venv.reset(seed=0)
        t = time.perf_counter()
        for _ in range(steps):
            venv.step(a)
        return time.perf_counter() - t

    return n * steps / best(once)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=100_000)
    p.add_argument("--batch", type=int, default=1024)
    p.add_argument("--batch-steps", type=int, default=200)
    args = p.parse_args()
    for env_id in ("hmauv/Spiral-v0", "hmauv/Spiral1kHz-v0"):
        raw = single(env_id, args.steps, wrapped=False)
        wrapped = single(env_id, args.steps // 4, wrapped=True)
        b = batch(env_id, args.batch, args.batch_steps)
        print(
            f"{env_id}: single {raw:,.0f} steps/s (gym.make wrappers: {wrapped:,.0f}); "
            f"batch of {args.batch}: {b:,.0f} vehicle-steps/s"
        )


if __name__ == "__main__":
    main()
