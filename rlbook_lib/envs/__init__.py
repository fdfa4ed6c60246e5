"""Environments: :class:`TabularEnv` on any finite MDP, a grid-world builder and the book's presets.

Every preset is also registered with gymnasium under the ``rlbook/`` namespace, e.g.
``gymnasium.make("rlbook/RussellNorvig4x3-v0")``.
"""

from .gridworld import COMPASS, as_grid, gridworld
from .presets import (
    bomb_robot,
    corridor_abcde,
    recycling_robot,
    robot_soccer,
    russell_norvig_4x3,
    sutton_4x4,
    sutton_gridworld,
)
from .registration import ENV_IDS, register_envs
from .tabular import TabularEnv

__all__ = [
    "COMPASS",
    "ENV_IDS",
    "TabularEnv",
    "as_grid",
    "bomb_robot",
    "corridor_abcde",
    "gridworld",
    "recycling_robot",
    "register_envs",
    "robot_soccer",
    "russell_norvig_4x3",
    "sutton_4x4",
    "sutton_gridworld",
]

register_envs()

from .registration import OTHER_ENV_IDS, register_other_envs  # noqa: E402

__all__ += ["OTHER_ENV_IDS", "register_other_envs"]
register_other_envs()

# The random walk of Sutton & Barto Example 6.2 (chapter 7); registered as rlbook/RandomWalk-v0.
from .random_walk import random_walk, random_walk_values  # noqa: E402

__all__ += ["random_walk", "random_walk_values"]
