r"""A small neural-network Q function in NumPy: one hidden layer, manual backprop, Adam, replay, target network.

See ``book/10_function_approximation.ipynb``. The network maps a state to one value per action,

.. math:: \hat q(s, \cdot\,; \boldsymbol\theta) = W_2^\top\,\mathrm{relu}(W_1^\top \mathbf x + \mathbf b_1) + \mathbf b_2 ,

and :func:`dqn` trains it the way Mnih et al. (2015) trained their deep Q-network, scaled down:
transitions go into a replay memory (Lin 1992), every step a random minibatch is drawn and the
Huber loss of the TD error

.. math:: \delta_i = r_i + \gamma (1 - \text{terminal}_i) \max_{a'} \hat q(s'_i, a'; \boldsymbol\theta^-) - \hat q(s_i, a_i; \boldsymbol\theta)

is minimised by Adam (Kingma & Ba 2015), where :math:`\boldsymbol\theta^-` is a *target network*,
a copy of :math:`\boldsymbol\theta` refreshed every ``target_update`` steps. No deep-learning
framework: the gradients are written out by hand (and checked against finite differences in
``tests/test_approx.py``).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validate import check_gamma, check_int, check_positive, check_probability, check_rng

__all__ = ["MLP", "Adam", "ReplayBuffer", "DQNResult", "dqn", "huber"]


class MLP:
    """A one-hidden-layer ReLU network ``n_in → n_hidden → n_out`` with parameters ``W1, b1, W2, b2``."""

    def __init__(self, n_in: int, n_hidden: int, n_out: int, *, seed: int | np.random.Generator = 0) -> None:
        n_in = check_int(n_in, "n_in", minimum=1)
        n_hidden = check_int(n_hidden, "n_hidden", minimum=1)
        n_out = check_int(n_out, "n_out", minimum=1)
        rng = check_rng(seed)
        # He initialisation for the ReLU layer, small output weights
        self.params = {
            "W1": rng.normal(0.0, np.sqrt(2.0 / n_in), (n_in, n_hidden)),
            "b1": np.zeros(n_hidden),
            "W2": rng.normal(0.0, np.sqrt(1.0 / n_hidden), (n_hidden, n_out)),
            "b2": np.zeros(n_out),
        }
        self.n_in, self.n_hidden, self.n_out = n_in, n_hidden, n_out

    def forward(self, X: np.ndarray, *, cache: bool = False) -> Any:
        """``Q = relu(X W1 + b1) W2 + b2`` for a batch ``X`` ``(N, n_in)``; with ``cache=True`` also what backward needs."""
        p = self.params
        pre = X @ p["W1"] + p["b1"]
        h = np.maximum(pre, 0.0)
        Q = h @ p["W2"] + p["b2"]
        return (Q, (X, pre, h)) if cache else Q

    __call__ = forward

    def backward(self, cached: tuple[np.ndarray, np.ndarray, np.ndarray], dQ: np.ndarray) -> dict[str, np.ndarray]:
        r"""Gradients of a loss with :math:`\partial L/\partial Q` = ``dQ`` with respect to every parameter (backprop)."""
        X, pre, h = cached
        W2 = self.params["W2"]
        dh = dQ @ W2.T
        dpre = dh * (pre > 0)
        return {"W1": X.T @ dpre, "b1": dpre.sum(axis=0), "W2": h.T @ dQ, "b2": dQ.sum(axis=0)}

    def copy(self) -> MLP:
        other = MLP.__new__(MLP)
        other.params = {k: v.copy() for k, v in self.params.items()}
        other.n_in, other.n_hidden, other.n_out = self.n_in, self.n_hidden, self.n_out
        return other

    def load(self, other: MLP) -> None:
        for k, v in other.params.items():
            self.params[k][...] = v

    @property
    def n_parameters(self) -> int:
        return int(sum(v.size for v in self.params.values()))

    def __repr__(self) -> str:
        return f"MLP({self.n_in} → {self.n_hidden} ReLU → {self.n_out}, {self.n_parameters} parameters)"


class Adam:
    r"""Adam (Kingma & Ba 2015): :math:`\theta \leftarrow \theta - \eta\,\hat m/(\sqrt{\hat v}+\epsilon)` with bias-corrected moment estimates."""

    def __init__(self, params: dict[str, np.ndarray], lr: float = 1e-3, beta1: float = 0.9, beta2: float = 0.999,
                 eps: float = 1e-8) -> None:
        self.params = params
        self.lr = check_positive(lr, "lr")
        self.beta1, self.beta2, self.eps = beta1, beta2, eps
        self.m = {k: np.zeros_like(v) for k, v in params.items()}
        self.v = {k: np.zeros_like(v) for k, v in params.items()}
        self.t = 0

    def step(self, grads: dict[str, np.ndarray]) -> None:
        self.t += 1
        b1, b2 = self.beta1, self.beta2
        c1, c2 = 1 - b1**self.t, 1 - b2**self.t
        for k, g in grads.items():
            m, v = self.m[k], self.v[k]
            m *= b1
            m += (1 - b1) * g
            v *= b2
            v += (1 - b2) * g * g
            self.params[k] -= self.lr * (m / c1) / (np.sqrt(v / c2) + self.eps)


class ReplayBuffer:
    """A ring buffer of the last ``capacity`` transitions, sampled uniformly (experience replay, Lin 1992)."""

    def __init__(self, capacity: int, obs_dim: int) -> None:
        self.capacity = check_int(capacity, "capacity", minimum=1)
        self.states = np.zeros((self.capacity, obs_dim))
        self.actions = np.zeros(self.capacity, dtype=np.int64)
        self.rewards = np.zeros(self.capacity)
        self.next_states = np.zeros((self.capacity, obs_dim))
        self.terminated = np.zeros(self.capacity)
        self.size, self._next = 0, 0

    def add(self, s: np.ndarray, a: int, r: float, s2: np.ndarray, terminated: bool) -> None:
        i = self._next
        self.states[i], self.actions[i], self.rewards[i] = s, a, r
        self.next_states[i], self.terminated[i] = s2, float(terminated)
        self._next = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, n: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
        idx = rng.integers(self.size, size=n)
        return self.states[idx], self.actions[idx], self.rewards[idx], self.next_states[idx], self.terminated[idx]

    def __len__(self) -> int:
        return self.size


def huber(x: np.ndarray, delta: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The Huber loss of ``x`` and its derivative: quadratic within ±``delta``, linear beyond."""
    a = np.abs(x)
    loss = np.where(a <= delta, 0.5 * x * x, delta * (a - 0.5 * delta))
    return loss, np.clip(x, -delta, delta)


@dataclass
class DQNResult:
    """What :func:`dqn` learned: the network, and per episode its return, length and the step it ended at."""

    net: MLP
    returns: np.ndarray
    lengths: np.ndarray
    end_steps: np.ndarray
    losses: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    input_scale: np.ndarray | None = field(repr=False, default=None)

    def q(self, states: Any) -> np.ndarray:
        X = np.atleast_2d(np.asarray(states, dtype=np.float64))
        return self.net(X / self.input_scale if self.input_scale is not None else X)

    def __repr__(self) -> str:
        return f"DQNResult({len(self.returns)} episodes, last return {self.returns[-1]:g}, {self.net})"


def dqn(env: Any, steps: int, *, hidden: int = 64, lr: float = 1e-3, gamma: float = 0.99, batch_size: int = 64,
        buffer_size: int = 10_000, learning_starts: int = 500, train_every: int = 1, target_update: int = 500,
        epsilon: tuple[float, float, int] = (1.0, 0.05, 5_000), huber_delta: float = 1.0,
        input_scale: Any = None, seed: int | np.random.Generator = 0, progress: bool = False) -> DQNResult:
    r"""A deep Q-network in miniature (Mnih et al. 2015): Q-learning with a one-hidden-layer network.

    For ``steps`` environment steps: act ε-greedily in :math:`\hat q(s,\cdot;\boldsymbol\theta)`
    (ε decays linearly from ``epsilon[0]`` to ``epsilon[1]`` over ``epsilon[2]`` steps), store
    the transition, and — once ``learning_starts`` transitions are stored, every ``train_every``
    steps — take one Adam step on the mean Huber loss of the TD errors of a random minibatch,
    with targets from the target network :math:`\boldsymbol\theta^-`, copied from
    :math:`\boldsymbol\theta` every ``target_update`` steps (``target_update=1``: no separate
    target network). Truncation (a time limit) is not termination: the target still bootstraps.
    Observations are divided by ``input_scale`` (default 1) before they enter the network.
    """
    steps = check_int(steps, "steps", minimum=1)
    gamma = check_gamma(gamma)
    batch_size = check_int(batch_size, "batch_size", minimum=1)
    learning_starts = check_int(learning_starts, "learning_starts", minimum=1)
    train_every = check_int(train_every, "train_every", minimum=1)
    target_update = check_int(target_update, "target_update", minimum=1)
    eps_start, eps_end, eps_steps = epsilon
    check_probability(eps_start, "epsilon start")
    check_probability(eps_end, "epsilon end")
    eps_steps = check_int(eps_steps, "epsilon decay steps", minimum=1)
    huber_delta = check_positive(huber_delta, "huber_delta")
    n_actions = getattr(env.action_space, "n", None)
    shape = env.observation_space.shape
    if n_actions is None or shape is None or len(shape) != 1:
        raise ValueError("dqn needs a Box observation space of shape (d,) and a Discrete action space")
    d = shape[0]
    scale = np.ones(d) if input_scale is None else np.asarray(input_scale, dtype=np.float64)
    if scale.shape != (d,) or np.any(scale <= 0):
        raise ValueError(f"input_scale must be {d} positive numbers (feature dimension mismatch otherwise), got {input_scale!r}")
    rng = check_rng(seed)
    net = MLP(d, hidden, int(n_actions), seed=rng)
    target = net.copy()
    opt = Adam(net.params, lr=lr)
    memory = ReplayBuffer(buffer_size, d)
    returns, lengths, end_steps, losses = [], [], [], []
    obs, _ = env.reset(seed=int(rng.integers(2**31)))
    x = np.asarray(obs, dtype=np.float64) / scale
    total, n = 0.0, 0
    rows = np.arange(batch_size)
    explore_u = rng.random(steps)
    explore_a = rng.integers(int(n_actions), size=steps)
    it: Iterable[int] = range(steps)
    if progress:
        from tqdm.auto import tqdm
        it = tqdm(it, desc="DQN", leave=False)
    for t in it:
        eps = eps_end + (eps_start - eps_end) * max(0.0, 1.0 - t / eps_steps)
        if explore_u[t] < eps:
            a = int(explore_a[t])
        else:
            a = int(np.argmax(net(x[None, :])[0]))
        obs2, r, terminated, truncated, _ = env.step(a)
        x2 = np.asarray(obs2, dtype=np.float64) / scale
        memory.add(x, a, r, x2, terminated)
        total += r
        n += 1
        if terminated or truncated:
            returns.append(total)
            lengths.append(n)
            end_steps.append(t + 1)
            obs, _ = env.reset()
            x = np.asarray(obs, dtype=np.float64) / scale
            total, n = 0.0, 0
        else:
            x = x2
        if len(memory) >= learning_starts and t % train_every == 0:
            S, A_, R, S2, D = memory.sample(batch_size, rng)
            y = R + gamma * (1.0 - D) * target(S2).max(axis=1)
            Q, cached = net.forward(S, cache=True)
            err = Q[rows, A_] - y
            loss, dloss = huber(err, huber_delta)
            dQ = np.zeros_like(Q)
            dQ[rows, A_] = dloss / batch_size
            opt.step(net.backward(cached, dQ))
            losses.append(float(loss.mean()))
        if (t + 1) % target_update == 0:
            target.load(net)
    return DQNResult(net=net, returns=np.array(returns), lengths=np.array(lengths, dtype=np.int64),
                     end_steps=np.array(end_steps, dtype=np.int64), losses=np.array(losses), input_scale=scale)
