"""Worlds from the ecosystem: gymnasium toy text and MiniGrid in, gymnasium environments out.

* :func:`from_toy_text`: a gymnasium environment with a deterministic table ``P`` (FrozenLake
  with ``is_slippery=False``, CliffWalking, Taxi) as a
  :class:`~csmisspec_theory.worlds.tabular.TabularWorld`, with a documented feature map;
* :func:`from_minigrid`: a MiniGrid lava layout (LavaGap, LavaCrossing, DistShift) as the exact
  tabular abstraction over ``(x, y, direction)``;
* :func:`ecosystem_world`: either, by name (``gymnasium:CliffWalking-v1``,
  ``minigrid:LavaGapS7``);
* :func:`as_gymnasium_env`: any of the package's worlds as a ``gymnasium.Env`` (gymnasium is
  imported on first use).

The adapters read the environments' own objects; gymnasium and minigrid are imported only when
an environment is made by name (the ``gym`` extra).
"""

from __future__ import annotations

from csmisspec_theory.worlds.ecosystem.gym_env import as_gymnasium_env
from csmisspec_theory.worlds.ecosystem.minigrid import (
    MINIGRID_ACTIONS,
    MINIGRID_FEATURES,
    from_minigrid,
)
from csmisspec_theory.worlds.ecosystem.names import (
    ECOSYSTEM_WORLDS,
    ecosystem_world,
    is_ecosystem_name,
)
from csmisspec_theory.worlds.ecosystem.toy_text import (
    FeatureMap,
    default_horizon,
    feature_map_for,
    from_toy_text,
)

__all__ = [
    "ECOSYSTEM_WORLDS",
    "MINIGRID_ACTIONS",
    "MINIGRID_FEATURES",
    "FeatureMap",
    "as_gymnasium_env",
    "default_horizon",
    "ecosystem_world",
    "feature_map_for",
    "from_minigrid",
    "from_toy_text",
    "is_ecosystem_name",
]
