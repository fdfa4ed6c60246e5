r"""Batches of transitions :math:`(s_i, a_i, r_i, s'_i)` for the batch methods (LSTD-Q, LSPI, fitted Q iteration).

See ``book/10_function_approximation.ipynb``. A :class:`Transitions` batch holds arrays, one row
per sample; ``terminated[i]`` marks an :math:`s'_i` that ends the episode (its value is 0).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validate import check_int, check_rng

__all__ = ["Transitions", "sample_pairs", "collect_transitions"]


@dataclass
class Transitions:
    """A batch of samples ``states[i], actions[i] → rewards[i], next_states[i]`` (+ ``terminated[i]``)."""

    states: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_states: np.ndarray
    terminated: np.ndarray

    def __post_init__(self) -> None:
        self.states = np.asarray(self.states)
        self.actions = np.asarray(self.actions)
        self.rewards = np.asarray(self.rewards, dtype=np.float64)
        self.next_states = np.asarray(self.next_states)
        self.terminated = np.asarray(self.terminated, dtype=bool)
        n = len(self.states)
        if n == 0:
            raise ValueError("a batch needs at least one transition")
        for name in ("actions", "rewards", "terminated"):
            if getattr(self, name).shape != (n,):
                raise ValueError(f"{name} must have shape ({n},), got {getattr(self, name).shape}")
        if self.next_states.shape != self.states.shape:
            raise ValueError(f"next_states must have the shape of states {self.states.shape}, got {self.next_states.shape}")
        if not np.issubdtype(self.actions.dtype, np.integer):
            raise ValueError(f"actions must be integer indices, got dtype {self.actions.dtype}")
        if not np.all(np.isfinite(self.rewards)):
            raise ValueError("rewards must be finite")

    def __len__(self) -> int:
        return len(self.states)

    def __repr__(self) -> str:
        return f"Transitions({len(self)} samples, {int(self.terminated.sum())} terminal)"


def sample_pairs(env: Any, repeats: int, *, seed: int | np.random.Generator = 0,
                 pairs: Any = None) -> Transitions:
    """Sample every state–action pair of a :class:`~rlbook_lib.envs.TabularEnv` ``repeats`` times.

    Each sample resets the env into ``s`` (``options={"state": s}``) and takes ``a``; terminal
    states are skipped, and so are actions a state does not offer. ``pairs`` (an ``(n, 2)`` array)
    restricts the sampled pairs.
    """
    repeats = check_int(repeats, "repeats", minimum=1)
    rng = check_rng(seed)
    mdp = env.unwrapped.mdp
    if pairs is None:
        live = mdp.available & ~mdp.terminal[:, None]
        pairs = np.argwhere(live)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    env.reset(seed=int(rng.integers(2**31)))
    S, A, R, S2, D = [], [], [], [], []
    for _ in range(repeats):
        for s, a in pairs.tolist():
            env.reset(options={"state": s})
            s2, r, term, _, _ = env.step(a)
            S.append(s)
            A.append(a)
            R.append(r)
            S2.append(s2)
            D.append(term)
    return Transitions(np.array(S), np.array(A), np.array(R), np.array(S2), np.array(D))


def collect_transitions(env: Any, policy: Callable[[Any, np.random.Generator], int], steps: int, *,
                        seed: int | np.random.Generator = 0, max_episode_steps: int | None = None) -> Transitions:
    """Run ``policy(obs, rng) -> action`` in a gymnasium env for ``steps`` steps and keep every transition.

    Episodes restart when they terminate, are truncated, or reach ``max_episode_steps``.
    """
    steps = check_int(steps, "steps", minimum=1)
    rng = check_rng(seed)
    obs, _ = env.reset(seed=int(rng.integers(2**31)))
    S, A, R, S2, D = [], [], [], [], []
    n = 0
    for _ in range(steps):
        a = int(policy(obs, rng))
        obs2, r, term, trunc, _ = env.step(a)
        n += 1
        S.append(obs)
        A.append(a)
        R.append(r)
        S2.append(obs2)
        D.append(term)
        obs = obs2
        if term or trunc or (max_episode_steps is not None and n >= max_episode_steps):
            obs, _ = env.reset()
            n = 0
    return Transitions(np.array(S), np.array(A), np.array(R), np.array(S2), np.array(D))
