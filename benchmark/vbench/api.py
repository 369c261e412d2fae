"""The contracts between the vbench core and its plugins.

A plugin implements one of the component classes below (:class:`Backend`,
:class:`Perturbation`, :class:`Controller`, a :class:`TextureSet` factory, an
:class:`Executor`), describes its parameters as a :class:`Params` model, and registers a
factory ``factory(params, context)`` through a registration hook
(:mod:`vbench.hookspecs`) with the typed registrar of its kind. What a controller ever
sees is a :class:`StereoFrame`; the ground truth stays with the protocol.

Besides this module a plugin may use the helpers of :mod:`vbench.imaging` and
:mod:`vbench.geometry`, and test itself with :mod:`vbench.testing`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol, TypeVar

import numpy as np
from pydantic import BaseModel, ConfigDict

from vbench.errors import ComponentError, VbenchError
from vbench.geometry import Box, CameraModel

__all__ = [
    "COMMAND_PROBE",
    "PAPER_ACTIONS_DEG",
    "THREAD_VARIABLES",
    "Backend",
    "BackendContext",
    "BackendRegistrar",
    "Box",
    "CameraModel",
    "ComponentError",
    "Controller",
    "ControllerContext",
    "ControllerRegistrar",
    "Executor",
    "ExecutorContext",
    "ExecutorRegistrar",
    "Eye",
    "JobOutcome",
    "JobReporter",
    "NoParams",
    "Params",
    "Perturbation",
    "PerturbationContext",
    "PerturbationRegistrar",
    "ProgressSink",
    "RunnableJob",
    "StartsFrom",
    "StereoFrame",
    "Texture",
    "TextureSet",
    "TextureSetContext",
    "TextureSetRegistrar",
    "VbenchError",
]

Eye = Literal["left", "right"]

#: The paper's 11 relative vergence actions, in degrees (log-spaced, coarse and fine).
PAPER_ACTIONS_DEG: tuple[float, ...] = (-8.0, -4.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0,
                                        8.0)

#: The :meth:`Controller.probe` key of the relative vergence change (deg) the controller
#: would command for the frame: ``vbench landscape`` finds where a command comes to rest.
COMMAND_PROBE = "command_deg"


# --- parameters ----------------------------------------------------------------------------

class Params(BaseModel):
    """Base class of a component's parameter model: frozen, unknown keys are errors.

    Give every field a ``description`` and a default, or (for a required field) an
    ``examples=[...]`` value the conformance kit can build the component with; ranges
    with ``Field(gt=..., le=...)``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)


class NoParams(Params):
    """For components that take no parameters."""


@dataclass(frozen=True)
class StartsFrom:
    """Marks a ``str | None`` field of a :class:`Params` model as a file the component
    starts from (e.g. a learned state), as ``Annotated[str | None, StartsFrom()]``.

    The core checks at validation that the file exists for every seed (``{seed}`` in the
    path stands for the seed index), hands the component the path with ``{seed}``
    expanded, and sets the field to None when it rebuilds a finished run to load the
    run's own stored state instead: the component simply loads what the field names.
    """


# --- what a controller sees, and what a backend shows ----------------------------------------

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


# --- components ------------------------------------------------------------------------------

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
        (e.g. :data:`COMMAND_PROBE`, the command it would give; an AEC's reconstruction
        errors); none: no plot.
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


# --- what each factory gets besides its parameters -----------------------------------------

@dataclass(frozen=True)
class BackendContext:
    """A backend's seed (its own stream of the job's seed) and the job's seed index."""

    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class PerturbationContext:
    """The camera whose images the perturbation transforms, and its own seed stream."""

    camera: CameraModel
    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class ControllerContext:
    """A controller's random generator and the seed it is built from.

    ``rng`` is ``default_rng(seed)``; a controller that needs more independent streams
    takes them from ``seed.spawn(n)`` (not ``default_rng(seed)``, which repeats ``rng``).
    ``seed_index`` is the job's seed number (0 .. seeds - 1).
    """

    rng: np.random.Generator
    seed: np.random.SeedSequence
    seed_index: int = 0


@dataclass(frozen=True)
class TextureSetContext:
    """How the scenario named the set (``"name"`` or ``"name:argument"``): for messages."""

    reference: str


@dataclass(frozen=True)
class ExecutorContext:
    """Command-line settings every executor honours: ``workers`` is ``--jobs``."""

    workers: int = 1


# --- executors -------------------------------------------------------------------------------

class JobReporter(Protocol):
    """Where a running job reports its progress (iterations done of a phase)."""

    def __call__(self, phase: str, done: int, total: int) -> None: ...


class RunnableJob(Protocol):
    """What an executor needs to know of a job: its key (and it must pickle)."""

    @property
    def key(self) -> str: ...


@dataclass(frozen=True)
class JobOutcome:
    """What an executor hands back for one job: a result or an error."""

    key: str
    result: Any | None = None
    error: str | None = None
    traceback: str | None = None


#: ``on_progress(key, phase, done, total)``.
ProgressSink = Callable[[str, str, int, int], None]

#: The environment variables an executor sets to "1" in its workers before they import
#: numpy or numba: one job, one thread (results must not depend on the executor).
THREAD_VARIABLES: tuple[str, ...] = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                                     "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")

JobT = TypeVar("JobT", bound=RunnableJob)


class Executor(ABC):
    """Runs jobs and hands back each outcome as soon as it is known.

    ``run_job(job, reporter)`` never raises for a failing job (it returns an outcome with
    the error); it must run with one BLAS thread. An executor that runs jobs in this
    process (``in_process = True``) is given a ``run_job`` bound to the caller's plugin
    registry; others rebuild the registry from the installed entry points in each worker.
    """

    in_process: bool = False

    @abstractmethod
    def run(self, jobs: Iterable[JobT], run_job: Callable[[JobT, JobReporter], JobOutcome],
            on_outcome: Callable[[JobOutcome], None], on_progress: ProgressSink) -> None:
        """Call ``run_job`` for every job; report each outcome exactly once, and progress.

        Take a job from ``jobs`` only when a worker is free to run it: taking it claims it
        in the results store (several runs of one scenario split its jobs that way).
        ``on_outcome`` is called in the caller's process. On KeyboardInterrupt, stop
        promptly, hand back what had finished, and re-raise.
        """


# --- registration ------------------------------------------------------------------------

P = TypeVar("P", bound=Params)


class BackendRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for backends."""

    def __call__(self, name: str, factory: Callable[[P, BackendContext], Backend], *,
                 params: type[P], description: str = "") -> None: ...


class PerturbationRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for perturbations."""

    def __call__(self, name: str, factory: Callable[[P, PerturbationContext], Perturbation],
                 *, params: type[P], description: str = "") -> None: ...


class ControllerRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for controllers."""

    def __call__(self, name: str, factory: Callable[[P, ControllerContext], Controller], *,
                 params: type[P], description: str = "") -> None: ...


class TextureSetRegistrar(Protocol):
    """``register(name, factory, params=Model, description=..., argument=field)``.

    ``argument`` names the field that ``"name:VALUE"`` in a scenario sets (e.g. a
    folder's ``path``); a set without one takes no argument.
    """

    def __call__(self, name: str, factory: Callable[[P, TextureSetContext], TextureSet], *,
                 params: type[P], description: str = "", argument: str | None = None
                 ) -> None: ...


class ExecutorRegistrar(Protocol):
    """``register(name, factory, params=Model, description=...)`` for executors."""

    def __call__(self, name: str, factory: Callable[[P, ExecutorContext], Executor], *,
                 params: type[P], description: str = "") -> None: ...
