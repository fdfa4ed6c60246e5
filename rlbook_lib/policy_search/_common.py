"""What the black-box searchers share: argument checks, the exploration noise and their result."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validate import check_int, check_positive

Objective = Callable[[np.ndarray, np.random.Generator], np.ndarray]
"""``objective(thetas (K, P), rng) -> returns (K,)``: one rollout (return) per parameter vector."""


@dataclass
class SearchResult:
    """The history of a black-box policy search (PI², CEM, finite differences)."""

    theta: np.ndarray
    """``(P,)`` the final parameters."""
    thetas: np.ndarray
    """``(G + 1, P)`` the parameters before each iteration and after the last."""
    returns: np.ndarray
    """``(G, K)`` the return of every rollout, iteration by iteration."""
    evaluations: np.ndarray
    """``(G + 1,)`` mean return of the *unperturbed* parameters ``thetas[g]`` over the evaluation
    rollouts (``nan`` when none were asked for)."""
    sigmas: np.ndarray
    """``(G, P)`` the exploration standard deviation per parameter used in each iteration."""
    weights: np.ndarray | None = field(default=None, repr=False)
    """PI²: ``(G, K)`` the probability weights of the rollouts; CEM: ``(G, K)`` 1/n_elite on the elites."""
    rollouts: int = 0
    """Rollouts used in total, evaluation rollouts included — the sample cost."""
    method: str = ""

    @property
    def mean_returns(self) -> np.ndarray:
        """``(G,)`` average return of the perturbed rollouts of each iteration."""
        return self.returns.mean(axis=1)

    def __repr__(self) -> str:
        ev = self.evaluations
        last = ev[-1] if ev.size and np.isfinite(ev[-1]) else self.mean_returns[-1]
        return (f"SearchResult({self.method}, {len(self.returns)} iterations × {self.returns.shape[1]} rollouts, "
                f"{self.theta.size} parameters, final return {last:.4g})")


def check_theta(theta0: Any) -> np.ndarray:
    theta = np.array(theta0, dtype=np.float64).ravel()
    if theta.size == 0:
        raise ValueError("theta0 must have at least one parameter")
    if not np.all(np.isfinite(theta)):
        raise ValueError("theta0 contains non-finite values")
    return theta


def check_sigma(sigma: Any, P: int, name: str = "sigma") -> np.ndarray:
    """Exploration standard deviations: a scalar or one per parameter, all > 0."""
    s = np.asarray(sigma, dtype=np.float64)
    if s.ndim == 0:
        s = np.full(P, float(s))
    if s.shape != (P,):
        raise ValueError(f"{name} must be a number or one standard deviation per parameter ({P}), got shape {s.shape}")
    if not np.all(np.isfinite(s)) or np.any(s <= 0):
        raise ValueError(f"{name} must be > 0 (a standard deviation), got {s}")
    return s


def check_rollouts(K: int, name: str = "K") -> int:
    K = check_int(K, name)
    if K < 2:
        raise ValueError(f"{name} (rollouts per iteration) must be ≥ 2, got {K}")
    return K


def check_decay(decay: float) -> float:
    d = check_positive(decay, "decay")
    if d > 1:
        raise ValueError(f"decay must be in (0, 1] (the factor σ shrinks by per iteration), got {decay}")
    return d


def call_objective(objective: Objective, thetas: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Evaluate a batch and check the answer: one finite return per parameter vector."""
    out = np.asarray(objective(thetas, rng), dtype=np.float64)
    if out.shape != (thetas.shape[0],):
        raise ValueError(f"the objective must return one return per parameter vector, shape ({thetas.shape[0]},), "
                         f"got {out.shape}")
    if not np.all(np.isfinite(out)):
        raise ValueError("the objective returned non-finite returns")
    return out
