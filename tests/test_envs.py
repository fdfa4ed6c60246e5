"""Environments: gymnasium's checker, sampling frequencies, registration, rendering."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from rlbook_lib import envs
from rlbook_lib.envs import TabularEnv


@pytest.mark.parametrize("env_id", envs.ENV_IDS)
def test_registered_env_passes_gymnasiums_checker(env_id):
    env = gym.make(env_id, render_mode="ansi")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    if not env.unwrapped.mdp.available.all():
        assert info["action_mask"].shape == (env.action_space.n,)


def test_tabular_env_samples_the_transition_probabilities():
    mdp = envs.russell_norvig_4x3()
    env = TabularEnv(mdp)
    env.reset(seed=0)
    s, a = mdp.state_index((1, 1)), mdp.action_index("north")
    counts = np.zeros(mdp.n_states)
    n = 20_000
    for _ in range(n):
        env.reset(options={"state": s})
        s2, *_ = env.step(a)
        counts[s2] += 1
    p = mdp.P[s, a]
    se = np.sqrt(p * (1 - p) / n) + 1e-12
    assert np.all(np.abs(counts / n - p) < 5 * se + 1e-9)


def test_tabular_env_is_reproducible_and_ends_in_terminals():
    env = TabularEnv(envs.sutton_4x4())
    def run(seed):
        obs, _ = env.reset(seed=seed)
        path = [obs]
        rng = np.random.default_rng(seed)
        while True:
            obs, r, term, trunc, _ = env.step(int(rng.integers(4)))
            path.append(obs)
            assert r == -1.0
            if term:
                return path
    assert run(3) == run(3)
    assert env.mdp.terminal[run(4)[-1]]


def test_ansi_render_shows_the_agent():
    env = gym.make("rlbook/RussellNorvig4x3-v0", render_mode="ansi")
    env.reset(seed=0)
    text = env.render()
    assert text.splitlines() == ["...+", ".#.-", "@..."]


def test_corridor_exit_action():
    mdp = envs.corridor_abcde()
    env = TabularEnv(mdp)
    env.reset(seed=0, options={"state": "D"})
    obs, reward, terminated, _, info = env.step(mdp.action_index("exit"))
    assert (mdp.states[obs], reward, terminated) == ("x", 10.0, True)
    env.reset(options={"state": "A"})
    _, _, _, _, info = env.step(0)
    assert info["action_mask"].tolist() == [0, 0, 0, 0, 1]
