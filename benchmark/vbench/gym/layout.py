"""The environment's observation layouts: :mod:`vbench.observation_layout` (public)."""

from __future__ import annotations

from vbench.observation_layout import Layout, LayoutKind, Observation, stereo

__all__ = ["Layout", "LayoutKind", "Observation", "stereo"]
