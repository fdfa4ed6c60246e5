r"""Monte Carlo methods: learning values and policies from complete returns.

See ``book/06_monte_carlo.ipynb``. The value of a state is the expected return from it,
:math:`v_\pi(s) = \mathbb E_\pi[G_t \mid S_t = s]`, so a Monte Carlo estimate is an average of
observed returns (Sutton & Barto §5.1):

.. math:: V(s) = \frac{1}{N(s)} \sum_{k=1}^{N(s)} G^{(k)}(s),

over the first visit to ``s`` in each episode (first-visit MC) or over every visit (every-visit MC).
The module holds

* prediction from episodes: :func:`visit_returns`, :func:`mc_prediction` (sample-average and
  constant-α forms), and :func:`mc_evaluate` (a lean loop over any gymnasium env);
* control: :func:`mc_control_es` (exploring starts) and :func:`mc_control_epsilon_soft`
  (on-policy, ε-soft) on discrete environments;
* off-policy prediction: :func:`off_policy_prediction` and the running estimators
  :func:`importance_sampling_estimates` (ordinary and weighted importance sampling);
* vectorised episodes of a :class:`~rlbook_lib.mdp.FiniteMDP` (:func:`sample_episodes`);
* Blackjack with the rules of Sutton & Barto's Example 5.1 (those of gymnasium's
  ``Blackjack-v1`` with ``sab=True``): a vectorised simulator (:func:`blackjack_episodes`),
  MC prediction and MC exploring starts on it, and the exact MDP (:func:`blackjack_mdp`);
* the one-state MDP of Example 5.5 whose ordinary importance-sampling estimate has infinite
  variance (:func:`infinite_variance_mdp`, :func:`infinite_variance_estimates`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import check_gamma, check_int, check_probability, check_rng, check_step_size
from .experience import Episode, Transition
from .mdp import FiniteMDP

__all__ = [
    "StateValues",
    "visit_returns",
    "mc_prediction",
    "mc_evaluate",
    "ControlResult",
    "mc_control_es",
    "mc_control_epsilon_soft",
    "off_policy_prediction",
    "importance_sampling_estimates",
    "EpisodeBatch",
    "sample_episodes",
    "BLACKJACK_SHAPE",
    "BLACKJACK_STATES",
    "blackjack_index",
    "blackjack_state",
    "stick_on",
    "BlackjackBatch",
    "blackjack_episodes",
    "blackjack_prediction",
    "blackjack_es",
    "blackjack_epsilon_soft",
    "blackjack_ratios",
    "blackjack_mdp",
    "blackjack_book_values",
    "infinite_variance_mdp",
    "infinite_variance_estimates",
]


# ============================================================================ prediction from episodes
class StateValues(dict):
    """A dict ``state label -> value estimate`` that also carries how it was computed.

    * ``counts[s]`` — the number of returns averaged for ``s`` (``N`` of worked number W34);
    * ``returns[s]`` — the returns themselves (sample-average estimates only).
    """

    def __init__(self, values: Mapping[Hashable, float] | None = None, *, counts: Mapping[Hashable, int] | None = None,
                 returns: Mapping[Hashable, list[float]] | None = None) -> None:
        super().__init__(values or {})
        self.counts: dict[Hashable, int] = dict(counts or {})
        self.returns: dict[Hashable, list[float]] = dict(returns or {})


def _episodes(episodes: Any) -> list[list[Transition]]:
    """Normalise a list of episodes (``Episode`` objects or lists of ``Transition``) and check it."""
    if isinstance(episodes, Episode):
        episodes = [episodes]
    if isinstance(episodes, str | bytes) or not isinstance(episodes, Iterable):
        raise ValueError(f"episodes must be a list of Episode objects, got {type(episodes).__name__}")
    out = []
    for k, ep in enumerate(episodes, start=1):
        ts = list(ep.transitions if isinstance(ep, Episode) else ep)
        if not ts:
            raise ValueError(f"episode {k} is empty")
        for t in ts:
            if not isinstance(t, Transition):
                raise ValueError(f"episode {k} holds {type(t).__name__}, not Transition objects")
        out.append(ts)
    if not out:
        raise ValueError("no episodes given")
    return out


def _episode_returns(ts: Sequence[Transition], gamma: float) -> list[float]:
    g, out = 0.0, [0.0] * len(ts)
    for t in range(len(ts) - 1, -1, -1):
        g = float(ts[t].reward) + gamma * g
        out[t] = g
    return out


def visit_returns(episodes: Iterable[Episode], gamma: float, first_visit: bool = True) -> dict[Hashable, list[float]]:
    r"""``Returns(s)`` of the MC prediction box: the return :math:`G_t` after each (first) visit to ``s``.

    :math:`G_t = R_{t+1} + \gamma G_{t+1}` is computed backwards through each episode. With
    ``first_visit=True`` only the first occurrence of ``s`` in an episode contributes, so each
    state gets at most one return per episode (:math:`N \le M`, W34); with ``first_visit=False``
    every occurrence does. States appear in order of first occurrence. See ``book/06_monte_carlo.ipynb``.
    """
    gamma = check_gamma(gamma)
    out: dict[Hashable, list[float]] = {}
    for ts in _episodes(episodes):
        G = _episode_returns(ts, gamma)
        seen: set[Hashable] = set()
        for t, tr in enumerate(ts):
            s = tr.state
            if first_visit and s in seen:
                continue
            seen.add(s)
            out.setdefault(s, []).append(G[t])
    return out


def mc_prediction(
    episodes: Iterable[Episode],
    gamma: float,
    first_visit: bool = True,
    *,
    alpha: float | None = None,
    V0: float | Mapping[Hashable, float] = 0.0,
) -> StateValues:
    r"""Monte Carlo prediction of :math:`v_\pi` from episodes generated by :math:`\pi`.

    * ``alpha=None`` — the sample average :math:`V(s) = \frac1{N(s)}\sum_k G^{(k)}(s)`
      (Sutton & Barto §5.1), computed exactly (equal to the incremental form
      :math:`V \leftarrow V + \frac1N (G - V)`);
    * ``alpha`` given — constant-α MC, :math:`V(S_t) \leftarrow V(S_t) + \alpha\,[G_t - V(S_t)]`
      (eq. 6.1), applied visit by visit in the order of the episodes, starting from ``V0``.

    Returns a :class:`StateValues` dict ``label -> estimate`` with ``.counts`` (the ``N`` per
    state) and, for sample averages, ``.returns``. Only visited states appear (plus the states of
    a ``V0`` mapping). See ``book/06_monte_carlo.ipynb`` (worked numbers W33, W34, W36, W37).
    """
    data = _episodes(episodes)
    rets = visit_returns(data, gamma, first_visit)
    counts = {s: len(g) for s, g in rets.items()}
    if alpha is None:
        values = {s: math.fsum(g) / len(g) for s, g in rets.items()}
        return StateValues(values, counts=counts, returns=rets)
    alpha = check_step_size(alpha)
    gamma = check_gamma(gamma)
    if isinstance(V0, Mapping):
        V: dict[Hashable, float] = {s: float(v) for s, v in V0.items()}
        default = 0.0
    else:
        V, default = {}, float(V0)
    for ts in data:
        G = _episode_returns(ts, gamma)
        seen: set[Hashable] = set()
        for t, tr in enumerate(ts):
            s = tr.state
            if first_visit and s in seen:
                continue
            seen.add(s)
            v = V.get(s, default)
            V[s] = v + alpha * (G[t] - v)
    return StateValues(V, counts=counts)


def mc_evaluate(
    env: Any,
    policy: Callable[[Any], Any] | np.ndarray,
    n_episodes: int,
    gamma: float,
    seed: int,
    *,
    first_visit: bool = True,
    max_steps: int = 10_000,
) -> StateValues:
    r"""Sample-average MC prediction directly on a gymnasium ``env``: a lean loop, no episode objects.

    ``policy`` maps an observation to an action (or is an ``(S,)`` / ``(S, A)`` array for a
    discrete env). The env is seeded once (``reset(seed=seed)``), the policy's own draws come from
    a generator seeded with ``seed``; observations must be hashable (Blackjack's tuples are). Per
    step the learner only appends the observation and reward to two lists; at the end of the
    episode it walks back computing :math:`G_t = R_{t+1} + \gamma G_{t+1}` and adds to running
    sums — the overhead per step is a fraction of an ``env.step``. See ``book/06_monte_carlo.ipynb``.
    """
    n_episodes = check_int(n_episodes, "n_episodes", minimum=1)
    max_steps = check_int(max_steps, "max_steps", minimum=1)
    gamma = check_gamma(gamma)
    rng = check_rng(seed)
    act = _policy_function(env, policy, rng)
    sums: dict[Hashable, float] = {}
    counts: dict[Hashable, int] = {}
    obs, _ = env.reset(seed=int(seed))
    for _ in range(n_episodes):
        states: list[Hashable] = []
        rewards: list[float] = []
        for _ in range(max_steps):
            states.append(obs)
            obs, r, terminated, truncated, _ = env.step(act(obs))
            rewards.append(r)
            if terminated or truncated:
                break
        g = 0.0
        first = {s: t for t, s in reversed(list(enumerate(states)))} if first_visit else None
        for t in range(len(states) - 1, -1, -1):
            g = rewards[t] + gamma * g
            s = states[t]
            if first is None or first[s] == t:
                sums[s] = sums.get(s, 0.0) + g
                counts[s] = counts.get(s, 0) + 1
        obs, _ = env.reset()
    return StateValues({s: sums[s] / counts[s] for s in sums}, counts=counts)


def _policy_function(env: Any, policy: Any, rng: np.random.Generator) -> Callable[[Any], int]:
    if callable(policy):
        return policy
    table = np.asarray(policy)
    n = getattr(env.observation_space, "n", None)
    if n is None:
        raise ValueError("an array policy needs a Discrete observation space; pass a function obs -> action")
    if table.ndim == 1 and table.shape[0] == n:
        actions = table.astype(int).tolist()
        return lambda s: actions[s]
    if table.ndim == 2 and table.shape == (n, env.action_space.n):
        cum = np.cumsum(table, axis=1)
        return lambda s: int(np.searchsorted(cum[s], rng.random() * cum[s, -1], side="right"))
    raise ValueError(f"policy must be a function, an ({n},) array of actions or an ({n}, A) array of probabilities; "
                     f"got shape {table.shape}")


# ============================================================================ control
@dataclass
class ControlResult:
    """What an MC control run learned: ``Q`` (S, A), the greedy ``policy`` (S,), visit ``counts`` (S, A)."""

    Q: np.ndarray
    policy: np.ndarray
    counts: np.ndarray
    returns: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    """The return of every episode (from its start state)."""


def _discrete_env(env: Any) -> tuple[int, int, np.ndarray, np.ndarray]:
    base = getattr(env, "unwrapped", env)
    S = getattr(env.observation_space, "n", None)
    A = getattr(env.action_space, "n", None)
    if S is None or A is None:
        raise ValueError("MC control here needs Discrete observation and action spaces")
    mdp = getattr(base, "mdp", None)
    available = mdp.available.copy() if mdp is not None else np.ones((S, A), dtype=bool)
    terminal = mdp.terminal.copy() if mdp is not None else np.zeros(S, dtype=bool)
    return int(S), int(A), available, terminal


def _greedy(Q: np.ndarray, available: np.ndarray, current: np.ndarray | None = None) -> np.ndarray:
    """Greedy actions among the available ones; ties keep ``current`` when it is among the best."""
    masked = np.where(available, Q, -np.inf)
    best = masked.max(axis=1, keepdims=True)
    greedy = available & (masked >= best - 1e-12)
    choice = np.argmax(greedy, axis=1)
    if current is not None:
        keep = greedy[np.arange(len(current)), current]
        choice = np.where(keep, current, choice)
    return choice


def mc_control_es(
    env: Any,
    n_episodes: int,
    gamma: float,
    seed: int,
    *,
    max_steps: int = 1000,
    policy0: np.ndarray | None = None,
) -> ControlResult:
    r"""Monte Carlo control with exploring starts (Sutton & Barto §5.3) on a :class:`~rlbook_lib.envs.TabularEnv`.

    Every episode starts in a random non-terminal state with a random available action
    (``env.reset(options={"state": s})``), then follows the current greedy policy. First-visit
    returns are averaged into :math:`Q(s,a)` and the policy is made greedy after every episode,
    :math:`\pi(s) \leftarrow \arg\max_a Q(s,a)`. See ``book/06_monte_carlo.ipynb``.
    """
    n_episodes = check_int(n_episodes, "n_episodes", minimum=1)
    gamma = check_gamma(gamma)
    rng = check_rng(seed)
    S, A, available, terminal = _discrete_env(env)
    starts = np.argwhere(available & ~terminal[:, None])
    if not len(starts):
        raise ValueError("the environment has no non-terminal state to start from")
    sums = np.zeros((S, A))
    counts = np.zeros((S, A))
    Q = np.zeros((S, A))
    policy = _greedy(Q, available) if policy0 is None else np.asarray(policy0, dtype=int).copy()
    env.reset(seed=int(seed))
    episode_returns = np.zeros(n_episodes)
    for i in range(n_episodes):
        s0, a0 = starts[rng.integers(len(starts))]
        obs, _ = env.reset(options={"state": int(s0)})
        states, actions, rewards = [], [], []
        a = int(a0)
        for _ in range(max_steps):
            nxt, r, terminated, truncated, _ = env.step(a)
            states.append(obs)
            actions.append(a)
            rewards.append(float(r))
            obs = nxt
            if terminated or truncated:
                break
            a = int(policy[obs])
        g = 0.0
        first = {}
        for t, (s, a_t) in enumerate(zip(states, actions, strict=True)):
            first.setdefault((s, a_t), t)
        for t in range(len(states) - 1, -1, -1):
            g = rewards[t] + gamma * g
            if first[(states[t], actions[t])] == t:
                sums[states[t], actions[t]] += g
                counts[states[t], actions[t]] += 1
                Q[states[t], actions[t]] = sums[states[t], actions[t]] / counts[states[t], actions[t]]
                policy[states[t]] = _greedy(Q[[states[t]]], available[[states[t]]], policy[[states[t]]])[0]
        episode_returns[i] = g
    return ControlResult(Q=Q, policy=policy, counts=counts, returns=episode_returns)


def mc_control_epsilon_soft(
    env: Any,
    n_episodes: int,
    gamma: float,
    epsilon: float,
    seed: int,
    *,
    max_steps: int = 1000,
) -> ControlResult:
    r"""On-policy first-visit MC control for ε-soft policies (Sutton & Barto §5.4).

    The agent follows the ε-greedy policy of its current :math:`Q`: the greedy action with
    probability :math:`1 - \varepsilon + \varepsilon/|\mathcal A(s)|`, every other available action
    with :math:`\varepsilon/|\mathcal A(s)|`; first-visit returns are averaged into :math:`Q`.
    It finds the best ε-soft policy, not :math:`\pi_*`. ``.policy`` is the greedy part.
    See ``book/06_monte_carlo.ipynb``.
    """
    n_episodes = check_int(n_episodes, "n_episodes", minimum=1)
    gamma = check_gamma(gamma)
    epsilon = check_probability(epsilon, "epsilon")
    rng = check_rng(seed)
    S, A, available, terminal = _discrete_env(env)
    n_avail = available.sum(axis=1)
    sums = np.zeros((S, A))
    counts = np.zeros((S, A))
    Q = np.zeros((S, A))
    greedy = _greedy(Q, available)
    avail_lists = [np.flatnonzero(row) for row in available]
    obs, _ = env.reset(seed=int(seed))
    episode_returns = np.zeros(n_episodes)
    for i in range(n_episodes):
        states, actions, rewards = [], [], []
        for _ in range(max_steps):
            if rng.random() < epsilon:
                a = int(avail_lists[obs][rng.integers(n_avail[obs])])
            else:
                a = int(greedy[obs])
            nxt, r, terminated, truncated, _ = env.step(a)
            states.append(obs)
            actions.append(a)
            rewards.append(float(r))
            obs = nxt
            if terminated or truncated:
                break
        first = {}
        for t, key in enumerate(zip(states, actions, strict=True)):
            first.setdefault(key, t)
        g = 0.0
        for t in range(len(states) - 1, -1, -1):
            g = rewards[t] + gamma * g
            s, a = states[t], actions[t]
            if first[(s, a)] == t:
                sums[s, a] += g
                counts[s, a] += 1
                Q[s, a] = sums[s, a] / counts[s, a]
                greedy[s] = _greedy(Q[[s]], available[[s]], greedy[[s]])[0]
        episode_returns[i] = g
        obs, _ = env.reset()
    return ControlResult(Q=Q, policy=greedy, counts=counts, returns=episode_returns)


# ============================================================================ off-policy prediction
def off_policy_prediction(
    episodes: Iterable[Episode],
    target: Callable[[Hashable, Hashable], float],
    behaviour: Callable[[Hashable, Hashable], float],
    gamma: float,
    *,
    weighted: bool = True,
    first_visit: bool = False,
) -> StateValues:
    r"""Off-policy MC prediction of :math:`v_\pi` from episodes of a behaviour policy :math:`b`.

    Each visit at time :math:`t` is weighted by the importance-sampling ratio of the rest of its
    episode, :math:`\rho_{t:T-1} = \prod_{k=t}^{T-1} \pi(A_k|S_k)/b(A_k|S_k)` (eq. 5.3), and

    .. math::

        V_{\text{ordinary}}(s) = \frac{\sum_{t \in \mathcal T(s)} \rho_{t:T-1} G_t}{|\mathcal T(s)|},
        \qquad
        V_{\text{weighted}}(s) = \frac{\sum_{t \in \mathcal T(s)} \rho_{t:T-1} G_t}{\sum_{t \in \mathcal T(s)} \rho_{t:T-1}}

    (eqs. 5.5 and 5.6; the weighted estimate is 0 while all its weights are 0). ``target`` and
    ``behaviour`` give the probability of an action in a state, by label; :math:`b` must cover
    :math:`\pi` (``b(s, a) > 0`` wherever ``π(s, a) > 0``). ``.counts`` holds :math:`|\mathcal T(s)|`.
    See ``book/06_monte_carlo.ipynb``.
    """
    gamma = check_gamma(gamma)
    num: dict[Hashable, float] = {}
    den: dict[Hashable, float] = {}
    counts: dict[Hashable, int] = {}
    for k, ts in enumerate(_episodes(episodes), start=1):
        g, w = 0.0, 1.0
        first = {}
        if first_visit:
            for t, tr in enumerate(ts):
                first.setdefault(tr.state, t)
        for t in range(len(ts) - 1, -1, -1):
            tr = ts[t]
            b = float(behaviour(tr.state, tr.action))
            if not b > 0:
                raise ValueError(f"episode {k}: the behaviour policy gives probability {b:g} to action "
                                 f"{tr.action!r} in state {tr.state!r}, which it took")
            g = float(tr.reward) + gamma * g
            w *= float(target(tr.state, tr.action)) / b
            if first_visit and first[tr.state] != t:
                continue
            num[tr.state] = num.get(tr.state, 0.0) + w * g
            den[tr.state] = den.get(tr.state, 0.0) + w
            counts[tr.state] = counts.get(tr.state, 0) + 1
    if weighted:
        values = {s: (num[s] / den[s] if den[s] > 0 else 0.0) for s in num}
    else:
        values = {s: num[s] / counts[s] for s in num}
    return StateValues(values, counts=counts)


def importance_sampling_estimates(rho: Any, G: Any, axis: int = -1) -> tuple[np.ndarray, np.ndarray]:
    r"""Running ordinary and weighted importance-sampling estimates along ``axis``.

    For episodes :math:`i = 1, \dots, n` with ratios :math:`\rho_i` and returns :math:`G_i`:

    .. math::

        V^{\text{ord}}_n = \frac1n\sum_{i\le n}\rho_i G_i, \qquad
        V^{\text{wtd}}_n = \frac{\sum_{i\le n}\rho_i G_i}{\sum_{i\le n}\rho_i}\ \ (0 \text{ while } \textstyle\sum\rho_i = 0).

    ``rho`` and ``G`` broadcast to one shape (e.g. runs × episodes, Sutton & Barto Fig. 5.3).
    See ``book/06_monte_carlo.ipynb``.
    """
    rho = np.asarray(rho, dtype=np.float64)
    G = np.asarray(G, dtype=np.float64)
    try:
        rho, G = np.broadcast_arrays(rho, G)
    except ValueError:
        raise ValueError(f"rho and G must have broadcastable shapes, got {rho.shape} and {G.shape}") from None
    if rho.size == 0:
        raise ValueError("no episodes given")
    if np.any(rho < 0) or not np.all(np.isfinite(rho)) or not np.all(np.isfinite(G)):
        raise ValueError("importance-sampling ratios must be finite and non-negative, returns finite")
    weighted_sum = np.cumsum(rho * G, axis=axis)
    weight = np.cumsum(rho, axis=axis)
    shape = [1] * rho.ndim
    shape[axis] = rho.shape[axis]
    n = np.arange(1, rho.shape[axis] + 1).reshape(shape)
    ordinary = weighted_sum / n
    with np.errstate(invalid="ignore", divide="ignore"):
        weighted = np.where(weight > 0, weighted_sum / np.where(weight > 0, weight, 1.0), 0.0)
    return ordinary, weighted


# ============================================================================ vectorised episodes of a FiniteMDP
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


# ============================================================================ Blackjack (Sutton & Barto Example 5.1)
BLACKJACK_SHAPE = (2, 10, 10)
"""Value arrays of Blackjack have shape ``(usable ace, player sum 12..21, dealer card 1..10)``."""
BLACKJACK_STATES: list[tuple[int, int, int]] = [(p, d, u) for u in (0, 1) for p in range(12, 22) for d in range(1, 11)]
"""The 200 decision states ``(player sum, dealer showing card, usable ace)`` in index order."""
STICK, HIT = 0, 1
_CARD_P = np.array([1, 1, 1, 1, 1, 1, 1, 1, 1, 4]) / 13  # card values 1..10 of an infinite deck


def blackjack_index(player_sum: Any, dealer: Any, usable: Any) -> Any:
    """Index ``usable·100 + (player_sum − 12)·10 + (dealer − 1)`` of a Blackjack state (vectorised)."""
    return np.asarray(usable, dtype=np.int64) * 100 + (np.asarray(player_sum, dtype=np.int64) - 12) * 10 \
        + np.asarray(dealer, dtype=np.int64) - 1


def blackjack_state(index: int) -> tuple[int, int, int]:
    """The ``(player sum, dealer card, usable ace)`` of a state index (the inverse of :func:`blackjack_index`)."""
    return BLACKJACK_STATES[int(index)]


def stick_on(threshold: int = 20) -> np.ndarray:
    """The policy "stick on ``threshold`` or more, otherwise hit" as ``(200,)`` actions (0 stick, 1 hit)."""
    return np.array([STICK if p >= threshold else HIT for p, _, _ in BLACKJACK_STATES], dtype=np.int64)


@dataclass
class BlackjackBatch:
    """Vectorised Blackjack episodes: visits as flat arrays plus one final reward per episode.

    Visit ``k`` is decision ``t[k]`` of episode ``episode[k]`` in state ``state[k]`` (an index of
    :data:`BLACKJACK_STATES`) with ``action[k]`` (0 stick, 1 hit). Every reward before the end is
    0, so with γ = 1 the return of every visit is ``reward[episode[k]]``.
    """

    episode: np.ndarray
    t: np.ndarray
    state: np.ndarray
    action: np.ndarray
    reward: np.ndarray
    length: np.ndarray
    natural: np.ndarray
    """``natural[i]``: episode ``i`` was dealt a natural (ace + ten-card) and stuck with it."""

    @property
    def visit_returns(self) -> np.ndarray:
        """The return (γ = 1) following every visit."""
        return self.reward[self.episode]


def _draw_cards(rng: np.random.Generator, n: int) -> np.ndarray:
    return np.minimum(rng.integers(1, 14, size=n, dtype=np.int64), 10)


def _policy_table(policy: Any) -> np.ndarray:
    p = np.asarray(policy, dtype=np.float64)
    if p.shape != (200,):
        raise ValueError(f"a Blackjack policy needs one entry per state: shape (200,), got {p.shape}")
    if np.any((p < 0) | (p > 1)) or not np.all(np.isfinite(p)):
        raise ValueError("a Blackjack policy holds actions (0 stick, 1 hit) or probabilities of hitting in [0, 1]")
    return p


def blackjack_episodes(
    policy: Any,
    n_episodes: int,
    seed: int | np.random.Generator,
    *,
    start: tuple[int, int, int] | None = None,
    exploring_starts: bool = False,
    cards: np.ndarray | None = None,
    ordered: bool = True,
) -> BlackjackBatch:
    r"""Play ``n_episodes`` hands of Blackjack at once, with the rules of gymnasium's ``Blackjack-v1(sab=True)``.

    Infinite deck (a card is 1–9 with probability 1/13 each, 10 with 4/13); the dealer shows the
    first of two cards and hits below 17 (standing on soft 17); a bust loses (−1); a natural
    (ace + ten-card dealt) wins +1 unless the dealer also has one (Sutton & Barto Example 5.1).
    The player's sums below 12 are always hit and not recorded (the book's convention), so every
    recorded state is one of the 200 of :data:`BLACKJACK_STATES`.

    ``policy`` is ``(200,)``: actions (0 stick, 1 hit) or probabilities of hitting. ``start``
    fixes the first state (e.g. ``(13, 2, 1)`` for Fig. 5.3); ``exploring_starts`` draws the first
    state uniformly from the 200 and the first action uniformly (Fig. 5.2). Such constructed hands
    are never naturals. ``cards`` (``n_episodes × k`` card values) replaces the random deck, in
    gymnasium's order of drawing: dealer, dealer, player, player, the player's hits, the dealer's
    hits — used to test the rules against gymnasium's own env. ``ordered=False`` skips sorting the
    visits by episode and time (averaging returns does not need it; :func:`blackjack_ratios` does).
    See ``book/06_monte_carlo.ipynb``.
    """
    n = check_int(n_episodes, "n_episodes", minimum=1)
    rng = check_rng(seed)
    table = _policy_table(policy)
    stochastic = not np.all((table == 0) | (table == 1))
    hit_table = table.astype(np.int64) if not stochastic else None
    if cards is not None:
        cards = np.asarray(cards, dtype=np.int64)
        if cards.ndim != 2 or cards.shape[0] != n:
            raise ValueError(f"cards must have shape (n_episodes, k) = ({n}, k), got {cards.shape}")
        if np.any((cards < 1) | (cards > 10)):
            raise ValueError("card values must be in 1..10")
    ptr = np.zeros(n, dtype=np.int64)

    def draw(idx: np.ndarray) -> np.ndarray:
        if cards is None:
            return _draw_cards(rng, idx.size)
        if np.any(ptr[idx] >= cards.shape[1]):
            raise ValueError("ran out of cards: give more columns")
        c = cards[idx, ptr[idx]]
        ptr[idx] += 1
        return c

    everyone = np.arange(n)
    d_show = draw(everyone)
    d_hidden = draw(everyone)
    first_action = None
    if start is not None or exploring_starts:
        if start is not None:
            p_sum0, d0, u0 = start
            if not (12 <= p_sum0 <= 21 and 1 <= d0 <= 10 and u0 in (0, 1)):
                raise ValueError(f"start must be (player sum 12..21, dealer card 1..10, usable 0/1), got {start!r}")
            p_sum = np.full(n, p_sum0)
            d_show = np.full(n, d0)
            usable = np.full(n, bool(u0))
        else:
            k = rng.integers(200, size=n)
            p_sum = (k % 100) // 10 + 12
            d_show = k % 10 + 1
            usable = k >= 100
            first_action = rng.integers(2, size=n)
        p_total = p_sum - 10 * usable          # aces counted as 1
        p_ace = usable.copy()
        natural = np.zeros(n, dtype=bool)
    else:
        c1, c2 = draw(everyone), draw(everyone)
        p_total = c1 + c2
        p_ace = (c1 == 1) | (c2 == 1)
        natural = p_ace & (p_total == 11)
        # sums below 12 are always hit (Sutton & Barto's convention; they are not decision states)
        while True:
            low = np.flatnonzero(p_total + 10 * (p_ace & (p_total <= 11)) < 12)
            if low.size == 0:
                break
            c = draw(low)
            p_total[low] += c
            p_ace[low] |= c == 1
    d_natural = ((d_show == 1) & (d_hidden == 10)) | ((d_show == 10) & (d_hidden == 1))
    reward = np.zeros(n)
    stuck = np.zeros(n, dtype=bool)
    live = everyone
    visits: list[tuple[np.ndarray, ...]] = []
    t = 0
    while live.size:
        use = p_ace[live] & (p_total[live] <= 11)
        s_sum = p_total[live] + 10 * use
        state = blackjack_index(s_sum, d_show[live], use)
        if first_action is not None and t == 0:
            a = first_action[live]
        elif stochastic:
            a = (rng.random(live.size) < table[state]).astype(np.int64)
        else:
            a = hit_table[state]
        visits.append((live, np.full(live.size, t), state, a))
        hitters = live[a == HIT]
        stick_now = live[a == STICK]
        stuck[stick_now] = True
        if hitters.size:
            c = draw(hitters)
            p_total[hitters] += c
            p_ace[hitters] |= c == 1
            natural[hitters] = False
            bust = p_total[hitters] > 21
            reward[hitters[bust]] = -1.0
            live = hitters[~bust]
        else:
            live = hitters
        t += 1
    # the dealer plays out the hands of the players who stuck
    who = np.flatnonzero(stuck)
    if who.size:
        d_total = d_show[who] + d_hidden[who]
        d_ace = (d_show[who] == 1) | (d_hidden[who] == 1)
        while True:
            d_sum = d_total + 10 * (d_ace & (d_total <= 11))
            low = np.flatnonzero(d_sum < 17)
            if low.size == 0:
                break
            c = draw(who[low])
            d_total[low] += c
            d_ace[low] |= c == 1
        d_score = np.where(d_sum > 21, 0, d_sum)
        p_score = p_total[who] + 10 * (p_ace[who] & (p_total[who] <= 11))
        r = np.sign(p_score - d_score).astype(np.float64)
        nat = natural[who] & ~d_natural[who]
        r[nat] = 1.0
        reward[who] = r
    cols = [np.concatenate(c) for c in zip(*visits, strict=True)]
    if ordered:
        order = np.lexsort((cols[1], cols[0]))
        cols = [c[order] for c in cols]
    episode, tt, state, action = cols
    return BlackjackBatch(episode=episode, t=tt, state=state, action=action, reward=reward,
                          length=np.bincount(episode, minlength=n), natural=natural & stuck)


def blackjack_prediction(policy: Any, n_episodes: int, seed: int | np.random.Generator, *,
                         chunk: int = 250_000) -> tuple[np.ndarray, np.ndarray]:
    r"""Every-visit (= first-visit: no state repeats in a hand) MC values of a Blackjack policy.

    Plays ``n_episodes`` vectorised hands (in chunks of ``chunk``) and averages the returns per
    state: :math:`V(s) = \sum G / N(s)`. Returns ``(V, N)``, each of shape :data:`BLACKJACK_SHAPE`
    (``[usable, player − 12, dealer − 1]``); unvisited states get ``V = 0``. Sutton & Barto Fig. 5.1.
    """
    n = check_int(n_episodes, "n_episodes", minimum=1)
    chunk = check_int(chunk, "chunk", minimum=1)
    rng = check_rng(seed)
    sums = np.zeros(200)
    counts = np.zeros(200)
    done = 0
    while done < n:
        m = min(chunk, n - done)
        batch = blackjack_episodes(policy, m, rng, ordered=False)
        sums += np.bincount(batch.state, weights=batch.visit_returns, minlength=200)
        counts += np.bincount(batch.state, minlength=200)
        done += m
    V = np.divide(sums, counts, out=np.zeros(200), where=counts > 0)
    return V.reshape(BLACKJACK_SHAPE), counts.reshape(BLACKJACK_SHAPE)


def blackjack_es(
    n_episodes: int,
    seed: int | np.random.Generator,
    *,
    batch: int = 20_000,
    policy0: Any = None,
) -> ControlResult:
    r"""Monte Carlo ES on Blackjack (Sutton & Barto §5.3, Fig. 5.2), vectorised in batches.

    Every episode starts in a uniformly random state with a uniformly random first action, then
    follows the current greedy policy; returns are averaged into :math:`Q(s, a)` over all episodes
    so far, and the policy is made greedy, :math:`\pi(s) = \arg\max_a Q(s, a)` (ties keep the old
    action), after every ``batch`` episodes — the book's algorithm with a coarser clock
    (``batch=1`` is the book's). The initial policy (default: stick on 20 or 21) is the book's.
    Returns a :class:`ControlResult` with ``Q`` and ``counts`` of shape (200, 2) and the greedy
    ``policy`` (200,).
    """
    n = check_int(n_episodes, "n_episodes", minimum=1)
    batch = check_int(batch, "batch", minimum=1)
    rng = check_rng(seed)
    policy = stick_on(20) if policy0 is None else np.asarray(policy0, dtype=np.int64).copy()
    _policy_table(policy)
    sums = np.zeros(400)
    counts = np.zeros(400)
    Q = np.zeros((200, 2))
    available = np.ones((200, 2), dtype=bool)
    done = 0
    while done < n:
        m = min(batch, n - done)
        b = blackjack_episodes(policy, m, rng, exploring_starts=True, ordered=False)
        key = b.state * 2 + b.action
        sums += np.bincount(key, weights=b.visit_returns, minlength=400)
        counts += np.bincount(key, minlength=400)
        Q = np.divide(sums, counts, out=np.zeros(400), where=counts > 0).reshape(200, 2)
        policy = _greedy(Q, available, policy)
        done += m
    return ControlResult(Q=Q, policy=policy, counts=counts.reshape(200, 2))


def blackjack_epsilon_soft(
    n_episodes: int,
    epsilon: float,
    seed: int | np.random.Generator,
    *,
    batch: int = 20_000,
) -> ControlResult:
    r"""On-policy first-visit MC control of an ε-soft policy on Blackjack (Sutton & Barto §5.4), in batches.

    No exploring starts: every hand is dealt normally and played with the ε-greedy policy of the
    current :math:`Q` (the greedy action with probability :math:`1 - \varepsilon/2`, the other with
    :math:`\varepsilon/2`); returns are averaged into :math:`Q` and the greedy part is updated after
    every ``batch`` hands. ``.policy`` is the greedy part; the policy actually played is ε-soft.
    """
    n = check_int(n_episodes, "n_episodes", minimum=1)
    batch = check_int(batch, "batch", minimum=1)
    epsilon = check_probability(epsilon, "epsilon")
    rng = check_rng(seed)
    greedy = stick_on(20)
    sums = np.zeros(400)
    counts = np.zeros(400)
    Q = np.zeros((200, 2))
    available = np.ones((200, 2), dtype=bool)
    done = 0
    while done < n:
        m = min(batch, n - done)
        hit_prob = np.where(greedy == HIT, 1 - epsilon / 2, epsilon / 2)
        b = blackjack_episodes(hit_prob, m, rng, ordered=False)
        key = b.state * 2 + b.action
        sums += np.bincount(key, weights=b.visit_returns, minlength=400)
        counts += np.bincount(key, minlength=400)
        Q = np.divide(sums, counts, out=np.zeros(400), where=counts > 0).reshape(200, 2)
        greedy = _greedy(Q, available, greedy)
        done += m
    return ControlResult(Q=Q, policy=greedy, counts=counts.reshape(200, 2))


def blackjack_ratios(batch: BlackjackBatch, target: Any, behaviour: Any) -> np.ndarray:
    r"""The importance-sampling ratio :math:`\rho_{0:T-1} = \prod_t \pi(A_t|S_t)/b(A_t|S_t)` of every hand (eq. 5.3).

    ``target`` and ``behaviour`` are ``(200,)`` probabilities of hitting (or 0/1 actions); the
    behaviour policy must give every action it took a positive probability.
    """
    pi = _policy_table(target)
    b = _policy_table(behaviour)
    p_pi = np.where(batch.action == HIT, pi[batch.state], 1 - pi[batch.state])
    p_b = np.where(batch.action == HIT, b[batch.state], 1 - b[batch.state])
    if np.any(p_b <= 0):
        raise ValueError("the behaviour policy took an action it gives probability 0 (it must cover its own actions)")
    starts = np.concatenate(([0], np.cumsum(batch.length)[:-1]))  # visits are sorted by episode; none is empty
    return np.multiply.reduceat(p_pi / p_b, starts)


def _dealer_outcomes() -> tuple[np.ndarray, np.ndarray]:
    """For each dealer card 1..10: P(final sum = 17..21, bust) (naturals included as 21) and P(natural)."""
    memo: dict[tuple[int, bool], np.ndarray] = {}

    def play(total: int, ace: bool) -> np.ndarray:  # distribution over [17, 18, 19, 20, 21, bust]
        key = (total, ace)
        if key in memo:
            return memo[key]
        s = total + 10 if ace and total <= 11 else total
        out = np.zeros(6)
        if s > 21:
            out[5] = 1.0
        elif s >= 17:
            out[s - 17] = 1.0
        else:
            for c in range(1, 11):
                out += _CARD_P[c - 1] * play(total + c, ace or c == 1)
        memo[key] = out
        return out

    final = np.zeros((10, 6))
    nat = np.zeros(10)
    for d in range(1, 11):
        for h in range(1, 11):
            final[d - 1] += _CARD_P[h - 1] * play(d + h, d == 1 or h == 1)
            if {d, h} == {1, 10}:
                nat[d - 1] += _CARD_P[h - 1]
    return final, nat


def blackjack_mdp() -> FiniteMDP:
    r"""Blackjack (Sutton & Barto Example 5.1, gymnasium ``sab=True`` rules) as an exact finite MDP.

    States: the 200 decision states :data:`BLACKJACK_STATES` (indices as :func:`blackjack_index`),
    then the 10 states ``(21, d, "natural")`` of a dealt natural (its value differs from that of a
    soft 21 reached by hitting), then the terminal ``"end"``. Actions ``"stick"``, ``"hit"``.
    Sticking moves to ``"end"`` with the expected outcome against the dealer's exact final-sum
    distribution (computed by recursion over the dealer's draws); hitting draws a card from the
    infinite deck. ``initial`` is the distribution of the first decision state after the deal
    (sums below 12 hit automatically). ``dp.evaluate_policy`` on it gives exact :math:`v_\pi`, and
    ``dp.value_iteration`` :math:`v_*` and :math:`\pi_*` (Fig. 5.2). See ``book/06_monte_carlo.ipynb``.
    """
    final, d_nat = _dealer_outcomes()
    S = 211
    END = 210
    P = np.zeros((S, 2, S))
    R = np.zeros((S, 2, S))
    dealer_sums = np.array([17, 18, 19, 20, 21])
    for idx, (p, d, u) in enumerate(BLACKJACK_STATES):
        dist = final[d - 1]
        win = dist[5] + dist[:5][dealer_sums < p].sum()
        lose = dist[:5][dealer_sums > p].sum()
        P[idx, STICK, END] = 1.0
        R[idx, STICK, END] = win - lose
        bust = 0.0
        for c in range(1, 11):
            q = _CARD_P[c - 1]
            if u:
                nxt = (p + c, d, 1) if p + c <= 21 else (p + c - 10, d, 0)
            else:
                nxt = (p + c, d, 0) if p + c <= 21 else None
            if nxt is None:
                bust += q
            else:
                P[idx, HIT, int(blackjack_index(*nxt))] += q
        if bust:
            P[idx, HIT, END] += bust
            R[idx, HIT, END] = -1.0
    for d in range(1, 11):
        nat = 200 + d - 1
        P[nat, STICK, END] = 1.0
        R[nat, STICK, END] = 1.0 - d_nat[d - 1]
        soft21 = int(blackjack_index(21, d, 1))
        P[nat, HIT] = P[soft21, HIT]
        R[nat, HIT] = R[soft21, HIT]
    P[END, :, END] = 1.0
    # the deal: two player cards, sums below 12 hit automatically; the dealer's card is independent
    initial = np.zeros(S)
    player = np.zeros((32, 2))  # (total with aces as 1, has ace) -> probability, before reaching 12
    first = np.zeros((32, 2))
    natural_p = 0.0
    for c1 in range(1, 11):
        for c2 in range(1, 11):
            q = _CARD_P[c1 - 1] * _CARD_P[c2 - 1]
            if {c1, c2} == {1, 10}:
                natural_p += q
            else:
                first[c1 + c2, int(c1 == 1 or c2 == 1)] += q
    frontier = first
    while frontier.sum() > 0:
        nxt = np.zeros_like(frontier)
        for total in range(32):
            for ace in (0, 1):
                q = frontier[total, ace]
                if q == 0:
                    continue
                s = total + 10 if ace and total <= 11 else total
                if s >= 12:
                    player[total, ace] += q
                    continue
                for c in range(1, 11):
                    nxt[total + c, int(ace or c == 1)] += q * _CARD_P[c - 1]
        frontier = nxt
    for total in range(32):
        for ace in (0, 1):
            q = player[total, ace]
            if q == 0:
                continue
            use = int(ace and total <= 11)
            s = total + 10 * use
            for d in range(1, 11):
                initial[int(blackjack_index(s, d, use))] += q * _CARD_P[d - 1]
    for d in range(1, 11):
        initial[200 + d - 1] = natural_p * _CARD_P[d - 1]
    states: list[Hashable] = [*BLACKJACK_STATES, *[(21, d, "natural") for d in range(1, 11)], "end"]
    terminal = np.zeros(S, dtype=bool)
    terminal[END] = True
    return FiniteMDP(P, R, terminal=terminal, states=states, actions=["stick", "hit"], initial=initial / initial.sum(),
                     name="Blackjack (Sutton & Barto rules)")


def blackjack_book_values(mdp: FiniteMDP, V: Any, policy: Any) -> np.ndarray:
    r"""Exact values on the book's 200 states, shape :data:`BLACKJACK_SHAPE`, as Monte Carlo sees them.

    The book (and gymnasium's observation) do not tell a dealt natural from a soft 21 reached by
    hitting, so an MC estimate of ``(21, d, 1)`` averages both. This merges the exact values of
    ``(21, d, 1)`` and ``(21, d, "natural")`` of :func:`blackjack_mdp` weighted by how often the
    policy visits each (expected visits from the initial distribution, :math:`\mu^\top(I-P_\pi)^{-1}`).
    """
    V = np.asarray(V, dtype=np.float64)
    pi = mdp.policy_matrix(policy)
    P_pi = np.einsum("sa,sat->st", pi, mdp.P)
    live = ~mdp.terminal
    visits = np.zeros(mdp.n_states)
    visits[live] = np.linalg.solve((np.eye(live.sum()) - P_pi[np.ix_(live, live)]).T, mdp.initial[live])
    out = V[:200].copy()
    for d in range(1, 11):
        soft, nat = int(blackjack_index(21, d, 1)), 200 + d - 1
        w = visits[soft] + visits[nat]
        if w > 0:
            out[soft] = (visits[soft] * V[soft] + visits[nat] * V[nat]) / w
    return out.reshape(BLACKJACK_SHAPE)


# ============================================================================ infinite variance (Example 5.5)
def infinite_variance_mdp() -> FiniteMDP:
    """The one-state MDP of Sutton & Barto Example 5.5 (Fig. 5.4).

    From ``"s"``, ``"right"`` ends the episode with reward 0; ``"left"`` returns to ``"s"`` with
    probability 0.9 (reward 0) and ends it with probability 0.1 (reward +1). The target policy
    always goes left (:math:`v_\\pi(s) = 1`); the behaviour policy picks each action with 0.5.
    """
    P = np.zeros((2, 2, 2))
    R = np.zeros((2, 2, 2))
    P[0, 0, 0], P[0, 0, 1], R[0, 0, 1] = 0.9, 0.1, 1.0
    P[0, 1, 1] = 1.0
    P[1, :, 1] = 1.0
    return FiniteMDP(P, R, terminal=["end"], states=["s", "end"], actions=["left", "right"], initial="s",
                     name="Example 5.5")


def infinite_variance_estimates(
    runs: int,
    n_episodes: int,
    seed: int | np.random.Generator,
    *,
    points: int = 200,
    max_length: int = 200,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Ordinary and weighted importance-sampling estimates of :math:`v_\pi(s)` in Example 5.5 at log-spaced episode counts.

    Every episode of the behaviour policy is a run of :math:`L \ge 1` steps: each step goes
    right (ends, :math:`G = 0`) with 0.5, left and ends (:math:`G = 1`) with 0.05, left and
    continues with 0.45. The target policy never goes right, so :math:`\rho G = 2^L` if the
    episode ended by going left and 0 otherwise. Episodes are i.i.d., so between two checkpoints
    we draw *how many* episodes of each kind occurred — one multinomial draw over
    (ended left after :math:`L = 1, 2, \dots`, anything else) — which gives exactly the
    distribution of the running sums :math:`\sum \rho G` and :math:`\sum \rho` without simulating
    the episodes one by one; that is what makes the book's :math:`10^8` episodes per run cheap.
    Returns ``(n, ordinary, weighted)`` with ``n`` the checkpoints ``(points,)`` and the
    estimates ``(runs, points)``. See ``book/06_monte_carlo.ipynb`` (Fig. 5.4).
    """
    runs = check_int(runs, "runs", minimum=1)
    n_episodes = check_int(n_episodes, "n_episodes", minimum=1)
    points = check_int(points, "points", minimum=2)
    rng = check_rng(seed)
    L = np.arange(1, max_length + 1)
    p_left_end = 0.45 ** (L - 1) * 0.05
    probs = np.append(p_left_end, 1.0 - p_left_end.sum())
    checkpoints = np.unique(np.geomspace(1, n_episodes, points).astype(np.int64))
    gaps = np.diff(np.concatenate(([0], checkpoints)))
    value = 2.0 ** L
    ordinary = np.zeros((runs, checkpoints.size))
    weighted = np.zeros((runs, checkpoints.size))
    for r in range(runs):
        counts = rng.multinomial(gaps, probs)            # (checkpoints, max_length + 1)
        num = np.cumsum(counts[:, :-1] @ value)          # Σ ρ G up to each checkpoint
        den = num.copy()                                 # here ρ > 0 only when G = 1, so Σ ρ = Σ ρ G
        ordinary[r] = num / checkpoints
        weighted[r] = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
    return checkpoints, ordinary, weighted
