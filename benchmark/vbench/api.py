"""The public API of vbench: the contracts between the core and its plugins.

A plugin imports only this module and :data:`vbench.hookimpl`. What a controller
ever sees is a :class:`StereoFrame`; the ground truth stays with the protocol.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationInfo

from vbench.errors import ComponentError, VbenchError
from vbench.geometry import (
    Box,
    CameraModel,
    apply_homography,
    rotation_x,
    rotation_y,
    rotation_z,
)
from vbench.imaging import (
    GRAY_WEIGHTS,
    central_square,
    gaussian_pyramid,
    pyramid_matrix,
    pyramid_reduce,
    to_gray,
)

__all__ = [
    "GRAY_WEIGHTS",
    "PAPER_ACTIONS_DEG",
    "RESTORING",
    "Backend",
    "Box",
    "CameraModel",
    "ComponentError",
    "Controller",
    "ControllerContext",
    "Executor",
    "ExecutorOptions",
    "Eye",
    "JobOutcome",
    "JobReporter",
    "NoParams",
    "Params",
    "Perturbation",
    "StereoFrame",
    "Texture",
    "TextureSet",
    "VbenchError",
    "apply_homography",
    "central_square",
    "gaussian_pyramid",
    "pyramid_matrix",
    "pyramid_reduce",
    "restoring",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "to_gray",
]

Eye = Literal["left", "right"]

#: The paper's 11 relative vergence actions, in degrees (log-spaced, coarse and fine).
PAPER_ACTIONS_DEG: tuple[float, ...] = (-8.0, -4.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0,
                                        8.0)


class Params(BaseModel):
    """Base class of a plugin's parameter model: frozen, unknown keys are errors.

    Give every field a default and a ``description``; ranges with ``Field(gt=..., le=...)``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)


#: Key of the pydantic validation context that is true when the component is rebuilt to
#: take a stored state (:attr:`ControllerContext.restoring`): files the parameters name
#: only to start from (an initial state) need not exist then.
RESTORING = "restoring"


def restoring(info: ValidationInfo) -> bool:
    """Whether these parameters are validated for a rebuild that loads a stored state."""
    return bool(info.context and info.context.get(RESTORING))


class NoParams(Params):
    """For components that take no parameters."""


@dataclass(frozen=True)
class StereoFrame:
    """The two central windows (float32 gray, same shape): all a controller sees."""

    left: np.ndarray
    right: np.ndarray

    @property
    def shape(self) -> tuple[int, int]:
        return (int(self.left.shape[0]), int(self.left.shape[1]))


@dataclass(frozen=True)
class Texture:
    """A square float32 gray image in [0, 1] to paint on the stimulus plane."""

    name: str
    pixels: np.ndarray


@dataclass(frozen=True)
class TextureSet:
    """A named, ordered set of textures, with where they come from."""

    name: str
    textures: tuple[Texture, ...]
    source: str = ""

    def __len__(self) -> int:
        return len(self.textures)


class Backend(ABC):
    """A simulated or real binocular head looking at a textured plane.

    Vergence is the full angle between the optical axes, in degrees; each eye turns
    inward by half of it. :meth:`render` returns any pixel box of an eye's image
    (pixels outside the sensor are 0), so a caller renders only what it needs.
    """

    camera: CameraModel
    vergence_limits: tuple[float, float] = (0.0, 20.0)

    @abstractmethod
    def set_stimulus(self, texture: Texture, depth_m: float) -> None:
        """Show ``texture`` on the fronto-parallel plane at ``depth_m`` metres."""

    @abstractmethod
    def set_vergence(self, vergence_deg: float) -> float:
        """Move the eyes (clipped to :attr:`vergence_limits`); return the vergence reached."""

    @property
    @abstractmethod
    def vergence_deg(self) -> float:
        """The current vergence."""

    @property
    @abstractmethod
    def depth_m(self) -> float:
        """The depth of the current stimulus (ground truth: the protocol's, not a controller's)."""

    @abstractmethod
    def render(self, eye: Eye, box: Box) -> np.ndarray:
        """The float32 gray pixels of ``box`` of one eye's image, shape ``box.shape``."""

    def target_vergence_deg(self) -> float:
        """alpha*: the vergence fixating the centre of the current stimulus."""
        return self.camera.target_vergence_deg(self.depth_m)

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release the simulator or the robot."""


class Perturbation(ABC):
    """An insult to the right camera: a transformation of its image.

    To produce the pixels of an output box, :meth:`apply` needs the input image over
    :meth:`source_box` of it (e.g. a blur margin, or where a rotation samples from).
    """

    def source_box(self, box: Box) -> Box:
        """The input box needed to produce the output ``box``."""
        return box

    @abstractmethod
    def apply(self, image: np.ndarray, source: Box, box: Box) -> np.ndarray:
        """Transform ``image`` (covering ``source``) into the pixels of ``box``."""

    def source_point(self, x: float, y: float) -> tuple[float, float]:
        """The input pixel that output pixel (x, y) shows (full-image coordinates).

        The protocol follows the fixation point (the image centre) back through the
        chain to find where the right eye really looks, and so the vergence that nulls
        the disparity there: a blur leaves it, a pan moves it. The default is the
        identity, right for any insult that does not move the image.
        """
        return x, y


#: The prefix under which a run's metrics keep its controller's :meth:`Controller.summary`.
LEARNED_PREFIX = "learned/"


class Controller(ABC):
    """A vergence controller: sees a :class:`StereoFrame`, returns a vergence change.

    :attr:`observation_size` is the (width, height) of the central window it needs,
    or None if it looks at nothing (the random policy).
    """

    observation_size: tuple[int, int] | None = None

    @abstractmethod
    def act(self, frame: StereoFrame, new_stimulus: bool) -> float:
        """Choose a relative vergence change in degrees (and learn, when training).

        ``new_stimulus`` is True on the first step after the stimulus changed, when
        no learning update must connect the old stimulus to the new one.
        """

    def set_training(self, training: bool) -> None:  # noqa: B027 - optional hook
        """Switch between training (learn, explore) and testing (frozen, greedy)."""

    def diagnostics(self) -> Mapping[str, float]:
        """Scalars of the last step to record as per-iteration series (e.g. the reward)."""
        return {}

    def probe(self, frame: StereoFrame) -> Mapping[str, float]:
        """What the controller makes of a frame, without acting on it or learning from it.

        ``vbench landscape`` plots these against the vergence offset from the target
        (e.g. the command it would give, an AEC's reconstruction errors); none: no plot.
        """
        return {}

    def save_state(self, path: Path) -> None:  # noqa: B027 - optional hook
        """Write the learned state to ``path`` (a controller without state writes nothing)."""

    def load_state(self, path: Path) -> None:
        """Restore a state written by :meth:`save_state`."""
        raise ComponentError(f"{type(self).__name__} has no state to load")

    def artifacts(self, directory: Path) -> Sequence[Path]:
        """Write figures or files about what it learned into ``directory``; return their paths."""
        return ()

    def summary(self) -> Mapping[str, float]:
        """Scalars about what it learned, taken at the end of the run (e.g. the share of an
        AEC's bases that are binocular); stored with the run's metrics as ``learned/<name>``
        and tabled by the leaderboard beside the scores."""
        return {}


@dataclass(frozen=True)
class ControllerContext:
    """What a controller factory gets besides its parameters.

    ``rng`` is built from ``seed``; a controller that needs more independent streams
    takes them from ``seed.spawn(n)`` (not ``default_rng(seed)``, which repeats ``rng``).
    ``seed_index`` is the job's seed number (0 .. seeds - 1). ``restoring`` is true when
    the caller loads a stored state right after building (e.g. to probe a finished run):
    the controller should then not load what it would start from.
    """

    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0
    actions_deg: tuple[float, ...] = PAPER_ACTIONS_DEG
    restoring: bool = False


class JobReporter(Protocol):
    """Where a running job reports its progress (iterations done of a phase)."""

    def __call__(self, phase: str, done: int, total: int) -> None: ...


@dataclass(frozen=True)
class JobOutcome:
    """What an executor hands back for one job."""

    key: str
    result: Any | None = None
    error: str | None = None
    traceback: str | None = None


class Executor(ABC):
    """Runs jobs (picklable) and hands back each outcome as soon as it is known.

    An executor that runs jobs in this process (``in_process = True``) is given a
    ``run_job`` bound to the caller's plugin registry; others rebuild the registry from
    the installed entry points in each worker.
    """

    in_process: bool = False

    @abstractmethod
    def run(self, jobs: Sequence[Any], run_job: Callable[..., Any],
            on_outcome: Callable[[JobOutcome], None],
            on_progress: Callable[[str, str, int, int], None]) -> None:
        """Call ``run_job(job, reporter)`` for every job; report each outcome and progress.

        ``on_progress(key, phase, done, total)``; ``on_outcome`` is called in the
        caller's process. On KeyboardInterrupt, stop promptly and re-raise.
        """


@dataclass(frozen=True)
class ExecutorOptions:
    """Executor settings from the command line."""

    workers: int = 1

