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
import itertools
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from numbers import Real
from typing import Any, Generic, TypeVar

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, MissingRewardError
from csmisspec_theory.validation import check_real, check_tol, float_array

__all__ = [
    "CLASS_CODES",
    "LOCATIONS",
    "PAPER_CLASSES",
    "RELATIONS",
    "Classification",
    "Location",
    "MisspecificationClass",
    "Relation",
    "Reward",
    "as_choice_set",
    "class_code",
    "classify",
    "optimal_choice",
    "relation",
    "tie_classes",
]

T = TypeVar("T", bound=Hashable)

Reward = Mapping[Any, float] | Callable[[Any], float]
"""A reward: a mapping from choices to real values, or a callable ``choice -> float``."""


class MisspecificationClass(enum.StrEnum):
    r"""The class code of a tuple ``⟨C_R, C_H⟩`` (paper, Table 1).

    ``A1``, ``A2``, ``A3``, ``B2``, ``B3`` are the paper's classes: the letter says where the
    optimum lies (``A``: in both sets; ``B``: only in the robot's), the digit how the sets relate
    (``1``: ``C_R ⊊ C_H``; ``2``: ``C_R ⊋ C_H``; ``3``: intersecting). ``B1`` cannot occur.
    ``EXACT`` means no misspecification (``C_R = C_H``); ``DETECTABLE`` means the human's
    choice is not in ``C_R``, so the robot sees an "impossible" choice; ``UNCLASSIFIED`` is a
    sub-optimal explicit human choice with the optimum only in ``C_H \ C_R`` (no cell of
    Table 1).

    ``str(m)`` is the code, e.g. ``"A1"``, and a member equals its code as a string
    (``MisspecificationClass.B2 == "B2"``). In arrays (:class:`MaskClassification`) a class is
    stored as its :attr:`int_code`, its position in :data:`CLASS_CODES`.
    """

    A1 = "A1"
    A2 = "A2"
    A3 = "A3"
    B2 = "B2"
    B3 = "B3"
    EXACT = "EXACT"
    DETECTABLE = "DETECTABLE"
    UNCLASSIFIED = "UNCLASSIFIED"

    @property
    def is_paper_class(self) -> bool:
        """Whether this is one of the paper's five classes A1, A2, A3, B2, B3."""
        return self in PAPER_CLASSES

    @property
    def int_code(self) -> int:
        """The integer code of the class in arrays: its position in :data:`CLASS_CODES`."""
        return CLASS_CODES.index(self)


PAPER_CLASSES: tuple[MisspecificationClass, ...] = (
    MisspecificationClass.A1,
    MisspecificationClass.A2,
    MisspecificationClass.A3,
    MisspecificationClass.B2,
    MisspecificationClass.B3,
)
"""The paper's five classes, in the paper's order."""

CLASS_CODES: tuple[MisspecificationClass, ...] = tuple(MisspecificationClass)
"""Every class in definition order; ``CLASS_CODES[i]`` is the class of integer code ``i``."""


class Relation(enum.StrEnum):
    """How the robot's set ``C_R`` relates to the human's set ``C_H``.

    ``SUBSET`` is code digit 1 (``C_R ⊊ C_H``), ``SUPERSET`` digit 2 (``C_R ⊋ C_H``),
    ``INTERSECTING`` digit 3 (neither contains the other, the intersection is non-empty).
    """

    EQUAL = "EQUAL"
    SUBSET = "SUBSET"
    SUPERSET = "SUPERSET"
    INTERSECTING = "INTERSECTING"
    DISJOINT = "DISJOINT"


class Location(enum.StrEnum):
    """Where the optimum ``v*`` over ``C_R ∪ C_H`` is attained (checked in this order)."""

    BOTH = "BOTH"
    """Attained in ``C_R ∩ C_H``."""
    ROBOT_ONLY = "ROBOT_ONLY"
    """Not in the intersection, but attained in ``C_R \\ C_H``."""
    HUMAN_ONLY = "HUMAN_ONLY"
    """Attained only in ``C_H \\ C_R``."""


RELATIONS: tuple[Relation, ...] = tuple(Relation)
"""Every relation in definition order; integer code ``i`` in arrays is ``RELATIONS[i]``."""

LOCATIONS: tuple[Location, ...] = tuple(Location)
"""Every location in definition order; integer code ``i`` in arrays is ``LOCATIONS[i]``."""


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
        values[c] = check_real(raw, f"reward of the choice {c!r}")
    return values


def relation(robot: Iterable[T], human: Iterable[T]) -> Relation:
    """How the robot's set relates to the human's set.

    Args:
        robot: The robot's assumed choice set ``C_R``.
        human: The human's real choice set ``C_H``.

    Returns:
        The :class:`Relation` of ``C_R`` to ``C_H``.

    Raises:
        InvalidTypeError: If a set is not an iterable of hashable choices (or is a string).
        InvalidArgumentError: If a set is empty or holds a choice twice.

    Examples:
        >>> relation(["a"], ["a", "b"])
        <Relation.SUBSET: 'SUBSET'>
    """
    # Order does not matter here, so a set or frozenset is accepted as well as a sequence.
    r = set(as_choice_set(list(robot) if isinstance(robot, set | frozenset) else robot, "robot"))
    h = set(as_choice_set(list(human) if isinstance(human, set | frozenset) else human, "human"))
    if r == h:
        return Relation.EQUAL
    if r < h:
        return Relation.SUBSET
    if r > h:
        return Relation.SUPERSET
    if r & h:
        return Relation.INTERSECTING
    return Relation.DISJOINT


def tie_classes(values: Sequence[float], tol: float = 0.0) -> list[int]:
    """Group values into tie classes (SPEC §2.2): sort them; a gap above ``tol`` starts a class.

    Args:
        values: The values of ``C_R ∪ C_H``, in any order.
        tol: The tie tolerance ``≥ 0``.

    Returns:
        The class of each value, in the order given: ``0`` is the highest class, ``1`` the next.
        Grouping the whole union at once makes ties transitive (chained gaps within ``tol``
        are one class) and the same for a tuple and its swap.

    Examples:
        >>> tie_classes([0.0, 6e-10, 1.2e-9, -1.0], tol=1e-9)
        [0, 0, 0, 1]
    """
    t = check_tol(tol)
    values = float_array(values, "values", 1).tolist()
    order = sorted(range(len(values)), key=lambda i: -values[i])
    out = [0] * len(values)
    level = 0
    for prev, i in itertools.pairwise(order):
        if values[prev] - values[i] > t:
            level += 1
        out[i] = level
    return out


def optimal_choice(
    human: Iterable[T],
    reward: Reward,
    *,
    prefer: Iterable[T] = (),
    tol: float = 0.0,
) -> T:
    """The choice of an optimal human from ``human`` (SPEC §2.2).

    A maximiser of ``reward`` over ``human``: an element of the highest tie class present in
    ``human``, the tie classes formed over ``human ∪ prefer`` (:func:`tie_classes`). Among tied
    maximisers it prefers one that is also in ``prefer`` (the robot's set), then the first in the
    order of ``human``.

    Args:
        human: The human's choice set, in order.
        reward: The true reward, a mapping or a callable (evaluated on ``human`` and ``prefer``).
        prefer: Choices to prefer among tied maximisers (usually ``C_R``).
        tol: Absolute tolerance for ties, ``≥ 0``.

    Returns:
        The chosen element of ``human``.

    Raises:
        InvalidArgumentError: If ``human`` is empty or has duplicates, a reward is not finite,
            or ``tol`` is negative or NaN.
        InvalidTypeError: If ``human`` or ``prefer`` is not a collection of hashable choices.

    Examples:
        >>> optimal_choice(["x", "y", "z"], {"x": 1.0, "y": 2.0, "z": 2.0}, prefer=["z"])
        'z'
    """
    h = as_choice_set(human, "human")
    t = check_tol(tol)
    h_set = set(h)
    preferred = _preferred(prefer)
    extra = [c for c in preferred if c not in h_set]
    values = _reward_values(reward, [*h, *extra])
    return _optimal_choice(h, values, set(preferred), t)


def _preferred(prefer: Iterable[T]) -> tuple[T, ...]:
    """``prefer`` as distinct choices in order: any iterable of hashables (may be empty)."""
    if isinstance(prefer, str | bytes) or not isinstance(prefer, Iterable):
        raise InvalidTypeError(
            f"prefer must be a collection of choices (the robot's set), got {type(prefer).__name__}"
        )
    try:
        return tuple(dict.fromkeys(prefer))
    except TypeError:
        raise InvalidTypeError(
            "prefer holds an unhashable choice (a list or an array?); choices must be hashable"
        ) from None


def _optimal_choice(h: Sequence[T], values: Mapping[T, float], prefer: set[T], tol: float) -> T:
    """The optimal human's choice; ``values`` holds every element of ``C_R ∪ C_H``."""
    union = list(values)
    level = dict(zip(union, tie_classes([values[c] for c in union], tol), strict=True))
    top = min(level[c] for c in h)
    maximisers = [c for c in h if level[c] == top]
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
        tol: Absolute tolerance ``≥ 0`` of the tie classes over ``C_R ∪ C_H``
            (:func:`tie_classes`): ``x`` attains ``v*`` when it is in the highest class.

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
    t = check_tol(tol)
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
    level = dict(zip(union, tie_classes([values[c] for c in union], t), strict=True))
    regions: tuple[tuple[Location, list[T]], ...] = (
        (Location.BOTH, [c for c in union if c in r_set and c in h_set]),
        (Location.ROBOT_ONLY, [c for c in union if c in r_set and c not in h_set]),
        (Location.HUMAN_ONLY, [c for c in union if c not in r_set]),
    )
    # The highest tie class is non-empty, so some region has an element that attains v*.
    optimum, best = next((where, c) for where, region in regions for c in region if level[c] == 0)
    return Classification(
        code=class_code(c_h in r_set, rel, optimum),
        relation=rel,
        optimum=optimum,
        best=best,
        human_choice=c_h,
        v_star=v_star,
    )


def class_code(inside: bool, rel: Relation, optimum: Location) -> MisspecificationClass:
    """The class code from its three ingredients (SPEC §2.2, Table 1).

    Args:
        inside: Whether ``c_H ∈ C_R``.
        rel: The relation of ``C_R`` to ``C_H``.
        optimum: Where ``v*`` is attained.

    Examples:
        >>> str(class_code(True, Relation.SUPERSET, Location.ROBOT_ONLY))
        'B2'
    """
    if not inside:
        return MisspecificationClass.DETECTABLE
    if rel is Relation.EQUAL:
        return MisspecificationClass.EXACT
    if optimum is Location.HUMAN_ONLY:
        return MisspecificationClass.UNCLASSIFIED
    # c_H ∈ C_R ∩ C_H, so the sets intersect and the relation has a digit.
    letter = "A" if optimum is Location.BOTH else "B"
    assert not (letter == "B" and rel is Relation.SUBSET), "B1 cannot occur"
    return MisspecificationClass(letter + _DIGIT[rel])
