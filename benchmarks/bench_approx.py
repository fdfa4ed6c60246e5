"""Speed of function approximation: MountainCar semi-gradient SARSA against the env alone; tile-coder lookups.

    .venv/bin/python benchmarks/bench_approx.py

Prints, side by side, the steps per second of

* the **env-only loop**: gymnasium's ``MountainCar-v0`` (time limit lifted) driven by random actions;
* **semi-gradient SARSA** (8 tilings of 8×8 tiles, α = 0.5/8, ε = 0) on the same env, the loop of
  ``book/10_function_approximation.ipynb`` (``approx.semi_gradient_sarsa``);
* the **vectorised runs** (``approx.semi_gradient_sarsa_runs`` on ``approx.MountainCarBatch``),
  counting every step of every run;

with the learner's overhead per step (SARSA minus env) and the ratios; then the throughput of
``TileCoder.active`` on batches of states (dense and hashed) against the one-state lean path.
Timings are process CPU time (``time.process_time``), best of a few repeats, since the machine may
be shared.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

from rlbook_lib import approx
from rlbook_lib.approx import TileCoder

REPEATS = 3


def best_of(fn, repeats: int = REPEATS) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeats):
        start = time.process_time()
        out = fn()
        best = min(best, time.process_time() - start)
    return best, out


def env_only(steps: int) -> int:
    env = gym.make("MountainCar-v0", max_episode_steps=10**9)
    rng = np.random.default_rng(0)
    actions = rng.integers(3, size=steps).tolist()
    env.reset(seed=0)
    for a in actions:
        _, _, terminated, _, _ = env.step(a)
        if terminated:
            env.reset()
    return steps


def sarsa(episodes: int) -> int:
    env = gym.make("MountainCar-v0", max_episode_steps=10**9)
    coder = TileCoder(env.observation_space.low, env.observation_space.high, 8, 8)
    return int(approx.semi_gradient_sarsa(env, coder, episodes, 0.5, seed=0).lengths.sum())


def sarsa_runs(runs: int, episodes: int) -> int:
    mc = approx.MountainCarBatch()
    coder = TileCoder(mc.low, mc.high, 8, 8)
    return int(approx.semi_gradient_sarsa_runs(mc, coder, runs, episodes, 0.5, seed=0).lengths.sum())


def main() -> None:
    t_env, n_env = best_of(lambda: env_only(100_000))
    t_sarsa, n_sarsa = best_of(lambda: sarsa(200))
    t_runs, n_runs = best_of(lambda: sarsa_runs(100, 50), repeats=1)
    us_env = 1e6 * t_env / n_env
    us_sarsa = 1e6 * t_sarsa / n_sarsa
    us_runs = 1e6 * t_runs / n_runs
    print("MountainCar-v0, 8 tilings × 9×9 tiles, α = 0.5/8 (CPU time, best of a few repeats)")
    print(f"{'loop':<44} {'steps':>10} {'steps/s':>10} {'µs/step':>8}")
    print(f"{'env only (gymnasium step, random actions)':<44} {n_env:>10,} {n_env / t_env:>10,.0f} {us_env:>8.1f}")
    print(f"{'semi-gradient SARSA on the gymnasium env':<44} {n_sarsa:>10,} {n_sarsa / t_sarsa:>10,.0f} {us_sarsa:>8.1f}")
    print(f"{'100 runs vectorised (MountainCarBatch)':<44} {n_runs:>10,} {n_runs / t_runs:>10,.0f} {us_runs:>8.2f}")
    print(f"learner overhead per step: {us_sarsa - us_env:.1f} µs; SARSA / env-only time per step: "
          f"{us_sarsa / us_env:.2f}×; vectorised runs are {us_sarsa / us_runs:.1f}× faster per step than the loop")

    print("\nTileCoder.active throughput (states per second)")
    low, high = np.array([-1.2, -0.07]), np.array([0.6, 0.07])
    X = np.random.default_rng(1).uniform(low, high, size=(100_000, 2))
    dense = TileCoder(low, high, 8, 8)
    hashed = TileCoder(low, high, 8, 8, hashing=4096)
    t_dense, _ = best_of(lambda: dense.active(X))
    t_hashed, _ = best_of(lambda: hashed.active(X[:20_000]))
    rows = X[:20_000].tolist()
    t_one, _ = best_of(lambda: [dense.active_one(x) for x in rows])
    t_single, _ = best_of(lambda: [dense.active(np.asarray(x)) for x in rows[:5000]])
    print(f"{'dense, batch of 100,000':<40} {len(X) / t_dense:>14,.0f}")
    print(f"{'hashed (IHT, tiles3 keys), batch of 20,000':<40} {20_000 / t_hashed:>14,.0f}")
    print(f"{'lean one-state path (active_one)':<40} {20_000 / t_one:>14,.0f}")
    print(f"{'active() called on one state at a time':<40} {5000 / t_single:>14,.0f}")
    print(f"batch lookup is {len(X) / t_dense / (5000 / t_single):.0f}× faster per state than one-by-one active()")


if __name__ == "__main__":
    main()
