"""The vectorised k-armed testbed (rlbook_lib.bandits) against Sutton & Barto (2018), chapter 2.

The figure tests run at the book's full size (2000 runs × 1000 plays): the library does each in
a fraction of a second.
"""

import numpy as np
import pytest

from rlbook_lib import bandits as B
from rlbook_lib import exploration as X


def final(result):
    return result.final_reward().mean, result.final_optimal_share().mean


# ------------------------------------------------------------------------------ the figures
def test_fig_2_2_epsilon_greedy():
    # Sutton & Barto (2018), Fig. 2.2: at play 1000 greedy earns ≈ 1.0 and picks the best arm
    # ≈ 1/3 of the time; ε = 0.1 earns ≈ 1.35 and is optimal ≈ 80% of the time; ε = 0.01 in between.
    greedy, small, big = B.run_testbed([B.EpsilonGreedy(e) for e in (0.0, 0.01, 0.1)])
    (rg, og), (rs, os_), (rb, ob) = final(greedy), final(small), final(big)
    assert 0.9 < rg < 1.1 and 0.28 < og < 0.42
    assert 1.3 < rb < 1.45 and 0.75 < ob < 0.85
    assert rg < rs < rb and og < os_ < ob
    # early on greedy is ahead of ε = 0.1 in reward for a few plays, then ε = 0.1 overtakes
    assert greedy.mean_reward.shape == greedy.optimal_share.shape == greedy.mean_reward_se.shape == (1000,)
    assert big.mean_reward[:100].mean() > greedy.mean_reward[:100].mean()
    # standard errors across 2000 runs: ≈ sd / sqrt(2000)
    assert 0.02 < big.mean_reward_se[-1] < 0.04


def test_fig_2_3_optimistic_initial_values():
    # Sutton & Barto (2018), Fig. 2.3: optimistic greedy (Q1 = 5, α = 0.1) ends with a higher
    # optimal-action share than realistic ε-greedy (Q1 = 0, ε = 0.1, α = 0.1), after a worse start
    optimistic, realistic = B.run_testbed([B.EpsilonGreedy(0.0, alpha=0.1, q0=5.0), B.EpsilonGreedy(0.1, alpha=0.1)])
    diff = optimistic.run_tail_optimal - realistic.run_tail_optimal
    assert diff.mean() > 4 * diff.std(ddof=1) / np.sqrt(diff.size)
    assert optimistic.optimal_share[10] > 0.35  # the spike at play 11 (all arms tried once)
    assert optimistic.optimal_share[20:60].mean() < realistic.optimal_share[20:60].mean()


def test_fig_2_4_ucb_beats_epsilon_greedy_and_spikes_at_play_11():
    # Sutton & Barto (2018), Fig. 2.4: UCB (c = 2) above ε-greedy (ε = 0.1) after the first plays,
    # with a distinct spike in average reward on play 11
    ucb, eps = B.run_testbed([B.UCB(2.0), B.EpsilonGreedy(0.1)])
    assert ucb.final_reward().mean > eps.final_reward().mean + 0.05
    assert int(np.argmax(ucb.mean_reward[:20])) + 1 == 11
    assert ucb.mean_reward[10] > 1.0 > ucb.mean_reward[11] - 0.05


def test_ucb_tries_every_arm_once_first():
    agent = B.UCB(1.0)
    agent.reset(50, 7, np.random.default_rng(0))
    seen = []
    for t in range(1, 8):
        a = agent.act(t)
        seen.append(a)
        agent.learn(a, np.random.default_rng(t).normal(size=50))
    assert (np.sort(np.array(seen), axis=0) == np.arange(7)[:, None]).all()


def test_fig_2_5_gradient_bandit_baseline_matters_when_rewards_are_shifted():
    # Sutton & Barto (2018), Fig. 2.5: q* ~ N(+4, 1); with baseline α = 0.1 > α = 0.4 > both without
    runs = B.run_testbed([B.GradientBandit(a, baseline=b) for b in (True, False) for a in (0.1, 0.4)], q_mean=4.0)
    with01, with04, without01, without04 = (r.final_optimal_share().mean for r in runs)
    assert with01 > 0.8 and with04 > 0.65
    assert without01 < 0.6 and without04 < 0.4
    assert with01 > with04 > without01 > without04


def test_fig_2_6_parameter_study_shape():
    # Sutton & Barto (2018), Fig. 2.6: average reward over the first 1000 plays is an inverted U in
    # each parameter; UCB is best, ε-greedy worst at their best settings
    def best(make, powers):
        values = [r.average_reward().mean for r in B.run_testbed([make(2.0**p) for p in powers])]
        return max(values), powers[int(np.argmax(values))], values

    eps, eps_at, eps_curve = best(lambda x: B.EpsilonGreedy(x), list(range(-7, -1)))
    ucb, ucb_at, _ = best(lambda x: B.UCB(x), list(range(-4, 3)))
    grad, _, _ = best(lambda x: B.GradientBandit(x), list(range(-5, 2)))
    opt, opt_at, _ = best(lambda x: B.EpsilonGreedy(0.0, alpha=0.1, q0=x), list(range(-2, 3)))
    assert eps_at in (-5, -4) and 1.28 < eps < 1.38
    assert ucb_at in (-1, 0) and 1.44 < ucb < 1.52
    assert opt_at in (0, 1) and 1.4 < opt < 1.5
    assert 1.35 < grad < 1.47
    assert ucb > max(grad, opt) > eps
    assert eps_curve[0] < eps and eps_curve[-1] < eps


def test_exercise_2_5_constant_step_size_tracks_a_nonstationary_problem():
    # Sutton & Barto (2018), Exercise 2.5: random-walk q*, ε = 0.1; constant α = 0.1 beats sample averages
    sample, constant = B.run_testbed([B.EpsilonGreedy(0.1), B.EpsilonGreedy(0.1, alpha=0.1)],
                                     runs=1000, steps=4000, stationary=False)
    assert constant.final_reward().mean > sample.final_reward().mean + 0.1
    assert constant.final_optimal_share().mean > sample.final_optimal_share().mean + 0.1


# --------------------------------------------------------------------------- the machinery
def test_bit_reproducible_and_independent_of_company():
    a = B.run_testbed(B.EpsilonGreedy(0.1), runs=300, steps=200, seed=7)
    b = B.run_testbed(B.EpsilonGreedy(0.1), runs=300, steps=200, seed=7)
    _, c = B.run_testbed([B.UCB(2.0), B.EpsilonGreedy(0.1)], runs=300, steps=200, seed=7)
    d = B.run_testbed(B.EpsilonGreedy(0.1), runs=300, steps=200, seed=8)
    for field in ("mean_reward", "optimal_share", "mean_reward_se", "run_tail_reward"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
        np.testing.assert_array_equal(getattr(a, field), getattr(c, field))
    assert not np.array_equal(a.mean_reward, d.mean_reward)
    # the random walk is drawn one chunk ahead in a worker thread: still bit-reproducible
    w1, w2 = (B.run_testbed(B.EpsilonGreedy(0.1, alpha=0.1), runs=200, steps=230, seed=5, stationary=False)
              for _ in range(2))
    np.testing.assert_array_equal(w1.mean_reward, w2.mean_reward)
    np.testing.assert_array_equal(w1.optimal_share, w2.optimal_share)


@pytest.mark.parametrize("stationary", [True, False])
def test_run_testbed_matches_a_manual_loop_over_the_public_interface(stationary):
    seed, runs, steps = 3, 40, 160
    problems, choices = np.random.SeedSequence(seed).spawn(2)
    tb = B.Testbed(runs, 10, stationary=stationary, seed=problems)
    agent = B.GradientBandit(0.2)
    agent.reset(runs, 10, np.random.default_rng(choices))
    R = np.empty((steps, runs))
    hits = np.empty((steps, runs))
    for t in range(1, steps + 1):
        tb.step()
        a = agent.act(t)
        R[t - 1] = tb.rewards(a)
        hits[t - 1] = tb.is_optimal(a)
        agent.learn(a, R[t - 1])
    tb.close()
    res = B.run_testbed(B.GradientBandit(0.2), runs=runs, steps=steps, seed=seed, tail=10, stationary=stationary)
    np.testing.assert_allclose(res.mean_reward, R.mean(axis=1), atol=1e-12)
    np.testing.assert_allclose(res.mean_reward_se, R.std(axis=1, ddof=1) / np.sqrt(runs), atol=1e-12)
    np.testing.assert_allclose(res.optimal_share, hits.mean(axis=1))
    np.testing.assert_allclose(res.optimal_share_se, hits.std(axis=1, ddof=1) / np.sqrt(runs), atol=1e-12)
    np.testing.assert_allclose(res.run_tail_reward, R[-10:].mean(axis=0), atol=1e-12)
    np.testing.assert_allclose(res.run_reward, R.mean(axis=0), atol=1e-12)
    est = res.final_reward()
    assert est.mean == pytest.approx(R[-10:].mean()) and est.se == pytest.approx(R[-10:].mean(axis=0).std(ddof=1) / np.sqrt(runs))
    assert f"{est:.2f}" == f"{est.mean:.2f} ± {est.se:.2f}"


def test_greedy_breaks_ties_at_random():
    # np.argmax would always pick arm 0 while all estimates are still 0
    agent = B.EpsilonGreedy(0.0)
    agent.reset(20000, 10, np.random.default_rng(0))
    counts = np.bincount(agent.act(1), minlength=10)
    assert (np.abs(counts - 2000) < 200).all()  # ±~4.7 sd
    agent._Q[:, :] = 0.0
    agent._Q[[2, 5]] = 1.0  # arms 2 and 5 tied best in every run
    a = agent.act(2)
    assert set(np.unique(a)) == {2, 5} and abs(np.mean(a == 2) - 0.5) < 0.02


@pytest.mark.parametrize("make, probs", [
    (lambda: B.EpsilonGreedy(0.3), lambda q: X.epsilon_greedy_probs(q, 0.3)),
    (lambda: B.Softmax(0.5), lambda q: X.softmax_probs(q, 0.5)),
])
def test_agents_sample_the_probabilities_of_the_exploration_module(make, probs):
    runs, arms = 40000, 4
    q = np.array([0.2, 1.0, -0.5, 0.9])
    agent = make()
    agent.reset(runs, arms, np.random.default_rng(5))
    agent._Q[:] = q[:, None]
    freq = np.bincount(agent.act(1), minlength=arms) / runs
    np.testing.assert_allclose(freq, probs(q), atol=0.01)


def test_gradient_bandit_agent_applies_the_pure_update():
    runs, arms = 6, 5
    rng = np.random.default_rng(0)
    agent = B.GradientBandit(0.3)
    agent.reset(runs, arms, np.random.default_rng(1))
    H = np.zeros((runs, arms))
    rewards_seen = []
    for t in range(1, 5):
        a = agent.act(t)
        np.testing.assert_allclose(agent.pi, X.softmax_probs(H, 1.0), atol=1e-12)
        r = rng.normal(size=runs)
        baseline = r if t == 1 else np.mean(rewards_seen, axis=0)
        H = B.gradient_bandit_update(H, a, r, baseline, 0.3)
        agent.learn(a, r)
        rewards_seen.append(r)
        np.testing.assert_allclose(agent.H, H, atol=1e-12)
    # Sutton & Barto (2018), Eq. 2.12: preferences keep summing to zero
    np.testing.assert_allclose(agent.H.sum(axis=1), 0.0, atol=1e-12)


def test_sample_average_agent_keeps_exact_means():
    agent = B.EpsilonGreedy(1.0)
    agent.reset(3, 2, np.random.default_rng(0))
    rewards = {(i, a): [] for i in range(3) for a in range(2)}
    rng = np.random.default_rng(1)
    for t in range(1, 30):
        a = agent.act(t)
        r = rng.normal(size=3)
        for i in range(3):
            rewards[i, int(a[i])].append(r[i])
        agent.learn(a, r)
    for (i, arm), rs in rewards.items():
        if rs:
            assert agent.Q[i, arm] == pytest.approx(np.mean(rs))
            assert agent.N[i, arm] == len(rs)


def test_testbed_problems():
    tb = B.Testbed(4000, 10, seed=0)
    assert tb.q_star.shape == (4000, 10)
    assert abs(tb.q_star.mean()) < 0.03 and abs(tb.q_star.std() - 1.0) < 0.03
    np.testing.assert_array_equal(tb.optimal_action, tb.q_star.argmax(axis=1))
    # run i faces the same problem whatever the number of runs
    np.testing.assert_array_equal(B.Testbed(5, 10, seed=0).q_star, tb.q_star[:5])
    assert abs(B.Testbed(2000, 10, q_mean=4.0, seed=0).q_star.mean() - 4.0) < 0.05
    walk = B.Testbed(2000, 10, stationary=False, seed=1)
    assert (walk.q_star == 0).all()
    before = walk.q_star.copy()
    walk.step()
    steps = walk.q_star - before
    assert abs(steps.std() - 0.01) < 0.0005
    for _ in range(399):
        walk.step()
    # after n steps each q* has moved by N(0, n·0.01²)
    assert abs(walk.q_star.std() - 0.01 * np.sqrt(400)) < 0.01


BAD = {
    "epsilon above 1": (lambda: B.EpsilonGreedy(1.5), r"epsilon must be in \[0, 1\], got 1.5"),
    "epsilon negative": (lambda: B.EpsilonGreedy(-0.1), r"epsilon must be in \[0, 1\]"),
    "alpha zero": (lambda: B.EpsilonGreedy(0.1, alpha=0.0), r"alpha must be in \(0, 1\], got 0"),
    "alpha above 1": (lambda: B.EpsilonGreedy(0.1, alpha=1.5), r"alpha must be in \(0, 1\]"),
    "q0 infinite": (lambda: B.EpsilonGreedy(0.1, q0=np.inf), "q0 must be finite"),
    "tau zero": (lambda: B.Softmax(0.0), "tau must be > 0, got 0"),
    "c negative": (lambda: B.UCB(-1.0), "c must be ≥ 0, got -1"),
    "gradient alpha zero": (lambda: B.GradientBandit(0.0), "alpha must be > 0"),
    "one arm": (lambda: B.run_testbed(B.EpsilonGreedy(0.1), arms=1), "at least 2 arms, got arms=1"),
    "zero steps": (lambda: B.run_testbed(B.EpsilonGreedy(0.1), steps=0), "steps must be ≥ 1, got 0"),
    "negative steps": (lambda: B.run_testbed(B.EpsilonGreedy(0.1), steps=-5), "steps must be ≥ 1, got -5"),
    "zero runs": (lambda: B.run_testbed(B.EpsilonGreedy(0.1), runs=0), "runs must be ≥ 1, got 0"),
    "fractional runs": (lambda: B.run_testbed(B.EpsilonGreedy(0.1), runs=2.5), "runs must be an integer"),
    "not an agent": (lambda: B.run_testbed("greedy"), "agent must be an Agent"),
    "same agent twice": (lambda: (lambda a: B.run_testbed([a, a]))(B.UCB(1.0)), "appears twice"),
    "negative walk": (lambda: B.Testbed(10, 10, walk_sd=-1.0), "walk_sd must be ≥ 0"),
    "testbed one arm": (lambda: B.Testbed(10, 1), "at least 2 arms"),
    "action out of range": (lambda: (lambda tb: (tb.step(), tb.rewards(np.full(3, 9))))(B.Testbed(3, 4)), r"actions must be in 0..3"),
    "pull before step": (lambda: B.Testbed(3, 4).rewards(np.zeros(3, int)), "call step"),
    "update action out of range": (lambda: B.gradient_bandit_update(np.zeros(3), 3, 1.0, 0.0, 0.1), r"action must be in 0..2"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_input_raises_a_named_value_error(case):
    fn, message = BAD[case]
    with pytest.raises(ValueError, match=message):
        fn()
