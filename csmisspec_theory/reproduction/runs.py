"""Runs of the paper's experiments over worlds: randomised classes and goal bias (SPEC §4)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES, MisspecificationClass
from csmisspec_theory.core.results import EvaluationBatch
from csmisspec_theory.core.sampling import IndexPair, sample_class_tuples
from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.reproduction.setup import WorldSetup, evaluate_setup, pair_masks
from csmisspec_theory.validation import TIE_TOL

__all__ = [
    "GoalBiasWorldCheck",
    "RandomizedRun",
    "check_goal_bias_world",
    "goal_bias_tuple",
    "run_randomized",
]

BoolArray = npt.NDArray[np.bool_]
FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class RandomizedRun:
    """Tuples of every class drawn in several worlds, and their evaluation.

    Attributes:
        setups: The worlds.
        pairs: ``pairs[w][code]``: the index tuples of class ``code`` in world ``w``.
        results: ``results[w]``: the evaluation of world ``w``'s tuples, in the order of the
            classes then the tuples.
        labels: ``labels[w]``: the class of each evaluated tuple of world ``w``.
    """

    setups: list[WorldSetup]
    pairs: list[dict[MisspecificationClass, list[IndexPair]]]
    results: list[EvaluationBatch]
    labels: list[list[MisspecificationClass]]

    def pooled(self, attr: str, cls: MisspecificationClass | str) -> FloatArray:
        """A measure (``"entropy_change"``, ``"regret"``, …) of class ``cls``, pooled over worlds.

        The worlds' values are concatenated in world order.
        """
        parts = [getattr(r, attr)[r.where(cls)] for r in self.results]
        return np.concatenate(parts) if parts else np.zeros(0)


def run_randomized(
    setups: Sequence[WorldSetup],
    beta: float,
    rng: np.random.Generator,
    *,
    per_class: int,
    classes: Sequence[MisspecificationClass] = PAPER_CLASSES,
    a2: Literal["mirror", "independent"] = "mirror",
    a3: Literal["independent", "symmetric"] = "independent",
    keep_probs: bool = True,
    method: Literal["sequential", "vectorised"] = "sequential",
) -> RandomizedRun:
    """Draw ``per_class`` tuples of each class in each world and evaluate them.

    ``method`` is the sampler's (:func:`~csmisspec_theory.core.sampling.sample_tuples`): the
    paper run draws sequentially, the large run vectorised.

    Worlds are processed in order, each drawing from the same ``rng``, so the whole run is a
    deterministic function of the generator's seed.
    """
    if per_class < 1:
        raise InvalidArgumentError(f"per_class must be at least 1, got {per_class}")
    all_pairs: list[dict[MisspecificationClass, list[IndexPair]]] = []
    results: list[EvaluationBatch] = []
    labels: list[list[MisspecificationClass]] = []
    for setup in setups:
        drawn = sample_class_tuples(
            setup.values,
            rng,
            per_class=per_class,
            classes=classes,
            a2=a2,
            a3=a3,
            tol=TIE_TOL,
            method=method,
        )
        flat = [p for m in drawn for p in drawn[m]]
        lab = [m for m in drawn for _ in drawn[m]]
        r, h = pair_masks(flat, len(setup.master))
        res = evaluate_setup(setup, r, h, beta, keep_probs=keep_probs)
        if res.classification.classes() != lab:
            raise AssertionError("a sampled tuple does not have its class")  # internal invariant
        all_pairs.append(drawn)
        results.append(res)
        labels.append(lab)
    return RandomizedRun(list(setups), all_pairs, results, labels)


def goal_bias_tuple(setup: WorldSetup) -> tuple[BoolArray, BoolArray]:
    """The goal-bias tuple of paper Section 4.4, as ``(1, n)`` masks ``(robot, human)``.

    ``C_H`` = the master trajectories that end at the goal, ``C_R`` = the whole master set.

    Raises:
        InvalidArgumentError: When no master trajectory ends at the goal.
    """
    human = np.array([[t.ends_at_goal for t in setup.master]])
    if not human.any():
        raise InvalidArgumentError("no master-set trajectory ends at the goal; goal bias needs one")
    return np.ones_like(human), human


@dataclass(frozen=True)
class GoalBiasWorldCheck:
    """How a world measures up to SPEC §3's requirements for the goal-bias experiment.

    Built by :func:`check_goal_bias_world`. The requirements: start and goal lava-free; every
    goal-ending master trajectory crosses substantial lava (a lava count of at least 1); the
    master set holds a lava-free trajectory that does not end at the goal; and under ``θ*`` the
    best such trajectory beats every goal-ending one (so the goal-bias tuple is B2).

    Attributes:
        ends_clear: Whether the start and the goal cells are lava-free.
        goal_ending: How many master trajectories end at the goal.
        min_goal_lava: The least lava count among them (``inf`` when there are none).
        lava_free: How many master trajectories are lava-free and do not end at the goal.
        margin: The best true return among those lava-free trajectories minus the best among
            the goal-ending ones (``-inf`` when there is no lava-free one, ``inf`` when there is
            no goal-ending one).
    """

    ends_clear: bool
    goal_ending: int
    min_goal_lava: float
    lava_free: int
    margin: float

    @property
    def ok(self) -> bool:
        """Whether every requirement holds (the margin must exceed the tie tolerance)."""
        return (
            self.ends_clear
            and self.goal_ending > 0
            and self.min_goal_lava >= 1.0
            and self.lava_free > 0
            and self.margin > TIE_TOL
        )


def check_goal_bias_world(setup: WorldSetup) -> GoalBiasWorldCheck:
    """Check a world against SPEC §3's requirements for the goal-bias experiment.

    Use it to design a fifth world of your own: a world that passes makes the goal-bias tuple
    (:func:`goal_bias_tuple`) class B2 with a lava-free alternative the biased human ignores.

    Args:
        setup: The world with its master set and true returns (:func:`setup_world`).

    Returns:
        The measured properties; ``.ok`` says whether all hold.

    Examples:
        >>> import csmisspec_theory as cs
        >>> from csmisspec_theory.reproduction import setup_world
        >>> prior = cs.circle_prior()
        >>> setup = setup_world("fifth", cs.goal_bias_gridworld(), prior, cs.default_theta_star())
        >>> check = check_goal_bias_world(setup)
        >>> check.ok, check.goal_ending, check.lava_free, round(check.min_goal_lava, 2)
        (True, 4, 1, 3.93)
    """
    world = setup.world
    goal = np.array([t.ends_at_goal for t in setup.master], dtype=bool)
    lava = setup.features[:, 0]
    free = ~goal & (lava == 0.0)
    best_free = float(setup.values[free].max()) if free.any() else -math.inf
    best_goal = float(setup.values[goal].max()) if goal.any() else -math.inf
    return GoalBiasWorldCheck(
        ends_clear=bool(world.lava[world.start] == 0.0 and world.lava[world.goal] == 0.0),
        goal_ending=int(goal.sum()),
        min_goal_lava=float(lava[goal].min()) if goal.any() else math.inf,
        lava_free=int(free.sum()),
        margin=best_free - best_goal if free.any() else -math.inf,
    )
