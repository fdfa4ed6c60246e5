"""Checks for the exercises of ``book/04_dynamic_programming.ipynb``."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import dp, envs
from ..exercises import Checker, ExerciseError
from ..mdp import FiniteMDP, random_mdp

HIDDEN_SEED = 4_0404


def _cases(include_terminal: bool = True) -> list[tuple[str, FiniteMDP, float, bool]]:
    cases = [("4×3 world, γ = 1", envs.russell_norvig_4x3(), 1.0, False)]
    rng = np.random.default_rng(HIDDEN_SEED)
    for i in range(4):
        mdp = random_mdp(int(rng.integers(2, 8)), int(rng.integers(2, 4)), rng,
                         n_terminal=int(rng.integers(0, 2)) if include_terminal else 0, density=0.5)
        cases.append((f"random MDP {i + 1}", mdp, float(rng.uniform(0.5, 0.95)), True))
    return cases


def check_value_iteration_sweep(sweep: Callable) -> None:
    """``sweep(P, R, V, gamma) -> V'``: one sweep of value iteration, checked iteration by iteration.

    Terminal states are absorbing with reward 0, so a correct sweep leaves them at 0 by itself.
    """
    c = Checker("value-iteration sweep")
    for name, mdp, gamma, hidden in _cases():
        V = np.zeros(mdp.n_states)
        for k in range(1, 6):
            expected = dp.bellman_optimality(mdp, V, gamma)
            got = c.run(sweep, mdp.P.copy(), mdp.R.copy(), V.copy(), gamma, name=name)
            c.expect(f"{name}, iteration {k}", got, expected, what="V", labels=mdp.states, hidden=hidden)
            V = expected
        c.passed(hidden=hidden)
    c.report()


def check_greedy_policy(greedy: Callable) -> None:
    """``greedy(P, R, V, gamma) -> (S,) actions``: policy improvement, any of several tied best actions accepted."""
    c = Checker("greedy policy improvement")
    for name, mdp, gamma, hidden in _cases():
        V = dp.value_iteration(mdp, gamma).V
        best = dp.greedy_actions(mdp, dp.q_from_v(mdp, V, gamma), atol=1e-7)
        got = np.asarray(c.run(greedy, mdp.P.copy(), mdp.R.copy(), V.copy(), gamma, name=name))
        if got.shape != (mdp.n_states,):
            raise ExerciseError(f"{c.title}, {name}: expected one action per state, shape ({mdp.n_states},), got {got.shape}")
        for s in np.flatnonzero(~mdp.terminal):
            a = int(got[s])
            if not (0 <= a < mdp.n_actions and best[s, a]):
                where = f"{name} (a hidden case)" if hidden else name
                options = [mdp.actions[b] for b in np.flatnonzero(best[s])]
                raise ExerciseError(f"{c.title}, {where}: in state {mdp.states[s]} the greedy action is one of "
                                    f"{options}, got {mdp.actions[a] if 0 <= a < mdp.n_actions else a}")
        c.passed(hidden=hidden)
    c.report()


def check_policy_iteration(policy_iteration: Callable) -> None:
    """``policy_iteration(P, R, gamma) -> (V, policy)``: must reach v* and an optimal policy."""
    c = Checker("policy iteration")
    for name, mdp, gamma, hidden in _cases(include_terminal=False)[1:] + [("5×5 grid world, γ = 0.9", envs.sutton_gridworld(), 0.9, False)]:
        ref = dp.value_iteration(mdp, gamma)
        V, policy = c.run(policy_iteration, mdp.P.copy(), mdp.R.copy(), gamma, name=name)
        c.expect(name, V, ref.V, what="V", labels=mdp.states, hidden=hidden, atol=1e-6)
        v_pi = dp.evaluate_policy(mdp, np.asarray(policy, dtype=int), gamma, method="exact").V
        c.expect(f"{name}, value of your policy", v_pi, ref.V, what="v_π", labels=mdp.states, hidden=hidden, atol=1e-6)
        c.passed(hidden=hidden)
    c.report()
