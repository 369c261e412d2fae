"""The environment's observation layouts: :mod:`vbench.observation_layout` (public)."""

from __future__ import annotations

from vbench.observation_layout import Kind, Layout, Observation, stereo

__all__ = ["Kind", "Layout", "Observation", "stereo"]
