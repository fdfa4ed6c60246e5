"""Benchmark: Sutton & Barto Fig. 2.2 — three ε × 2000 runs × 1000 steps — library vs a per-run loop.

The library (:func:`rlbook_lib.bandits.run_testbed`) advances all 2000 runs together on
``(runs, arms)`` arrays and loops over time steps only. The baseline is the classic reference
code: one run at a time, one play at a time, scalar NumPy/Python operations, ties broken with
``rng.choice``. It runs fewer runs and is scaled explicitly to 2000. Both print their final-100-step
statistics with standard errors so that one can see they compute the same thing.

Run with ``make bench`` (or ``.venv/bin/python benchmarks/bench_bandits.py``). Prints, never
asserts: timings depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

from rlbook_lib.bandits import EpsilonGreedy, run_testbed

EPSILONS = (0.0, 0.01, 0.1)
RUNS, STEPS, ARMS, TAIL = 2000, 1000, 10, 100


def loop_epsilon_greedy(epsilon: float, runs: int, steps: int = STEPS, arms: int = ARMS,
                        seed: int = 0, tail: int = TAIL) -> tuple[np.ndarray, np.ndarray]:
    """ε-greedy with sample averages, the straightforward way: one run, one play at a time.

    Returns the per-run average reward and optimal-action share over the last ``tail`` plays.
    """
    rng = np.random.default_rng(seed)
    tail_reward = np.zeros(runs)
    tail_optimal = np.zeros(runs)
    for run in range(runs):
        q_star = rng.normal(0.0, 1.0, arms)
        best = int(np.argmax(q_star))
        Q = np.zeros(arms)
        N = np.zeros(arms)
        for t in range(steps):
            if rng.random() < epsilon:
                a = int(rng.integers(arms))
            else:
                a = int(rng.choice(np.flatnonzero(Q == Q.max())))
            r = rng.normal(q_star[a], 1.0)
            N[a] += 1
            Q[a] += (r - Q[a]) / N[a]
            if t >= steps - tail:
                tail_reward[run] += r
                tail_optimal[run] += a == best
    return tail_reward / tail, tail_optimal / tail


def mean_se(x: np.ndarray) -> tuple[float, float]:
    return float(np.mean(x)), float(np.std(x, ddof=1) / math.sqrt(len(x)))


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--baseline-runs", type=int, default=50, help="runs of the loop baseline per ε (scaled to 2000)")
    parser.add_argument("--repeat", type=int, default=5, help="timings of the library (best and median are printed)")
    args = parser.parse_args(argv)

    print(f"Fig. 2.2: ε ∈ {{{', '.join(f'{e:g}' for e in EPSILONS)}}}, {RUNS} runs × {STEPS} steps, {ARMS} arms")

    run_testbed(EpsilonGreedy(0.1), runs=RUNS, steps=20)  # warm-up (imports, first allocations)
    one_call, three_calls = [], []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        results = run_testbed([EpsilonGreedy(e) for e in EPSILONS], runs=RUNS, steps=STEPS, seed=0)
        one_call.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for e in EPSILONS:
            run_testbed(EpsilonGreedy(e), runs=RUNS, steps=STEPS, seed=0)
        three_calls.append(time.perf_counter() - t0)
    lib = min(one_call)
    print(f"  library, one call (3 agents on shared problems): best {lib:.3f} s, median {statistics.median(one_call):.3f} s"
          f" over {args.repeat}")
    print(f"  library, three separate calls:                    best {min(three_calls):.3f} s, median {statistics.median(three_calls):.3f} s")

    n = args.baseline_runs
    scale = RUNS / n
    baseline = {}
    t0 = time.perf_counter()
    for e in EPSILONS:
        baseline[e] = loop_epsilon_greedy(e, n)
    loop = time.perf_counter() - t0
    print(f"  per-run loop baseline: {loop:.2f} s for {n} runs per ε  → ×{scale:g} = {loop * scale:.1f} s for {RUNS} runs")
    print(f"  ratio (scaled baseline / library best): {loop * scale / lib:.0f}×"
          f"   (target: library ≤ 0.5 s and ≥ 100×)")

    print(f"\nStatistical agreement, averages over the last {TAIL} plays (mean ± standard error across runs):")
    print(f"  {'ε':>5}  {'reward, library':>17}  {'reward, loop':>15}  {'z':>5}   {'optimal, library':>17}  {'optimal, loop':>15}  {'z':>5}")
    for e, res in zip(EPSILONS, results, strict=True):
        lr, lo = res.final_reward(), res.final_optimal_share()
        br, bo = mean_se(baseline[e][0]), mean_se(baseline[e][1])
        zr = (lr.mean - br[0]) / math.hypot(lr.se, br[1])
        zo = (lo.mean - bo[0]) / math.hypot(lo.se, bo[1])
        print(f"  {e:>5g}  {lr.mean:8.3f} ± {lr.se:.3f}  {br[0]:6.3f} ± {br[1]:.3f}  {zr:+5.1f}"
              f"   {lo.mean:8.3f} ± {lo.se:.3f}  {bo[0]:6.3f} ± {bo[1]:.3f}  {zo:+5.1f}")
    print("  (|z| ≲ 2 means the two agree within their standard errors)")


if __name__ == "__main__":
    main()
