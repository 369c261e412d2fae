"""The random policy: only the paper's actions, uniformly, reproducibly."""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from pydantic import ValidationError

from vbench.api import PAPER_ACTIONS_DEG, ControllerContext, StereoFrame
from vbench_classic import RandomPolicy
from vbench_classic.random_policy import RandomPolicyParams

FRAME = StereoFrame(np.zeros((0, 0), np.float32), np.zeros((0, 0), np.float32))


def policy(seed: int, **params: object) -> RandomPolicy:
    sequence = np.random.SeedSequence(seed)
    return RandomPolicy.from_params(RandomPolicyParams(**params),
                                    ControllerContext(np.random.default_rng(sequence), sequence))


def test_emits_the_eleven_actions_uniformly() -> None:
    random = policy(0)
    counts = Counter(random.act(FRAME, False) for _ in range(11_000))
    assert set(counts) == set(PAPER_ACTIONS_DEG)
    assert all(800 < count < 1200 for count in counts.values())


def test_is_reproducible_and_takes_another_action_set() -> None:
    first, second = policy(3), policy(3)
    a = [first.act(FRAME, False) for _ in range(50)]
    assert a == [second.act(FRAME, False) for _ in range(50)]
    assert len(set(a)) > 5
    two = policy(1, actions_deg=(-1.0, 1.0))
    assert {two.act(FRAME, True) for _ in range(50)} == {-1, 1}
    with pytest.raises(ValidationError):
        RandomPolicyParams(actions_deg=())
