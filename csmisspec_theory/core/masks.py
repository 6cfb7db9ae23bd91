r"""Batched classification: many tuples over one master set, as membership masks (SPEC §2.2).

The vectorised equivalent of :func:`~csmisspec_theory.core.choices.classify`, with integer class,
relation and location codes in arrays, and the constructor of a classification from its
ingredients for feedback types whose sets are implicit.
"""

from __future__ import annotations

import itertools
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import TypeVar, cast

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import (
    CLASS_CODES,
    LOCATIONS,
    RELATIONS,
    Classification,
    Location,
    MisspecificationClass,
    Relation,
    class_code,
)
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_array, check_tol, float_array

__all__ = [
    "SUBSET_PAIRS_MAX_N",
    "MaskClassification",
    "classification_from_parts",
    "classify_masks",
    "classify_subset_pairs",
    "index_set_masks",
]

T = TypeVar("T")

IntArray = npt.NDArray[np.intp]
CodeArray = npt.NDArray[np.int8]

# _CODE_TABLE[inside, relation, optimum]: the integer class code, from the one definition.
_CODE_TABLE = np.array(
    [
        [
            [
                class_code(bool(inside), rel, opt).int_code
                if not (bool(inside) and rel is Relation.SUBSET and opt is Location.ROBOT_ONLY)
                and not (bool(inside) and rel is Relation.DISJOINT)
                else -1
                for opt in Location
            ]
            for rel in Relation
        ]
        for inside in (0, 1)
    ],
    dtype=np.int8,
)


@dataclass(frozen=True, eq=False)
class MaskClassification:
    """The classification of many tuples over one master set, from :func:`classify_masks`.

    Every array has one entry per tuple ``p``; indices are rows of the master set. Codes,
    relations and locations are integer codes into :data:`CLASS_CODES`, :data:`RELATIONS` and
    :data:`LOCATIONS` (compare with :meth:`where`, never with strings).

    Attributes:
        code: Integer class codes, shape ``(P,)`` (``CLASS_CODES[code[p]]`` is the class).
        human_choice: Index of the human's choice ``c_H``.
        relation: Integer relation codes (``RELATIONS[relation[p]]``).
        optimum: Integer location codes (``LOCATIONS[optimum[p]]``).
        best: Index of the optimal element ``.best`` of :func:`classify`.
        v_star: The optimal value over ``C_R ∪ C_H``.
    """

    code: CodeArray
    human_choice: IntArray
    relation: CodeArray
    optimum: CodeArray
    best: IntArray
    v_star: npt.NDArray[np.float64]

    def __len__(self) -> int:
        return int(self.code.shape[0])

    def where(self, cls: MisspecificationClass | str) -> npt.NDArray[np.bool_]:
        """Boolean mask of the tuples of class ``cls``, shape ``(P,)``.

        Raises:
            InvalidArgumentError: For a name that is no class.
        """
        try:
            code = MisspecificationClass(cls).int_code
        except ValueError:
            names = " ".join(str(c) for c in MisspecificationClass)
            raise InvalidArgumentError(f"unknown class {cls!r}; expected one of {names}") from None
        mask: npt.NDArray[np.bool_] = self.code == code
        return mask

    def classes(self) -> list[MisspecificationClass]:
        """The class of each tuple, as enum members."""
        return [CLASS_CODES[int(c)] for c in self.code]

    def classification(self, p: int, choices: Sequence[T]) -> Classification[T]:
        """Tuple ``p`` as a :class:`Classification` over the master ``choices``."""
        return Classification(
            code=CLASS_CODES[int(self.code[p])],
            relation=RELATIONS[int(self.relation[p])],
            optimum=LOCATIONS[int(self.optimum[p])],
            best=choices[int(self.best[p])],
            human_choice=choices[int(self.human_choice[p])],
            v_star=float(self.v_star[p]),
        )


def _mask_tie_classes(
    v: npt.NDArray[np.float64], union: npt.NDArray[np.bool_], tol: float
) -> IntArray:
    """Tie classes of every row's union at once: ``(P, n)`` class of each member (0 = top).

    Non-members get a class too (that of the member above them); callers mask them out.
    """
    order = np.argsort(-v, kind="stable")
    vs = v[order]
    us = union[:, order]
    n = v.size
    if n < 2 or bool(np.all(vs[:-1] - vs[1:] > tol)):
        # No two master values within tol: every member of a union is its own class, so a
        # member's class is its rank in the union (the general rule below gives the same).
        ranked = np.maximum(np.cumsum(us, axis=1) - 1, 0)
        fast: IntArray = np.empty_like(ranked)
        fast[:, order] = ranked
        return fast
    idx = np.where(us, np.arange(n), -1)
    last = np.maximum.accumulate(idx, axis=1)  # last member at or before each position
    prev = np.concatenate([np.full((us.shape[0], 1), -1), last[:, :-1]], axis=1)
    gap = us & (prev >= 0) & (vs[np.maximum(prev, 0)] - vs[None, :] > tol)
    level_sorted = np.cumsum(gap, axis=1)
    level = np.empty_like(level_sorted)
    level[:, order] = level_sorted
    return level


def classify_masks(
    values: npt.ArrayLike,
    robot: npt.ArrayLike,
    human: npt.ArrayLike,
    *,
    tol: float = 0.0,
    human_choice: npt.ArrayLike | None = None,
) -> MaskClassification:
    """Classify many tuples at once, given as membership masks over a master set.

    The vectorised equivalent of :func:`classify` with both sets listed in master order (so
    "first in the order of ``C_H``" is "lowest index"): tuple ``p`` gets the same code, relation,
    optimum, best element and human choice as ``classify(C_R, C_H, values, tol=tol)`` with
    ``C_R``, ``C_H`` the rows of ``robot[p]`` and ``human[p]`` in increasing order.

    Args:
        values: True rewards of the master set, shape ``(n,)``, finite.
        robot: Masks of ``C_R``, shape ``(P, n)``, boolean, each row non-empty.
        human: Masks of ``C_H``, shape ``(P, n)``, likewise.
        tol: Tie tolerance ``≥ 0`` (tie classes over each ``C_R ∪ C_H``).
        human_choice: The human's choice of each tuple, master indices ``(P,)`` inside
            ``C_H``; ``None`` for the optimal human of :func:`optimal_choice`.

    Returns:
        The :class:`MaskClassification`.

    Raises:
        InvalidArgumentError: For mismatched shapes, an empty set, non-finite values, a bad
            ``tol`` or a human choice outside its ``C_H``.

    Examples:
        >>> r = [[True, False, True]]
        >>> h = [[True, True, False]]
        >>> out = classify_masks([1.0, 0.0, 2.0], r, h)
        >>> str(out.classes()[0]), int(out.human_choice[0]), int(out.best[0])
        ('B3', 0, 2)
    """
    t = check_tol(tol)
    v = float_array(values, "values", 1)
    if v.size == 0:
        raise InvalidArgumentError(
            f"values must be a non-empty 1-d array of finite rewards, got shape {v.shape}"
        )
    r = as_array(robot, "robot")
    h = as_array(human, "human")
    if r.dtype != np.bool_ or h.dtype != np.bool_:
        raise InvalidTypeError("robot and human must be boolean membership masks")
    if r.shape != h.shape or r.ndim != 2 or r.shape[1] != v.size:
        raise InvalidArgumentError(
            f"robot and human masks must both have shape (P, {v.size}); got {r.shape}, {h.shape}"
        )
    if not (r.any(axis=1).all() and h.any(axis=1).all()):
        raise InvalidArgumentError("every robot and human set must be non-empty")
    rows = np.arange(r.shape[0])
    union = r | h
    level = _mask_tie_classes(v, union, t)
    if human_choice is None:
        h_level = np.where(h, level, np.iinfo(level.dtype).max).min(axis=1)
        cand = h & (level == h_level[:, None])
        pref = cand & r
        choice = np.where(pref.any(axis=1), pref.argmax(axis=1), cand.argmax(axis=1))
    else:
        choice = np.asarray(human_choice)
        if choice.shape != (r.shape[0],) or not np.issubdtype(choice.dtype, np.integer):
            raise InvalidArgumentError(
                f"human_choice must be {r.shape[0]} integer master indices, got {choice!r}"
            )
        if np.any((choice < 0) | (choice >= v.size)) or not h[rows, choice].all():
            raise InvalidArgumentError("every human_choice must be a member of its human set")
    v_star = np.where(union, v[None, :], -np.inf).max(axis=1)
    attains = union & (level == 0)
    in_both = attains & r & h
    in_robot = attains & r & ~h
    in_human = attains & ~r
    both = in_both.any(axis=1)
    robot_only = ~both & in_robot.any(axis=1)
    optimum = np.where(both, 0, np.where(robot_only, 1, 2))  # LOCATIONS order
    best = np.where(
        both,
        in_both.argmax(axis=1),
        np.where(robot_only, in_robot.argmax(axis=1), in_human.argmax(axis=1)),
    )
    equal = (r == h).all(axis=1)
    r_extra = (r & ~h).any(axis=1)
    h_extra = (h & ~r).any(axis=1)
    meet = (r & h).any(axis=1)
    rel = np.where(equal, 0, np.where(~r_extra, 1, np.where(~h_extra, 2, np.where(meet, 3, 4))))
    return classification_from_parts(r[rows, choice], rel, optimum, choice, best, v_star)


def classification_from_parts(
    inside: npt.ArrayLike,
    relation: npt.ArrayLike,
    optimum: npt.ArrayLike,
    human_choice: npt.ArrayLike,
    best: npt.ArrayLike,
    v_star: npt.ArrayLike,
) -> MaskClassification:
    """The classification of tuples from its ingredients (SPEC §2.2), for sets given implicitly.

    :func:`classify_masks` computes the ingredients from membership masks; a feedback type whose
    sets are implicit (a correction tube) computes them its own way (membership of ``c_H`` in
    ``C_R``, the relation from exact counts, where the optimum lies by a max DP) and gets the
    same codes from the one table of Table 1.

    Args:
        inside: Whether ``c_H ∈ C_R``, ``(P,)`` bool.
        relation: Integer relation codes into :data:`RELATIONS`, ``(P,)``.
        optimum: Integer location codes into :data:`LOCATIONS`, ``(P,)``.
        human_choice: The human's choice per tuple, ``(P,)`` (any integer labels).
        best: One optimal element per tuple, ``(P,)`` (likewise).
        v_star: The optimal value per tuple, ``(P,)``.

    Raises:
        InvalidArgumentError: For an impossible combination (``B1``, or a disjoint tuple whose
            human choice is in ``C_R``).

    Examples:
        >>> out = classification_from_parts([True], [2], [1], [0], [1], [3.0])
        >>> str(out.classes()[0])
        'B2'
    """
    ins = np.asarray(inside, dtype=bool)
    rel = np.asarray(relation, dtype=np.intp)
    opt = np.asarray(optimum, dtype=np.intp)
    code = _CODE_TABLE[ins.astype(np.intp), rel, opt]
    if np.any(code < 0):
        bad = int(np.flatnonzero(code < 0)[0])
        raise InvalidArgumentError(
            f"tuple {bad}: no class has c_H in C_R with relation {RELATIONS[rel[bad]]} and the "
            f"optimum {LOCATIONS[opt[bad]]} (B1 cannot occur)"
        )
    return MaskClassification(
        code=code,
        human_choice=np.asarray(human_choice).astype(np.intp),
        relation=rel.astype(np.int8),
        optimum=opt.astype(np.int8),
        best=np.asarray(best).astype(np.intp),
        v_star=np.asarray(v_star, dtype=np.float64),
    )


SUBSET_PAIRS_MAX_N = 12
"""Largest master set :func:`classify_subset_pairs` enumerates (``(2¹² − 1)²`` ≈ 16.8 M pairs)."""

_CHUNK_PAIRS = 2**18
"""Pairs classified at once by :func:`classify_subset_pairs` (bounds its working memory)."""


def classify_subset_pairs(values: npt.ArrayLike, *, tol: float = 0.0) -> MaskClassification:
    """Classify every ordered pair of non-empty subsets of a small master set, bit by bit.

    The same classification as ``classify_masks(values, *enumerate_pairs(n), tol=tol)`` (the
    optimal human), tuple for tuple and in the same order (pair ``(C_R, C_H)`` at
    ``(r − 1)·(2ⁿ − 1) + (h − 1)`` where ``r`` and ``h`` are the sets' bit codes, element ``j``
    being bit ``j``), but computed from per-subset tables with integer bit operations instead of
    ``(P, n)`` masks: the tie classes of each union, its top tie class and the lowest member of a
    set are looked up once per subset, so ``n = 12`` (16.8 M pairs) takes seconds.

    Args:
        values: True rewards of the master set, shape ``(n,)`` with ``1 ≤ n ≤ 12``, finite.
        tol: Tie tolerance ``≥ 0``.

    Returns:
        The :class:`MaskClassification` of all ``(2ⁿ − 1)²`` pairs.

    Raises:
        InvalidArgumentError: For ``n`` outside ``1 … 12``, non-finite values or a bad ``tol``.

    Examples:
        >>> out = classify_subset_pairs([1.0, 0.0])
        >>> [str(c) for c in out.classes()]  # codes 1 = {0}, 2 = {1}, 3 = {0, 1}
        ['EXACT', 'DETECTABLE', 'A1', 'DETECTABLE', 'EXACT', 'DETECTABLE', 'A2', 'B2', 'EXACT']
    """
    t = check_tol(tol)
    v = float_array(values, "values", 1)
    n = v.size
    if not 1 <= n <= SUBSET_PAIRS_MAX_N:
        raise InvalidArgumentError(
            f"values must hold 1 to {SUBSET_PAIRS_MAX_N} rewards for an exhaustive "
            f"classification, got {n}"
        )
    k = 2**n - 1
    tables = _SubsetTables.build(v, t)
    out = {
        "code": np.empty(k * k, dtype=np.int8),
        "human_choice": np.empty(k * k, dtype=np.intp),
        "relation": np.empty(k * k, dtype=np.int8),
        "optimum": np.empty(k * k, dtype=np.int8),
        "best": np.empty(k * k, dtype=np.intp),
        "v_star": np.empty(k * k, dtype=np.float64),
    }
    rows = max(1, _CHUNK_PAIRS // k)
    human = np.arange(1, k + 1, dtype=np.int16)[None, :]
    for lo in range(0, k, rows):
        robot = np.arange(lo + 1, min(lo + rows, k) + 1, dtype=np.int16)[:, None]
        span = slice(lo * k, (lo + robot.shape[0]) * k)
        tables.classify_into(robot, human, {name: array[span] for name, array in out.items()})
    return MaskClassification(**out)


@dataclass(frozen=True)
class _SubsetTables:
    """Per-subset lookup tables of :func:`classify_subset_pairs` (index: a set's bit code)."""

    n: int
    tied: npt.NDArray[np.int16]  # (2ⁿ·n,): members of union u tied with element e, at u·n + e
    top: npt.NDArray[np.intp]  # (2ⁿ,): an element of highest value in the set
    top_class: npt.NDArray[np.int16]  # (2ⁿ,): the members of the set's top tie class
    v_star: npt.NDArray[np.float64]  # (2ⁿ,): the set's highest value
    lowest: npt.NDArray[np.intp]  # (2ⁿ,): the set's lowest member

    @classmethod
    def build(cls, v: npt.NDArray[np.float64], tol: float) -> _SubsetTables:
        n = v.size
        codes = np.arange(2**n)
        bits = ((codes[:, None] >> np.arange(n)) & 1).astype(bool)
        level = _mask_tie_classes(v, bits | ~bits.any(axis=1, keepdims=True), tol)
        same = (level[:, :, None] == level[:, None, :]) & bits[:, None, :]
        tied = (same * (1 << np.arange(n))).sum(axis=2).astype(np.int16)
        masked = np.where(bits, v[None, :], -np.inf)
        top = np.argmax(masked, axis=1)
        return cls(
            n=n,
            tied=tied.ravel(),
            top=top,
            top_class=tied[codes, top],
            v_star=masked.max(axis=1),
            lowest=np.argmax(bits, axis=1).astype(np.intp),
        )

    def classify_into(
        self,
        robot: npt.NDArray[np.int16],
        human: npt.NDArray[np.int16],
        out: dict[str, npt.NDArray[np.generic]],
    ) -> None:
        """Classify the pairs of bit codes ``robot`` ``(R, 1)`` × ``human`` ``(1, H)`` into ``out``.

        ``out`` holds the flat ``(R·H,)`` slices of the :class:`MaskClassification` fields.
        """
        r, h = robot, human
        union = r | h
        cand = h & self.tied[union.astype(np.int32) * self.n + self.top[h]]
        pref = cand & r  # C_H's top tie class (within the union), inside C_R
        choice = self.lowest[np.where(pref != 0, pref, cand)]
        attains = self.top_class[union]
        in_both, in_robot = attains & r & h, attains & r & ~h
        both, robot_only = in_both != 0, in_robot != 0
        optimum = np.where(both, 0, np.where(robot_only, 1, 2)).astype(np.int8)
        best = self.lowest[np.where(both, in_both, np.where(robot_only, in_robot, attains & ~r))]
        r_extra, h_extra = (r & ~h) != 0, (h & ~r) != 0
        rel = np.where(
            r == h, 0, np.where(~r_extra, 1, np.where(~h_extra, 2, np.where((r & h) != 0, 3, 4)))
        ).astype(np.int8)
        inside = ((r >> choice) & 1).astype(np.int8)
        code = _FLAT_CODES[(inside * len(Relation) + rel) * len(Location) + optimum]
        if np.any(code < 0):  # pragma: no cover - the definitions exclude it (B1, disjoint)
            raise AssertionError("a subset pair with no class")
        for name, value in (("code", code), ("human_choice", choice), ("relation", rel),
                            ("optimum", optimum), ("best", best),
                            ("v_star", self.v_star[union])):  # fmt: skip
            out[name][...] = value.ravel()


_FLAT_CODES = _CODE_TABLE.reshape(-1)
"""``_CODE_TABLE`` flattened: the code of (inside, relation, optimum) at one integer index."""


_INDEX_COLLECTIONS = (list, tuple, range, set, frozenset)
"""The types of the index collections :func:`index_set_masks` reads at once."""


def index_set_masks(sets: Sequence[object], n: int) -> npt.NDArray[np.bool_] | None:
    """``(S, n)`` membership masks of ``S`` sets, all parsed at once, or ``None``.

    Each set is an ``(n,)`` boolean mask, taken as is, or a list, tuple, range or set of
    distinct integer indices in ``[0, n)``. Every index of every set is read in one pass: the
    types once over the flat list, then one conversion, one range check and one duplicate check
    for all of them. Emptiness is left to the caller. ``None`` when any set is something else
    or breaks a rule (a wrong type, an index out of range or repeated, a mask of another shape):
    the caller then parses the sets one by one to name the first error, as its message must.

    Args:
        sets: The sets.
        n: The size of the master set.

    Returns:
        The masks, or ``None``.

    Examples:
        >>> index_set_masks([[2, 0], range(1), np.array([False, True, False])], 3).tolist()
        [[True, False, True], [True, False, False], [False, True, False]]
        >>> index_set_masks([[0, 0]], 3) is None  # a repeated index: parse one by one
        True
    """
    masks = np.zeros((len(sets), n), dtype=bool)
    listed: Sequence[int] = range(len(sets))
    if not set(map(type, sets)).issubset(_INDEX_COLLECTIONS):  # some masks, or worse
        listed = []
        for s, spec in enumerate(sets):
            if type(spec) in _INDEX_COLLECTIONS:
                listed.append(s)
            elif type(spec) is np.ndarray and spec.dtype == np.bool_ and spec.shape == (n,):
                masks[s] = spec
            else:
                return None
    chosen = cast("list[Collection[object]]", [sets[s] for s in listed])
    flat: list[object] = list(itertools.chain.from_iterable(chosen))
    if not all(t is int or issubclass(t, np.integer) for t in set(map(type, flat))):
        return None  # bool (a subclass of int), floats, strings: the careful parse refuses them
    try:
        values = np.array(flat, dtype=np.intp)
    except OverflowError:
        return None
    if values.size and (values.min() < 0 or values.max() >= n):
        return None
    lengths = np.fromiter(map(len, chosen), dtype=np.intp, count=len(chosen))
    keys = np.repeat(np.array(listed, dtype=np.intp) * n, lengths) + values  # flat positions
    if keys.size > 1 and bool((np.diff(np.sort(keys)) == 0).any()):
        return None
    masks.ravel()[keys] = True
    return masks
