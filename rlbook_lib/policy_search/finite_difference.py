r"""Finite-difference policy gradients: perturb the parameters, regress the change in return on them.

With :math:`n` perturbations :math:`\Delta\theta_i` and central differences
:math:`\Delta J_i = \tfrac12\,[J(\theta + \Delta\theta_i) - J(\theta - \Delta\theta_i)]`, the
gradient estimate is the least-squares solution of :math:`\Delta\Theta\, g \approx \Delta J`
(Peters & Schaal 2008):

.. math:: \hat g = (\Delta\Theta^\top \Delta\Theta)^{-1} \Delta\Theta^\top \Delta J,

followed by gradient ascent :math:`\theta \leftarrow \theta + \alpha \hat g`. It needs :math:`2n`
rollouts per step, :math:`n \ge P`, and a perturbation size :math:`\delta` large enough for the
difference to rise above the noise of the rollouts. See ``book/11_policy_search.ipynb``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validate import check_int, check_positive, check_rng
from ._common import Objective, SearchResult, call_objective, check_sigma, check_theta

__all__ = ["fd_gradient", "finite_difference"]


def fd_gradient(objective: Objective, theta: Any, delta: Any, n_perturbations: int,
                rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    r"""Central-difference regression estimate of :math:`\nabla_\theta J` (module docstring).

    Perturbations are Gaussian, :math:`\Delta\theta_{ij} = \delta_j\,\xi_{ij}` with
    :math:`\xi_{ij} \sim \mathcal N(0, 1)` (a full-rank design almost surely). Returns ``(gradient (P,), returns (2n,))``.
    """
    th = check_theta(theta)
    P = th.size
    d = check_sigma(delta, P, "delta")
    n = check_int(n_perturbations, "n_perturbations", minimum=1)
    if n < P:
        raise ValueError(f"n_perturbations must be ≥ the number of parameters ({P}) for the regression, got {n}")
    dTheta = d * rng.standard_normal((n, P))
    R = call_objective(objective, np.vstack([th + dTheta, th - dTheta]), rng)
    dJ = 0.5 * (R[:n] - R[n:])
    g, *_ = np.linalg.lstsq(dTheta, dJ, rcond=None)
    return g, R


def finite_difference(
    objective: Objective,
    theta0: Any,
    *,
    iterations: int,
    step_size: float,
    delta: Any,
    n_perturbations: int | None = None,
    eval_rollouts: int = 0,
    seed: int | np.random.Generator = 0,
) -> SearchResult:
    r"""Gradient ascent with :func:`fd_gradient` estimates: :math:`\theta \leftarrow \theta + \alpha\hat g`.

    ``n_perturbations`` defaults to the number of parameters; ``result.returns`` holds the
    :math:`2n` rollouts of each iteration. See ``book/11_policy_search.ipynb``.
    """
    theta = check_theta(theta0)
    P = theta.size
    iterations = check_int(iterations, "iterations", minimum=1)
    alpha = check_positive(step_size, "step_size")
    d = check_sigma(delta, P, "delta")
    n = P if n_perturbations is None else check_int(n_perturbations, "n_perturbations", minimum=1)
    n_eval = check_int(eval_rollouts, "eval_rollouts", minimum=0)
    rng = check_rng(seed)
    thetas, all_R, evals = [theta.copy()], [], []
    for _ in range(iterations):
        if n_eval:
            evals.append(call_objective(objective, np.repeat(theta[None], n_eval, axis=0), rng).mean())
        else:
            evals.append(np.nan)
        g, R = fd_gradient(objective, theta, d, n, rng)
        theta = theta + alpha * g
        thetas.append(theta.copy())
        all_R.append(R)
    evals.append(call_objective(objective, np.repeat(theta[None], n_eval, axis=0), rng).mean() if n_eval else np.nan)
    return SearchResult(theta=theta, thetas=np.array(thetas), returns=np.array(all_R), evaluations=np.array(evals),
                        sigmas=np.tile(d, (iterations, 1)), rollouts=iterations * (2 * n + n_eval) + n_eval,
                        method="finite differences")
