"""Speed of the policy-search and pendulum-lab building blocks, as ratios against baselines.

Run with ``make bench`` (or ``.venv/bin/python benchmarks/bench_policy_search.py``). Prints, never
asserts; CPU time (``time.process_time``), best of a few repeats (the machine is shared).

1. **FastPendulum vs the wrapped Pendulum-v1** — steps per second of the discretised swing-up task
   (``wrappers.make_pendulum(fast=True)`` vs the five gymnasium wrappers around ``Pendulum-v1``),
   bare and under ``control.q_learning``; the two produce identical trajectories
   (``tests/test_wrappers.py``).
2. **Batched rollouts** — K = 20 CartPole-v1 episodes of a linear policy: one vectorised call
   (``PolicyObjective``, gymnasium's ``CartPoleVectorEnv``) vs a Python loop over K single envs.
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

from rlbook_lib import control, wrappers
from rlbook_lib import policy_search as ps

REPEATS = 3


def best(fn, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        start = time.process_time()
        fn()
        times.append(time.process_time() - start)
    return min(times)


def bare_steps(env, n: int) -> None:
    env.reset(seed=0)
    for k in range(n):
        if env.step(k % 3)[3]:
            env.reset()


def pendulum() -> None:
    n = 20_000
    fast, slow = wrappers.make_pendulum(21, 3, fast=True), wrappers.make_pendulum(21, 3)
    t_fast, t_slow = best(lambda: bare_steps(fast, n)), best(lambda: bare_steps(slow, n))
    print(f"env step        FastPendulum {1e6 * t_fast / n:6.2f} µs   wrapped Pendulum-v1 {1e6 * t_slow / n:6.2f} µs"
          f"   ratio {t_slow / t_fast:5.1f}×")
    episodes = 50
    t_fast = best(lambda: control.q_learning(fast, episodes, 0.2, 0.98, 0.05, seed=0))
    t_slow = best(lambda: control.q_learning(slow, episodes, 0.2, 0.98, 0.05, seed=0), repeats=1)
    steps = episodes * 200
    print(f"q_learning      FastPendulum {1e6 * t_fast / steps:6.2f} µs   wrapped Pendulum-v1 {1e6 * t_slow / steps:6.2f} µs"
          f"   ratio {t_slow / t_fast:5.1f}× (per step, learning included)")


def rollouts() -> None:
    K = 20
    theta = np.tile([0.0, -0.1, 1.0, 0.1], (K, 1))
    objective = ps.PolicyObjective("CartPole-v1", ps.Linear(4, 1, bias=False))
    singles = [gym.make("CartPole-v1") for _ in range(K)]

    def looped() -> None:
        for k, env in enumerate(singles):
            obs, _ = env.reset(seed=k)
            done = False
            while not done:
                obs, _, term, trunc, _ = env.step(int(theta[k] @ obs > 0))
                done = term or trunc

    t_vec = best(lambda: objective.rollout(theta, seed=0))
    t_loop = best(looped)
    print(f"K = {K} rollouts vectorised {1e3 * t_vec:7.1f} ms   Python loop over single envs {1e3 * t_loop:7.1f} ms"
          f"   ratio {t_loop / t_vec:5.1f}×")


if __name__ == "__main__":
    pendulum()
    rollouts()
