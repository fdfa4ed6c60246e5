"""Q-learning against the environment's own speed, and against a NumPy-scalar implementation.

Run with ``make bench`` (or ``.venv/bin/python benchmarks/bench_control.py``). Prints, never asserts.

For gymnasium's ``FrozenLake-v1`` (slippery 4×4) and ``CliffWalking-v1``, three loops run over
the same env object (as ``gym.make`` returns it, wrappers included), and for a fast ``TabularEnv``:

1. **env alone** — the cost of ``env.step`` (random actions drawn beforehand) and of ``env.reset``,
   measured separately: the floor for a learner's steps and episodes;
2. **library** — ``control.q_learning`` (ε-greedy with random tie-breaking, per-episode
   statistics, block-drawn random numbers, list-based tables);
3. **NumPy scalar** — the textbook loop written the obvious way: ``Q`` a NumPy array,
   ``rng.random()`` and ``np.argmax(Q[s])`` per step, ``Q[s, a] += alpha * (r + gamma *
   np.max(Q[s2]) - Q[s, a])``.

The learner's **overhead per step** is its time minus what the env alone needs for the same
number of steps and resets, divided by the number of steps.
Target: ≤ 2 µs for the library. Each figure is the best of a few interleaved repeats (the
machine is shared, so single timings are noisy).
"""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np

from rlbook_lib import control

REPEATS = 5


def env_costs(env, steps: int, resets: int, seed: int) -> tuple[float, float]:
    """Seconds per ``env.step`` (random actions drawn beforehand) and per ``env.reset``, measured apart."""
    rng = np.random.default_rng(seed)
    actions = rng.integers(env.action_space.n, size=steps).tolist()
    env.reset(seed=seed)
    step, reset = env.step, env.reset
    n_resets = 0
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            reset()
            n_resets += 1
    loop = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(resets):
        reset()
    per_reset = (time.perf_counter() - t0) / resets
    return (loop - n_resets * per_reset) / steps, per_reset


def library(env, episodes: int, alpha: float, gamma: float, epsilon: float, seed: int) -> tuple[float, int]:
    t0 = time.perf_counter()
    result = control.q_learning(env, episodes, alpha, gamma, epsilon, seed=seed)
    return time.perf_counter() - t0, int(result.lengths.sum())


def numpy_scalar(env, episodes: int, alpha: float, gamma: float, epsilon: float, seed: int) -> tuple[float, int]:
    """The obvious implementation: a NumPy table, NumPy random numbers and NumPy reductions per step."""
    rng = np.random.default_rng(seed)
    S, A = env.observation_space.n, env.action_space.n
    Q = np.zeros((S, A))
    steps = 0
    t0 = time.perf_counter()
    env.reset(seed=seed)
    for _ in range(episodes):
        s, _ = env.reset()
        while True:
            a = rng.integers(A) if rng.random() < epsilon else np.argmax(Q[s])
            s2, r, terminated, truncated, _ = env.step(a)
            Q[s, a] += alpha * (r + gamma * np.max(Q[s2]) * (not terminated) - Q[s, a])
            steps += 1
            s = s2
            if terminated or truncated:
                break
    return time.perf_counter() - t0, steps


def bench(label: str, env, episodes: int, alpha: float, gamma: float, epsilon: float) -> None:
    lib, base, per_step, per_reset = [], [], [], []
    for k in range(REPEATS):
        t, lib_steps = library(env, episodes, alpha, gamma, epsilon, seed=k)
        lib.append((t, lib_steps))
        t, base_steps = numpy_scalar(env, episodes, alpha, gamma, epsilon, seed=k)
        base.append((t, base_steps))
        st, rs = env_costs(env, max(lib_steps, base_steps), episodes, seed=k)
        per_step.append(st)
        per_reset.append(rs)
    t_step, t_reset = min(per_step), min(per_reset)

    def overhead(runs: list[tuple[float, int]]) -> tuple[float, float]:
        """Best time per step, and best time per step above the env's own cost for the same steps and resets."""
        best = min(t / n for t, n in runs)
        over = min((t - n * t_step - episodes * t_reset) / n for t, n in runs)
        return best, over

    (t_lib, over_lib), (t_base, over_base) = overhead(lib), overhead(base)
    us = 1e6
    print(f"{label}: {episodes} episodes of Q-learning, α={alpha}, γ={gamma}, ε={epsilon} "
          f"(about {lib[0][1]:,} steps)")
    print(f"  env alone    : {t_step * us:6.2f} µs per step, {t_reset * us:6.2f} µs per reset "
          f"-> {1 / t_step:12,.0f} steps/s")
    print(f"  library      : {t_lib * us:6.2f} µs per step  {1 / t_lib:12,.0f} steps/s   "
          f"overhead {over_lib * us:5.2f} µs/step (target <= 2)")
    print(f"  NumPy scalar : {t_base * us:6.2f} µs per step  {1 / t_base:12,.0f} steps/s   "
          f"overhead {over_base * us:5.2f} µs/step")
    ratio = over_base / over_lib if over_lib > 0 else float("inf")
    print(f"  NumPy scalar / library: {t_base / t_lib:4.2f}x the time per step, {ratio:4.1f}x the learner's overhead")


def bench_runs() -> None:
    """The vectorised engine on Example 6.7 at the book's size (10 000 runs × 300 episodes)."""
    from rlbook_lib.envs import MaxBiasEnv

    env = MaxBiasEnv()
    t0 = time.perf_counter()
    result = control.td_control_runs(env, "q_learning", runs=10_000, episodes=300, alpha=0.1, gamma=1.0,
                                     epsilon=0.1, seed=0)
    dt = time.perf_counter() - t0
    steps = int(result.lengths.sum())
    print(f"td_control_runs, maximisation bias, 10 000 runs × 300 episodes: {dt:5.2f} s, "
          f"{steps:,} steps -> {dt / steps * 1e9:5.0f} ns per run-step")


if __name__ == "__main__":
    from rlbook_lib import envs
    from rlbook_lib.envs import TabularEnv

    bench("FrozenLake-v1", gym.make("FrozenLake-v1"), 10_000, 0.1, 0.99, 0.1)
    bench("CliffWalking-v1", gym.make("CliffWalking-v1"), 3_000, 0.5, 1.0, 0.1)
    # a fast env (about 1 µs per step) makes the learner's own cost easiest to see
    bench("TabularEnv(russell_norvig_4x3)", TabularEnv(envs.russell_norvig_4x3()), 10_000, 0.1, 1.0, 0.1)
    bench_runs()
