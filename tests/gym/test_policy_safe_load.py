"""A saved model is code under SB3's loader: vbench loads the weights only unless trusted."""

from __future__ import annotations

import base64
import json
import pickle
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("gymnasium", reason="needs the extra [gym]: pip install -e '.[gym]'")

import gymnasium as gym
from support import require

import vbench.gym  # noqa: F401 - registers the envs
from vbench._host.plugins import Registry
from vbench.api import ControllerContext, StereoFrame
from vbench.errors import ComponentError

require("torch", "rl")  # looked up, not imported: torch loads in the tests

LAYOUT: dict[str, Any] = {"window": 64, "levels": 1}


class _WritesFile:
    """Unpickled, it creates ``marker`` (as a model author's code could do anything)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self) -> tuple[Any, ...]:
        return (open, (str(self.marker), "w"))


@pytest.fixture(scope="module")
def saved(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from stable_baselines3 import PPO

    env = gym.make("vbench/Vergence-v0", **LAYOUT)
    model = PPO("MlpPolicy", env, seed=0, device="cpu", n_steps=64, batch_size=64,
                policy_kwargs={"net_arch": [32, 16]})
    path = tmp_path_factory.mktemp("safe") / "ppo.zip"
    model.save(path)
    return path


def _poisoned(saved: Path, folder: Path, marker: Path) -> Path:
    """A copy of ``saved`` whose policy_kwargs are a pickle that writes ``marker``."""
    out = folder / "poisoned.zip"
    with zipfile.ZipFile(saved) as source, zipfile.ZipFile(out, "w") as target:
        for item in source.namelist():
            payload = source.read(item)
            if item == "data":
                data = json.loads(payload)
                code = base64.b64encode(pickle.dumps(_WritesFile(marker))).decode()
                data["policy_kwargs"] = {":type:": "<class 'dict'>", ":serialized:": code}
                payload = json.dumps(data).encode()
            target.writestr(item, payload)
    return out


def _with_member(saved: Path, target: Path, member: str, payload: bytes) -> Path:
    """A copy of ``saved`` with ``member`` replaced by ``payload``."""
    with zipfile.ZipFile(saved) as source, zipfile.ZipFile(target, "w") as out:
        for item in source.namelist():
            out.writestr(item, payload if item == member else source.read(item))
    return target


def _controller(registry: Registry, **params: Any) -> Any:
    spec = registry.get("controller", "policy")
    return spec.factory(spec.validate({**LAYOUT, **params}),
                        ControllerContext(rng=np.random.default_rng(0),
                                          seed=np.random.SeedSequence(0)))


def _frame(seed: int) -> StereoFrame:
    rng = np.random.default_rng(seed)
    return StereoFrame(left=rng.random((64, 64), np.float32),
                       right=rng.random((64, 64), np.float32))


def test_weights_only_acts_as_sb3s_own_loader(registry: Registry, saved: Path) -> None:
    safe = _controller(registry, sb3_model=str(saved))
    trusted = _controller(registry, sb3_model=str(saved), trust_code=True)
    for controller in (safe, trusted):
        controller.set_training(False)
    actions = [(safe.act(_frame(k), True), trusted.act(_frame(k), True)) for k in range(8)]
    assert [a for a, _ in actions] == [b for _, b in actions]


def test_a_pickled_field_is_refused_and_never_runs(registry: Registry, saved: Path,
                                                   tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    poisoned = _poisoned(saved, tmp_path, marker)
    controller = _controller(registry, sb3_model=str(poisoned))
    with pytest.raises(ComponentError, match=r"policy_kwargs are pickled.*trust_code = true"):
        controller.act(_frame(0), True)
    assert not marker.exists()
    trusted = _controller(registry, sb3_model=str(poisoned), trust_code=True)
    with pytest.raises(Exception):  # noqa: B017 - SB3 fails on what the pickle built
        trusted.act(_frame(0), True)
    assert marker.exists()  # the payload is live: SB3's loader ran it


def test_weights_that_do_not_fit_the_layout_say_so(registry: Registry, saved: Path) -> None:
    controller = _controller(registry, sb3_model=str(saved), window=128)
    with pytest.raises(ComponentError, match=r"do not fit a MlpPolicy.*window 128"):
        controller.act(_frame(0), True)


def test_pickled_weights_are_refused_and_never_run(registry: Registry, saved: Path,
                                                   tmp_path: Path) -> None:
    marker = tmp_path / "pwned-by-weights"
    poisoned = _with_member(saved, tmp_path / "weights.zip", "policy.pth",
                            pickle.dumps(_WritesFile(marker), protocol=2))
    controller = _controller(registry, sb3_model=str(poisoned))
    with pytest.raises(ComponentError, match=r"policy.pth is not plain weights"):
        controller.act(_frame(0), True)
    assert not marker.exists()
