"""Benchmark: learning from episodes — Blackjack MC evaluation and the random-walk study (chapters 6 and 7).

Run with ``make bench`` (or ``.venv/bin/python benchmarks/bench_episodes.py``). Prints, never
asserts: timings depend on the machine and its load.

1. **Blackjack, Monte Carlo evaluation of "stick on 20 or 21", 500 000 episodes** (Sutton & Barto
   Fig. 5.1). Three ways, side by side:

   * gymnasium's ``Blackjack-v1(sab=True)`` driven by the policy alone (the environment's cost);
   * the same loop with the library's lean learner, :func:`rlbook_lib.mc.mc_evaluate`;
     the difference per step is the **learner overhead** (target: ≤ the environment's own cost);
   * the library's vectorised simulator, :func:`rlbook_lib.blackjack.prediction` (same rules,
     checked card by card against gymnasium in ``tests/test_mc.py``).

   The gymnasium loops run ``--gym-episodes`` episodes (default 50 000), ``--repeat`` times
   interleaved (the fastest of each counts), and are scaled to 500 000 explicitly
   (``--gym-episodes 500000`` runs them in full). All estimates are compared with the exact
   values of :func:`rlbook_lib.blackjack.exact_mdp`.

2. **Random walk, Fig. 6.2: 100 runs × 100 episodes, TD(0) at 3 step sizes and constant-α MC at
   4.** The library (:func:`rlbook_lib.td.prediction_runs`, one array operation per time step
   over all runs and step sizes) against the classic reference loop: one run, one episode, one
   step at a time in Python. Both print their final RMS errors (they compute the same thing).
   Also timed: batch TD(0) and batch MC after every episode (Fig. 6.3, :func:`rlbook_lib.td.batch_runs`).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from rlbook_lib import blackjack, dp, envs, mc, td

BLACKJACK_EPISODES = 500_000
RUNS, EPISODES = 100, 100
TD_ALPHAS, MC_ALPHAS = (0.05, 0.1, 0.15), (0.01, 0.02, 0.03, 0.04)


def stick_on_20(obs: tuple[int, int, int]) -> int:
    return 0 if obs[0] >= 20 else 1


def env_only(env: gym.Env, n: int, seed: int) -> tuple[float, int]:
    """Play ``n`` hands with the policy and no learner: the environment's (and the policy's) cost."""
    t0 = time.perf_counter()
    obs, _ = env.reset(seed=seed)
    steps = 0
    for _ in range(n):
        while True:
            obs, _, terminated, truncated, _ = env.step(stick_on_20(obs))
            steps += 1
            if terminated or truncated:
                break
        obs, _ = env.reset()
    return time.perf_counter() - t0, steps


def book_values(V: dict, shape: tuple[int, ...] = blackjack.SHAPE) -> np.ndarray:
    out = np.full(shape, np.nan)
    for (p, d, u), v in V.items():
        if p >= 12:
            out[u, p - 12, d - 1] = v
    return out


def bench_blackjack(gym_episodes: int, repeat: int) -> None:
    print(f"1. Blackjack, MC evaluation of 'stick on 20 or 21', {BLACKJACK_EPISODES:,} episodes")
    bj = blackjack.exact_mdp()
    policy = np.concatenate([blackjack.stick_on(20), np.zeros(11, dtype=int)])
    exact = blackjack.book_values(bj, dp.evaluate_policy(bj, policy, 1.0, method="exact").V, policy)
    env = gym.make("Blackjack-v1", sab=True)
    env_only(env, 2000, 0)  # warm-up
    scale = BLACKJACK_EPISODES / gym_episodes
    # interleaved repetitions on the same hands (same seed); the fastest of each is the least disturbed
    t_env = t_learn = float("inf")
    for _ in range(repeat):
        seconds, steps = env_only(env, gym_episodes, seed=1)
        t_env = min(t_env, seconds)
        t0 = time.perf_counter()
        V_gym = mc.mc_evaluate(env, stick_on_20, gym_episodes, 1.0, seed=1)
        t_learn = min(t_learn, time.perf_counter() - t0)
    env_step = t_env / steps * 1e6
    overhead = (t_learn - t_env) / steps * 1e6
    note = f"  (best of {repeat}" + ("" if scale == 1 else f" on {gym_episodes:,} episodes, ×{scale:g}") + ")"
    print(f"  gymnasium env + policy only      : {t_env * scale:7.2f} s{note}")
    print(f"  gymnasium env + mc.mc_evaluate   : {t_learn * scale:7.2f} s")
    print(f"  per step ({steps / gym_episodes:.2f} steps per hand): env + policy {env_step:.2f} µs, "
          f"learner overhead {overhead:.2f} µs = {overhead / env_step:.2f}× the env's cost (target ≤ 1×)")
    blackjack.prediction(blackjack.stick_on(20), 10_000, seed=0)  # warm-up
    t0 = time.perf_counter()
    V_vec, _ = blackjack.prediction(blackjack.stick_on(20), BLACKJACK_EPISODES, seed=2)
    t_vec = time.perf_counter() - t0
    print(f"  vectorised blackjack.prediction: {t_vec:7.2f} s  → {t_learn * scale / t_vec:,.0f}× faster than the "
          f"gymnasium loop with learner, {t_env * scale / t_vec:,.0f}× faster than the env alone")
    gym_vals = book_values(V_gym)
    seen = np.isfinite(gym_vals)
    rms_gym = np.sqrt(np.mean((gym_vals[seen] - exact[seen]) ** 2))
    rms_vec = np.sqrt(np.mean((V_vec - exact) ** 2))
    print(f"  RMS error against the exact values: gymnasium loop ({gym_episodes:,} episodes) {rms_gym:.4f}, "
          f"vectorised ({BLACKJACK_EPISODES:,}) {rms_vec:.4f}")


def loop_random_walk(method: str, alpha: float, runs: int, episodes: int, seed: int) -> np.ndarray:
    """The reference code: one run, one episode, one step at a time (V0 = 0.5, γ = 1). Final RMS per run."""
    rng = np.random.default_rng(seed)
    true = np.arange(1, 6) / 6
    rms = np.zeros(runs)
    for run in range(runs):
        V = np.full(7, 0.5)
        V[0] = V[6] = 0.0
        for _ in range(episodes):
            s, states, rewards = 3, [], []
            while s not in (0, 6):
                s2 = s + (1 if rng.random() < 0.5 else -1)
                r = 1.0 if s2 == 6 else 0.0
                if method == "td":
                    V[s] += alpha * (r + V[s2] - V[s])
                else:
                    states.append(s)
                    rewards.append(r)
                s = s2
            if method == "mc":
                G = 0.0
                returns = []
                for r in reversed(rewards):
                    G = r + G
                    returns.append(G)
                for st, g in zip(states, reversed(returns), strict=True):
                    V[st] += alpha * (g - V[st])
        rms[run] = np.sqrt(np.mean((V[1:6] - true) ** 2))
    return rms


def random_walk() -> None:
    print(f"\n2. Random walk (Fig. 6.2): {RUNS} runs × {EPISODES} episodes, TD α ∈ {TD_ALPHAS}, MC α ∈ {MC_ALPHAS}")
    walk = envs.random_walk()
    policy = np.zeros(walk.n_states, dtype=int)
    true = envs.random_walk_values()
    td.prediction_runs(walk, policy, alphas=[0.1], runs=5, n_episodes=5, seed=0)  # warm-up
    t0 = time.perf_counter()
    h_td = td.prediction_runs(walk, policy, alphas=TD_ALPHAS, runs=RUNS, n_episodes=EPISODES, V0=0.5, seed=1)
    h_mc = td.prediction_runs(walk, policy, alphas=MC_ALPHAS, runs=RUNS, n_episodes=EPISODES, method="mc", V0=0.5,
                              seed=2)
    t_lib = time.perf_counter() - t0
    t0 = time.perf_counter()
    loop = {("td", a): loop_random_walk("td", a, RUNS, EPISODES, seed=10 + i) for i, a in enumerate(TD_ALPHAS)}
    loop |= {("mc", a): loop_random_walk("mc", a, RUNS, EPISODES, seed=20 + i) for i, a in enumerate(MC_ALPHAS)}
    t_loop = time.perf_counter() - t0
    print(f"  library (td.prediction_runs, 2 calls): {t_lib:6.3f} s")
    print(f"  reference loop (run by run, step by step): {t_loop:6.3f} s  → ratio {t_loop / t_lib:.0f}×")
    print("  final RMS error after 100 episodes, mean over runs (library | loop):")
    for method, alphas, hist in (("td", TD_ALPHAS, h_td), ("mc", MC_ALPHAS, h_mc)):
        final = np.sqrt(((hist[:, :, -1, 1:-1] - true) ** 2).mean(axis=-1))
        for i, a in enumerate(alphas):
            lib, ref = final[i], loop[(method, a)]
            se = np.hypot(lib.std(ddof=1), ref.std(ddof=1)) / np.sqrt(RUNS)
            print(f"    {method.upper()}, α = {a:<4}: {lib.mean():.3f} | {ref.mean():.3f}   (z = {(lib.mean() - ref.mean()) / se:+.1f})")
    t0 = time.perf_counter()
    td.batch_runs(walk, policy, runs=RUNS, n_episodes=EPISODES, method="td", V0=0.5, seed=3)
    t_btd = time.perf_counter() - t0
    t0 = time.perf_counter()
    td.batch_runs(walk, policy, runs=RUNS, n_episodes=EPISODES, method="mc", V0=0.5, seed=3)
    t_bmc = time.perf_counter() - t0
    print(f"  batch updating after every episode (Fig. 6.3, {RUNS} runs): TD(0) {t_btd:.2f} s, MC {t_bmc:.2f} s")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--gym-episodes", type=int, default=50_000,
                        help="episodes of the gymnasium loops (scaled to 500 000; 500000 runs them in full)")
    parser.add_argument("--repeat", type=int, default=3, help="interleaved repetitions of the gymnasium loops")
    args = parser.parse_args(argv)
    bench_blackjack(args.gym_episodes, args.repeat)
    random_walk()


if __name__ == "__main__":
    main()
