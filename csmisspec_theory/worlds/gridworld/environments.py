"""The paper's environments: four 20 × 20 lava worlds and the goal-bias world (4.1, 4.4)."""

from __future__ import annotations

import numpy as np

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_int
from csmisspec_theory.worlds.gridworld.lava import generate_lava
from csmisspec_theory.worlds.gridworld.world import Gridworld

__all__ = [
    "GOAL_BIAS_SEED",
    "PAPER_SEEDS",
    "goal_bias_gridworld",
    "paper_gridworlds",
    "seeded_gridworld",
]

PAPER_SEEDS: tuple[int, ...] = (0, 1, 2, 3)
"""Seeds of the four default worlds (the paper's maps are not published)."""

GOAL_BIAS_SEED: int = 276
"""Seed of the goal-bias world's lava (see :func:`goal_bias_gridworld`)."""


def seeded_gridworld(
    seed: int, shape: tuple[int, int] = (20, 20), *, horizon: int = 35
) -> Gridworld:
    """A world of the package's lava generator: the recipe of every built-in world.

    :func:`~csmisspec_theory.worlds.gridworld.lava.generate_lava` on ``shape`` with its default
    options and ``numpy.random.default_rng(seed)``, the start ``(0, 0)`` and the goal (the lower
    right corner) kept lava-free. :func:`paper_gridworlds` are seeds 0–3 at 20 × 20 with horizon
    35, :func:`goal_bias_gridworld` is seed :data:`GOAL_BIAS_SEED` at 10 × 10 with horizon 10.

    Args:
        seed: The generator's seed, ``≥ 0``.
        shape: ``(H, W)``; the start and the goal must differ.
        horizon: The episode length, ``≥ 1``.

    Returns:
        A new :class:`Gridworld`, the same for the same arguments.

    Raises:
        InvalidArgumentError: For a negative seed, a non-positive size or horizon, or a
            one-cell grid.

    Examples:
        >>> world = seeded_gridworld(0)
        >>> bool((world.lava == paper_gridworlds()[0].lava).all())
        True
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidArgumentError(f"seed must be a non-negative integer, got {seed!r}")
    if not isinstance(shape, tuple | list) or len(shape) != 2:
        raise InvalidTypeError(f"shape must be a pair (H, W) of integers, got {shape!r}")
    rows, cols = as_int(shape[0], "shape[0] (H)"), as_int(shape[1], "shape[1] (W)")
    lava = generate_lava(
        shape, rng=np.random.default_rng(int(seed)), clear=[(0, 0), (rows - 1, cols - 1)]
    )
    return Gridworld(lava, horizon=horizon)


def paper_gridworlds() -> list[Gridworld]:
    """The four default 20 × 20 worlds of the randomised experiments (paper, Section 4.1).

    Each is :func:`seeded_gridworld` for ``seed`` in :data:`PAPER_SEEDS`: the lava generator's
    default options on a 20 × 20 grid, the start ``(0, 0)`` and goal ``(19, 19)`` kept
    lava-free, horizon 35. The paper's own lava maps are not published, so these differ from
    its Fig. 2.

    Returns:
        Four new :class:`Gridworld` objects, the same on every call.

    Examples:
        >>> worlds = paper_gridworlds()
        >>> [w.shape for w in worlds], worlds[0].start, worlds[0].goal, worlds[0].horizon
        ([(20, 20), (20, 20), (20, 20), (20, 20)], (0, 0), (19, 19), 35)
    """
    return [seeded_gridworld(seed) for seed in PAPER_SEEDS]


def goal_bias_gridworld() -> Gridworld:
    r"""The fifth world, for the goal-bias experiment (paper, Section 4.4; SPEC §3).

    A 10 × 10 grid, start ``(0, 0)``, goal ``(9, 9)``, **horizon 10**: the goal is 9 moves away,
    nearly a horizon. The lava is :func:`seeded_gridworld` with seed :data:`GOAL_BIAS_SEED`: the
    generator's default options, as for :func:`paper_gridworlds`. A lava mass covers the
    diagonal and the upper right; the start cell is lava-free (its neighbours are not), and so
    is the ground in the bottom centre.

    The properties SPEC §3 asks of this world, under the default prior and ``θ*``:

    * every goal-ending master trajectory crosses lava (the least lava count is 3.93);
    * staying at the lava-free start for the 10 moves is in the master set (it is optimal, for
      instance, for ``w_lava = −1, w_alive = 0``);
    * at ``−10 √½ ≈ −7.07`` it beats every goal-ending trajectory. The best of those is not the
      9-move diagonal (lava 5.80) but a 10-move path that steps down once, runs diagonally one
      row below the main diagonal and ends with a step east (lava 3.93); it earns
      ``2 − √½ (10 + 3.93) ≈ −7.85``.

    So the goal-bias tuple is B2. On a 20 × 20 grid with horizon 35 this is impossible (SPEC §3).

    How the seed was chosen: by a search over the generator's seeds 0–999 for claim C8 as SPEC
    states it (``ΔH < 0`` and regret ``> 0``), taking the seed with the most negative ``ΔH``;
    ``experiments/goal_bias_worlds.py`` repeats that search. 979 of the seeds give worlds with the
    properties above and 17 of those show C8, so the outcome belongs to a world chosen for it,
    not to a typical one (the paper does not publish its world either). Under the sign reading
    that explains claim C4 (the paper computing ``H(B_R) − H(B_H)``), the paper's ``ΔH`` would be
    positive in our convention, as in 958 of the 979 worlds; see the reproduction page.

    Returns:
        A new :class:`Gridworld`, the same on every call.

    Examples:
        >>> world = goal_bias_gridworld()
        >>> world.shape, world.start, world.goal, world.horizon
        ((10, 10), (0, 0), (9, 9), 10)
        >>> float(world.lava[world.start]), float(world.lava[world.goal])
        (0.0, 0.0)
    """
    return seeded_gridworld(GOAL_BIAS_SEED, (10, 10), horizon=10)
