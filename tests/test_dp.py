"""Dynamic-programming solvers: agreement, contraction, convergence, ties, sparse storage."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rlbook_lib import dp, envs
from rlbook_lib.mdp import random_mdp

mdp_params = st.tuples(st.integers(1, 9), st.integers(1, 4), st.integers(0, 2**20), st.integers(0, 2),
                       st.floats(0.2, 1.0))


@settings(max_examples=40, deadline=None)
@given(params=mdp_params, gamma=st.floats(0.0, 0.97))
def test_bellman_optimality_operator_is_a_gamma_contraction(params, gamma):
    S, A, seed, n_terminal, density = params
    mdp = random_mdp(S, A, seed, n_terminal=min(n_terminal, S - 1), density=density)
    rng = np.random.default_rng(seed)
    U, W = rng.normal(scale=10, size=(2, S))
    U[mdp.terminal] = W[mdp.terminal] = 0.0
    lhs = np.max(np.abs(dp.bellman_optimality(mdp, U, gamma) - dp.bellman_optimality(mdp, W, gamma)))
    assert lhs <= gamma * np.max(np.abs(U - W)) + 1e-9


@settings(max_examples=40, deadline=None)
@given(params=mdp_params, gamma=st.floats(0.0, 0.95))
def test_value_iteration_policy_iteration_and_linear_solve_agree(params, gamma):
    S, A, seed, n_terminal, density = params
    mdp = random_mdp(S, A, seed, n_terminal=min(n_terminal, S - 1), density=density)
    vi = dp.value_iteration(mdp, gamma, tol=1e-12)
    pi = dp.policy_iteration(mdp, gamma)
    qvi = dp.q_value_iteration(mdp, gamma, tol=1e-12)
    exact = dp.evaluate_policy(mdp, pi.policy, gamma, method="exact")
    iterative = dp.evaluate_policy(mdp, pi.policy, gamma, tol=1e-12)
    np.testing.assert_allclose(vi.V, pi.V, atol=1e-8)
    np.testing.assert_allclose(qvi.V, vi.V, atol=1e-8)  # W23: v = max_a q
    np.testing.assert_allclose(exact.V, pi.V, atol=1e-8)
    np.testing.assert_allclose(iterative.V, exact.V, atol=1e-8)
    # the greedy policy of value iteration is optimal (W23)
    np.testing.assert_allclose(dp.evaluate_policy(mdp, vi.policy, gamma, method="exact").V, vi.V, atol=1e-7)


@settings(max_examples=20, deadline=None)
@given(params=mdp_params, gamma=st.floats(0.0, 0.95))
def test_sparse_solvers_match_dense(params, gamma):
    S, A, seed, n_terminal, density = params
    mdp = random_mdp(S, A, seed, n_terminal=min(n_terminal, S - 1), density=density)
    sparse = mdp.to_sparse()
    np.testing.assert_allclose(dp.value_iteration(sparse, gamma).V, dp.value_iteration(mdp, gamma).V, atol=1e-9)
    pi = mdp.uniform_policy()
    np.testing.assert_allclose(dp.evaluate_policy(sparse, pi, gamma, method="exact").V,
                               dp.evaluate_policy(mdp, pi, gamma, method="exact").V, atol=1e-9)
    np.testing.assert_allclose(dp.evaluate_policy(sparse, pi, gamma).V,
                               dp.evaluate_policy(mdp, pi, gamma).V, atol=1e-8)


def test_value_iteration_history_is_monotone_in_error_and_stops_at_tol():
    mdp = envs.sutton_gridworld()
    sol = dp.value_iteration(mdp, 0.9, tol=1e-8)
    errors = [np.max(np.abs(v - sol.V)) for v in sol.history]
    assert all(b <= a * 0.9 + 1e-12 for a, b in zip(errors, errors[1:], strict=False))
    assert np.max(np.abs(sol.history[-1] - sol.history[-2])) < 1e-8
    assert len(sol.history) == sol.iterations + 1


def test_policy_iteration_terminates_with_ties():
    # every action ties in the 4x4 grid's corner-adjacent cells; PI must still stop
    mdp = envs.sutton_4x4()
    start = dp.evaluate_policy(mdp, mdp.uniform_policy(), 1.0).policy  # proper: greedy in v_random
    sol = dp.policy_iteration(mdp, 1.0, policy0=start)
    assert sol.iterations <= 10
    np.testing.assert_allclose(sol.V, dp.value_iteration(mdp, 1.0).V)


def test_policy_iteration_records_every_policy():
    mdp = envs.robot_soccer()
    start = mdp.policy_matrix({"s0": "a1", "s1": "a4", "s2": "a1", "s3": "a5"}).argmax(axis=1)
    sol = dp.policy_iteration(mdp, 0.9, policy0=start)
    assert len(sol.policies) == len(sol.history) == sol.iterations
    assert mdp.actions[sol.policies[0][1]] == "a4" and mdp.actions[sol.policy[1]] == "a3"


def test_evaluate_improper_policy_with_gamma_one_is_refused():
    mdp = envs.sutton_4x4()
    stay_north = np.zeros(mdp.n_states, dtype=int)  # bumps against the top edge forever
    with pytest.raises(ValueError, match="terminal state"):
        dp.evaluate_policy(mdp, stay_north, 1.0, method="exact")
    with pytest.raises(ValueError, match="did not converge"):
        dp.evaluate_policy(mdp, stay_north, 1.0, max_iterations=500)


def test_greedy_actions_reports_ties():
    mdp = envs.sutton_gridworld()
    sol = dp.value_iteration(mdp, 0.9)
    ties = dp.greedy_actions(mdp, sol.Q, atol=1e-6)
    # Sutton & Barto (2018), Fig. 3.5 (right): the bottom-left cell may go north or east
    s = mdp.state_index((4, 0))
    assert [mdp.actions[a] for a in np.flatnonzero(ties[s])] == ["north", "east"]


def test_policy_iteration_can_start_from_the_random_policy():
    # Sutton & Barto (2018), Example 4.1: from the equiprobable policy on the 4x4 grid (gamma = 1)
    mdp = envs.sutton_4x4()
    sol = dp.policy_iteration(mdp, 1.0, policy0=mdp.uniform_policy())
    assert sol.policies[0].shape == (mdp.n_states, mdp.n_actions)
    np.testing.assert_allclose(sol.V, dp.value_iteration(mdp, 1.0).V)
    np.testing.assert_allclose(sol.history[0], dp.evaluate_policy(mdp, mdp.uniform_policy(), 1.0, method="exact").V)
