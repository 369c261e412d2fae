"""Vergence and version onto two eye pan joints, and back.

With REP 103 axes (z up, a positive pan turns an eye to its left), converging turns the
left eye right and the right eye left: ``left = version - vergence / 2`` and
``right = version + vergence / 2``; ``pan_sign = -1`` flips both. As the ``icub``
backend holds version while it moves vergence, the version stays at ``version_deg``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class EyeSplit:
    """The vergence/version split of one head (angles in degrees)."""

    pan_sign: int = 1
    version_deg: float = 0.0

    def pans(self, vergence_deg: float) -> tuple[float, float]:
        """(left, right) pan joint positions for ``vergence_deg`` at the held version."""
        half = vergence_deg / 2.0
        return (self.pan_sign * (self.version_deg - half),
                self.pan_sign * (self.version_deg + half))

    def vergence(self, left_deg: float, right_deg: float) -> float:
        """The vergence the two pan positions make."""
        return self.pan_sign * (right_deg - left_deg)

    def vergence_range(self, eye_min_deg: float, eye_max_deg: float) -> tuple[float, float]:
        """The vergences whose two pans both stay within the joints' limits.

        The pans are ``centre -+ vergence / 2`` (centre: the signed version): both within
        [eye_min, eye_max] bounds the vergence by twice the room on either side.
        """
        centre = self.pan_sign * self.version_deg
        room = min(eye_max_deg - centre, centre - eye_min_deg)
        return (-2.0 * room, 2.0 * room)
