"""Ecosystem worlds by name: ``gymnasium:ENV-ID`` and ``minigrid:NAME``.

The names a sweep's ``world`` factor and the experiments accept:

* ``gymnasium:ID``: ``gymnasium.make(ID)`` read by
  :func:`~csmisspec_theory.worlds.ecosystem.toy_text.from_toy_text` (FrozenLake ids are made
  with ``is_slippery=False``, their deterministic variant), e.g. ``gymnasium:CliffWalking-v1``;
* ``minigrid:NAME``: ``gymnasium.make("MiniGrid-NAME-v0")`` read by
  :func:`~csmisspec_theory.worlds.ecosystem.minigrid.from_minigrid`, e.g.
  ``minigrid:LavaGapS7``.

Either may end in ``@SEED`` (``minigrid:LavaGapS7@3``): the seed of the environment's reset,
which draws MiniGrid's layout and Taxi's start (default 0).
"""

from __future__ import annotations

import importlib
from typing import Any

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, require
from csmisspec_theory.validation import as_int
from csmisspec_theory.worlds.tabular import TabularWorld

__all__ = ["ECOSYSTEM_WORLDS", "ecosystem_world", "is_ecosystem_name"]

ECOSYSTEM_WORLDS = (
    "gymnasium:FrozenLake-v1",
    "gymnasium:FrozenLake8x8-v1",
    "gymnasium:CliffWalking-v1",
    "gymnasium:Taxi-v4",
    "minigrid:LavaGapS5",
    "minigrid:LavaGapS6",
    "minigrid:LavaGapS7",
    "minigrid:LavaCrossingS9N1",
    "minigrid:LavaCrossingS9N2",
    "minigrid:LavaCrossingS9N3",
    "minigrid:DistShift1",
    "minigrid:DistShift2",
)
"""The worlds the issue names (any other toy-text id or MiniGrid lava name works too)."""

PREFIXES = ("gymnasium:", "minigrid:")

_WORLDS: dict[tuple[str, int, int | None], TabularWorld] = {}


def is_ecosystem_name(name: object) -> bool:
    """Whether ``name`` is a ``gymnasium:…`` or ``minigrid:…`` world name."""
    return isinstance(name, str) and name.startswith(PREFIXES)


def _make(env_id: str, **kwargs: Any) -> Any:
    gymnasium = importlib.import_module("gymnasium")
    try:
        return gymnasium.make(env_id, **kwargs)
    except gymnasium.error.Error as exc:
        raise InvalidArgumentError(f"gymnasium cannot make {env_id!r}: {exc}") from None


def ecosystem_world(name: str, *, seed: int = 0, horizon: int | None = None) -> TabularWorld:
    """The tabular world called ``name`` (cached: the same object for the same arguments).

    Args:
        name: ``gymnasium:ID`` or ``minigrid:NAME``, optionally ending in ``@SEED`` (see the
            module's docstring).
        seed: Seeds the environment's reset (start state, MiniGrid layout); a name's
            ``@SEED`` takes precedence.
        horizon: Most moves of an episode; ``None``: the adapter's default.

    Raises:
        InvalidTypeError: For a name that is not a string.
        InvalidArgumentError: For a name without a known prefix or an id gymnasium cannot make.
        MissingExtraError: When gymnasium (or minigrid) is not installed: the ``gym`` extra.
    """
    if not isinstance(name, str):
        raise InvalidTypeError(f"world name must be a string, got {name!r}")
    if not is_ecosystem_name(name):
        raise InvalidArgumentError(
            f"world name must start with 'gymnasium:' or 'minigrid:', got {name!r}"
        )
    base, at, tail = name.partition("@")
    if at:
        if not tail.isdigit():
            raise InvalidArgumentError(f"a world name's @SEED must be a whole number, got {name!r}")
        name, seed = base, int(tail)
    key = (name, as_int(seed, "seed"), None if horizon is None else as_int(horizon, "horizon"))
    if key in _WORLDS:
        return _WORLDS[key]
    require("gymnasium", "gym", f"the world {name}")
    prefix, _, env_name = name.partition(":")
    if prefix == "gymnasium":
        from csmisspec_theory.worlds.ecosystem.toy_text import from_toy_text

        kwargs = {"is_slippery": False} if env_name.startswith("FrozenLake") else {}
        env = _make(env_name, **kwargs)
        world = from_toy_text(env, horizon=horizon, seed=seed, name=f"{name} (seed {seed})")
    else:
        require("minigrid", "gym", f"the world {name}")
        from csmisspec_theory.worlds.ecosystem.minigrid import from_minigrid

        importlib.import_module("minigrid")  # registers the MiniGrid-… ids
        env = _make(f"MiniGrid-{env_name}-v0")
        world = from_minigrid(env, seed=seed, horizon=horizon, name=f"{name} (seed {seed})")
    env.close()
    _WORLDS[key] = world
    return world
