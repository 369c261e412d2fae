"""The intrinsically motivated coder (AEC) as a vbench controller.

Each step: cut the coarse (128 px, reduced to 16) and fine (72 px) windows into
normalised stereo patches, encode each scale with its own sparse coder, reward the
actor-critic with minus the summed reconstruction errors, choose a relative vergence
change from the pooled coefficients, and (in training) adapt both dictionaries.
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from vbench.api import (
    COMMAND_PROBE,
    PAPER_ACTIONS_DEG,
    ComponentError,
    Controller,
    ControllerContext,
    StereoFrame,
)
from vbench_aec.actor_critic import NaturalActorCritic, Rates
from vbench_aec.coder import SparseCoder
from vbench_aec.params import AECParams
from vbench_aec.patches import Scale
from vbench_aec.tuning import basis_tuning, write_tuning

STATE_VERSION = 1
#: What :meth:`AEC.summary` reports of each scale's basis tuning (vbench_aec.tuning).
SUMMARY_KEYS = ("binocular", "matched", "oriented", "shifted", "vshifted", "rotation_deg")


class AEC(Controller):
    """Two sparse coders (coarse, fine) and a natural actor-critic over their features."""

    def __init__(self, params: AECParams, context: ControllerContext) -> None:
        self.params = params
        self.rng = context.rng
        self.actions = np.asarray(params.actions_deg or PAPER_ACTIONS_DEG, dtype=np.float64)
        self.scales = (Scale("coarse", params.coarse_window, params.coarse_levels,
                             params.patch_size, params.coarse_stride),
                       Scale("fine", params.fine_window, 0, params.patch_size,
                             params.fine_stride))
        side = max(params.coarse_window, params.fine_window)
        self.observation_size = (side, side)
        dims = 2 * params.patch_size ** 2
        sigma = params.foveal_sigma
        self.coders = tuple(SparseCoder(params.bases, dims, scale.patches, params.pursuit_steps,
                                        self.rng, params.gram_refresh,
                                        None if sigma is None else scale.foveal_weights(sigma))
                            for scale in self.scales)
        self._patches = tuple(np.empty((scale.patches, dims), np.float32)
                              for scale in self.scales)
        self.learner = NaturalActorCritic(
            2 * params.bases, self.actions.size,
            Rates(params.average_reward_rate, params.xi, params.critic_rate,
                  params.natural_rate, params.actor_rate, params.weight_decay,
                  params.inverse_temperature),
            self.rng, params.actor_init, params.critic_init)
        self.training = True
        self._diagnostics: dict[str, float] = {}
        if params.init_state:  # the core has expanded '{seed}' (vbench.api.StartsFrom)
            self.load_state(Path(params.init_state))

    @classmethod
    def from_params(cls, params: AECParams, context: ControllerContext) -> AEC:
        return cls(params, context)

    def set_training(self, training: bool) -> None:
        self.training = training
        self.learner.forget()

    def encode(self, frame: StereoFrame) -> tuple[np.ndarray, list[float]]:
        """The state (pooled features of both scales) and each scale's reconstruction error."""
        errors, features = [], []
        for scale, coder, buffer in zip(self.scales, self.coders, self._patches, strict=True):
            error, pooled = coder.encode(scale.extract(frame.left, frame.right, buffer))
            errors.append(error)
            features.append(pooled)
        return np.concatenate(features).astype(np.float64), errors

    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        state, errors = self.encode(frame)
        reward = -sum(errors)
        if new_stimulus:
            self.learner.forget()
        learning = self.training and not self.params.freeze_policy
        if learning:
            self.learner.learn(state, reward)
        action = self.learner.act(state, self.rng, greedy=not self.training)
        if self.training and not self.params.freeze_bases:
            for coder in self.coders:
                coder.learn(self.params.basis_rate)
        self._diagnostics = {"error_coarse": errors[0], "error_fine": errors[1]}
        return float(self.actions[action])

    def diagnostics(self) -> Mapping[str, float]:
        return self._diagnostics

    def probe(self, frame: StereoFrame) -> Mapping[str, float]:
        """Reconstruction error per scale, the greedy command and the policy's mean one."""
        state, errors = self.encode(frame)
        probabilities = self.learner.probabilities(state)
        return {"error_coarse": errors[0], "error_fine": errors[1],
                COMMAND_PROBE: float(self.actions[int(np.argmax(probabilities))]),
                "policy_mean_deg": float(probabilities @ self.actions)}

    # --- state ---------------------------------------------------------------------

    def state(self) -> dict[str, np.ndarray]:
        learner = self.learner
        arrays = {"version": np.array(STATE_VERSION), "actions_deg": self.actions,
                  "theta": learner.theta, "critic": learner.critic,
                  "advantage": learner.advantage,
                  "average_reward": np.array(learner.average_reward)}
        for scale, coder in zip(self.scales, self.coders, strict=True):
            arrays[f"{scale.name}_dictionary"] = coder.dictionary
            arrays[f"{scale.name}_gram"] = coder.gram
            arrays[f"{scale.name}_updates"] = np.array(coder.updates)
        return arrays

    def save_state(self, path: Path) -> None:
        """An .npz file (a zip of .npy arrays), byte-identical for an identical state."""
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
            for name, array in self.state().items():
                member = io.BytesIO()
                np.lib.format.write_array(member, np.asarray(array), allow_pickle=False)
                info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                archive.writestr(info, member.getvalue())
        path.write_bytes(buffer.getvalue())

    def load_state(self, path: Path) -> None:
        try:
            with np.load(path) as saved:
                arrays = {key: saved[key] for key in saved.files}
        except FileNotFoundError:
            raise ComponentError(f"aec: state file not found: {path}") from None
        except (OSError, ValueError) as exc:
            raise ComponentError(f"aec: cannot read state file {path}: {exc}") from None
        if int(arrays.get("version", -1)) != STATE_VERSION:
            raise ComponentError(f"aec: {path} is not an AEC state of version {STATE_VERSION}")
        try:
            if not np.array_equal(arrays["actions_deg"], self.actions):
                raise ValueError("it was learned with other actions")
            for scale, coder in zip(self.scales, self.coders, strict=True):
                coder.load(arrays[f"{scale.name}_dictionary"], arrays[f"{scale.name}_gram"],
                           int(arrays[f"{scale.name}_updates"]))
            learner = self.learner
            for name in ("theta", "critic", "advantage"):
                target = getattr(learner, name)
                if arrays[name].shape != target.shape:
                    raise ValueError(f"{name} has shape {arrays[name].shape}, "
                                     f"expected {target.shape}")
                target[...] = arrays[name]
            learner.average_reward = float(arrays["average_reward"])
        except (KeyError, ValueError) as exc:
            raise ComponentError(f"aec: {path} does not fit these parameters: {exc}") from None
        learner.forget()

    def summary(self) -> Mapping[str, float]:
        """Per scale, the shares of the bases that are binocular, matched, oriented, shifted
        horizontally and vertically, and the median rotation of their right halves."""
        out = {}
        for scale, coder in zip(self.scales, self.coders, strict=True):
            tuning = basis_tuning(coder.dictionary, self.params.patch_size).summary()
            for key in SUMMARY_KEYS:
                if key in tuning:  # no rotation where no basis has two oriented halves
                    out[f"{scale.name}_{key}"] = tuning[key]
        return out

    def artifacts(self, directory: Path) -> Sequence[Path]:
        """``bases_tuning.json`` (what the bases encode); the figures of the bases are drawn
        from the stored state on request (``vbench aec figures``)."""
        dictionaries = [(scale.name, coder.dictionary) for scale, coder in
                        zip(self.scales, self.coders, strict=True)]
        return [write_tuning(directory, dictionaries, self.params.patch_size)]
