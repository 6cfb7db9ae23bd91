r"""Experiments of the paper over gridworlds: randomised classes, goal bias, exact enumeration.

The functions here are the engine behind ``csmisspec reproduce`` and the scripts in
``experiments/``. They evaluate many tuples ``⟨C_R, C_H⟩`` of one world at once:

1. the master set ``C_M(x)`` and its feature matrix ``F`` ``(n, 3)``;
2. the optimal human's choice of every tuple (:func:`~csmisspec_theory.choices.classify_masks`,
   ``tol = 1e-9``);
3. both beliefs of every tuple in one batched posterior call over ``F``;
4. one batched DP over the distinct mean parameters, and the true return of each plan
   (steps 2–4 are :func:`~csmisspec_theory.gridworld.evaluate_masks`).

Posteriors and plans depend only on (set, chosen element), so a tuple and its swap are computed
by exactly the same arithmetic and their regrets and entropy changes negate each other to the
last bit (the anti-symmetry behind Theorem 1).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal, TypeVar

import numpy as np
import numpy.typing as npt

from csmisspec_theory.choices import PAPER_CLASSES, MisspecificationClass, classify_masks
from csmisspec_theory.errors import CsMisspecError, InvalidArgumentError, _os_error_line
from csmisspec_theory.gridworld import Gridworld, Trajectory, master_choice_set
from csmisspec_theory.gridworld import optimal_trajectories as _plans
from csmisspec_theory.gridworld.evaluation import EVALUATION_TOL, EvaluationBatch, evaluate_masks
from csmisspec_theory.inference import (
    Prior,
    _check_beta,
    default_theta_star_index,
    linear_rewards,
    posterior_batch,
)
from csmisspec_theory.sampling import IndexPair, enumerate_pairs, sample_class_tuples

__all__ = [
    "ExactSummary",
    "GoalBiasWorldCheck",
    "RandomizedRun",
    "WorldSetup",
    "check_goal_bias_world",
    "evaluate_setup",
    "exact_enumeration",
    "goal_bias_tuple",
    "nonnegative_int",
    "run_randomized",
    "run_script",
    "script_config",
    "script_parser",
    "setup_world",
    "theta_star_at",
]

FloatArray = npt.NDArray[np.float64]
_C = TypeVar("_C")
BoolArray = npt.NDArray[np.bool_]
M = MisspecificationClass


def theta_star_at(prior: Prior, index: int | None = None) -> FloatArray:
    """The true parameters ``θ*``: row ``index`` of the prior's grid.

    ``None`` is the default of SPEC §2.4, the point nearest 225° of a circle prior.

    Raises:
        InvalidArgumentError: For an index outside ``0 … K−1``.
    """
    k = default_theta_star_index(prior.k) if index is None else index
    if isinstance(k, bool) or not isinstance(k, int | np.integer) or not 0 <= k < prior.k:
        raise InvalidArgumentError(f"theta_star_index must be in 0..{prior.k - 1}, got {index!r}")
    return np.array(prior.thetas[int(k)])


def nonnegative_int(text: str) -> int:
    """An ``argparse`` type for the experiment scripts: a non-negative integer."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


def script_parser(description: str) -> argparse.ArgumentParser:
    """An argument parser with the options every experiment script has, all unset by default.

    ``--k``, ``--beta``, ``--theta-star-index`` (SPEC §2.4: they are parameters of every
    experiment) and ``--smoke``. Unset options are ``None``, so that :func:`script_config` can
    tell an option given on the command line from a default.
    """
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--k", type=nonnegative_int, help="points of the prior circle (72)")
    parser.add_argument("--beta", type=float, help="rationality β (1.0)")
    parser.add_argument(
        "--theta-star-index",
        type=nonnegative_int,
        help="index of θ* in the prior (default: the point nearest 225°)",
    )
    parser.add_argument(
        "--smoke", action="store_true", help="a seconds-long preset; explicit options still apply"
    )
    return parser


def script_config(cls: Callable[..., _C], args: argparse.Namespace, smoke: Mapping[str, Any]) -> _C:
    """An experiment script's typed configuration from its parsed options.

    For each field of the dataclass ``cls``: the option given on the command line wins (a list
    becomes a tuple); an option left unset takes the ``smoke`` preset's value under ``--smoke``,
    and the configuration's default otherwise. A given ``beta`` is checked at once.
    """
    values: dict[str, Any] = {}
    for field in dataclasses.fields(cls):  # type: ignore[arg-type]
        given = getattr(args, field.name, None)
        if given is not None:
            values[field.name] = tuple(given) if isinstance(given, list) else given
        elif getattr(args, "smoke", False) and field.name in smoke:
            values[field.name] = smoke[field.name]
    if "beta" in values:  # checked before any work, as the posterior would check it
        _check_beta(values["beta"])
    return cls(**values)


def run_script(
    parser: argparse.ArgumentParser,
    cls: Callable[..., _C],
    main: Callable[[_C], object],
    *,
    smoke: Mapping[str, Any],
    argv: Sequence[str] | None = None,
) -> None:
    """Parse, configure and run an experiment script; a user mistake exits 2 with one line.

    A :class:`~csmisspec_theory.errors.CsMisspecError` or an ``OSError`` (a missing file, say)
    is printed as ``error: …`` on stderr without a traceback.
    """
    args = parser.parse_args(argv)
    try:
        main(script_config(cls, args, smoke))
    except CsMisspecError as exc:
        parser.exit(2, f"error: {exc}\n")
    except BrokenPipeError:  # the reader went away (e.g. `| head`): nothing to report
        sys.stderr.close()
        raise SystemExit(0) from None
    except OSError as exc:
        parser.exit(2, f"error: {_os_error_line(exc)}\n")


@dataclass(frozen=True, eq=False)
class WorldSetup:
    """A world with its master set under a prior and true parameters.

    Attributes:
        name: A label for tables (``"world 0"`` …).
        world: The gridworld.
        master: The master choice set ``C_M``, in prior order.
        features: Feature matrix of the master set, ``(n, 3)``.
        values: True returns ``θ*·φ`` of the master set, ``(n,)``.
        theta_star: The true parameters, ``(3,)``.
    """

    name: str
    world: Gridworld
    master: list[Trajectory]
    features: FloatArray
    values: FloatArray
    theta_star: FloatArray


def setup_world(name: str, world: Gridworld, prior: Prior, theta_star: npt.ArrayLike) -> WorldSetup:
    """Compute the master set of ``world`` and the true return of each of its elements."""
    master = master_choice_set(world, prior)
    feats = np.stack([t.features for t in master])
    ts = np.asarray(theta_star, dtype=np.float64)
    values = linear_rewards(ts[None, :], feats)[0]
    return WorldSetup(name, world, master, feats, values, ts)


def _plan_returns(setup: WorldSetup, means: FloatArray) -> FloatArray:
    """True return of the optimal plan of each mean-parameter row (one batched DP)."""
    if means.shape[0] == 0:
        return np.zeros(0)
    uniq, inverse = np.unique(means, axis=0, return_inverse=True)
    plans = _plans(setup.world, uniq)
    feats = np.stack([p.features for p in plans])
    returns = linear_rewards(setup.theta_star[None, :], feats)[0]
    out: FloatArray = returns[inverse.reshape(-1)]
    return out


def evaluate_setup(
    setup: WorldSetup,
    robot: BoolArray,
    human: BoolArray,
    prior: Prior,
    beta: float,
    *,
    keep_probs: bool = True,
) -> EvaluationBatch:
    """Evaluate tuples given as masks over the setup's master set (``evaluate_masks``)."""
    return evaluate_masks(
        setup.world, setup.master, robot, human, setup.theta_star, prior, beta,
        keep_probs=keep_probs,
    )  # fmt: skip


def _masks(pairs: Sequence[IndexPair], n: int) -> tuple[BoolArray, BoolArray]:
    r = np.zeros((len(pairs), n), dtype=bool)
    h = np.zeros((len(pairs), n), dtype=bool)
    for i, (a, b) in enumerate(pairs):
        r[i, list(a)] = True
        h[i, list(b)] = True
    return r, h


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


def run_randomized(
    setups: Sequence[WorldSetup],
    prior: Prior,
    beta: float,
    rng: np.random.Generator,
    *,
    per_class: int,
    classes: Sequence[MisspecificationClass] = PAPER_CLASSES,
    a2: Literal["mirror", "independent"] = "mirror",
    a3: Literal["independent", "symmetric"] = "independent",
    keep_probs: bool = True,
) -> RandomizedRun:
    """Draw ``per_class`` tuples of each class in each world and evaluate them.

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
            setup.values, rng, per_class=per_class, classes=classes, a2=a2, a3=a3, tol=1e-9
        )
        flat = [p for m in drawn for p in drawn[m]]
        lab = [m for m in drawn for _ in drawn[m]]
        r, h = _masks(flat, len(setup.master))
        res = evaluate_setup(setup, r, h, prior, beta, keep_probs=keep_probs)
        if not all(str(m) == c for m, c in zip(lab, res.codes, strict=True)):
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
            and self.margin > EVALUATION_TOL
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


@dataclass(frozen=True)
class ExactSummary:
    """Exact statistics over every ordered pair of subsets of the first ``n`` master elements.

    Attributes:
        world: The world's name.
        n: How many master elements were enumerated.
        pairs: How many ordered pairs of non-empty subsets, ``(2ⁿ − 1)²``.
        counts: Pairs of each class.
        mean_entropy_change, mean_regret: Uniform-over-the-class means, per class.
        a1a2_expected_regret, a1a2_expected_entropy_change: Expectation under the uniform
            (symmetric) distribution on A1 ∪ A2 pairs (Theorem 1, claim C3).
        a3_expected_regret, a3_expected_entropy_change: The same on A3 pairs (claim C9).
        max_abs_antisymmetry: Largest ``|f(x, y) + f(y, x)|`` over the A1, A2 and A3 pairs, for
            regret and entropy change alike (0.0 when exactly anti-symmetric).
        condition_violations: Pairs whose two orientations are both non-DETECTABLE but whose
            human choices differ (the theorem's condition; claim C9 says 0).
        worst_by_class: Per class, the pairs with ``|C_H| ≥ 2`` whose human choice is strictly
            the worst element of ``C_R`` (``|C_R| ≥ 2``; claim C7 says only B3).
        worst_singleton_by_class: The same for ``|C_H| = 1`` (B2 can occur there: the paper's
            argument needs ``|C_H| > 1``).
        seconds: Wall time.
    """

    world: str
    n: int
    pairs: int
    counts: dict[str, int]
    mean_entropy_change: dict[str, float]
    mean_regret: dict[str, float]
    a1a2_expected_regret: float
    a1a2_expected_entropy_change: float
    a3_expected_regret: float
    a3_expected_entropy_change: float
    max_abs_antisymmetry: float
    condition_violations: int
    worst_by_class: dict[str, int]
    worst_singleton_by_class: dict[str, int]
    seconds: float


def _class_means(
    values: FloatArray,
    codes: npt.NDArray[np.str_],
    names: Sequence[str],
    counts: dict[str, int],
    sym_expectation: Callable[[FloatArray, npt.NDArray[np.bool_]], float],
) -> dict[str, float]:
    """Uniform-over-the-class means.

    The swap-closed A3 class is summed pair by pair with its swaps (:func:`math.fsum`), so
    anti-symmetric measures give exactly 0.0 there too.
    """
    out = {}
    for c in names:
        if not counts[c]:
            out[c] = math.nan
        elif c == "A3":
            out[c] = sym_expectation(values, codes == c)
        else:
            out[c] = float(np.mean(values[codes == c]))
    return out


def exact_enumeration(setup: WorldSetup, prior: Prior, beta: float, n: int) -> ExactSummary:
    """Enumerate every ordered pair of subsets of the first ``n`` master elements (SPEC §4).

    Beliefs and plans depend only on (set, chosen element), so they are computed once per
    distinct key (at most ``n·2ⁿ``) and looked up for the ``(2ⁿ − 1)²`` pairs.

    Raises:
        InvalidArgumentError: For ``n`` outside ``1 … min(12, |C_M|)``.
    """
    import time

    t0 = time.perf_counter()
    size = len(setup.master)
    if not 1 <= n <= min(12, size):
        raise InvalidArgumentError(
            f"exact enumeration needs 1 <= n <= min(12, |C_M| = {size}), got n = {n}"
        )
    sub = WorldSetup(
        setup.name,
        setup.world,
        setup.master[:n],
        setup.features[:n],
        setup.values[:n],
        setup.theta_star,
    )
    robot, human = enumerate_pairs(n)
    classified = classify_masks(sub.values, robot, human, tol=1e-9)
    codes, choice = classified.codes, classified.human_choice
    k = 2**n - 1
    weights = 1 << np.arange(n, dtype=np.int64)
    r_id = robot.astype(np.int64) @ weights  # subset id 1 .. 2^n - 1
    h_id = human.astype(np.int64) @ weights
    key_h = h_id * n + choice
    key_r = r_id * n + choice
    ok = codes != "DETECTABLE"
    keys, inverse = np.unique(np.concatenate([key_h[ok], key_r[ok]]), return_inverse=True)
    inverse = inverse.reshape(-1)
    key_masks = ((keys[:, None] // n >> np.arange(n)) & 1).astype(bool)
    beliefs = posterior_batch(sub.features, key_masks, keys % n, prior, beta)
    ent = beliefs.entropies()
    rets = _plan_returns(sub, beliefs.means())
    m_ok = int(ok.sum())
    ih, ir = inverse[:m_ok], inverse[m_ok:]
    dh = np.full(codes.shape, np.nan)
    reg = np.full(codes.shape, np.nan)
    dh[ok] = ent[ih] - ent[ir]
    reg[ok] = rets[ih] - rets[ir]
    idx = np.arange(codes.size)
    swap_idx = (idx % k) * k + idx // k  # pair (r, h) is at r*k + h; its swap at h*k + r

    def sym_expectation(values: FloatArray, members: npt.NDArray[np.bool_]) -> float:
        sel = np.flatnonzero(members & (idx < swap_idx))
        diag = np.flatnonzero(members & (idx == swap_idx))
        total = members.sum()
        if total == 0:
            return math.nan
        terms = (values[sel] + values[swap_idx[sel]]).tolist() + values[diag].tolist()
        return math.fsum(terms) / float(total)

    a1a2 = (codes == "A1") | (codes == "A2")
    a3 = codes == "A3"
    sym = a1a2 | a3
    anti = max(
        float(np.max(np.abs(reg[sym] + reg[swap_idx[sym]]), initial=0.0)),
        float(np.max(np.abs(dh[sym] + dh[swap_idx[sym]]), initial=0.0)),
    )
    both_ok = ok & ok[swap_idx]
    violations = int(np.sum(both_ok & (choice != choice[swap_idx])))
    vv = np.broadcast_to(sub.values, robot.shape)
    others = np.where(robot, vv, np.inf)
    others[idx, choice] = np.inf
    worst = ok & (robot.sum(axis=1) >= 2) & (sub.values[choice] < others.min(axis=1) - 1e-9)
    single = human.sum(axis=1) == 1
    names = [str(c) for c in (*PAPER_CLASSES, M.EXACT)]
    counts = {c: int(np.sum(codes == c)) for c in names}
    return ExactSummary(
        world=setup.name,
        n=n,
        pairs=int(codes.size),
        counts=counts,
        mean_entropy_change=_class_means(dh, codes, names, counts, sym_expectation),
        mean_regret=_class_means(reg, codes, names, counts, sym_expectation),
        a1a2_expected_regret=sym_expectation(reg, a1a2),
        a1a2_expected_entropy_change=sym_expectation(dh, a1a2),
        a3_expected_regret=sym_expectation(reg, a3),
        a3_expected_entropy_change=sym_expectation(dh, a3),
        max_abs_antisymmetry=anti,
        condition_violations=violations,
        worst_by_class={c: int(np.sum(worst & ~single & (codes == c))) for c in names},
        worst_singleton_by_class={c: int(np.sum(worst & single & (codes == c))) for c in names},
        seconds=time.perf_counter() - t0,
    )
