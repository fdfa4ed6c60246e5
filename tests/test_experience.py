"""Returns, rollouts and the episode notation of the lecture notes."""

import pytest

from rlbook_lib import envs
from rlbook_lib.envs import TabularEnv
from rlbook_lib.experience import discounted_return, parse_episodes, returns, rollout


def test_discounted_return_of_pole_balancing_failure():
    # W02: reward -1 on failure after k = 10 steps, gamma = 0.9 gives -gamma^k = -0.3487
    rewards = [0.0] * 10 + [-1.0]
    assert discounted_return(rewards, 0.9) == pytest.approx(-(0.9**10))
    assert round(discounted_return(rewards, 0.9), 4) == -0.3487


def test_returns_recursion():
    rs = [1.0, 2.0, 3.0]
    assert returns(rs, 0.5) == [1 + 0.5 * 2 + 0.25 * 3, 2 + 0.5 * 3, 3.0]


def test_parse_the_four_episodes_of_the_notes():
    text = """
    Episode 1: B,east,C,-1   C,east,D,-1   D,exit,x,+10
    Episode 2: B,east,C,-1   C,east,D,-1   D,exit,x,+10
    Episode 3: E,north,C,-1  C,east,D,-1   D,exit,x,+10
    Episode 4: E,north,C,-1  C,east,A,-1   A,exit,x,-10
    """
    eps = parse_episodes(text)
    assert len(eps) == 4
    assert eps[3].states == ["E", "C", "A"] and eps[3].rewards == [-1.0, -1.0, -10.0]
    assert eps[0].returns(1.0) == [8.0, 9.0, 10.0]
    assert eps[0][-1].terminated


def test_parse_grid_trials():
    text = "Trial 2: (1,1) (1,2) (1,3) (2,3) (3,3) (3,2) (3,3) (4,3)  ends +1"
    (trial,) = parse_episodes(text, step_reward=-0.04)
    assert trial.states[0] == (1, 1) and trial.states[-1] == (4, 3)
    g = trial.returns(1.0)
    assert round(g[trial.states.index((3, 2))], 2) == 0.92  # W36


def test_rollout_records_a_reproducible_episode():
    env = TabularEnv(envs.corridor_abcde())
    mdp = env.mdp
    pi = mdp.policy_matrix({"B": "east", "C": "east", "E": "north", "D": "exit", "A": "exit"})
    a = rollout(env, pi, seed=5, labels=True)
    b = rollout(env, pi, seed=5, labels=True)
    assert a.transitions == b.transitions
    assert a[-1].next_state == "x" and a[-1].terminated
    assert all(t.action in ("east", "north", "exit") for t in a)
