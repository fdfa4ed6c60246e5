"""rlbook_lib — the tested helper library of the rlbook executable textbook.

One idea per module: :mod:`~rlbook_lib.mdp` (finite MDPs as arrays), :mod:`~rlbook_lib.dp`
(exact solvers), :mod:`~rlbook_lib.envs` (gymnasium environments), :mod:`~rlbook_lib.experience`
(transitions, episodes, returns), :mod:`~rlbook_lib.plotting`, :mod:`~rlbook_lib.widgets`
(explorable figures) and :mod:`~rlbook_lib.exercises` (self-checking exercises).
"""

from .mdp import FiniteMDP, GridSpec

__version__ = "0.1.0"
__all__ = ["FiniteMDP", "GridSpec", "__version__"]
