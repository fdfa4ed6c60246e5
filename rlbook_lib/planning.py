r"""Learning and planning: Dyna-Q, Dyna-Q+ and prioritized sweeping (``book/09_nstep_traces_and_planning.ipynb``).

A **model** remembers what the environment did: for a deterministic environment, the reward and
next state of every pair tried, :math:`\text{Model}(s, a) = (r, s')`. **Planning** replays the
model to make extra, *simulated* one-step Q-learning updates,

.. math:: Q(s, a) \leftarrow Q(s, a) + \alpha\bigl[r + \gamma \max_{a'} Q(s', a') - Q(s, a)\bigr],
          \qquad (r, s') = \text{Model}(s, a),

between the real steps (Sutton 1990; Sutton & Barto 2018, §8.2):

* :func:`dyna_q` — after each real step (a direct Q-learning update and a model update), ``n``
  planning updates on pairs drawn at random: a random previously observed state, then a random
  action previously taken in it (the *Tabular Dyna-Q* box).
* Dyna-Q+ (``kappa > 0``, or :func:`dyna_q_plus`) — planning pretends that a pair not tried for
  :math:`\tau` real steps pays :math:`r + \kappa\sqrt{\tau}`, and also plans actions never tried in
  an observed state (modelled as staying put with reward 0): curiosity about the parts of the
  world that may have changed (§8.3).
* :func:`prioritized_sweeping` — planning updates taken from a priority queue ordered by the size
  of the update, working backwards from the states whose value just changed through the model's
  predecessors (Moore & Atkeson 1993; §8.4).

:func:`plan_from_model` is the planning loop alone, on a model kept as a dict (for reading and
for the chapter's exercise). The learners loop in Python on lists of floats and draw their
random numbers in blocks from a seeded ``numpy.random.Generator`` (as :mod:`rlbook_lib.control`
does), about a microsecond per planning update.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._validate import (
    check_gamma,
    check_int,
    check_positive,
    check_probability,
    check_rng,
    check_step_size,
)
from .control import (
    _discrete_sizes,
    _initial_table,
    _uniforms,
    greedy_path,
    q_learning_target,
    td_update,
)
from .mdp import FiniteMDP

__all__ = [
    "PlanningResult",
    "dyna_q",
    "dyna_q_plus",
    "prioritized_sweeping",
    "plan_from_model",
    "updates_until_optimal",
]


@dataclass
class PlanningResult:
    """What a planning agent learned, and how its experience went."""

    Q: np.ndarray
    """``(S, A)`` action values at the end."""
    lengths: np.ndarray
    """``(episodes,)`` real steps of each completed episode."""
    returns: np.ndarray
    """``(episodes,)`` undiscounted sum of rewards of each completed episode."""
    rewards: np.ndarray
    """``(steps,)`` the reward of every real time step (``cumsum`` gives Figs. 8.4–8.5)."""
    updates: np.ndarray
    """``(episodes,)`` the number of Q updates (real and simulated) made by the end of each episode."""
    method: str
    snapshots: dict[int, np.ndarray] = field(default_factory=dict, repr=False)
    """``{t: Q}`` copies of the table after real step ``t`` (for the steps asked for in ``snapshot_steps``)."""
    reached_target: bool | None = None
    """With ``target_length``: whether the greedy path reached the goal within it before the budget ran out."""

    @property
    def steps(self) -> int:
        """Real time steps taken."""
        return int(self.rewards.size)

    @property
    def total_updates(self) -> int:
        """Q updates made in all (the last entry of ``updates``, or 0)."""
        return int(self.updates[-1]) if self.updates.size else 0

    @property
    def policy(self) -> np.ndarray:
        """The greedy policy of ``Q`` as ``(S,)`` action indices (lowest index on ties)."""
        return np.argmax(self.Q, axis=1)

    def __repr__(self) -> str:
        return (f"PlanningResult({self.method}, {len(self.lengths)} episodes, {self.steps} steps, "
                f"{self.total_updates} updates)")


# ---------------------------------------------------------------------------------------------
# Checks shared by the learners
# ---------------------------------------------------------------------------------------------
def _budget(episodes: int | None, steps: int | None) -> tuple[float, float]:
    if episodes is None and steps is None:
        raise ValueError("give episodes= or steps= (or both): the learner needs a budget")
    e = math.inf if episodes is None else check_int(episodes, "episodes", minimum=1)
    s = math.inf if steps is None else check_int(steps, "steps", minimum=1)
    return e, s


def _target(env: Any, target_length: int | None) -> FiniteMDP | None:
    if target_length is None:
        return None
    check_int(target_length, "target_length", minimum=1)
    mdp = getattr(getattr(env, "unwrapped", env), "mdp", None)
    if not isinstance(mdp, FiniteMDP):
        raise ValueError("target_length needs an env built on a FiniteMDP (env.unwrapped.mdp): "
                         "the greedy path is followed in it")
    return mdp


def _reaches(mdp: FiniteMDP, Q: list[list[float]], target_length: int) -> bool:
    path = greedy_path(mdp, np.array(Q), max_steps=target_length)
    return bool(mdp.terminal[path[-1]])


def _snapshots(snapshot_steps: Sequence[int]) -> set[int]:
    return {check_int(t, "snapshot_steps", minimum=1) for t in snapshot_steps}


def _result(Q: list[list[float]], lengths: list[int], returns: list[float], rewards: list[float], updates: list[int],
            method: str, snaps: dict[int, np.ndarray], reached: bool | None) -> PlanningResult:
    return PlanningResult(Q=np.array(Q, dtype=np.float64), lengths=np.array(lengths, dtype=np.int64),
                          returns=np.array(returns, dtype=np.float64), rewards=np.array(rewards, dtype=np.float64),
                          updates=np.array(updates, dtype=np.int64), method=method, snapshots=snaps,
                          reached_target=reached)


# ---------------------------------------------------------------------------------------------
# Dyna-Q and Dyna-Q+
# ---------------------------------------------------------------------------------------------
def _epsilon_greedy(Q: list[list[float]], A: int, epsilon: float, rand: Callable[[], float]) -> Callable[[int], int]:
    """ε-greedy on the rows of ``Q`` (Python lists), ties broken at random, drawing from ``rand``."""

    def choose(s: int) -> int:
        if epsilon and rand() < epsilon:
            return int(rand() * A)
        row = Q[s]
        best = max(row)
        if row.count(best) == 1:
            return row.index(best)
        ties = [a for a in range(A) if row[a] == best]
        return ties[int(rand() * len(ties))]

    return choose


def dyna_q(
    env: Any,
    *,
    planning_steps: int,
    alpha: float,
    gamma: float,
    epsilon: float,
    episodes: int | None = None,
    steps: int | None = None,
    kappa: float = 0.0,
    seed: int | np.random.Generator = 0,
    q0: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    target_length: int | None = None,
    snapshot_steps: Sequence[int] = (),
) -> PlanningResult:
    r"""Tabular Dyna-Q (Sutton & Barto 2018, §8.2) — and Dyna-Q+ (§8.3) when ``kappa > 0``.

    Every real step: (a) choose :math:`A` ε-greedily in :math:`S` (ties at random); (b) act,
    observe :math:`R, S'`; (c) the direct RL update — one Q-learning update,
    :math:`Q(S,A) \leftarrow Q(S,A) + \alpha[R + \gamma\max_a Q(S',a) - Q(S,A)]`; (d) the model
    update :math:`\text{Model}(S,A) \leftarrow R, S'`; (e) ``planning_steps`` times: a random
    previously observed state, a random action previously taken in it, and the same update on
    the modelled :math:`(R, S')`. The model is deterministic (the last outcome of each pair), as in
    the book. ``planning_steps = 0`` is plain one-step Q-learning.

    With ``kappa`` :math:`= \kappa > 0` (Dyna-Q+) a planning update uses the reward
    :math:`r + \kappa\sqrt{\tau}`, :math:`\tau` the number of real steps since the pair was last
    tried (since the start for a pair never tried), and the planned action is drawn from *all*
    actions of the observed state; an untried action is modelled as leaving the state unchanged
    with reward 0 (the book's footnote to Example 8.2).

    Budget: stop after ``episodes`` completed episodes or ``steps`` real steps, whichever comes
    first (the changing mazes count steps). ``max_steps`` truncates an episode (it then
    bootstraps); ``target_length`` stops at the end of the first episode after which the greedy
    path from the start reaches a terminal state within that many steps (Example 8.4);
    ``snapshot_steps`` keeps copies of ``Q`` after the listed real steps (Fig. 8.3).

    Acting and planning draw their random numbers from two separate streams of ``seed``, so two
    agents that differ only in ``planning_steps`` act identically for as long as their values
    agree — e.g. through the whole first episode of the Dyna maze, where every value is 0 until
    the goal is reached (common random numbers make their comparison less noisy).

    Returns a :class:`PlanningResult`. See ``book/09_nstep_traces_and_planning.ipynb``.
    """
    S, A = _discrete_sizes(env)
    n = check_int(planning_steps, "planning_steps", minimum=0)
    alpha = check_step_size(alpha)
    gamma = check_gamma(gamma)
    epsilon = check_probability(epsilon, "epsilon")
    kappa = check_positive(kappa, "kappa", allow_zero=True)
    max_episodes, max_total = _budget(episodes, steps)
    if max_steps is not None:
        max_steps = check_int(max_steps, "max_steps", minimum=1)
    goal_mdp = _target(env, target_length)
    snap_at = _snapshots(snapshot_steps)
    rng = check_rng(seed)
    reset_seed = int(rng.integers(2**31))
    act_rng, plan_rng = rng.spawn(2)  # separate streams: the planning draws do not shift the agent's actions
    rand, prand = _uniforms(act_rng), _uniforms(plan_rng)
    plus = kappa > 0

    Q = _initial_table(q0, S, A).tolist()
    nxt = [[-1] * A for _ in range(S)]     # model: next state (-1: never tried)
    rew = [[0.0] * A for _ in range(S)]    # model: reward
    end = [[False] * A for _ in range(S)]  # model: did the episode end
    last = [[0] * A for _ in range(S)]     # real step at which each pair was last tried (Dyna-Q+)
    tried: list[list[int]] = [[] for _ in range(S)]
    observed: list[int] = []               # states in which some action was taken, in order of first visit

    choose = _epsilon_greedy(Q, A, epsilon, rand)

    lengths: list[int] = []
    returns: list[float] = []
    rewards: list[float] = []
    updates_at: list[int] = []
    snaps: dict[int, np.ndarray] = {}
    updates = 0
    t = 0
    reached: bool | None = None if goal_mdp is None else False
    obs, _ = env.reset(seed=reset_seed)
    s = int(obs)
    ep_len, ep_ret = 0, 0.0
    while len(lengths) < max_episodes and t < max_total:
        a = choose(s)
        obs, r, terminated, truncated, _ = env.step(a)
        s2, r = int(obs), float(r)
        t += 1
        ep_len += 1
        ep_ret += r
        rewards.append(r)
        # direct RL: one Q-learning update
        q = Q[s]
        q[a] += alpha * ((r if terminated else r + gamma * max(Q[s2])) - q[a])
        updates += 1
        # model learning
        if nxt[s][a] < 0:
            if not tried[s]:
                observed.append(s)
            tried[s].append(a)
        nxt[s][a], rew[s][a], end[s][a] = s2, r, bool(terminated)
        last[s][a] = t
        # planning
        n_obs = len(observed)
        for _ in range(n):
            ps = observed[int(prand() * n_obs)]
            if plus:
                pa = int(prand() * A)
                ns = nxt[ps][pa]
                if ns < 0:  # never tried: stays put, reward 0
                    ns, pr, done = ps, 0.0, False
                else:
                    pr, done = rew[ps][pa], end[ps][pa]
                pr += kappa * math.sqrt(t - last[ps][pa])
            else:
                acts = tried[ps]
                pa = acts[int(prand() * len(acts))]
                ns, pr, done = nxt[ps][pa], rew[ps][pa], end[ps][pa]
            q = Q[ps]
            q[pa] += alpha * ((pr if done else pr + gamma * max(Q[ns])) - q[pa])
        updates += n
        if t in snap_at:
            snaps[t] = np.array(Q)
        s = s2
        if terminated or truncated or (max_steps is not None and ep_len >= max_steps):
            lengths.append(ep_len)
            returns.append(ep_ret)
            updates_at.append(updates)
            ep_len, ep_ret = 0, 0.0
            if goal_mdp is not None and _reaches(goal_mdp, Q, target_length):
                reached = True
                break
            obs, _ = env.reset()
            s = int(obs)
    method = "dyna_q_plus" if plus else "dyna_q"
    return _result(Q, lengths, returns, rewards, updates_at, method, snaps, reached)


def dyna_q_plus(env: Any, *, kappa: float, **options: Any) -> PlanningResult:
    r"""Dyna-Q+ (Sutton & Barto 2018, §8.3): Dyna-Q whose planning adds the bonus :math:`\kappa\sqrt{\tau}`.

    ``kappa`` must be > 0; ``options`` as for :func:`dyna_q`. See ``book/09_nstep_traces_and_planning.ipynb``.
    """
    return dyna_q(env, kappa=check_positive(kappa, "kappa"), **options)


# ---------------------------------------------------------------------------------------------
# Prioritized sweeping
# ---------------------------------------------------------------------------------------------
def prioritized_sweeping(
    env: Any,
    *,
    planning_steps: int,
    alpha: float,
    gamma: float,
    epsilon: float,
    theta: float = 1e-4,
    episodes: int | None = None,
    steps: int | None = None,
    seed: int | np.random.Generator = 0,
    q0: float | np.ndarray = 0.0,
    max_steps: int | None = None,
    target_length: int | None = None,
) -> PlanningResult:
    r"""Prioritized sweeping for a deterministic environment (Sutton & Barto 2018, §8.4; Moore & Atkeson 1993).

    Every real step: act ε-greedily, record :math:`\text{Model}(S,A) = (R, S')` and the
    predecessor :math:`(S, A)` of :math:`S'`; compute the priority
    :math:`P = |R + \gamma\max_a Q(S',a) - Q(S,A)|` and queue :math:`(S,A)` if :math:`P > \theta`.
    Then, up to ``planning_steps`` times while the queue is not empty: pop the pair with the
    largest priority, update it from the model, and queue every predecessor
    :math:`(\bar S, \bar A)` of its state whose own update would now exceed :math:`\theta`. A pair
    already queued keeps the larger of its two priorities. The real step itself changes ``Q`` only
    through the queue, as in the book's box. ``updates`` counts the Q updates made.

    Budget, ``max_steps`` and ``target_length`` as for :func:`dyna_q`. Returns a
    :class:`PlanningResult`. See ``book/09_nstep_traces_and_planning.ipynb``.
    """
    S, A = _discrete_sizes(env)
    n = check_int(planning_steps, "planning_steps", minimum=0)
    alpha = check_step_size(alpha)
    gamma = check_gamma(gamma)
    epsilon = check_probability(epsilon, "epsilon")
    theta = check_positive(theta, "theta", allow_zero=True)
    max_episodes, max_total = _budget(episodes, steps)
    if max_steps is not None:
        max_steps = check_int(max_steps, "max_steps", minimum=1)
    goal_mdp = _target(env, target_length)
    rng = check_rng(seed)
    rand = _uniforms(rng)

    Q = _initial_table(q0, S, A).tolist()
    nxt = [[-1] * A for _ in range(S)]
    rew = [[0.0] * A for _ in range(S)]
    end = [[False] * A for _ in range(S)]
    preds: list[list[tuple[int, int]]] = [[] for _ in range(S)]
    queue: list[tuple[float, int, int, int]] = []  # (-priority, insertion number, s, a)
    queued: dict[int, float] = {}                  # s·A + a -> the priority it is queued with
    counter = 0

    def push(s: int, a: int, p: float) -> None:
        nonlocal counter
        key = s * A + a
        if queued.get(key, -1.0) >= p:
            return
        queued[key] = p
        counter += 1
        heapq.heappush(queue, (-p, counter, s, a))

    def pop() -> tuple[int, int] | None:
        while queue:
            neg, _, s, a = heapq.heappop(queue)
            key = s * A + a
            if queued.get(key) == -neg:
                del queued[key]
                return s, a
        return None

    choose = _epsilon_greedy(Q, A, epsilon, rand)

    lengths: list[int] = []
    returns: list[float] = []
    rewards: list[float] = []
    updates_at: list[int] = []
    updates = 0
    t = 0
    reached: bool | None = None if goal_mdp is None else False
    obs, _ = env.reset(seed=int(rng.integers(2**31)))
    s = int(obs)
    ep_len, ep_ret = 0, 0.0
    while len(lengths) < max_episodes and t < max_total:
        a = choose(s)
        obs, r, terminated, truncated, _ = env.step(a)
        s2, r = int(obs), float(r)
        t += 1
        ep_len += 1
        ep_ret += r
        rewards.append(r)
        if nxt[s][a] != s2:
            if nxt[s][a] >= 0:
                preds[nxt[s][a]].remove((s, a))
            preds[s2].append((s, a))
        nxt[s][a], rew[s][a], end[s][a] = s2, r, bool(terminated)
        p = abs((r if terminated else r + gamma * max(Q[s2])) - Q[s][a])
        if p > theta:
            push(s, a, p)
        for _ in range(n):
            pair = pop()
            if pair is None:
                break
            ps, pa = pair
            ns, pr, done = nxt[ps][pa], rew[ps][pa], end[ps][pa]
            q = Q[ps]
            q[pa] += alpha * ((pr if done else pr + gamma * max(Q[ns])) - q[pa])
            updates += 1
            v = max(q)
            for bs, ba in preds[ps]:
                p = abs(rew[bs][ba] + gamma * v - Q[bs][ba])
                if p > theta:
                    push(bs, ba, p)
        s = s2
        if terminated or truncated or (max_steps is not None and ep_len >= max_steps):
            lengths.append(ep_len)
            returns.append(ep_ret)
            updates_at.append(updates)
            ep_len, ep_ret = 0, 0.0
            if goal_mdp is not None and _reaches(goal_mdp, Q, target_length):
                reached = True
                break
            obs, _ = env.reset()
            s = int(obs)
    return _result(Q, lengths, returns, rewards, updates_at, "prioritized_sweeping", {}, reached)


def updates_until_optimal(env: Any, method: str = "dyna_q", *, target_length: int, max_episodes: int = 10_000,
                          **options: Any) -> int:
    """Q updates a planning agent needs until its greedy path from the start is at most ``target_length`` steps.

    ``method`` is ``"dyna_q"`` or ``"prioritized_sweeping"``; ``options`` go to the learner
    (``planning_steps``, ``alpha``, ``gamma``, ``epsilon``, ``seed``, …). Raises ``ValueError`` if the
    target is not reached within ``max_episodes``. Example 8.4 of Sutton & Barto (2018); see
    ``book/09_nstep_traces_and_planning.ipynb``.
    """
    learners = {"dyna_q": dyna_q, "prioritized_sweeping": prioritized_sweeping}
    if method not in learners:
        raise ValueError(f"unknown method {method!r}; choose one of {', '.join(learners)}")
    result = learners[method](env, episodes=max_episodes, target_length=target_length, **options)
    if not result.reached_target:
        raise ValueError(f"{method} did not reach a greedy path of {target_length} steps in {max_episodes} episodes")
    return result.total_updates


# ---------------------------------------------------------------------------------------------
# The planning loop alone, on a dict model
# ---------------------------------------------------------------------------------------------
def plan_from_model(
    Q: np.ndarray,
    model: Mapping[Hashable, Mapping[Hashable, tuple[float, int, bool]]],
    n: int,
    alpha: float,
    gamma: float,
    rng: int | np.random.Generator,
) -> np.ndarray:
    r"""``n`` Dyna planning updates of ``Q`` from a model kept as a dict; returns a new table.

    ``model[s][a] = (r, s_next, terminal)`` for every pair tried so far (states and actions are
    indices into ``Q``, shape ``(S, A)``). Each update draws a state uniformly from
    ``list(model)`` (``rng.integers``), then an action uniformly from ``list(model[s])``, and applies
    :math:`Q(s,a) \leftarrow Q(s,a) + \alpha[r + \gamma\max_{a'} Q(s',a') - Q(s,a)]` (just :math:`r`
    when ``terminal``), with :func:`rlbook_lib.control.q_learning_target` and
    :func:`rlbook_lib.control.td_update`. The input ``Q`` is not changed. Step (e) of the Tabular
    Dyna-Q box of Sutton & Barto (2018), §8.2; see ``book/09_nstep_traces_and_planning.ipynb``.
    """
    Q = np.array(Q, dtype=np.float64, copy=True)
    if Q.ndim != 2:
        raise ValueError(f"Q must be an (S, A) table, got shape {Q.shape}")
    n = check_int(n, "n", minimum=0)
    alpha = check_step_size(alpha)
    gamma = check_gamma(gamma)
    rng = check_rng(rng)
    if n and not model:
        raise ValueError("the model is empty: planning needs at least one observed pair")
    states = list(model)
    for s in states:
        if not model[s]:
            raise ValueError(f"model[{s!r}] has no action; list only states with tried actions")
    for _ in range(n):
        s = states[int(rng.integers(len(states)))]
        actions = list(model[s])
        a = actions[int(rng.integers(len(actions)))]
        r, s2, terminal = model[s][a]
        target = q_learning_target(Q[s2], r, gamma, terminated=bool(terminal))
        Q[s, a] = td_update(Q[s, a], target, alpha)
    return Q
