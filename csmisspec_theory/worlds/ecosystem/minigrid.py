r"""Tabular worlds from MiniGrid's lava environments (LavaGap, LavaCrossing, DistShift).

MiniGrid's lava worlds are the paper's idea (reach the goal, avoid lava) in the suite reward
learners already use. :func:`from_minigrid` builds the exact tabular abstraction of one layout:

* **states**: ``(x, y, direction)`` for every cell that is not a wall, ``direction`` MiniGrid's
  ``0 = right, 1 = down, 2 = left, 3 = up``; the labels are kept in
  :attr:`~csmisspec_theory.worlds.tabular.TabularWorld.state_labels`;
* **actions**: MiniGrid's own first three, ``0 = left`` and ``1 = right`` (turn in place),
  ``2 = forward`` (move one cell ahead unless a wall is there); the others (pick up, drop,
  toggle, done) change nothing in these worlds and are left out;
* **features** of the state entered ``(lava, goal, alive)``: entering lava or the goal ends the
  episode (MiniGrid terminates there), and every move costs ``alive``;
* the **layout** is the one ``env.reset(seed=seed)`` draws (LavaGap's gap and LavaCrossing's
  rivers depend on the seed; DistShift's do not).

MiniGrid's own reward, ``1 − 0.9 · t / max_steps`` on reaching the goal at step ``t`` and 0
otherwise, is ``goal · (1 − 0.9 · alive / max_steps)`` of a trajectory's features (not linear in
them; the tests replay episodes through ``env.step`` and check it).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_int
from csmisspec_theory.worlds.ecosystem.toy_text import default_horizon
from csmisspec_theory.worlds.tabular import TabularWorld

__all__ = ["MINIGRID_ACTIONS", "MINIGRID_FEATURES", "from_minigrid"]

MINIGRID_ACTIONS = ("left", "right", "forward")
"""The actions of the abstraction: MiniGrid's action numbers 0, 1 and 2."""

MINIGRID_FEATURES = ("lava", "goal", "alive")
"""The features of a state: lava, goal, and 1 for every move."""

_DIRECTIONS = ((1, 0), (0, 1), (-1, 0), (0, -1))  # MiniGrid's DIR_TO_VEC, (dx, dy)
_PASSABLE = {"lava", "goal", "floor"}


def _cells(grid: Any) -> dict[tuple[int, int], str]:
    """``(x, y) -> type`` of every cell that is not a wall (``"empty"`` for an empty cell)."""
    cells = {}
    for y in range(grid.height):
        for x in range(grid.width):
            obj = grid.get(x, y)
            kind = "empty" if obj is None else str(obj.type)
            if kind == "wall":
                continue
            if kind != "empty" and kind not in _PASSABLE:
                raise InvalidArgumentError(
                    f"cell ({x}, {y}) holds a {kind}; only empty, floor, lava, goal and wall "
                    "cells have a tabular abstraction here"
                )
            cells[(x, y)] = kind
    return cells


def from_minigrid(
    env: Any, *, seed: int = 0, horizon: int | None = None, name: str | None = None
) -> TabularWorld:
    """The tabular world of a MiniGrid environment's layout under ``seed``.

    Args:
        env: A MiniGrid environment (wrapped or not), e.g.
            ``gymnasium.make("MiniGrid-LavaGapS7-v0")``.
        seed: Seeds ``env.reset``, which draws the layout and the agent's start.
        horizon: Most moves of an episode; ``None``: twice the fewest moves to the goal
            (:func:`~csmisspec_theory.worlds.ecosystem.toy_text.default_horizon`).
        name: A label; ``None``: the environment's id and seed.

    Returns:
        The :class:`~csmisspec_theory.worlds.tabular.TabularWorld` with state labels
        ``(x, y, direction)``.

    Raises:
        InvalidTypeError: For an environment without a MiniGrid grid.
        InvalidArgumentError: For a layout with objects other than walls, floor, lava and goal.
    """
    raw = getattr(env, "unwrapped", env)
    if not hasattr(raw, "grid") or not hasattr(raw, "agent_dir"):
        raise InvalidTypeError(f"env must be a MiniGrid environment, got {type(raw).__name__}")
    env.reset(seed=as_int(seed, "seed"))
    cells = _cells(raw.grid)
    labels = [(x, y, d) for (x, y) in cells for d in range(4)]
    index = {label: i for i, label in enumerate(labels)}
    nxt = np.zeros((len(labels), 3), dtype=np.intp)
    for i, (x, y, d) in enumerate(labels):
        dx, dy = _DIRECTIONS[d]
        ahead = (x + dx, y + dy)
        nxt[i] = (
            index[(x, y, (d - 1) % 4)],
            index[(x, y, (d + 1) % 4)],
            index[(*ahead, d)] if ahead in cells else i,
        )
    kinds = [cells[(x, y)] for x, y, _ in labels]
    feats = np.array([[k == "lava", k == "goal", 1.0] for k in kinds], dtype=np.float64)
    terminal = feats[:, 0].astype(bool) | feats[:, 1].astype(bool)
    start = index[(int(raw.agent_pos[0]), int(raw.agent_pos[1]), int(raw.agent_dir))]
    if horizon is None:
        horizon = default_horizon(nxt, feats[nxt][:, :, 1], terminal, start)
    spec = getattr(env, "spec", None)
    label = name or f"{getattr(spec, 'id', type(raw).__name__)} (seed {seed})"
    return TabularWorld(nxt, feats, terminal, start, horizon, MINIGRID_FEATURES,
                        MINIGRID_ACTIONS, label, tuple(labels))  # fmt: skip
