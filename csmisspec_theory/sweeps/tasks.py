"""A sweep's tasks: the grid planned into chunks, each a seeded, batched evaluation.

A *task* is one chunk of one cell: ``count`` tuples of the cell's class, drawn and evaluated in
one batched call (:func:`compute_task`: one :func:`~csmisspec_theory.core.sampling.sample_tuples`
and one :func:`~csmisspec_theory.feedback.demonstration.evaluate_paper_setting`, so every tuple goes
through :func:`~csmisspec_theory.core.pipeline.evaluate`). A task's generator is a
``numpy.random.SeedSequence`` keyed by the factors that decide its draw (see
:mod:`~csmisspec_theory.sweeps.run`).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import PAPER_CLASSES
from csmisspec_theory.core.sampling import sample_tuples
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.sweeps.config import ARMS, SweepConfig, World
from csmisspec_theory.validation import TIE_TOL, as_int, check_beta, check_instance, check_size
from csmisspec_theory.worlds.ecosystem.names import is_ecosystem_name
from csmisspec_theory.worlds.gridworld import PAPER_SEEDS
from csmisspec_theory.worlds.gridworld.prior import MAX_PRIOR_POINTS

__all__ = ["Columns", "TaskSpec", "compute_task", "plan_tasks"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
Columns = dict[str, npt.NDArray[Any]]


@dataclass(frozen=True)
class TaskSpec:
    """One task: a chunk of one cell, self-contained (a worker needs nothing else).

    Attributes:
        key: The task's identity, 16 hex digits (its file is ``part-<key>.parquet``).
        world: The world's label in the results (``"world 0"`` or the lava file as configured).
        paper_world: The paper world's index, or ``None`` for a lava world.
        lava: A lava world's grid ``(H, W)`` as nested tuples, or ``None``.
        ecosystem: An ecosystem world's name (``minigrid:LavaGapS7``), or ``None``.
        cls: The class code.
        beta: The rationality ``β_R`` the robot's inference assumes.
        beta_h: The human's ``β_H`` (``inf``: the optimal human).
        arm: The robot arm (:data:`~csmisspec_theory.sweeps.config.ARMS`).
        k: The circle prior's size.
        seed: The replicate seed.
        chunk: The chunk's index within its cell.
        start: The cell-wide index of the chunk's first tuple.
        count: How many tuples the task draws and evaluates.
        setting: The world generator and conventions
            (:mod:`~csmisspec_theory.sweeps.sensitivity`); ``"paper"``: the defaults.
    """

    key: str
    world: str
    paper_world: int | None
    lava: tuple[tuple[float, ...], ...] | None
    cls: str
    beta: float
    beta_h: float
    arm: str
    k: int
    seed: int
    chunk: int
    start: int
    count: int
    ecosystem: str | None = None
    setting: str = "paper"

    def __post_init__(self) -> None:
        for name in ("key", "world"):
            if not isinstance(getattr(self, name), str):
                raise InvalidTypeError(f"TaskSpec.{name} must be a string")
        given = [x is not None for x in (self.paper_world, self.lava, self.ecosystem)]
        if sum(given) != 1:
            raise InvalidArgumentError("TaskSpec needs exactly one of paper_world, lava, ecosystem")
        if self.ecosystem is not None and not is_ecosystem_name(self.ecosystem):
            raise InvalidArgumentError(
                f"TaskSpec.ecosystem is not a world name: {self.ecosystem!r}"
            )
        if self.paper_world is not None:
            check_size(self.paper_world, "TaskSpec.paper_world", low=0, limit=len(PAPER_SEEDS) - 1)
        elif self.ecosystem is None and not isinstance(self.lava, tuple):
            raise InvalidTypeError("TaskSpec.lava must be a grid as nested tuples")
        if not isinstance(self.cls, str) or self.cls not in [str(c) for c in PAPER_CLASSES]:
            raise InvalidArgumentError(f"TaskSpec.cls must be a paper class, got {self.cls!r:.40}")
        if not isinstance(self.arm, str):
            raise InvalidArgumentError(f"TaskSpec.arm must be one of {' '.join(ARMS)}")
        check_beta(self.beta, "TaskSpec.beta")
        check_beta(self.beta_h, "TaskSpec.beta_h")
        if self.arm not in ARMS:
            raise InvalidArgumentError(f"TaskSpec.arm must be one of {' '.join(ARMS)}")
        check_size(self.k, "TaskSpec.k", low=3, limit=MAX_PRIOR_POINTS)
        for name in ("seed", "chunk", "start"):
            if as_int(getattr(self, name), f"TaskSpec.{name}") < 0:
                raise InvalidArgumentError(f"TaskSpec.{name} must be at least 0")
        check_size(self.count, "TaskSpec.count", limit=10**9)

    def entropy(self) -> list[int]:
        """The task's ``SeedSequence`` entropy: a digest of its draw's factors and chunk."""
        if self.ecosystem is not None:
            world = f"ecosystem:{self.ecosystem}"
        elif self.paper_world is not None:
            world = f"paper:{self.paper_world}"
        else:
            world = "lava:" + hashlib.sha256(repr(self.lava).encode()).hexdigest()
        text = f"world={world}|class={self.cls}|k={self.k}|seed={self.seed}|chunk={self.chunk}"
        if self.setting != "paper":  # the paper setting keeps its earlier draws
            text += f"|setting={self.setting}"
        digest = hashlib.sha256(text.encode()).digest()
        return [int.from_bytes(digest[i : i + 4], "little") for i in range(0, 32, 4)]


def _world_label(world: World) -> str:
    return f"world {world}" if isinstance(world, int) else str(world)


def plan_tasks(config: SweepConfig) -> list[TaskSpec]:
    """Every task of a sweep, in a fixed order (factors in :data:`FACTORS` order, then chunks).

    Raises:
        InvalidArgumentError: When a lava file cannot be read or is not a lava grid.
    """
    from csmisspec_theory.worlds.gridworld import load_lava

    check_instance(config, SweepConfig, "config")
    lava: dict[str, tuple[tuple[float, ...], ...]] = {}
    for w in config.worlds:
        if is_ecosystem_name(w):  # made now, so a missing extra or a bad id fails before running
            from csmisspec_theory.worlds.ecosystem import ecosystem_world

            ecosystem_world(str(w))
        elif isinstance(w, str):
            try:
                grid = load_lava(config.world_path(w))
            except OSError as exc:
                raise InvalidArgumentError(
                    f"grid.world: cannot read lava file {str(config.world_path(w))!r}: "
                    f"{exc.strerror or exc}"
                ) from None
            lava[w] = tuple(tuple(float(x) for x in row) for row in grid)
    tasks = []
    cells = itertools.product(  # the factors in FACTORS order
        config.worlds, config.classes, config.betas, config.betas_h, config.arms, config.ks,
        config.seeds, config.settings,
    )  # fmt: skip
    for w, cls, beta, beta_h, arm, k, seed, setting in cells:
        if setting != "paper" and not isinstance(w, int):
            raise InvalidArgumentError(
                f"grid.setting {setting!r} builds its own maps: use paper world indices in "
                f"grid.world, not the lava file {w!r}"
            )
        for chunk in range(config.tasks_per_cell):
            start = chunk * config.tuples_per_task
            count = min(config.tuples_per_task, config.tuples - start)
            ident = [_world_label(w), cls, beta.hex(), beta_h.hex(), arm, k, seed, chunk, count]
            ident += [setting] if setting != "paper" else []  # earlier sweeps keep their keys
            tasks.append(
                TaskSpec(
                    key=hashlib.sha256(json.dumps(ident).encode()).hexdigest()[:16],
                    world=_world_label(w),
                    paper_world=w if isinstance(w, int) else None,
                    lava=lava.get(w) if isinstance(w, str) else None,
                    ecosystem=str(w) if is_ecosystem_name(w) else None,
                    cls=cls,
                    beta=beta,
                    beta_h=beta_h,
                    arm=arm,
                    k=k,
                    seed=seed,
                    chunk=chunk,
                    start=start,
                    count=count,
                    setting=setting,
                )
            )
    return tasks


_SETUPS: dict[tuple[Any, ...], Any] = {}


def _setup(spec: TaskSpec) -> Any:
    """The task's world setup (master set and problem), cached per process."""
    from csmisspec_theory.worlds.gridworld import (
        Gridworld,
        circle_prior,
        paper_gridworlds,
        theta_star_at,
    )
    from csmisspec_theory.worlds.setup import setup_world

    key = (spec.paper_world, spec.lava, spec.ecosystem, spec.k, spec.setting,
           spec.seed if spec.setting != "paper" else None)  # fmt: skip
    if key not in _SETUPS and spec.setting != "paper" and spec.paper_world is not None:
        from csmisspec_theory.sweeps.sensitivity import setting_setup

        _SETUPS[key] = setting_setup(spec.setting, spec.paper_world, spec.seed, spec.k, spec.world)
    if key not in _SETUPS:
        world: Any
        if spec.ecosystem is not None:
            from csmisspec_theory.worlds.ecosystem import ecosystem_world

            world = ecosystem_world(spec.ecosystem)
        elif spec.paper_world is not None:
            world = paper_gridworlds()[spec.paper_world]
        else:
            world = Gridworld(np.array(spec.lava, dtype=np.float64), horizon=35)
        prior = circle_prior(spec.k)
        _SETUPS[key] = setup_world(spec.world, world, prior, theta_star_at(prior))
    return _SETUPS[key]


def compute_task(spec: TaskSpec) -> Columns:
    """Draw and evaluate one task's tuples: the task's rows as named columns.

    One batched call of each kernel: the sampler draws ``spec.count`` distinct tuples of class
    ``spec.cls`` from the task's own generator (the same tuples for every ``β_R`` and ``β_H``),
    and the pipeline evaluates them all at once with a Boltzmann robot of ``β_R``: for the
    optimal human (``β_H = inf``)
    :func:`~csmisspec_theory.feedback.demonstration.evaluate_paper_setting`, the paper's setting;
    for a Boltzmann human :func:`~csmisspec_theory.models.expectation.expected_evaluation`,
    whose measures are exact expectations over the human's choice given ``c ∈ C_R``.

    Returns:
        Columns of equal length ``spec.count``: the factors, ``tuple_id`` (cell-wide), the sizes,
        the human's choice (``-1`` for a Boltzmann human, who has none), ``robot``/``human``
        (master indices, space-separated), the entropies, ``entropy_change``, the returns,
        ``regret``, the mean parameters, and ``detection``, ``P(c ∉ C_R)`` (0 for the optimal
        human of these classes).

    Raises:
        ImpossibleRequestError: When the world's master set cannot supply the tuples.
    """
    from csmisspec_theory.worlds.setup import pair_masks

    check_instance(spec, TaskSpec, "spec")
    setup = _setup(spec)
    rng = np.random.default_rng(np.random.SeedSequence(spec.entropy()))
    pairs = sample_tuples(setup.values, spec.cls, spec.count, rng, tol=TIE_TOL)
    robot, human = pair_masks(pairs, len(setup.master))
    measures = _measures(setup, robot, human, spec)
    n = spec.count

    def members(masks: npt.NDArray[np.bool_]) -> npt.NDArray[np.object_]:
        return np.array([" ".join(map(str, np.flatnonzero(m))) for m in masks], dtype=object)

    cols: Columns = {
        "task": np.full(n, spec.key, dtype=object),
        "world": np.full(n, spec.world, dtype=object),
        "class": np.full(n, spec.cls, dtype=object),
        "beta": np.full(n, spec.beta, dtype=np.float64),
        "beta_h": np.full(n, spec.beta_h, dtype=np.float64),
        "arm": np.full(n, spec.arm, dtype=object),
        "k": np.full(n, spec.k, dtype=np.int64),
        "seed": np.full(n, spec.seed, dtype=np.int64),
        "setting": np.full(n, spec.setting, dtype=object),
        "tuple_id": np.arange(spec.start, spec.start + n, dtype=np.int64),
        "size_r": robot.sum(axis=1).astype(np.int64),
        "size_h": human.sum(axis=1).astype(np.int64),
        "human_choice": measures.pop("human_choice"),
        "robot": members(robot),
        "human": members(human),
    }
    cols.update(measures)
    return cols


_MEASURES = ("entropy_h", "entropy_r", "entropy_change", "return_r")

ARM_P_GRID = (0.5, 0.7, 0.9, 1.0)
"""The ``marginal`` arm's grid of ``p`` (the robust-inference experiment's). The other arms use
the models' defaults: ``AvailabilityRobot``'s ``p = 0.9``, ``CVaRPlanner``'s ``α = 0.25`` and
``λ = 0.5``."""


def _measures(setup: Any, robot: BoolArray, human: BoolArray, spec: TaskSpec) -> Columns:
    """The rows' measures: the optimal human's evaluation, or a Boltzmann human's expectation.

    The paper arm is the pipeline in the paper's setting; another arm swaps the robot model and,
    with ``+cvar``, the planner of ``B_R``. ``B_H`` is always the paper's belief and ``return_h``
    the world planner's on it, so every arm's regret has the same reference.
    """
    from csmisspec_theory.core.masks import classify_masks
    from csmisspec_theory.feedback.demonstration import evaluate_paper_setting

    optimal = math.isinf(spec.beta_h)
    if optimal:  # the paper's setting, which classifies the tuples on the way
        paper: Any = evaluate_paper_setting(
            setup.problem, robot, human, spec.beta, keep_probs=False
        )
        classification = paper.classification
    else:
        paper = _evaluate(setup, robot, human, spec, "paper")
        classification = classify_masks(setup.values, robot, human, tol=TIE_TOL)
    if [str(c) for c in classification.classes()] != [spec.cls] * spec.count:
        raise AssertionError("a sampled tuple does not have its class")  # internal invariant
    arm = paper if spec.arm == "paper" else _evaluate(setup, robot, human, spec, spec.arm)
    cols: Columns = {
        "human_choice": np.asarray(paper.human_choice if optimal else np.full(spec.count, -1),
                                   dtype=np.int64),
        "detection": np.zeros(spec.count) if optimal else np.asarray(paper.detection),
    }  # fmt: skip
    for name in _MEASURES:
        cols[name] = np.asarray(getattr(arm, name), dtype=np.float64)
    cols["return_h"] = np.asarray(paper.return_h, dtype=np.float64)
    cvar = spec.arm.endswith("+cvar")  # B_R planned by CVaR: regret against the paper's plan
    regret = paper.return_h - arm.return_r if cvar else arm.regret
    cols["regret"] = np.asarray(regret, dtype=np.float64)
    for side, source in (("h", paper), ("r", arm)):
        mean = _means(source, side, optimal)
        for j, feat in enumerate(("lava", "goal", "alive")):
            cols[f"mean_{side}_{feat}"] = np.asarray(mean[:, j], dtype=np.float64)
    return cols


def _evaluate(setup: Any, robot: BoolArray, human: BoolArray, spec: TaskSpec, arm: str) -> Any:
    """One arm's evaluation: the pipeline for the optimal human, else the exact expectation."""
    from dataclasses import replace

    from csmisspec_theory.core.pipeline import evaluate
    from csmisspec_theory.models import (
        AvailabilityRobot,
        BoltzmannHuman,
        BoltzmannRobot,
        CVaRPlanner,
        MarginalAvailabilityRobot,
        OptimalHuman,
    )
    from csmisspec_theory.models.expectation import expected_evaluation

    inference, _, planning = arm.partition("+")
    model: Any = BoltzmannRobot(spec.beta)
    if inference == "availability":
        model = AvailabilityRobot(beta=spec.beta)
    elif inference == "marginal":
        model = MarginalAvailabilityRobot(ARM_P_GRID, beta=spec.beta)
    problem = setup.problem
    if planning:
        cvar = CVaRPlanner(setup.features, plans=setup.master)
        problem = replace(problem, planner=cvar)
    kw: dict[str, Any] = {"robot_model": model, "reference_model": BoltzmannRobot(spec.beta)}
    if math.isinf(spec.beta_h):
        return evaluate(problem, robot, human, human_model=OptimalHuman(TIE_TOL), tol=TIE_TOL,
                        keep_probs=False, **kw)  # fmt: skip
    return expected_evaluation(problem, robot, human, human_model=BoltzmannHuman(spec.beta_h),
                               tol=TIE_TOL, **kw)  # fmt: skip


def _means(source: Any, side: str, optimal: bool) -> FloatArray:
    """``(P, 3)`` mean parameters of ``B_H`` or ``B_R`` (expected, for a Boltzmann human)."""
    if optimal:
        return np.asarray(getattr(source, f"mean_{side}"), dtype=np.float64)
    rows = getattr(source.rows, f"mean_{side}")
    return np.stack([source.expect(rows[:, j]) for j in range(3)], axis=1)


# --------------------------------------------------------------------------------------------
# the folder
