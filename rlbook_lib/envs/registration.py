"""Register the book's environments with gymnasium under the ``rlbook/`` namespace."""

from __future__ import annotations

from typing import Any

import gymnasium as gym

from . import presets
from .tabular import TabularEnv

# id -> (preset function, max_episode_steps; continuing tasks get a time limit)
_PRESETS: dict[str, tuple[str, int | None]] = {
    "rlbook/RussellNorvig4x3-v0": ("russell_norvig_4x3", 200),
    "rlbook/SuttonGridworld-v0": ("sutton_gridworld", 100),
    "rlbook/Sutton4x4-v0": ("sutton_4x4", 200),
    "rlbook/CorridorABCDE-v0": ("corridor_abcde", 100),
    "rlbook/RecyclingRobot-v0": ("recycling_robot", 100),
    "rlbook/RobotSoccer-v0": ("robot_soccer", 50),
    "rlbook/BombRobot-v0": ("bomb_robot", 200),
}
ENV_IDS = tuple(_PRESETS)


def make_preset(preset: str, render_mode: str | None = None, **kwargs: Any) -> TabularEnv:
    """Entry point of the registered ids: ``TabularEnv(presets.<preset>(**kwargs))``."""
    return TabularEnv(getattr(presets, preset)(**kwargs), render_mode=render_mode)


def register_envs() -> None:
    """Register every preset (idempotent)."""
    for env_id, (preset, steps) in _PRESETS.items():
        if env_id in gym.registry:
            continue
        gym.register(id=env_id, entry_point="rlbook_lib.envs.registration:make_preset",
                     kwargs={"preset": preset}, max_episode_steps=steps)


# Environments with entry points of their own (not presets): the windy grid world, the
# maximisation-bias MDP and tic-tac-toe (chapters 1 and 8).
_OTHER: dict[str, tuple[str, int | None]] = {
    "rlbook/WindyGridworld-v0": ("rlbook_lib.envs.windy:make_windy_env", 10_000),
    "rlbook/MaxBias-v0": ("rlbook_lib.envs.max_bias:MaxBiasEnv", 100),
    "rlbook/TicTacToe-v0": ("rlbook_lib.envs.tictactoe:TicTacToeEnv", None),
    "rlbook/RandomWalk-v0": ("rlbook_lib.envs.random_walk:make_random_walk_env", None),  # Example 6.2, chapter 7
    # The Dyna maze and its changing variants (Examples 8.1-8.3, chapter 9)
    "rlbook/DynaMaze-v0": ("rlbook_lib.envs.dyna_maze:make_dyna_maze_env", None),
    "rlbook/BlockingMaze-v0": ("rlbook_lib.envs.dyna_maze:blocking_maze", None),
    "rlbook/ShortcutMaze-v0": ("rlbook_lib.envs.dyna_maze:shortcut_maze", None),
    # The 1000-state random walk (Example 9.1) and Baird's counterexample (Example 11.1), chapter 10
    "rlbook/RandomWalk1000-v0": ("rlbook_lib.envs.random_walk_1000:RandomWalk1000Env", None),
    "rlbook/Baird-v0": ("rlbook_lib.envs.baird:make_baird_env", 1000),
}
OTHER_ENV_IDS = tuple(_OTHER)


def register_other_envs() -> None:
    """Register the non-preset environments (idempotent)."""
    for env_id, (entry_point, steps) in _OTHER.items():
        if env_id not in gym.registry:
            gym.register(id=env_id, entry_point=entry_point, max_episode_steps=steps)
