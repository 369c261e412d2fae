"""vbench as a Gymnasium environment: ``gymnasium.make("vbench/Vergence-v0")``.

Importing this module registers the environments (:func:`register_envs`): the clean
condition and one variant per insult level of the paper (docs/gym.md). Gymnasium 1.x
loads no plugins by itself: ``import vbench.gym`` first, or name the module in the id,
``gymnasium.make("vbench.gym:vbench/Vergence-v0")``.
"""

from __future__ import annotations

from vbench.gym.env import MAX_ACTION_DEG, VergenceEnv
from vbench.gym.variants import ENV_IDS, PAPER_INSULTS, register_envs
from vbench.observation_layout import Layout, stereo

__all__ = ["ENV_IDS", "MAX_ACTION_DEG", "PAPER_INSULTS", "Layout", "VergenceEnv",
           "register_envs", "stereo"]

register_envs()
