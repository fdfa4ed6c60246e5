"""Checks for the exercises of ``book/11_policy_search.ipynb``.

Each check runs the reader's function on the chapter's worked example and on hidden cases drawn
from a fixed seed, comparing with :mod:`rlbook_lib.policy_search`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .. import policy_search as ps
from ..exercises import Checker, ExerciseError

HIDDEN_SEED = 11_0011


def _where(name: str, hidden: bool) -> str:
    return f"{name} (a hidden case)" if hidden else name


def _array(c: Checker, got: object, shape: tuple[int, ...], name: str, hidden: bool, what: str) -> np.ndarray:
    try:
        arr = np.asarray(got, dtype=np.float64)
    except (TypeError, ValueError):
        raise ExerciseError(f"{c.title}, {_where(name, hidden)}: expected an array of numbers for {what}, "
                            f"got {type(got).__name__}") from None
    if arr.shape != shape:
        raise ExerciseError(f"{c.title}, {_where(name, hidden)}: {what} should have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ExerciseError(f"{c.title}, {_where(name, hidden)}: {what} contains non-finite values {arr} — "
                            "exp(R/λ) overflows; subtract the largest return before exponentiating")
    return arr


def check_pi2_weights(pi2_weights: Callable) -> None:
    """``pi2_weights(returns, temperature) -> (K,)``: P_k = exp(R_k/λ) / Σ_j exp(R_j/λ), computed stably."""
    c = Checker("PI² probability weights")
    cases = [("returns (1, 2, 3), λ = 1", np.array([1.0, 2.0, 3.0]), 1.0, False),
             ("returns (1, 2, 3), λ = 100", np.array([1.0, 2.0, 3.0]), 100.0, False),
             ("CartPole-sized returns (9, 10, 500, 120), λ = 0.1", np.array([9.0, 10.0, 500.0, 120.0]), 0.1, False)]
    rng = np.random.default_rng(HIDDEN_SEED)
    for i in range(4):
        K = int(rng.integers(2, 30))
        cases.append((f"case {i + 1}: K = {K}", rng.normal(-500, 300, K), float(rng.choice([0.05, 1.0, 30.0, 1e4])), True))
    cases.append(("equal returns", np.full(5, -7.0), 0.3, True))
    cases.append(("huge returns, tiny λ", np.array([1e6, 1e6 - 1, -1e6]), 1e-3, True))
    for name, R, lam, hidden in cases:
        with np.errstate(all="ignore"):
            got = c.run(pi2_weights, R.copy(), lam, name=name)
        arr = _array(c, got, R.shape, name, hidden, "the weights")
        expected = ps.pi2_weights(R, lam)
        c.expect(name, arr, expected, hidden=hidden, what="P", labels=[f"{k + 1}" for k in range(len(R))], atol=1e-9)
        c.passed(hidden=hidden)
    c.report()


def check_cem_update(cem_update: Callable) -> None:
    """``cem_update(samples (K, P), returns (K,), n_elite) -> (mean (P,), std (P,))`` of the best n_elite samples."""
    c = Checker("cross-entropy elite update")
    X = np.array([[0.0, 1.0], [2.0, 3.0], [4.0, 5.0], [6.0, 7.0]])
    cases = [("4 samples, returns (1, 4, 3, -2), 2 elites", X, np.array([1.0, 4.0, 3.0, -2.0]), 2, False),
             ("4 samples, 1 elite", X, np.array([1.0, 4.0, 3.0, -2.0]), 1, False)]
    rng = np.random.default_rng(HIDDEN_SEED + 1)
    for i in range(4):
        K, P = int(rng.integers(5, 40)), int(rng.integers(1, 8))
        n = int(rng.integers(1, K + 1))
        cases.append((f"case {i + 1}: K = {K}, P = {P}, {n} elites", rng.normal(0, 2, (K, P)), rng.normal(0, 100, K), n, True))
    for name, X_, R, n, hidden in cases:
        got = c.run(cem_update, X_.copy(), R.copy(), n, name=name)
        if not isinstance(got, tuple | list) or len(got) != 2:
            raise ExerciseError(f"{c.title}, {_where(name, hidden)}: return a pair (mean, std), got {type(got).__name__}")
        mu_e, sd_e = ps.cem_update(X_, R, n)
        mu = _array(c, got[0], mu_e.shape, name, hidden, "the mean")
        sd = _array(c, got[1], sd_e.shape, name, hidden, "the standard deviation")
        c.expect(name, mu, mu_e, hidden=hidden, what="mean", atol=1e-9)
        if n > 1 and np.allclose(sd, np.sqrt(n / (n - 1)) * sd_e) and not np.allclose(sd, sd_e):
            raise ExerciseError(f"{c.title}, {_where(name, hidden)}: your standard deviation divides by n_elite − 1; "
                                "the maximum-likelihood fit divides by n_elite (np.std's default)")
        c.expect(name, sd, sd_e, hidden=hidden, what="std", atol=1e-9)
        c.passed(hidden=hidden)
    c.report()


def _reference_softmax_gradient(theta: np.ndarray, X: np.ndarray, actions: np.ndarray, G: np.ndarray) -> np.ndarray:
    param = ps.Linear(theta.shape[0], theta.shape[1], bias=False)
    return param.vjp(theta.ravel(), X, (np.eye(theta.shape[1])[actions] - ps.softmax(X @ theta)) * G[:, None]).reshape(theta.shape)


def check_reinforce_gradient(reinforce_gradient: Callable) -> None:
    """``reinforce_gradient(theta (d, A), X (T, d), actions (T,), G (T,)) -> (d, A)``: Σ_t G_t ∇ ln π(A_t|S_t) for π ∝ exp(x·θ)."""
    c = Checker("REINFORCE gradient of a linear softmax policy")
    X = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    cases = [("θ = 0, three steps", np.zeros((2, 2)), X, np.array([0, 1, 1]), np.array([3.0, 2.0, 1.0]), False),
             ("θ = [[1, -1], [0, 2]], three steps", np.array([[1.0, -1.0], [0.0, 2.0]]), X, np.array([1, 0, 1]),
              np.array([-1.0, 0.5, 2.0]), False)]
    rng = np.random.default_rng(HIDDEN_SEED + 2)
    for i in range(4):
        d, A, T = int(rng.integers(1, 6)), int(rng.integers(2, 5)), int(rng.integers(1, 50))
        cases.append((f"case {i + 1}: d = {d}, {A} actions, T = {T}", rng.normal(0, 1, (d, A)), rng.normal(0, 1, (T, d)),
                      rng.integers(A, size=T), rng.normal(0, 50, T), True))
    cases.append(("large logits", np.array([[300.0, -300.0]]), np.ones((2, 1)), np.array([1, 0]), np.array([1.0, 1.0]), True))
    for name, theta, X_, a, G, hidden in cases:
        with np.errstate(all="ignore"):
            got = c.run(reinforce_gradient, theta.copy(), X_.copy(), a.copy(), G.copy(), name=name)
        arr = _array(c, got, theta.shape, name, hidden, "the gradient")
        c.expect(name, arr, _reference_softmax_gradient(theta, X_, a, G), hidden=hidden, what="∇θ", atol=1e-8)
        c.passed(hidden=hidden)
    c.report()


def check_pi2_iteration(pi2_iteration: Callable) -> None:
    """``pi2_iteration(theta (P,), eps (K, P), returns (K,), temperature) -> (P,)``: θ ← Σ_k P_k (θ + ε_k)."""
    c = Checker("one PI² iteration")
    cases = [("θ = (0, 0), three perturbations", np.zeros(2), np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, -1.0]]),
              np.array([10.0, 20.0, 0.0]), 10.0, False)]
    rng = np.random.default_rng(HIDDEN_SEED + 3)
    for i in range(4):
        K, P = int(rng.integers(2, 25)), int(rng.integers(1, 9))
        cases.append((f"case {i + 1}: K = {K}, P = {P}", rng.normal(0, 3, P), rng.normal(0, 1, (K, P)),
                      rng.normal(0, 200, K), float(rng.choice([0.5, 10.0, 100.0])), True))
    for name, theta, eps, R, lam, hidden in cases:
        with np.errstate(all="ignore"):
            got = c.run(pi2_iteration, theta.copy(), eps.copy(), R.copy(), lam, name=name)
        arr = _array(c, got, theta.shape, name, hidden, "the new parameters")
        c.expect(name, arr, ps.pi2_update(theta, eps, R, lam), hidden=hidden, what="θ", atol=1e-9)
        c.passed(hidden=hidden)
    c.report()
