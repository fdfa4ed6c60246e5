r"""Experience: transitions, episodes, returns, and rolling a policy out in a gymnasium env.

The return of an episode from time :math:`t` (Sutton & Barto eq. 3.8, ``book/01_rl_problem.ipynb``):

.. math:: G_t = R_{t+1} + \gamma R_{t+2} + \gamma^2 R_{t+3} + \dots = \sum_{k=0}^{T-t-1}\gamma^k R_{t+k+1}.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import check_gamma, check_int, check_rng
from .mdp import FiniteMDP

__all__ = ["Transition", "Episode", "EpisodeBatch", "discounted_return", "returns", "rollout",
           "sample_episodes", "parse_episodes"]


@dataclass(frozen=True)
class Transition:
    """One step of experience ``(S_t, A_t, S_{t+1}, R_{t+1})``."""

    state: Hashable
    action: Hashable
    next_state: Hashable
    reward: float
    terminated: bool = False
    truncated: bool = False


@dataclass
class Episode:
    """A sequence of transitions, from a start state to the end (or a time limit)."""

    transitions: list[Transition] = field(default_factory=list)
    name: str = ""

    def __len__(self) -> int:
        return len(self.transitions)

    def __iter__(self) -> Iterator[Transition]:
        return iter(self.transitions)

    def __getitem__(self, i: int) -> Transition:
        return self.transitions[i]

    @property
    def states(self) -> list[Hashable]:
        """``S_0, …, S_{T-1}`` — the states actions were taken in."""
        return [t.state for t in self.transitions]

    @property
    def actions(self) -> list[Hashable]:
        return [t.action for t in self.transitions]

    @property
    def rewards(self) -> list[float]:
        """``R_1, …, R_T``."""
        return [t.reward for t in self.transitions]

    def returns(self, gamma: float) -> list[float]:
        """``G_0, …, G_{T-1}``: the return from every time step."""
        return returns(self.rewards, gamma)

    def __str__(self) -> str:
        body = "   ".join(f"{t.state},{t.action},{t.next_state},{t.reward:+g}" for t in self.transitions)
        return f"{self.name + ': ' if self.name else ''}{body}"


def discounted_return(rewards: Iterable[float], gamma: float) -> float:
    r"""``G = Σ_k γ^k R_{k+1}`` of a reward sequence (eq. 3.8), summed backwards as ``G = R + γ G``."""
    gamma = check_gamma(gamma)
    g = 0.0
    for r in reversed(list(rewards)):
        g = float(r) + gamma * g
    return g


def returns(rewards: Sequence[float], gamma: float) -> list[float]:
    r"""Every ``G_t`` of a reward sequence via the recursion ``G_t = R_{t+1} + γ G_{t+1}`` (eq. 3.9)."""
    gamma = check_gamma(gamma)
    out = [0.0] * len(rewards)
    g = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        g = float(rewards[t]) + gamma * g
        out[t] = g
    return out


def rollout(
    env: Any,
    policy: Callable[[Any], Any] | np.ndarray,
    seed: int,
    *,
    max_steps: int = 10_000,
    labels: bool = False,
    options: dict[str, Any] | None = None,
) -> Episode:
    """Run one episode of ``policy`` in a gymnasium ``env`` and record it.

    ``policy`` is a function ``observation -> action``, or for discrete envs an ``(S, A)`` array
    of action probabilities or an ``(S,)`` array of actions. ``seed`` seeds both the env's reset
    and the policy's action draws, so a rollout is reproducible. With ``labels=True`` (a
    :class:`~rlbook_lib.envs.TabularEnv`) the episode records state and action labels;
    ``options`` is passed to ``env.reset`` (``{"state": "s0"}`` starts a TabularEnv in s0).
    """
    max_steps = check_int(max_steps, "max_steps", minimum=1)
    rng = check_rng(seed)
    if isinstance(policy, np.ndarray | list):
        table = np.asarray(policy)
        n = getattr(env.observation_space, "n", None)
        if n is None:
            raise ValueError("an array policy needs a Discrete observation space")
        if table.ndim == 1:
            if table.shape[0] != n:
                raise ValueError(f"policy has {table.shape[0]} entries for {n} states")
            act: Callable[[Any], Any] = lambda s: int(table[s])  # noqa: E731
        elif table.ndim == 2:
            if table.shape != (n, env.action_space.n):
                raise ValueError(f"policy must have shape {(n, env.action_space.n)}, got {table.shape}")
            cum = np.cumsum(table, axis=1)
            act = lambda s: int(np.searchsorted(cum[s], rng.random() * cum[s, -1], side="right"))  # noqa: E731
        else:
            raise ValueError(f"an array policy must be (S,) or (S, A), got shape {table.shape}")
    elif callable(policy):
        act = policy
    else:
        raise ValueError(f"policy must be a function or an array, got {type(policy).__name__}")
    mdp = getattr(getattr(env, "unwrapped", env), "mdp", None) if labels else None
    obs, _ = env.reset(seed=int(rng.integers(2**31)), options=options)
    episode = Episode()
    for _ in range(max_steps):
        action = act(obs)
        nxt, reward, terminated, truncated, _ = env.step(action)
        if mdp is not None:
            episode.transitions.append(Transition(mdp.states[obs], mdp.actions[action], mdp.states[nxt],
                                                  float(reward), terminated, truncated))
        else:
            episode.transitions.append(Transition(obs, action, nxt, float(reward), terminated, truncated))
        obs = nxt
        if terminated or truncated:
            break
    return episode


_NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)"
_HEADER = re.compile(r"^\s*(?P<name>(?:episode|trial)\s*\d*)\s*:\s*(?P<body>.*)$", re.IGNORECASE)
_CELL = re.compile(r"\(\s*(" + _NUMBER + r")\s*,\s*(" + _NUMBER + r")\s*\)")
_ENDS = re.compile(r"\bends\s+(" + _NUMBER + r")\s*$", re.IGNORECASE)


def _label(token: str) -> Hashable:
    token = token.strip()
    m = _CELL.fullmatch(token)
    if m:
        return tuple(int(float(x)) if float(x).is_integer() else float(x) for x in m.groups())
    return token


def parse_episodes(text: str, *, step_reward: float | None = None, exit_label: Hashable = "x") -> list[Episode]:
    """Read episodes written the way the lecture notes write them.

    Two notations, one episode per line (blank lines and ``#`` comments are skipped):

    * transitions ``state,action,next_state,reward`` separated by spaces::

          Episode 1: B,east,C,-1   C,east,D,-1   D,exit,x,+10

    * grid trials: the cells visited and the final reward, with ``step_reward`` earned by every
      move (actions are unknown and recorded as ``None``); the final reward is a last transition
      from the final cell to ``exit_label``::

          Trial 1: (1,1) (1,2) (1,3) (2,3) (3,3) (4,3)  ends +1

    A malformed line raises ``ValueError`` naming the line number and what was expected.
    """
    if not isinstance(text, str):
        raise ValueError(f"parse_episodes needs a string, got {type(text).__name__}")
    episodes: list[Episode] = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        m = _HEADER.match(line)
        name, body = (m.group("name").strip(), m.group("body")) if m else (f"Episode {len(episodes) + 1}", line)
        ends = _ENDS.search(body)
        if ends or body.lstrip().startswith("("):
            if not ends:
                raise ValueError(f"line {lineno}: a trial must end with 'ends <reward>', got {raw.strip()!r}")
            if step_reward is None:
                raise ValueError(f"line {lineno}: a grid trial needs step_reward= (the reward of every move)")
            cells_text = body[: ends.start()]
            cells = [_label(c.group(0)) for c in _CELL.finditer(cells_text)]
            leftover = _CELL.sub("", cells_text).strip()
            if leftover or not cells:
                raise ValueError(f"line {lineno}: expected cells like (1,1) (1,2) … ends +1, found {leftover or raw.strip()!r}")
            final = float(ends.group(1))
            ts = [Transition(a, None, b, float(step_reward)) for a, b in zip(cells, cells[1:], strict=False)]
            ts.append(Transition(cells[-1], None, exit_label, final, terminated=True))
            episodes.append(Episode(ts, name=name))
            continue
        ts = []
        for k, token in enumerate(re.split(r"\s{2,}|\s+(?=\S+,\S+,\S+,)", body.strip()), start=1):
            parts = [p.strip() for p in token.split(",")]
            if len(parts) == 6 and parts[0].startswith("("):  # (1,3),east,(2,3),-0.04 style
                parts = [",".join(parts[0:2]), parts[2], ",".join(parts[3:5]), parts[5]]
            if len(parts) != 4 or not all(parts):
                raise ValueError(
                    f"line {lineno}, transition {k}: expected 'state,action,next_state,reward', got {token!r}"
                )
            try:
                reward = float(parts[3])
            except ValueError:
                raise ValueError(f"line {lineno}, transition {k}: reward {parts[3]!r} is not a number") from None
            ts.append(Transition(_label(parts[0]), parts[1], _label(parts[2]), reward))
        for k, (t, u) in enumerate(zip(ts, ts[1:], strict=False), start=1):
            if t.next_state != u.state:
                raise ValueError(
                    f"line {lineno}: transition {k} ends in {t.next_state!r} but transition {k + 1} starts in {u.state!r}"
                )
        ts[-1] = Transition(ts[-1].state, ts[-1].action, ts[-1].next_state, ts[-1].reward, terminated=True)
        episodes.append(Episode(ts, name=name))
    if not episodes:
        raise ValueError("no episodes found in the text")
    return episodes


# ---------------------------------------------------------------------------- many episodes at once
@dataclass
class EpisodeBatch:
    """Many episodes of a :class:`~rlbook_lib.mdp.FiniteMDP` as flat arrays, in time order within each episode.

    Transition ``k`` is step ``t[k]`` of episode ``episode[k]``: ``state[k] --action[k]-->
    next_state[k]`` with ``reward[k]``; ``done[k]`` marks the transition into a terminal state.
    ``start[i]`` and ``length[i]`` locate episode ``i`` (``slice(start[i], start[i] + length[i])``).
    """

    episode: np.ndarray
    t: np.ndarray
    state: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    next_state: np.ndarray
    done: np.ndarray
    start: np.ndarray
    length: np.ndarray

    @property
    def n_episodes(self) -> int:
        return len(self.length)

    def returns(self, gamma: float) -> np.ndarray:
        r"""``G_t`` of every transition, :math:`G_t = R_{t+1} + \gamma G_{t+1}`, vectorised over episodes."""
        gamma = check_gamma(gamma)
        G = np.zeros(len(self.reward))
        tail = np.zeros(self.n_episodes)
        # walk all episodes backwards together: the k-th last step of every episode at once
        for back in range(1, int(self.length.max(initial=0)) + 1):
            live = np.flatnonzero(self.length >= back)
            k = self.start[live] + self.length[live] - back
            tail[live] = self.reward[k] + gamma * tail[live]
            G[k] = tail[live]
        return G

    def to_episodes(self, mdp: FiniteMDP) -> list[Episode]:
        """The batch as labelled :class:`~rlbook_lib.experience.Episode` objects."""
        out = []
        for i in range(self.n_episodes):
            sl = slice(int(self.start[i]), int(self.start[i] + self.length[i]))
            out.append(Episode([Transition(mdp.states[s], mdp.actions[a], mdp.states[s2], float(r), bool(d))
                                for s, a, s2, r, d in zip(self.state[sl], self.action[sl], self.next_state[sl],
                                                          self.reward[sl], self.done[sl], strict=True)]))
        return out


def sample_episodes(
    mdp: FiniteMDP,
    policy: Any,
    n_episodes: int,
    seed: int | np.random.Generator,
    *,
    start: Hashable | None = None,
    max_steps: int = 10_000,
) -> EpisodeBatch:
    r"""Sample ``n_episodes`` episodes of ``policy`` in ``mdp`` at once, advancing all of them in lockstep.

    Each time step is a handful of array operations over the episodes still running (inverse-CDF
    draws of :math:`A_t \sim \pi(\cdot|S_t)` and :math:`S_{t+1} \sim p(\cdot|S_t, A_t)`), so
    thousands of episodes cost little more than one. Episodes start from ``mdp.initial`` or in
    the state labelled ``start``; an episode still running after ``max_steps`` is cut off (its
    last transition has ``done=False``). The reward of a transition is :math:`r(s, a, s')`.
    See ``book/06_monte_carlo.ipynb`` and ``book/07_temporal_difference.ipynb``.
    """
    n = check_int(n_episodes, "n_episodes", minimum=1)
    max_steps = check_int(max_steps, "max_steps", minimum=1)
    rng = check_rng(seed)
    pi = mdp.policy_matrix(policy)
    if mdp.n_states ** 2 * mdp.n_actions > 50_000_000:
        raise ValueError(f"sample_episodes works on a dense copy of P; {mdp.n_states} states × {mdp.n_actions} "
                         "actions is too large (use TabularEnv and experience.rollout)")
    dense = mdp.to_dense()
    pi_cum = np.cumsum(pi, axis=1)
    pi_cum[:, -1] = 1.0 + 1e-12
    P_cum = np.cumsum(dense.P, axis=2)
    P_cum[:, :, -1] = 1.0 + 1e-12
    if start is None:
        init_cum = np.cumsum(mdp.initial)
        init_cum[-1] = 1.0 + 1e-12
        s = np.searchsorted(init_cum, rng.random(n), side="right")
    else:
        s = np.full(n, mdp.state_index(start))
    if np.any(mdp.terminal[s]):
        raise ValueError("episodes cannot start in a terminal state")
    live = np.arange(n)
    chunks: list[tuple[np.ndarray, ...]] = []
    for t in range(max_steps):
        u = rng.random((2, live.size))
        a = (u[0][:, None] >= pi_cum[s]).sum(axis=1)
        s2 = (u[1][:, None] >= P_cum[s, a]).sum(axis=1)
        r = dense.R[s, a, s2]
        done = mdp.terminal[s2]
        chunks.append((live, np.full(live.size, t), s, a, r, s2, done))
        keep = ~done
        live, s = live[keep], s2[keep]
        if live.size == 0:
            break
    cols = [np.concatenate(c) for c in zip(*chunks, strict=True)]
    order = np.lexsort((cols[1], cols[0]))  # by episode, then time
    episode, t, state, action, reward, next_state, done = (c[order] for c in cols)
    length = np.bincount(episode, minlength=n)
    start_idx = np.concatenate(([0], np.cumsum(length)[:-1]))
    return EpisodeBatch(episode=episode, t=t, state=state, action=action, reward=reward, next_state=next_state,
                        done=done, start=start_idx, length=length)
