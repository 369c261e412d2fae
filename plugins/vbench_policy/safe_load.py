"""A saved Stable-Baselines3 model loaded without unpickling anything from the file.

SB3's own loader (``PPO.load``) unpickles the zip's serialized fields (the spaces, the
policy class, schedules, any ``policy_kwargs`` that are not plain JSON), so opening a
shared model runs whatever code its author put there. Here only two things are read:
the zip's ``data`` as plain JSON (for ``policy_kwargs`` and ``use_sde``, refused when
pickled) and the weights, ``policy.pth``, through ``torch.load(..., weights_only=True)``.
The policy is rebuilt from the controller's parameters (the observation layout and the
action kind give the spaces; ``sb3_policy`` the class) and the weights are loaded into it.
"""

from __future__ import annotations

import importlib
import io
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from vbench.api import PAPER_ACTIONS_DEG, ComponentError
from vbench.imaging import pyramid_reduce
from vbench_policy.params import PolicyParams

#: The largest relative vergence change of a continuous policy, deg (the env's).
MAX_ACTION_DEG = 8.0
SERIALIZED = ":serialized:"
WEIGHTS = "policy.pth"


def _refuse(path: str, what: str) -> ComponentError:
    return ComponentError(
        f"policy: {path}: {what}; vbench loads a model's weights only, so that opening a "
        f"shared file runs none of its code. Set trust_code = true in the controller's "
        f"params to use Stable-Baselines3's full loader (it unpickles the file: only for "
        f"a file you trust)")


def _data(archive: zipfile.ZipFile, path: str) -> dict[str, Any]:
    try:
        data = json.loads(archive.read("data"))
    except KeyError:
        raise ComponentError(f"policy: {path}: no 'data' in the zip; not a saved "
                             f"Stable-Baselines3 model") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ComponentError(f"policy: {path}: its 'data' is not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ComponentError(f"policy: {path}: its 'data' is not a JSON object")
    return data


def _plain(value: Any) -> bool:
    """Whether ``value`` holds no pickled field at any depth."""
    if isinstance(value, dict):
        return SERIALIZED not in value and all(_plain(item) for item in value.values())
    if isinstance(value, list):
        return all(_plain(item) for item in value)
    return True


def _spaces(params: PolicyParams) -> tuple[Any, Any]:
    spaces = importlib.import_module("gymnasium.spaces")
    side = pyramid_reduce(np.zeros((params.window, params.window)), params.levels).shape \
        if params.levels else (params.window, params.window)
    coarse = spaces.Box(0.0, 1.0, (2, *side), np.float32)
    observation = coarse if params.observation == "stereo" else spaces.Dict(
        {"coarse": coarse,
         "fine": spaces.Box(0.0, 1.0, (2, params.fine_window, params.fine_window),
                            np.float32)})
    action = (spaces.Discrete(len(PAPER_ACTIONS_DEG)) if params.action == "discrete" else
              spaces.Box(-MAX_ACTION_DEG, MAX_ACTION_DEG, (1,), np.float32))
    return observation, action


def load_weights_only(path: str, params: PolicyParams, algorithm: Any) -> Any:
    """The saved model's policy (an SB3 ``BasePolicy``, in evaluation mode), unpickled from
    nothing: the architecture from ``params``, the weights from the zip."""
    torch = importlib.import_module("torch")
    try:
        with zipfile.ZipFile(Path(path)) as archive:
            data = _data(archive, path)
            if WEIGHTS not in archive.namelist():
                raise ComponentError(f"policy: {path}: no {WEIGHTS} in the zip; not a saved "
                                     f"Stable-Baselines3 model")
            weights = archive.read(WEIGHTS)
    except zipfile.BadZipFile as exc:
        raise ComponentError(f"policy: {path}: not a zip file ({exc})") from None
    kwargs = data.get("policy_kwargs", {})
    if not isinstance(kwargs, dict) or not _plain(kwargs):
        raise _refuse(path, "its policy_kwargs are pickled (reading them would run code "
                            "from the file)")
    name = params.sb3_policy or ("MlpPolicy" if params.observation == "stereo"
                                 else "MultiInputPolicy")
    policy_class = getattr(algorithm, "policy_aliases", {}).get(name)
    if policy_class is None:
        known = ", ".join(sorted(getattr(algorithm, "policy_aliases", {}))) or "none"
        raise ComponentError(f"policy: sb3_policy: {algorithm.__name__} has no policy "
                             f"{name!r} (it has: {known})")
    if data.get("use_sde") is True:
        kwargs = {**kwargs, "use_sde": True}
    try:
        state = torch.load(io.BytesIO(weights), map_location="cpu", weights_only=True)
    except Exception as exc:  # torch's UnpicklingError names what it refused to build
        raise _refuse(path, f"its {WEIGHTS} is not plain weights ({exc})") from None
    observation_space, action_space = _spaces(params)
    try:
        policy = policy_class(observation_space, action_space, lambda _: 0.0, **kwargs)
        policy.load_state_dict(state)
    except (TypeError, ValueError, RuntimeError) as exc:
        raise ComponentError(
            f"policy: {path}: its weights do not fit a {name} of the layout in the params "
            f"(observation {params.observation!r}, window {params.window}, levels "
            f"{params.levels}, action {params.action!r}): {exc}") from None
    policy.set_training_mode(False)
    return policy
