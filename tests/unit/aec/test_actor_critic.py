"""The natural actor-critic against a step computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from vbench_aec.actor_critic import NaturalActorCritic, Rates

RATES = Rates(average_reward=0.1, xi=0.3, critic=0.4, natural=0.2, actor=0.5,
              weight_decay=0.01, inverse_temperature=2.0)


def learner() -> NaturalActorCritic:
    agent = NaturalActorCritic(3, 2, RATES, np.random.default_rng(0))
    agent.theta[...] = [[0.1, -0.2, 0.3], [0.0, 0.4, -0.1]]
    agent.critic[...] = [0.05, -0.02, 0.01]
    agent.advantage[...] = [[0.01, 0.0, -0.02], [0.03, 0.01, 0.0]]
    agent.average_reward = -1.0
    return agent


def test_policy_is_the_softmax_of_beta_theta_x() -> None:
    agent = learner()
    x = np.array([1.0, 2.0, 0.5])
    z = 2.0 * agent.theta @ x
    np.testing.assert_allclose(agent.probabilities(x), np.exp(z) / np.exp(z).sum())


def test_one_update_matches_the_hand_computed_step() -> None:
    agent = learner()
    x_prev, x = np.array([1.0, 2.0, 0.5]), np.array([0.5, 0.0, 1.5])
    reward = -0.8
    theta, v, w = agent.theta.copy(), agent.critic.copy(), agent.advantage.copy()
    z = 2.0 * theta @ x_prev
    pi = np.exp(z) / np.exp(z).sum()
    agent._previous = (x_prev, 1, pi)  # as if action 1 was taken in x_prev
    # by hand, line by line of Bhatnagar et al.'s algorithm 3 (docs/model.md)
    J = 0.9 * -1.0 + 0.1 * reward
    delta = reward - J + 0.3 * (v @ x) - v @ x_prev
    v_new = v + 0.4 * delta * x_prev
    psi = 2.0 * np.outer(np.array([0.0, 1.0]) - pi, x_prev)
    w_new = w + 0.2 * (delta * psi - psi * np.sum(psi * w))
    theta_new = theta * (1 - 0.5 * 0.01) + 0.5 * w_new
    assert agent.learn(x, reward) == pytest.approx(delta)
    assert agent.average_reward == pytest.approx(J)
    np.testing.assert_allclose(agent.critic, v_new)
    np.testing.assert_allclose(agent.advantage, w_new)
    np.testing.assert_allclose(agent.theta, theta_new)


def test_no_update_without_a_previous_step() -> None:
    agent = learner()
    theta = agent.theta.copy()
    assert agent.learn(np.ones(3), -1.0) == 0.0
    agent.act(np.ones(3), np.random.default_rng(0), greedy=False)
    agent.forget()
    assert agent.learn(np.ones(3), -1.0) == 0.0
    np.testing.assert_array_equal(agent.theta, theta)


def test_greedy_takes_the_arg_max_and_sampling_follows_pi() -> None:
    agent = learner()
    x = np.array([0.0, 1.0, 0.0])
    assert agent.act(x, np.random.default_rng(0), greedy=True) == 1
    rng = np.random.default_rng(1)
    draws = [agent.act(x, rng, greedy=False) for _ in range(20_000)]
    assert np.mean(draws) == pytest.approx(agent.probabilities(x)[1], abs=0.01)
