"""Checks for the exercises of ``book/09_nstep_traces_and_planning.ipynb``.

The worked cases are the chapter's examples — an episode of the 5-state random walk
(C → D → E → right, +1) and the model a Dyna agent holds after walking the shortest path of the
Dyna maze; the hidden cases use random episodes, values and models drawn from a fixed seed.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import nstep, planning, traces
from ..control import greedy_path
from ..dp import q_value_iteration
from ..envs import dyna_maze
from ..exercises import Checker, ExerciseError

HIDDEN_SEED = 9_0909

# the 5-state random walk C -> D -> E -> right (+1): states 3, 4, 5, then the terminal 6
WALK_STATES = [3, 4, 5, 6]
WALK_REWARDS = [0.0, 0.0, 1.0]
WALK_LABELS = ["left", "A", "B", "C", "D", "E", "right"]


def check_n_step_return(n_step_return: Callable) -> None:
    """``n_step_return(rewards, values, t, n, gamma) -> G_{t:t+n}`` (eq. 7.1).

    ``rewards[i]`` is :math:`R_{i+1}` (length T), ``values[i]`` is :math:`V(S_i)` for i = 0..T (the
    last state is terminal: its value counts as 0).
    """
    c = Checker("the n-step return")
    values = np.array([0.5, 0.5, 0.5, 0.0])
    cases = []
    for gamma in (1.0, 0.9):
        for n in (1, 2, 3, 5):
            for t in range(3):
                name = f"walk C→D→E→right, γ = {gamma}, t = {t}, n = {n}"
                cases.append((name, WALK_REWARDS, values, t, n, gamma, False))
    rng = np.random.default_rng(HIDDEN_SEED)
    for i in range(6):
        T = int(rng.integers(2, 9))
        r, v = rng.normal(size=T), rng.normal(size=T + 1)
        gamma = float(rng.uniform(0.5, 1.0))
        for t in range(T):
            n = int(rng.integers(1, T + 3))
            cases.append((f"random episode {i + 1} (T = {T}), t = {t}, n = {n}", r, v, t, n, gamma, True))
    for name, r, v, t, n, gamma, hidden in cases:
        expected = nstep.nstep_returns(r, v, n, gamma)[t]
        got = c.run(n_step_return, np.array(r, dtype=float), np.array(v, dtype=float), t, n, gamma, name=name)
        c.expect(name, got, expected, what="G", hidden=hidden)
        c.passed(hidden=hidden)
    c.report()


def check_td_lambda_step(td_lambda_step: Callable) -> None:
    """``td_lambda_step(V, z, s, r, s_next, terminal, alpha, gamma, lam) -> (V, z)``: one accumulating TD(λ) step."""
    c = Checker("the accumulating-trace TD(λ) step")
    episodes = [("the walk C→D→E→right, α = 0.1, γ = 1, λ = 0.8", np.array([0, 0.5, 0.5, 0.5, 0.5, 0.5, 0.0]),
                 WALK_STATES, WALK_REWARDS, 0.1, 1.0, 0.8, WALK_LABELS, False)]
    rng = np.random.default_rng(HIDDEN_SEED + 1)
    for i in range(5):
        S = int(rng.integers(3, 8))
        T = int(rng.integers(2, 10))
        states = list(rng.integers(0, S - 1, size=T)) + [S - 1]   # S - 1 is terminal
        episodes.append((f"random episode {i + 1}", np.append(rng.normal(size=S - 1), 0.0), states,
                         list(rng.normal(size=T)), float(rng.uniform(0.05, 0.5)), float(rng.uniform(0.5, 1)),
                         float(rng.uniform(0, 1)), None, True))
    for name, V0, states, rewards, alpha, gamma, lam, labels, hidden in episodes:
        V, z = V0.copy(), np.zeros_like(V0)
        mine_V, mine_z = V0.copy(), np.zeros_like(V0)
        for t, r in enumerate(rewards):
            s, s2 = int(states[t]), int(states[t + 1])
            terminal = t == len(rewards) - 1
            V, z = traces.td_lambda_step(V, z, s, float(r), s2, terminal, alpha, gamma, lam)
            got = c.run(td_lambda_step, mine_V.copy(), mine_z.copy(), s, float(r), s2, terminal, alpha, gamma, lam,
                        name=f"{name}, step {t + 1}")
            if not isinstance(got, tuple) or len(got) != 2:
                raise ExerciseError(f"{c.title}, {name}: return the pair (V, z), got {type(got).__name__}")
            mine_V, mine_z = (np.asarray(x, dtype=float) for x in got)
            c.expect(f"{name}, step {t + 1}", mine_z, z, what="z", labels=labels, hidden=hidden)
            c.expect(f"{name}, step {t + 1}", mine_V, V, what="V", labels=labels, hidden=hidden)
        c.passed(hidden=hidden)
    c.report()


def _shortest_path_model() -> tuple[np.ndarray, dict]:
    """The model after walking the shortest path of the Dyna maze once: {s: {a: (r, s', terminal)}}."""
    maze = dyna_maze()
    Q = q_value_iteration(maze, 0.95).Q
    path = greedy_path(maze, Q)
    model: dict = {}
    for s, s2 in zip(path, path[1:], strict=False):
        a = int(np.argmax(Q[s]))
        model.setdefault(int(s), {})[a] = (1.0 if maze.terminal[s2] else 0.0, int(s2), bool(maze.terminal[s2]))
    return np.zeros((maze.n_states, maze.n_actions)), model


def check_dyna_planning(dyna_planning: Callable) -> None:
    """``dyna_planning(Q, model, n, alpha, gamma, rng) -> Q``: n planning updates from a dict model (Dyna-Q, (e)).

    ``model[s][a] = (r, s_next, terminal)``; each update draws ``s = states[rng.integers(len(states))]``
    with ``states = list(model)``, then ``a = actions[rng.integers(len(actions))]`` with
    ``actions = list(model[s])``.
    """
    c = Checker("the Dyna planning loop")
    Q0, model = _shortest_path_model()
    cases = [(f"Dyna maze, shortest path seen once, n = {n}", Q0, model, n, 0.1, 0.95, 2024, False)
             for n in (1, 50, 500)]
    rng = np.random.default_rng(HIDDEN_SEED + 2)
    for i in range(5):
        S, A = int(rng.integers(3, 9)), int(rng.integers(2, 5))
        m: dict = {}
        for s in rng.permutation(S - 1)[: int(rng.integers(1, S))]:
            for a in rng.permutation(A)[: int(rng.integers(1, A + 1))]:
                s2 = int(rng.integers(S))
                m.setdefault(int(s), {})[int(a)] = (float(rng.normal()), s2, s2 == S - 1)
        Q = rng.normal(size=(S, A))
        Q[S - 1] = 0.0
        cases.append((f"random model {i + 1}", Q, m, int(rng.integers(1, 40)), float(rng.uniform(0.1, 1)),
                      float(rng.uniform(0.5, 1)), int(rng.integers(10_000)), True))
    for name, Q, m, n, alpha, gamma, seed, hidden in cases:
        expected = planning.plan_from_model(Q, m, n, alpha, gamma, np.random.default_rng(seed))
        got = c.run(dyna_planning, Q.copy(), m, n, alpha, gamma, np.random.default_rng(seed), name=name)
        c.expect(name, got, expected, what="Q", hidden=hidden)
        c.passed(hidden=hidden)
    c.report()
