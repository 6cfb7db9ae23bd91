"""A world prepared for experiments: its master set, prior, θ* and the pipeline's problem.

A world owns its set-up (STYLE: "a world owns its set-up"): every client (the paper's
reproduction, the experiments, the sweeps) builds it here, for any world the package has: the
lava :class:`~csmisspec_theory.worlds.gridworld.Gridworld` and any
:class:`~csmisspec_theory.worlds.tabular.TabularWorld` (gymnasium and MiniGrid environments
become tabular worlds through :mod:`csmisspec_theory.worlds.ecosystem`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.pipeline import ChoiceProblem
from csmisspec_theory.core.sampling import IndexPair
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.worlds.gridworld import Gridworld, master_choice_set, planner_for
from csmisspec_theory.worlds.gridworld.world import check_thetas
from csmisspec_theory.worlds.tabular import (
    TabularWorld,
    check_tabular_thetas,
    tabular_master_choice_set,
    tabular_planner_for,
)

__all__ = ["World", "WorldSetup", "pair_masks", "setup_from_master", "setup_world"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

World = Gridworld | TabularWorld
"""The worlds a set-up accepts."""


@dataclass(frozen=True, eq=False)
class WorldSetup:
    """A world with its master set under a prior and true parameters.

    Attributes:
        name: A label for tables (``"world 0"`` …).
        world: The world, a :data:`World` (typed ``Any`` so that a client that set up a
            gridworld reads its grid attributes without narrowing the type).
        master: The master choice set ``C_M``, in prior order.
        problem: The evaluation pipeline's problem for demonstrations over the master set.
    """

    name: str
    world: Any
    master: list[Any]
    problem: ChoiceProblem

    @property
    def features(self) -> FloatArray:
        """Feature matrix of the master set, ``(n, d)``."""
        return np.stack([t.features for t in self.master])

    @property
    def values(self) -> FloatArray:
        """True returns ``θ*·φ`` of the master set, ``(n,)``."""
        return self.problem.true_values

    @property
    def theta_star(self) -> FloatArray:
        """The true parameters, ``(d,)``."""
        return self.problem.theta_star

    def head(self, n: int) -> WorldSetup:
        """The same world restricted to its first ``n`` master elements."""
        return setup_from_master(self.name, self.world, self.master[:n], self.problem.prior,
                                 self.theta_star)  # fmt: skip


def _check(world: object, prior: object) -> World:
    if not isinstance(world, Gridworld | TabularWorld):
        raise InvalidTypeError(
            f"world must be a Gridworld or a TabularWorld, got {type(world).__name__}"
        )
    if not isinstance(prior, Prior):
        raise InvalidTypeError(f"prior must be a Prior, got {type(prior).__name__}")
    dim = 3 if isinstance(world, Gridworld) else world.dim
    if prior.dim != dim:
        raise InvalidArgumentError(
            f"prior parameters must have dimension {dim} (the world's features), got {prior.dim}"
        )
    return world


def setup_from_master(
    name: str, world: World, master: Sequence[Any], prior: Prior, theta_star: npt.ArrayLike
) -> WorldSetup:
    """A set-up over a given master list (for instance a prefix of the master set).

    The grounding of demonstrations is the identity, so the problem is ``U = Φ θᵀ`` over the
    prior's grid, the true values ``θ*·φ`` and the world's exact planner.

    Raises:
        InvalidTypeError: For a world that is neither a gridworld nor a tabular world, or a
            prior that is not a :class:`~csmisspec_theory.core.beliefs.Prior`.
        InvalidArgumentError: For an empty master list, or a prior or ``theta_star`` whose
            dimension is not the world's feature count.
    """
    w = _check(world, prior)
    items = list(master)
    if not items:
        raise InvalidArgumentError("master is empty; it must hold at least one trajectory")
    features = np.stack([traj.features for traj in items])
    if isinstance(w, Gridworld):
        t_star = check_thetas(theta_star, "theta_star", single=True)[0]
        planner: Any = planner_for(w)
    else:
        if np.ndim(theta_star) != 1:
            raise InvalidArgumentError(
                f"theta_star must have shape ({w.dim},), got shape {np.shape(theta_star)}"
            )
        t_star = check_tabular_thetas(w, theta_star, "theta_star")[0]
        planner = tabular_planner_for(w)
    problem = ChoiceProblem.linear(features, prior, t_star, planner, elements=items)
    return WorldSetup(name, w, items, problem)


def setup_world(name: str, world: World, prior: Prior, theta_star: npt.ArrayLike) -> WorldSetup:
    """Compute the master set of ``world`` under ``prior`` and the pipeline's problem over it.

    Args:
        name: A label for tables.
        world: A :class:`~csmisspec_theory.worlds.gridworld.Gridworld` or a
            :class:`~csmisspec_theory.worlds.tabular.TabularWorld`.
        prior: The prior; its dimension is the world's feature count.
        theta_star: The true parameters ``(d,)``.

    Returns:
        The :class:`WorldSetup`.

    Raises:
        InvalidTypeError: For a world or prior of the wrong type.
        InvalidArgumentError: For dimensions that do not match.

    Examples:
        >>> import csmisspec_theory as cs
        >>> world, prior = cs.paper_gridworlds()[0], cs.circle_prior()
        >>> s = setup_world("w", world, prior, cs.default_theta_star())
        >>> len(s.master), s.values.shape
        (9, (9,))
    """
    w = _check(world, prior)
    if isinstance(w, Gridworld):
        master: list[Any] = list(master_choice_set(w, prior))
    else:
        master = list(tabular_master_choice_set(w, prior))
    return setup_from_master(name, w, master, prior, theta_star)


def pair_masks(pairs: Sequence[IndexPair], n: int) -> tuple[BoolArray, BoolArray]:
    """``(robot, human)`` membership masks ``(P, n)`` of index pairs over a master set of ``n``.

    Examples:
        >>> r, h = pair_masks([((0,), (0, 1))], 3)
        >>> r.tolist(), h.tolist()
        ([[True, False, False]], [[True, True, False]])
    """
    r = np.zeros((len(pairs), n), dtype=bool)
    h = np.zeros((len(pairs), n), dtype=bool)
    for i, (a, b) in enumerate(pairs):
        r[i, list(a)] = True
        h[i, list(b)] = True
    return r, h
