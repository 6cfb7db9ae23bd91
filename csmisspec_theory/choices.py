r"""Choice sets and the A1–B3 classification of choice-set misspecification.

This module implements Section 3 and Table 1 of the paper, with the conventions of SPEC §2.2.
A *choice* is any hashable value; a *choice set* is a finite, non-empty, ordered collection of
distinct choices; a *reward* is a mapping or a callable from choices to real numbers.

Given the robot's assumed set :math:`C_R`, the human's real set :math:`C_H` and the true reward
:math:`v`, the classifier locates the optimum :math:`v^* = \max_{C_R \cup C_H} v` and the
relation between the sets, and returns the paper's class code.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from numbers import Real
from typing import Any, Generic, TypeVar

import numpy as np
import numpy.typing as npt

from csmisspec_theory._validate import is_real
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, MissingRewardError

__all__ = [
    "Classification",
    "Location",
    "MaskClassification",
    "MisspecificationClass",
    "Relation",
    "Reward",
    "as_choice_set",
    "classify",
    "classify_masks",
    "optimal_choice",
    "relation",
]

T = TypeVar("T", bound=Hashable)

Reward = Mapping[Any, float] | Callable[[Any], float]
"""A reward: a mapping from choices to real values, or a callable ``choice -> float``."""


class MisspecificationClass(enum.Enum):
    r"""The class code of a tuple ``⟨C_R, C_H⟩`` (paper, Table 1).

    ``A1``, ``A2``, ``A3``, ``B2``, ``B3`` are the paper's classes: the letter says where the
    optimum lies (``A``: in both sets; ``B``: only in the robot's), the digit how the sets relate
    (``1``: ``C_R ⊊ C_H``; ``2``: ``C_R ⊋ C_H``; ``3``: intersecting). ``B1`` cannot occur.
    ``EXACT`` means no misspecification (``C_R = C_H``); ``DETECTABLE`` means the human's
    choice is not in ``C_R``, so the robot sees an "impossible" choice; ``UNCLASSIFIED`` is a
    sub-optimal explicit human choice with the optimum only in ``C_H \ C_R`` (no cell of
    Table 1).

    ``str(m)`` is the code, e.g. ``"A1"``.
    """

    A1 = "A1"
    A2 = "A2"
    A3 = "A3"
    B2 = "B2"
    B3 = "B3"
    EXACT = "EXACT"
    DETECTABLE = "DETECTABLE"
    UNCLASSIFIED = "UNCLASSIFIED"

    def __str__(self) -> str:
        return self.value

    @property
    def is_paper_class(self) -> bool:
        """Whether this is one of the paper's five classes A1, A2, A3, B2, B3."""
        return self in PAPER_CLASSES


PAPER_CLASSES: tuple[MisspecificationClass, ...] = (
    MisspecificationClass.A1,
    MisspecificationClass.A2,
    MisspecificationClass.A3,
    MisspecificationClass.B2,
    MisspecificationClass.B3,
)
"""The paper's five classes, in the paper's order."""


class Relation(enum.Enum):
    """How the robot's set ``C_R`` relates to the human's set ``C_H``.

    ``SUBSET`` is code digit 1 (``C_R ⊊ C_H``), ``SUPERSET`` digit 2 (``C_R ⊋ C_H``),
    ``INTERSECTING`` digit 3 (neither contains the other, the intersection is non-empty).
    """

    EQUAL = "EQUAL"
    SUBSET = "SUBSET"
    SUPERSET = "SUPERSET"
    INTERSECTING = "INTERSECTING"
    DISJOINT = "DISJOINT"

    def __str__(self) -> str:
        return self.value


class Location(enum.Enum):
    """Where the optimum ``v*`` over ``C_R ∪ C_H`` is attained (checked in this order)."""

    BOTH = "BOTH"
    """Attained in ``C_R ∩ C_H``."""
    ROBOT_ONLY = "ROBOT_ONLY"
    """Not in the intersection, but attained in ``C_R \\ C_H``."""
    HUMAN_ONLY = "HUMAN_ONLY"
    """Attained only in ``C_H \\ C_R``."""

    def __str__(self) -> str:
        return self.value


_DIGIT = {Relation.SUBSET: "1", Relation.SUPERSET: "2", Relation.INTERSECTING: "3"}


@dataclass(frozen=True)
class Classification(Generic[T]):
    r"""The result of :func:`classify`.

    Attributes:
        code: The class code (paper, Table 1).
        relation: How ``C_R`` relates to ``C_H``.
        optimum: Where ``v*`` is attained.
        best: One optimal element: the first attaining ``v*`` in ``C_R ∩ C_H``, else in
            ``C_R \ C_H``, else in ``C_H \ C_R``, each in the order of ``C_R`` then ``C_H``.
        human_choice: The human's choice ``c_H`` (given, or the optimal human's).
        v_star: The optimal value ``max v`` over ``C_R ∪ C_H``.
    """

    code: MisspecificationClass
    relation: Relation
    optimum: Location
    best: T
    human_choice: T
    v_star: float

    @property
    def detectable(self) -> bool:
        """Whether the human's choice lies outside ``C_R`` (the code is ``DETECTABLE``)."""
        return self.code is MisspecificationClass.DETECTABLE


def as_choice_set(choices: Iterable[T], name: str = "choice set") -> tuple[T, ...]:
    """Validate an ordered collection of distinct hashable choices and return it as a tuple.

    Args:
        choices: The choices, in order.
        name: How to name the argument in error messages.

    Returns:
        The choices as a tuple, in the given order.

    Raises:
        InvalidTypeError: If ``choices`` is not iterable (or is a string or a set, whose
            order is not the caller's), or a choice is unhashable.
        InvalidArgumentError: If the collection is empty or holds a choice twice.

    Examples:
        >>> as_choice_set(["a", "b"])
        ('a', 'b')
    """
    if isinstance(choices, str | bytes):
        raise InvalidTypeError(
            f"{name} must be an ordered collection of choices, got the string {choices!r}"
        )
    if isinstance(choices, set | frozenset):
        raise InvalidTypeError(
            f"{name} must be ordered (a list or tuple); a set has no reliable order, and "
            "the order breaks ties (SPEC §2.2)"
        )
    try:
        items = tuple(choices)
    except TypeError:
        raise InvalidTypeError(
            f"{name} must be an iterable of choices, got {type(choices).__name__}"
        ) from None
    if not items:
        raise InvalidArgumentError(f"{name} is empty; a choice set needs at least one choice")
    seen: set[T] = set()
    for item in items:
        try:
            duplicate = item in seen
        except TypeError:
            raise InvalidTypeError(
                f"{name} holds an unhashable choice {item!r} ({type(item).__name__}); "
                "choices must be hashable"
            ) from None
        if duplicate:
            raise InvalidArgumentError(f"{name} holds the choice {item!r} more than once")
        seen.add(item)
    return items


def _reward_values(reward: Reward, choices: Sequence[T]) -> dict[T, float]:
    """Evaluate ``reward`` on every choice, checking each value is a finite real."""
    lookup: Callable[[Any], Any]
    if isinstance(reward, Mapping):

        def lookup(c: Any) -> Any:
            try:
                return reward[c]
            except KeyError:
                raise MissingRewardError(f"reward has no value for the choice {c!r}") from None

    elif callable(reward):
        lookup = reward
    else:
        raise InvalidTypeError(
            f"reward must be a mapping or a callable, got {type(reward).__name__}"
        )
    values: dict[T, float] = {}
    for c in choices:
        raw = lookup(c)
        if isinstance(raw, bool) or not isinstance(raw, Real):
            raise InvalidTypeError(
                f"reward of the choice {c!r} must be a real number, got {raw!r} "
                f"({type(raw).__name__})"
            )
        value = float(raw)
        if not math.isfinite(value):
            raise InvalidArgumentError(
                f"reward of the choice {c!r} is {value}; rewards must be finite"
            )
        values[c] = value
    return values


def relation(robot: Iterable[T], human: Iterable[T]) -> Relation:
    """How the robot's set relates to the human's set.

    Args:
        robot: The robot's assumed choice set ``C_R``.
        human: The human's real choice set ``C_H``.

    Returns:
        The :class:`Relation` of ``C_R`` to ``C_H``.

    Examples:
        >>> relation(["a"], ["a", "b"])
        <Relation.SUBSET: 'SUBSET'>
    """
    r, h = set(robot), set(human)
    if r == h:
        return Relation.EQUAL
    if r < h:
        return Relation.SUBSET
    if r > h:
        return Relation.SUPERSET
    if r & h:
        return Relation.INTERSECTING
    return Relation.DISJOINT


def _check_tol(tol: object) -> float:
    if not is_real(tol):
        raise InvalidTypeError(f"tol must be a real number, got {tol!r}")
    t = float(tol)
    if math.isnan(t) or t < 0:
        raise InvalidArgumentError(f"tol must be a non-negative number, got {tol!r}")
    return t


def optimal_choice(
    human: Iterable[T],
    reward: Reward,
    *,
    prefer: Iterable[T] = (),
    tol: float = 0.0,
) -> T:
    """The choice of an optimal human from ``human`` (SPEC §2.2).

    A maximiser of ``reward`` over ``human`` (within ``tol`` of the maximum), preferring among
    tied maximisers one that is also in ``prefer`` (the robot's set), then the first in the order
    of ``human``.

    Args:
        human: The human's choice set, in order.
        reward: The true reward, a mapping or a callable.
        prefer: Choices to prefer among tied maximisers (usually ``C_R``).
        tol: Absolute tolerance for ties, ``≥ 0``.

    Returns:
        The chosen element of ``human``.

    Raises:
        InvalidArgumentError: If ``human`` is empty or has duplicates, a reward is not finite,
            or ``tol`` is negative or NaN.

    Examples:
        >>> optimal_choice(["x", "y", "z"], {"x": 1.0, "y": 2.0, "z": 2.0}, prefer=["z"])
        'z'
    """
    h = as_choice_set(human, "human")
    t = _check_tol(tol)
    values = _reward_values(reward, h)
    return _optimal_choice(h, values, set(prefer), t)


def _optimal_choice(h: Sequence[T], values: Mapping[T, float], prefer: set[T], tol: float) -> T:
    top = max(values[c] for c in h)
    maximisers = [c for c in h if values[c] >= top - tol]
    for c in maximisers:
        if c in prefer:
            return c
    return maximisers[0]


def classify(
    robot: Iterable[T],
    human: Iterable[T],
    reward: Reward,
    *,
    human_choice: T | None = None,
    tol: float = 0.0,
) -> Classification[T]:
    r"""Classify the choice-set misspecification of ``⟨C_R, C_H⟩`` (paper, Table 1).

    Args:
        robot: The robot's assumed choice set ``C_R``: an ordered iterable of distinct
            hashable choices.
        human: The human's real choice set ``C_H``, likewise.
        reward: The true reward ``v``: a mapping from every choice in ``C_R ∪ C_H`` to a finite
            real, or a callable.
        human_choice: The human's choice ``c_H``; it must be in ``C_H``. When ``None`` the human
            is optimal (see :func:`optimal_choice`, preferring choices in ``C_R``).
        tol: Absolute tolerance ``≥ 0``: ``x`` attains ``v*`` when ``v(x) ≥ v* − tol``.

    Returns:
        The :class:`Classification`, with the code, the relation, where the optimum lies, one
        optimal element and the human's choice.

    Raises:
        InvalidArgumentError: For an empty set, a duplicated choice, a non-finite reward, a
            negative or NaN ``tol``, or a ``human_choice`` outside ``C_H``.
        InvalidTypeError: For an unhashable choice or a reward that is not a mapping or
            callable of real numbers.
        MissingRewardError: When a reward mapping lacks a choice.

    Notes:
        The code is ``DETECTABLE`` when ``c_H ∉ C_R``; else ``EXACT`` when ``C_R = C_H``; else
        ``A`` (optimum in ``C_R ∩ C_H``) or ``B`` (optimum only in ``C_R \ C_H``) followed by the
        relation's digit; else ``UNCLASSIFIED``. ``B1`` cannot occur: ``C_R ⊊ C_H`` leaves
        ``C_R \ C_H`` empty.

    Examples:
        The paper's supermarket: the human only notices the flashy pack, the robot assumes
        both packs were considered.

        >>> v = {"flashy": 1.0, "cheap": 3.0}
        >>> c = classify(["flashy", "cheap"], ["flashy"], v)
        >>> str(c.code), c.human_choice, c.best
        ('B2', 'flashy', 'cheap')
    """
    r = as_choice_set(robot, "robot")
    h = as_choice_set(human, "human")
    t = _check_tol(tol)
    r_set, h_set = set(r), set(h)
    union = list(r) + [c for c in h if c not in r_set]
    values = _reward_values(reward, union)

    if human_choice is None:
        c_h = _optimal_choice(h, values, r_set, t)
    else:
        try:
            inside = human_choice in h_set
        except TypeError:
            raise InvalidTypeError(
                f"human_choice {human_choice!r} is unhashable; choices must be hashable"
            ) from None
        if not inside:
            raise InvalidArgumentError(
                f"human_choice {human_choice!r} is not in the human's choice set"
            )
        c_h = human_choice

    rel = relation(r, h)
    v_star = max(values.values())

    def attains(c: T) -> bool:
        return values[c] >= v_star - t

    regions: tuple[tuple[Location, list[T]], ...] = (
        (Location.BOTH, [c for c in union if c in r_set and c in h_set]),
        (Location.ROBOT_ONLY, [c for c in union if c in r_set and c not in h_set]),
        (Location.HUMAN_ONLY, [c for c in union if c not in r_set]),
    )
    # v* is attained somewhere in the union, so some region has an attaining element.
    optimum, best = next((where, c) for where, region in regions for c in region if attains(c))

    if c_h not in r_set:
        code = MisspecificationClass.DETECTABLE
    elif rel is Relation.EQUAL:
        code = MisspecificationClass.EXACT
    elif optimum is Location.HUMAN_ONLY:
        code = MisspecificationClass.UNCLASSIFIED
    else:
        # c_H ∈ C_R ∩ C_H, so the sets intersect and the relation has a digit.
        letter = "A" if optimum is Location.BOTH else "B"
        assert not (letter == "B" and rel is Relation.SUBSET), "B1 cannot occur"
        code = MisspecificationClass(letter + _DIGIT[rel])
    return Classification(
        code=code, relation=rel, optimum=optimum, best=best, human_choice=c_h, v_star=v_star
    )


@dataclass(frozen=True, eq=False)
class MaskClassification:
    """The classification of many tuples over one master set, from :func:`classify_masks`.

    Every array has one entry per tuple ``p``; indices are rows of the master set.

    Attributes:
        codes: Class names, shape ``(P,)`` (``"A1"`` … ``"DETECTABLE"``, ``"UNCLASSIFIED"``).
        human_choice: Index of the optimal human's choice ``c_H``.
        relation: Relation names (``"EQUAL"``, ``"SUBSET"``, …).
        optimum: Location names (``"BOTH"``, ``"ROBOT_ONLY"``, ``"HUMAN_ONLY"``).
        best: Index of the optimal element ``.best`` of :func:`classify`.
        v_star: The optimal value over ``C_R ∪ C_H``.
    """

    codes: npt.NDArray[np.str_]
    human_choice: npt.NDArray[np.intp]
    relation: npt.NDArray[np.str_]
    optimum: npt.NDArray[np.str_]
    best: npt.NDArray[np.intp]
    v_star: npt.NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.codes.shape[0])

    def classification(self, p: int, choices: Sequence[T]) -> Classification[T]:
        """Tuple ``p`` as a :class:`Classification` over the master ``choices``."""
        return Classification(
            code=MisspecificationClass(str(self.codes[p])),
            relation=Relation(str(self.relation[p])),
            optimum=Location(str(self.optimum[p])),
            best=choices[int(self.best[p])],
            human_choice=choices[int(self.human_choice[p])],
            v_star=float(self.v_star[p]),
        )


def classify_masks(
    values: npt.ArrayLike, robot: npt.ArrayLike, human: npt.ArrayLike, *, tol: float = 0.0
) -> MaskClassification:
    """Classify many tuples at once, given as membership masks over a master set.

    The vectorised equivalent of :func:`classify` with an optimal human and both sets listed in
    master order (so "first in the order of ``C_H``" is "lowest index"): tuple ``p`` gets the
    same code, relation, optimum, best element and human choice as
    ``classify(C_R, C_H, values, tol=tol)`` with ``C_R``, ``C_H`` the rows of ``robot[p]`` and
    ``human[p]`` in increasing order.

    Args:
        values: True rewards of the master set, shape ``(n,)``, finite.
        robot: Masks of ``C_R``, shape ``(P, n)``, boolean, each row non-empty.
        human: Masks of ``C_H``, shape ``(P, n)``, likewise.
        tol: Tie tolerance ``≥ 0``.

    Returns:
        The :class:`MaskClassification`.

    Raises:
        InvalidArgumentError: For mismatched shapes, an empty set, non-finite values or a bad
            ``tol``.

    Examples:
        >>> r = [[True, False, True]]
        >>> h = [[True, True, False]]
        >>> out = classify_masks([1.0, 0.0, 2.0], r, h)
        >>> str(out.codes[0]), int(out.human_choice[0]), int(out.best[0])
        ('B3', 0, 2)
    """
    t = _check_tol(tol)
    try:
        v = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidTypeError("values must be an array of real rewards") from None
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)):
        raise InvalidArgumentError(
            f"values must be a non-empty 1-d array of finite rewards, got shape {v.shape}"
        )
    r = np.asarray(robot)
    h = np.asarray(human)
    if r.dtype != np.bool_ or h.dtype != np.bool_:
        raise InvalidTypeError("robot and human must be boolean membership masks")
    if r.shape != h.shape or r.ndim != 2 or r.shape[1] != v.size:
        raise InvalidArgumentError(
            f"robot and human masks must both have shape (P, {v.size}); got {r.shape}, {h.shape}"
        )
    if not (r.any(axis=1).all() and h.any(axis=1).all()):
        raise InvalidArgumentError("every robot and human set must be non-empty")
    vv = np.broadcast_to(v, r.shape)
    rows = np.arange(r.shape[0])
    max_h = np.where(h, vv, -np.inf).max(axis=1)
    cand = h & (vv >= max_h[:, None] - t)
    pref = cand & r
    choice = np.where(pref.any(axis=1), pref.argmax(axis=1), cand.argmax(axis=1))
    union = r | h
    v_star = np.where(union, vv, -np.inf).max(axis=1)
    attains = union & (vv >= v_star[:, None] - t)
    in_both = attains & r & h
    in_robot = attains & r & ~h
    in_human = attains & ~r
    both = in_both.any(axis=1)
    robot_only = ~both & in_robot.any(axis=1)
    optimum = np.where(both, "BOTH", np.where(robot_only, "ROBOT_ONLY", "HUMAN_ONLY"))
    best = np.where(
        both,
        in_both.argmax(axis=1),
        np.where(robot_only, in_robot.argmax(axis=1), in_human.argmax(axis=1)),
    )
    equal = (r == h).all(axis=1)
    r_extra = (r & ~h).any(axis=1)
    h_extra = (h & ~r).any(axis=1)
    meet = (r & h).any(axis=1)
    rel = np.where(
        equal,
        "EQUAL",
        np.where(
            ~r_extra,
            "SUBSET",
            np.where(~h_extra, "SUPERSET", np.where(meet, "INTERSECTING", "DISJOINT")),
        ),
    )
    digit = np.where(rel == "SUBSET", "1", np.where(rel == "SUPERSET", "2", "3"))
    letter = np.where(both, "A", "B")
    codes = np.char.add(letter, digit).astype("<U12")
    codes = np.where(optimum == "HUMAN_ONLY", "UNCLASSIFIED", codes)
    codes = np.where(equal, "EXACT", codes)
    codes = np.where(~r[rows, choice], "DETECTABLE", codes)
    return MaskClassification(
        codes=codes,
        human_choice=choice.astype(np.intp),
        relation=rel.astype("<U12"),
        optimum=optimum.astype("<U12"),
        best=best.astype(np.intp),
        v_star=v_star,
    )
