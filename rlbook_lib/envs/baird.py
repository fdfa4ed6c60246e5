r"""Baird's counterexample (Baird 1995; Sutton & Barto 2018, Example 11.1 and Fig. 11.1).

Seven states. The *dashed* action jumps to one of the six upper states (index 0…5) with equal
probability; the *solid* action goes to the lower state (index 6). Every reward is 0, so
:math:`v_\pi = 0` for every policy, and the task is continuing (γ = 0.99 in the book). The behaviour policy
takes dashed with probability 6/7 and solid with 1/7 (so it visits the states uniformly); the
target policy always takes solid. The linear features make the value of upper state :math:`i`
:math:`2w_i + w_8` and that of the lower state :math:`w_7 + 2w_8` (``BAIRD_FEATURES``, 7 × 8) —
:math:`\mathbf w = 0` represents :math:`v_\pi` exactly, yet off-policy semi-gradient TD diverges
from ``BAIRD_W0`` = (1, 1, 1, 1, 1, 1, 10, 1).
"""

from __future__ import annotations

import numpy as np

from ..mdp import FiniteMDP
from .tabular import TabularEnv

__all__ = ["baird_mdp", "BAIRD_FEATURES", "BAIRD_W0", "baird_behaviour", "baird_target", "make_baird_env"]

BAIRD_FEATURES = np.zeros((7, 8))
BAIRD_FEATURES[np.arange(6), np.arange(6)] = 2.0
BAIRD_FEATURES[:6, 7] = 1.0
BAIRD_FEATURES[6, 6], BAIRD_FEATURES[6, 7] = 1.0, 2.0
BAIRD_FEATURES.setflags(write=False)
BAIRD_W0 = np.array([1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 10.0, 1.0])
BAIRD_W0.setflags(write=False)


def baird_mdp() -> FiniteMDP:
    """The seven-state MDP: actions ``"dashed"`` (to a uniform upper state) and ``"solid"`` (to the lower state)."""
    P = np.zeros((7, 2, 7))
    P[:, 0, :6] = 1.0 / 6.0
    P[:, 1, 6] = 1.0
    return FiniteMDP(P, np.zeros((7, 2)), states=[f"upper {i}" for i in range(1, 7)] + ["lower"],
                     actions=["dashed", "solid"], name="Baird's counterexample")


def baird_behaviour() -> np.ndarray:
    """b(dashed | s) = 6/7, b(solid | s) = 1/7 in every state, shape (7, 2)."""
    return np.tile([6.0 / 7.0, 1.0 / 7.0], (7, 1))


def baird_target() -> np.ndarray:
    """π(solid | s) = 1 in every state, shape (7, 2)."""
    return np.tile([0.0, 1.0], (7, 1))


def make_baird_env(render_mode: str | None = None) -> TabularEnv:
    """Entry point of ``gymnasium.make("rlbook/Baird-v0")``: a :class:`~rlbook_lib.envs.TabularEnv` on :func:`baird_mdp`."""
    return TabularEnv(baird_mdp(), render_mode=render_mode)
