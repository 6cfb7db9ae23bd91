"""The paper's environments: four 20 × 20 lava worlds and the goal-bias world (4.1, 4.4)."""

from __future__ import annotations

import numpy as np

from csmisspec_theory.gridworld.lava import generate_lava
from csmisspec_theory.gridworld.world import Gridworld

__all__ = ["GOAL_BIAS_BAND", "PAPER_SEEDS", "goal_bias_gridworld", "paper_gridworlds"]

PAPER_SEEDS: tuple[int, ...] = (0, 1, 2, 3)
"""Seeds of the four default worlds (the paper's maps are not published)."""

GOAL_BIAS_BAND: tuple[int, int] = (2, 8)
"""Rows ``[lo, hi)`` of the goal-bias world's lava band."""

_GOAL_BIAS_MIN_LAVA = 0.7


def paper_gridworlds() -> list[Gridworld]:
    """The four default 20 × 20 worlds of the randomised experiments (paper, Section 4.1).

    Each is :func:`~csmisspec_theory.gridworld.lava.generate_lava` on a 20 × 20 grid with its
    default options and ``numpy.random.default_rng(seed)`` for ``seed`` in
    :data:`PAPER_SEEDS`, with the start ``(0, 0)`` and goal ``(19, 19)`` kept lava-free, and
    horizon 35. The paper's own lava maps are not published, so these differ from its Fig. 2.

    Returns:
        Four new :class:`Gridworld` objects, the same on every call.

    Examples:
        >>> worlds = paper_gridworlds()
        >>> [w.shape for w in worlds], worlds[0].start, worlds[0].goal, worlds[0].horizon
        ([(20, 20), (20, 20), (20, 20), (20, 20)], (0, 0), (19, 19), 35)
    """
    worlds = []
    for seed in PAPER_SEEDS:
        lava = generate_lava((20, 20), rng=np.random.default_rng(seed), clear=[(0, 0), (19, 19)])
        worlds.append(Gridworld(lava, horizon=35))
    return worlds


def goal_bias_gridworld() -> Gridworld:
    r"""The fifth world, for the goal-bias experiment (paper, Section 4.4; SPEC §3).

    A 10 × 10 grid, start ``(0, 0)``, goal ``(9, 9)``, **horizon 10**: the goal is 9 moves away,
    nearly a horizon. Rows 2 to 7 (:data:`GOAL_BIAS_BAND`) are a full-width band of continuous
    lava with every value in ``[0.7, 1]`` (a blob-like pattern from
    :func:`~csmisspec_theory.gridworld.lava.generate_lava` with seed 4, rescaled); rows 0–1 and
    8–9 are lava-free, start and goal included.

    Why it works: a move changes the row by at most one, so every trajectory that reaches the
    goal enters each of the six band rows, collecting lava ``L ≥ 6 · 0.7 = 4.2``, and has
    ``T ≥ 9`` moves. Under the default ``θ* = (−√½, 2, −√½)`` its return is at most
    ``2 − √½ (T + L) ≤ 2 − 13.2 √½ ≈ −7.33``, while staying lava-free for the 10 moves (for
    instance at the start) earns ``−10 √½ ≈ −7.07``. Such a lava-free trajectory is optimal for
    the prior point ``w_lava = −1, w_alive = 0``, so it is in the master set. Hence the
    goal-bias tuple (``C_H`` = the goal-ending master trajectories, ``C_R`` = the whole master
    set) is class B2. On a 20 × 20 grid with horizon 35 this is impossible (SPEC §3).

    Returns:
        A new :class:`Gridworld`, the same on every call.

    Examples:
        >>> world = goal_bias_gridworld()
        >>> world.shape, world.start, world.goal, world.horizon
        ((10, 10), (0, 0), (9, 9), 10)
        >>> float(world.lava[2:8].min()) >= 0.7, float(world.lava[[0, 1, 8, 9]].max())
        (True, 0.0)
    """
    shape = (10, 10)
    lo, hi = GOAL_BIAS_BAND
    pattern = generate_lava(
        (hi - lo, shape[1]), rng=np.random.default_rng(4), peak=(0.2, 0.5), floor=0.0
    )
    span = float(pattern.max() - pattern.min())
    scaled = (pattern - pattern.min()) / span if span > 0 else np.zeros_like(pattern)
    lava = np.zeros(shape, dtype=np.float64)
    lava[lo:hi] = _GOAL_BIAS_MIN_LAVA + (1.0 - _GOAL_BIAS_MIN_LAVA) * scaled
    return Gridworld(lava, horizon=10, start=(0, 0), goal=(9, 9))
