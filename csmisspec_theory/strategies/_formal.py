"""Hypothesis strategies for the formal layer: choice sets, rewards, priors, labelled pairs."""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from typing import Any, NamedTuple

import numpy as np
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument
from hypothesis.extra import numpy as hnp

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.choices import MisspecificationClass

__all__ = [
    "OVERFLOW_SCALE",
    "ChoiceSetPair",
    "choice_set_pairs",
    "choice_sets",
    "feature_matrices",
    "priors",
    "rewards",
]

M = MisspecificationClass

# (letter, relation) of each code that choice_set_pairs can build.
_BUILDABLE = (M.A1, M.A2, M.A3, M.B2, M.B3, M.EXACT, M.DETECTABLE)


class ChoiceSetPair(NamedTuple):
    """A tuple ``⟨C_R, C_H⟩`` with a reward, as drawn by :func:`choice_set_pairs`.

    Attributes:
        robot: The robot's set ``C_R``, in master order.
        human: The human's set ``C_H``, in master order.
        reward: The true reward, a dict over ``C_R ∪ C_H``.
        master: Every choice of the pair, in master order (the order both sets follow).
        code: The class the pair was built to have (the human is optimal).
    """

    robot: tuple[Any, ...]
    human: tuple[Any, ...]
    reward: dict[Any, float]
    master: tuple[Any, ...]
    code: MisspecificationClass


def _check_sizes(min_size: int, max_size: int | None, *, least: int = 1) -> None:
    if not isinstance(min_size, int) or min_size < least:
        raise InvalidArgument(f"min_size={min_size!r} must be an integer >= {least}")
    if max_size is not None and (not isinstance(max_size, int) or max_size < min_size):
        raise InvalidArgument(f"max_size={max_size!r} must be an integer >= min_size={min_size}")


def choice_sets(
    elements: st.SearchStrategy[Hashable] | None = None,
    *,
    min_size: int = 1,
    max_size: int | None = 8,
) -> st.SearchStrategy[list[Hashable]]:
    """Ordered choice sets: non-empty lists of distinct hashable choices.

    Args:
        elements: Strategy for one choice; small integers by default.
        min_size: Least number of choices, ``≥ 1``.
        max_size: Most number of choices (``None``: unbounded).

    Returns:
        A strategy of lists with distinct elements.

    Raises:
        InvalidArgument: For ``min_size < 1`` or ``max_size < min_size``.
    """
    _check_sizes(min_size, max_size)
    elems = st.integers(-1000, 1000) if elements is None else elements
    return st.lists(elems, min_size=min_size, max_size=max_size, unique=True)


def rewards(
    choices: Sequence[Hashable],
    *,
    values: st.SearchStrategy[float] | None = None,
    distinct: bool = False,
) -> st.SearchStrategy[dict[Hashable, float]]:
    """Rewards over given choices: a dict from each choice to a finite real.

    Args:
        choices: The choices to reward.
        values: Strategy for one reward value; by default integers in ``[-5, 5]`` so that ties
            are frequent.
        distinct: Whether all values must differ.

    Returns:
        A strategy of dicts ``choice -> float``.
    """
    base = st.integers(-5, 5).map(float) if values is None else values
    items = list(choices)
    if distinct:
        if values is None:
            base = st.integers(-(10**6), 10**6).map(float)
        return st.lists(base, min_size=len(items), max_size=len(items), unique=True).map(
            lambda vs: dict(zip(items, vs, strict=True))
        )
    return st.lists(base, min_size=len(items), max_size=len(items)).map(
        lambda vs: dict(zip(items, vs, strict=True))
    )


OVERFLOW_SCALE = 1e4
"""The largest feature magnitude :func:`feature_matrices` draws by default: times a prior entry
up to ``3`` and summed over up to four dimensions it gives logits up to ``1.2·10⁵``."""

_DEFAULT_FEATURES: st.SearchStrategy[float] = st.one_of(
    st.integers(-5, 5).map(float),
    st.floats(-10, 10, allow_nan=False, allow_infinity=False, allow_subnormal=False),
    st.floats(
        -OVERFLOW_SCALE,
        OVERFLOW_SCALE,
        allow_nan=False,
        allow_infinity=False,
        allow_subnormal=False,
    ),
)


def feature_matrices(
    *,
    min_rows: int = 1,
    max_rows: int = 8,
    min_dim: int = 1,
    max_dim: int = 4,
    elements: st.SearchStrategy[float] | None = None,
) -> st.SearchStrategy[np.ndarray[Any, np.dtype[np.float64]]]:
    """Feature matrices ``(n, d)`` of finite floats, one row per element of a choice set.

    Args:
        min_rows: Least number of rows ``n``, ``≥ 1``.
        max_rows: Most rows.
        min_dim: Least number of columns ``d``, ``≥ 1``.
        max_dim: Most columns.
        elements: Strategy for one entry. By default a mix of three scales: small integers
            (ties), floats in ``[-10, 10]``, and floats up to :data:`OVERFLOW_SCALE` in
            magnitude, so that with the default :func:`priors` the logits ``β θ·φ`` reach
            ``10⁴``–``10⁵``, far past ``exp``'s overflow at about ``709``: a learner that
            exponentiates without subtracting the maximum (or normalises outside log space)
            is caught.

    Returns:
        A strategy of float64 arrays.
    """
    _check_sizes(min_rows, max_rows)
    _check_sizes(min_dim, max_dim)
    elems = _DEFAULT_FEATURES if elements is None else elements
    shapes = st.tuples(st.integers(min_rows, max_rows), st.integers(min_dim, max_dim))
    return shapes.flatmap(lambda s: hnp.arrays(np.float64, s, elements=elems))


def priors(
    *,
    min_k: int = 1,
    max_k: int = 12,
    dim: int | st.SearchStrategy[int] = 3,
    uniform: bool = False,
    elements: st.SearchStrategy[float] | None = None,
) -> st.SearchStrategy[Prior]:
    """Priors: a random ``(K, d)`` parameter grid with random non-negative weights.

    Args:
        min_k: Least number of grid points, ``≥ 1``.
        max_k: Most grid points.
        dim: The parameter dimension, or a strategy for it.
        uniform: Whether weights are uniform; otherwise random, zeros included.
        elements: Strategy for one parameter entry; floats in ``[-3, 3]`` by default.

    Returns:
        A strategy of :class:`~csmisspec_theory.Prior`.
    """
    _check_sizes(min_k, max_k)
    elems = (
        st.floats(-3, 3, allow_nan=False, allow_infinity=False, allow_subnormal=False)
        if elements is None
        else elements
    )
    dims = dim if isinstance(dim, st.SearchStrategy) else st.just(dim)

    @st.composite
    def build(draw: st.DrawFn) -> Prior:
        k = draw(st.integers(min_k, max_k))
        d = draw(dims)
        thetas = draw(hnp.arrays(np.float64, (k, d), elements=elems))
        if uniform:
            return Prior(thetas)
        weights = draw(st.lists(st.integers(0, 5), min_size=k, max_size=k))
        if sum(weights) == 0:
            weights[draw(st.integers(0, k - 1))] = 1
        return Prior(thetas, np.asarray(weights, dtype=np.float64))

    return build()


def choice_set_pairs(
    code: MisspecificationClass | str,
    *,
    max_size: int = 6,
    distinct_rewards: bool = False,
    elements: st.SearchStrategy[Hashable] | None = None,
) -> st.SearchStrategy[ChoiceSetPair]:
    r"""Tuples ``⟨C_R, C_H⟩`` of a requested class, built from the class's definition.

    The pair is constructed, not filtered: the intersection ``I = C_R ∩ C_H``, ``C_R \ C_H``
    and ``C_H \ C_R`` are drawn with the sizes the relation requires, and the reward is built so
    that the optimum lies where the letter says and the optimal human's choice lies in ``C_R``:

    * ``A1``, ``A2``, ``A3``, ``EXACT``: the maximum over ``C_R ∪ C_H`` is attained in ``I``;
    * ``B2``, ``B3``: ``max(C_R \ C_H) > max(I) ≥ max(C_H \ C_R)``;
    * ``DETECTABLE``: ``max(C_H \ C_R) > max(I)`` (or ``I`` is empty), so the optimal human
      picks a choice outside ``C_R``.

    Ties are frequent unless ``distinct_rewards``. Both sets are listed in one random master
    order, as in the experiments.

    Args:
        code: The class, a :class:`~csmisspec_theory.MisspecificationClass` or its name; one of
            A1, A2, A3, B2, B3, EXACT, DETECTABLE.
        max_size: Largest size of each set.
        distinct_rewards: Whether all rewards must differ.
        elements: Strategy for one choice; integers by default.

    Returns:
        A strategy of :class:`ChoiceSetPair`.

    Raises:
        InvalidArgument: For an unknown or unbuildable code, or a ``max_size`` too small for it
            (A1, A2, A3, B2 and B3 need sets of two).
    """
    try:
        m = code if isinstance(code, MisspecificationClass) else MisspecificationClass(code)
    except ValueError:
        raise InvalidArgument(f"code={code!r} is not a MisspecificationClass") from None
    if m not in _BUILDABLE:
        raise InvalidArgument(
            f"code={m} cannot be built; choose one of {[str(c) for c in _BUILDABLE]}"
        )
    need = 1 if m in (M.EXACT, M.DETECTABLE) else 2
    if not isinstance(max_size, int) or max_size < need:
        raise InvalidArgument(f"max_size={max_size!r} is too small for {m}: it needs {need}")
    digit = str(m)[-1] if m.is_paper_class else ""
    robot_only_min = 1 if digit in ("2", "3") else 0
    robot_only_max = 0 if digit == "1" or m is M.EXACT else None
    human_only_min = 1 if digit in ("1", "3") or m is M.DETECTABLE else 0
    human_only_max = 0 if digit == "2" or m is M.EXACT else None
    letter_b = str(m).startswith("B")
    elems = st.integers() if elements is None else elements

    @st.composite
    def build(draw: st.DrawFn) -> ChoiceSetPair:
        i_min = 0 if m is M.DETECTABLE else 1
        i_max = max_size - (1 if robot_only_min or human_only_min else 0)
        n_i = draw(st.integers(i_min, i_max))
        hi_r = max_size - n_i if robot_only_max is None else robot_only_max
        hi_h = max_size - n_i if human_only_max is None else human_only_max
        n_r = draw(
            st.integers(max(robot_only_min, 1 if n_i == 0 else 0), max(hi_r, 1 if n_i == 0 else 0))
        )
        n_h = draw(st.integers(human_only_min, hi_h))
        n = n_i + n_r + n_h
        # Reward levels by group, built so the definition holds (ties allowed).
        lo, hi = -6, 6
        if letter_b:
            top_i = draw(st.integers(lo, hi - 1))
            top_r = draw(st.integers(top_i + 1, hi))
            tops = {"I": top_i, "R": top_r, "H": top_i}
        elif m is M.DETECTABLE:
            top_h = draw(st.integers(lo + 1, hi))
            tops = {"I": top_h - 1, "R": hi, "H": top_h}
        else:
            t = draw(st.integers(lo, hi))
            tops = {"I": t, "R": t, "H": t}
        # The designated maxima attain their group's top level: the first element of I (all
        # codes but DETECTABLE), of C_R \ C_H (B codes) and of C_H \ C_R (DETECTABLE).
        designated = {"I": m is not M.DETECTABLE, "R": letter_b, "H": m is M.DETECTABLE}
        groups: list[tuple[str, int]] = [("I", n_i), ("R", n_r), ("H", n_h)]
        labels: list[str] = []
        levels: list[int] = []
        top_flags: list[bool] = []
        for g, size in groups:
            for j in range(size):
                labels.append(g)
                if j == 0 and designated[g]:
                    levels.append(tops[g])
                    top_flags.append(True)
                else:
                    levels.append(draw(st.integers(lo, tops[g])))
                    top_flags.append(False)
        if distinct_rewards:
            # Break every tie, keeping each designated maximum strictly on top of its level.
            ranks = draw(st.permutations(range(n)))
            values = [
                float(2 * n * lev + (2 * n - 1 if flag else r))
                for lev, flag, r in zip(levels, top_flags, ranks, strict=True)
            ]
            # Non-designated ranks are < n < 2n - 1, so the designated maximum is strictly the
            # largest at its level, and distinct levels stay 2n apart.
        else:
            values = [float(v) for v in levels]
        choices = draw(st.lists(elems, min_size=n, max_size=n, unique=True))
        order = draw(st.permutations(range(n)))
        master = tuple(choices[i] for i in order)
        label_of = dict(zip(choices, labels, strict=True))
        robot = tuple(c for c in master if label_of[c] in ("I", "R"))
        human = tuple(c for c in master if label_of[c] in ("I", "H"))
        reward = dict(zip(choices, values, strict=True))
        return ChoiceSetPair(robot, human, reward, master, m)

    return build()
