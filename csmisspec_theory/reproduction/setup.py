"""A world prepared for experiments: its master set, the pipeline's problem, pair masks."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.pipeline import ChoiceProblem
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.sampling import IndexPair
from csmisspec_theory.feedback.demonstration import demonstration_problem, evaluate_paper_setting
from csmisspec_theory.worlds.gridworld import Gridworld, Trajectory, master_choice_set

__all__ = ["WorldSetup", "evaluate_setup", "pair_masks", "setup_world"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class WorldSetup:
    """A world with its master set under a prior and true parameters.

    Attributes:
        name: A label for tables (``"world 0"`` …).
        world: The gridworld.
        master: The master choice set ``C_M``, in prior order.
        problem: The evaluation pipeline's problem for demonstrations over the master set.
    """

    name: str
    world: Gridworld
    master: list[Trajectory]
    problem: ChoiceProblem

    @property
    def features(self) -> FloatArray:
        """Feature matrix of the master set, ``(n, 3)``."""
        return np.stack([t.features for t in self.master])

    @property
    def values(self) -> FloatArray:
        """True returns ``θ*·φ`` of the master set, ``(n,)``."""
        return self.problem.true_values

    @property
    def theta_star(self) -> FloatArray:
        """The true parameters, ``(3,)``."""
        return self.problem.theta_star

    def head(self, n: int) -> WorldSetup:
        """The same world restricted to its first ``n`` master elements."""
        return setup_from_master(self.name, self.world, self.master[:n], self.problem.prior,
                                 self.theta_star)  # fmt: skip


def setup_from_master(
    name: str,
    world: Gridworld,
    master: Sequence[Trajectory],
    prior: Prior,
    theta_star: npt.ArrayLike,
) -> WorldSetup:
    """A setup over a given master list (for instance a prefix of the master set)."""
    items = list(master)
    return WorldSetup(name, world, items, demonstration_problem(world, items, prior, theta_star))


def setup_world(name: str, world: Gridworld, prior: Prior, theta_star: npt.ArrayLike) -> WorldSetup:
    """Compute the master set of ``world`` and the pipeline's problem over it.

    Examples:
        >>> import csmisspec_theory as cs
        >>> world, prior = cs.paper_gridworlds()[0], cs.circle_prior()
        >>> s = setup_world("w", world, prior, cs.default_theta_star())
        >>> len(s.master), s.values.shape
        (9, (9,))
    """
    return setup_from_master(name, world, master_choice_set(world, prior), prior, theta_star)


def evaluate_setup(
    setup: WorldSetup,
    robot: BoolArray,
    human: BoolArray,
    beta: float,
    *,
    keep_probs: bool = True,
) -> EvaluationBatch:
    """Evaluate tuples given as masks over the setup's master set, in the paper's setting.

    The optimal human and the Boltzmann robot with ``beta`` on both sides, ``tol = 1e-9``
    (:func:`~csmisspec_theory.core.pipeline.evaluate`).
    """
    return evaluate_paper_setting(setup.problem, robot, human, beta, keep_probs=keep_probs)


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
