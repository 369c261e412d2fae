"""The natural actor-critic with advantage parameters (Bhatnagar et al. 2009, alg. 3).

With x the current state, r the current reward, x' and a' the previous state and action:

    J     <- (1 - g) J + g r
    delta  = r - J + xi v.x - v.x'
    v     <- v + a_v delta x'
    psi    = vec(beta (e_a' - pi(x')) x'^T)        (compatible features)
    w     <- w + a_n (delta psi - psi psi^T w)
    theta <- theta (1 - a_p lambda) + a_p w

and pi(x) = softmax(beta theta x). Weight decay replaces the algorithm's projection.
The updates are numba kernels (float64); the class keeps the state between steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class Rates:
    average_reward: float = 0.01
    xi: float = 0.3
    critic: float = 0.4
    natural: float = 0.4
    actor: float = 0.4
    weight_decay: float = 0.01
    inverse_temperature: float = 1.0


@numba.njit(cache=True)
def policy(theta: np.ndarray, state: np.ndarray, beta: float, out: np.ndarray) -> None:
    """out = softmax(beta theta state)."""
    actions, features = theta.shape
    for a in range(actions):
        z = 0.0
        for i in range(features):
            z += theta[a, i] * state[i]
        out[a] = beta * z
    top = out.max()
    total = 0.0
    for a in range(actions):
        out[a] = math.exp(out[a] - top)
        total += out[a]
    for a in range(actions):
        out[a] /= total


@numba.njit(cache=True)
def natural_step(theta: np.ndarray, critic: np.ndarray, advantage: np.ndarray,
                 state: np.ndarray, previous: np.ndarray, action: int,
                 probabilities: np.ndarray, reward: float, average_reward: float,
                 g: float, xi: float, a_v: float, a_n: float, a_p: float, decay: float,
                 beta: float) -> tuple[float, float]:
    """One update from (previous, action) to (state, reward); returns (J, delta)."""
    actions, features = theta.shape
    average_reward = (1.0 - g) * average_reward + g * reward
    value, previous_value = 0.0, 0.0
    for i in range(features):
        value += critic[i] * state[i]
        previous_value += critic[i] * previous[i]
    delta = reward - average_reward + xi * value - previous_value
    for i in range(features):
        critic[i] += a_v * delta * previous[i]
    # psi[a, i] = beta (e_action - pi)[a] previous[i]; psi . w first, then the updates
    psi_dot_w = 0.0
    for a in range(actions):
        chosen = (1.0 if a == action else 0.0) - probabilities[a]
        row = 0.0
        for i in range(features):
            row += advantage[a, i] * previous[i]
        psi_dot_w += beta * chosen * row
    keep = 1.0 - a_p * decay
    for a in range(actions):
        factor = beta * ((1.0 if a == action else 0.0) - probabilities[a])
        for i in range(features):
            psi = factor * previous[i]
            advantage[a, i] += a_n * (delta * psi - psi * psi_dot_w)
            theta[a, i] = theta[a, i] * keep + a_p * advantage[a, i]
    return average_reward, delta


class NaturalActorCritic:
    """Linear actor (one weight row per action) and linear critic over the features."""

    def __init__(self, features: int, actions: int, rates: Rates, rng: np.random.Generator,
                 actor_init: float = 0.4, critic_init: float = 0.05) -> None:
        self.rates = rates
        self.theta = rng.uniform(-actor_init, actor_init, (actions, features))
        self.critic = rng.uniform(-critic_init, critic_init, features)
        self.advantage = np.zeros((actions, features))
        self.average_reward = 0.0
        self._previous: tuple[np.ndarray, int, np.ndarray] | None = None

    def probabilities(self, state: np.ndarray) -> np.ndarray:
        """pi(state): the softmax of beta theta x."""
        out = np.empty(self.theta.shape[0])
        policy(self.theta, state, self.rates.inverse_temperature, out)
        return out

    def forget(self) -> None:
        """Drop the previous step (a new stimulus: no update connects the two)."""
        self._previous = None

    def learn(self, state: np.ndarray, reward: float) -> float:
        """One update from the previous step to this one; returns the TD error delta."""
        if self._previous is None:
            return 0.0
        previous, action, probabilities = self._previous
        r = self.rates
        self.average_reward, delta = natural_step(
            self.theta, self.critic, self.advantage, state, previous, action, probabilities,
            reward, self.average_reward, r.average_reward, r.xi, r.critic, r.natural,
            r.actor, r.weight_decay, r.inverse_temperature)
        return float(delta)

    def act(self, state: np.ndarray, rng: np.random.Generator, greedy: bool) -> int:
        """Choose an action: sampled from pi (training) or its arg-max (eq. 9, testing)."""
        probabilities = self.probabilities(state)
        if greedy:
            action = int(np.argmax(probabilities))
        else:
            action = int(np.searchsorted(np.cumsum(probabilities), rng.random(), side="right"))
            action = min(action, probabilities.size - 1)
        self._previous = (state, action, probabilities)
        return action
