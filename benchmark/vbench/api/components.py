"""The components a plugin implements: a backend (the head), a perturbation (an insult to
the right camera) and a controller (sees a :class:`StereoFrame`, returns a vergence change)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from vbench.api.frames import Eye, GazeHit, StereoFrame, Texture
from vbench.errors import ComponentError
from vbench.geometry import Box, CameraModel

#: The paper's 11 relative vergence actions, in degrees (log-spaced, coarse and fine).
PAPER_ACTIONS_DEG: tuple[float, ...] = (-8.0, -4.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0,
                                        8.0)

#: The :meth:`Controller.probe` key of the relative vergence change (deg) the controller
#: would command for the frame: ``vbench landscape`` finds where a command comes to rest.
COMMAND_PROBE = "command_deg"


class Backend(ABC):
    """A simulated or real binocular head looking at a textured plane (or, for a backend
    with a ``scene`` parameter, at a :class:`~vbench.scene.Scene`).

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
        """The depth of the current stimulus (ground truth: the protocol's, not a controller's).

        A backend showing a :class:`~vbench.scene.Scene` reports the depth of the surface
        the cyclopean gaze ray meets first (:meth:`gaze_hit`), so the target and the
        protocol's scoring follow whatever the eyes look at."""

    @abstractmethod
    def render(self, eye: Eye, box: Box) -> np.ndarray:
        """The float32 gray pixels of ``box`` of one eye's image, shape ``box.shape``."""

    def target_vergence_deg(self) -> float:
        """alpha*: the vergence fixating the centre of the current stimulus (with a scene,
        the point where the cyclopean gaze ray meets its first surface: ``depth_m``)."""
        return self.camera.target_vergence_deg(self.depth_m)

    def gaze_hit(self) -> GazeHit:
        """The surface the cyclopean gaze ray meets first, and how far (the ground truth of a
        scene; a backend without scenes: the stimulus plane at ``depth_m``)."""
        return GazeHit(self.depth_m, "stimulus")

    def surface_shares(self, eye: Eye, box: Box, step: int = 4) -> Mapping[str, float]:
        """What fills ``box`` of one eye's image at the eyes' current pose: per surface
        (named as :class:`GazeHit` names them; ``"surround"`` where a line of sight meets
        none), the share of the box's pixels, one in ``step`` each way, whose line of sight
        meets it first. Empty when the backend cannot tell (a robot's camera)."""
        return {}

    def provenance(self) -> Mapping[str, str]:
        """What a run records of what rendered its images (e.g. ``gl_renderer``: software GL
        must show), beside the versions; call after a render."""
        return {}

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
