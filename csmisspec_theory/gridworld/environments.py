"""The paper's environments: four 20 × 20 lava worlds and the goal-bias world (4.1, 4.4)."""

from __future__ import annotations

import numpy as np

from csmisspec_theory.gridworld.lava import generate_lava
from csmisspec_theory.gridworld.world import Gridworld

__all__ = ["GOAL_BIAS_SEED", "PAPER_SEEDS", "goal_bias_gridworld", "paper_gridworlds"]

PAPER_SEEDS: tuple[int, ...] = (0, 1, 2, 3)
"""Seeds of the four default worlds (the paper's maps are not published)."""

GOAL_BIAS_SEED: int = 276
"""Seed of the goal-bias world's lava (see :func:`goal_bias_gridworld`)."""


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
    nearly a horizon. The lava is :func:`~csmisspec_theory.gridworld.lava.generate_lava` on the
    10 × 10 grid with its default options (as for :func:`paper_gridworlds`) and
    ``numpy.random.default_rng(GOAL_BIAS_SEED)``, start and goal kept lava-free: a lava mass
    covers the diagonal and the upper right, with lava-free ground at the start and in the
    lower left.

    The properties SPEC §3 asks of this world, under the default prior and ``θ*``: every
    goal-ending master trajectory crosses lava (the least lava count is 3.93), staying at the
    lava-free start for the 10 moves is in the master set (it is optimal for
    ``w_lava = −1, w_alive = 0``) and, at ``−10 √½ ≈ −7.07``, it beats every goal-ending
    trajectory (the best earns ``2 − √½ (10 + 3.93) ≈ −7.85``), so the goal-bias tuple is B2. On
    a 20 × 20 grid with horizon 35 this is impossible (SPEC §3).

    How the seed was chosen: ``experiments/goal_bias_worlds.py`` scans the seeds 0–999 of this
    generator. 979 of them give worlds with the properties above, and 17 of those also show the
    paper's outcome (claim C8: ``ΔH < 0`` and regret ``> 0``); seed 276 is the one of the 17 with
    the most negative ``ΔH``. The paper's outcome is therefore a property of a designed world,
    not of a typical one (the paper does not publish its world either).

    Returns:
        A new :class:`Gridworld`, the same on every call.

    Examples:
        >>> world = goal_bias_gridworld()
        >>> world.shape, world.start, world.goal, world.horizon
        ((10, 10), (0, 0), (9, 9), 10)
        >>> float(world.lava[world.start]), float(world.lava[world.goal])
        (0.0, 0.0)
    """
    lava = generate_lava(
        (10, 10), rng=np.random.default_rng(GOAL_BIAS_SEED), clear=[(0, 0), (9, 9)]
    )
    return Gridworld(lava, horizon=10)
