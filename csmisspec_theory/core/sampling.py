r"""Class-conditional samplers of choice-set tuples over a master set (SPEC §4).

A master set is any ordered list of choices with their true rewards ``v``; the samplers work on
indices ``0 … n−1`` into it, so they serve the gridworld (where the master set is ``C_M(x)``)
and any other domain. Every tuple is a pair of index tuples ``(C_R, C_H)`` in master order.

**The distribution each sampler draws from.** For a class of letter ``A`` or ``B`` and digit
``1``, ``2`` or ``3``, one draw is:

1. a union size ``u`` uniform on the sizes the class can use (``2 … max_union``; three for
   ``B3``), and a union ``U`` uniform among the ``u``-subsets of the master set;
2. for ``A`` classes, one maximiser ``x`` of ``v`` over ``U`` (within ``tol``), uniform among
   them, goes into the intersection ``I = C_R ∩ C_H``; for ``B`` classes, every maximiser of
   ``v`` over ``U`` goes into ``C_R \ C_H``, and one maximiser ``y`` of the rest of ``U``,
   uniform among them, goes into ``I``;
3. every other element of ``U`` goes, independently and uniformly, to one of the groups the
   relation allows: ``I`` or ``C_H \ C_R`` (digit 1), ``I`` or ``C_R \ C_H`` (digit 2), any of
   the three (digit 3);
4. a draw in which a group the relation needs is empty, or a tuple already drawn, is redrawn.

So a tuple has its class *by construction*: for ``A`` classes ``x`` attains ``v*`` inside the
intersection; for ``B`` classes ``v*`` is attained only in ``C_R \ C_H`` and ``y`` attains the
maximum over ``C_H``, so the optimal human (who prefers choices in ``C_R`` among ties) picks a
choice inside ``C_R``. The redraw in step 4 is on the structure only, never on the classifier.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from itertools import count
from typing import Literal

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.choices import MisspecificationClass
from csmisspec_theory.errors import ImpossibleRequestError, InvalidArgumentError, InvalidTypeError
from csmisspec_theory.validation import as_sequence, float_array, is_real

__all__ = [
    "MAX_SEQUENTIAL_TUPLES",
    "MAX_TUPLES",
    "IndexPair",
    "enumerate_pairs",
    "sample_class_tuples",
    "sample_tuples",
    "swap",
]

IndexPair = tuple[tuple[int, ...], tuple[int, ...]]
"""A tuple ``(C_R, C_H)`` of index tuples into a master set, each in increasing order."""

M = MisspecificationClass
_GROUPS = {"1": ("I", "H"), "2": ("I", "R"), "3": ("I", "R", "H")}
_NEEDS = {"1": ("H",), "2": ("R",), "3": ("R", "H")}
_MAX_FAILURES = 2000
_MAX_BATCH = 2**15

MAX_SEQUENTIAL_TUPLES = 20_000
"""The most tuples :func:`sample_tuples` draws one at a time (``method="sequential"``).

A sequential draw costs about 0.4 ms in Python (20 choices, 2 cores), so the limit is about
8 s of work; ``method="vectorised"`` draws from the same distribution about 40 times faster."""

_MICROSECONDS_PER_TUPLE = {"sequential": 400, "vectorised": 7}

MAX_TUPLES = 10**6
"""The most tuples :func:`sample_tuples` draws in one call with ``method="vectorised"`` (a few
seconds and a few hundred MB of index tuples; draw larger samples in batches with ``exclude``)."""


def swap(pair: IndexPair) -> IndexPair:
    """The swapped tuple ``(C_H, C_R)``: A1 ↔ A2, A3 → A3 (SPEC §2.6).

    Raises:
        InvalidTypeError: If ``pair`` is not a sequence of two items.

    Examples:
        >>> swap(((0,), (0, 1)))
        ((0, 1), (0,))
    """
    items = as_sequence(pair, "pair")
    if len(items) != 2:
        raise InvalidTypeError(f"pair must be a tuple (C_R, C_H) of two sets, got {pair!r}")
    return items[1], items[0]


def _values(values: npt.ArrayLike) -> npt.NDArray[np.float64]:
    v = float_array(values, "values", 1)
    if v.size == 0:
        raise InvalidArgumentError(f"values must be a non-empty 1-d array, got shape {v.shape}")
    return v


def _paper_code(code: MisspecificationClass | str) -> MisspecificationClass:
    try:
        m = code if isinstance(code, MisspecificationClass) else MisspecificationClass(code)
    except (ValueError, TypeError):
        raise InvalidArgumentError(
            f"unknown class {code!r:.40}; expected one of A1 A2 A3 B2 B3"
        ) from None
    if not m.is_paper_class:
        raise InvalidArgumentError(f"class {m} cannot be sampled; expected one of A1 A2 A3 B2 B3")
    return m


def _levels(v: npt.NDArray[np.float64], tol: float) -> int:
    """How many distinct reward levels (maximal runs within tol, from the top) there are."""
    order = np.sort(v)[::-1]
    levels, top = 1, order[0]
    for x in order[1:]:
        if x < top - tol:
            levels += 1
            top = x
    return levels


def _min_union(m: MisspecificationClass) -> int:
    return 3 if m is M.B3 else 2


def _feasible(m: MisspecificationClass, v: npt.NDArray[np.float64], tol: float) -> str | None:
    """Why the class cannot be drawn from this master set, or None when it can."""
    n = v.size
    if n < _min_union(m):
        return f"{m} needs at least {_min_union(m)} choices in the master set, it has {n}"
    if str(m).startswith("B") and _levels(v, tol) < 2:
        return (
            f"{m} needs a choice strictly better than another (by more than tol={tol}); all "
            f"{n} choices of the master set have the same reward"
        )
    return None


def _draw_one(
    m: MisspecificationClass,
    v: npt.NDArray[np.float64],
    rng: np.random.Generator,
    tol: float,
    max_union: int,
) -> IndexPair | None:
    """One draw of the procedure in the module docstring; None when step 4 rejects it."""
    n = v.size
    lo = _min_union(m)
    u = int(rng.integers(lo, max_union + 1))
    union = np.sort(rng.choice(n, size=u, replace=False))
    vals = v[union]
    top = vals.max()
    is_max = vals >= top - tol
    digit = str(m)[1]
    group = np.full(u, "", dtype=object)
    rest = np.ones(u, dtype=bool)
    if str(m).startswith("A"):
        x = int(rng.choice(np.flatnonzero(is_max)))
        group[x] = "I"
        rest[x] = False
    else:
        group[is_max] = "R"
        rest[is_max] = False
        if not rest.any():
            return None
        second = vals[rest].max()
        cand = np.flatnonzero(rest & (vals >= second - tol))
        y = int(rng.choice(cand))
        group[y] = "I"
        rest[y] = False
    allowed = _GROUPS[digit]
    for i in np.flatnonzero(rest):
        group[i] = allowed[int(rng.integers(len(allowed)))]
    if any(not np.any(group == g) for g in _NEEDS[digit]):
        return None
    robot = tuple(int(union[i]) for i in range(u) if group[i] in ("I", "R"))
    human = tuple(int(union[i]) for i in range(u) if group[i] in ("I", "H"))
    return robot, human


def _draw_batch(
    m: MisspecificationClass,
    v: npt.NDArray[np.float64],
    rng: np.random.Generator,
    tol: float,
    max_union: int,
    count: int,
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """``count`` independent draws of the procedure at once: ``(robot, human, kept)`` masks.

    Each row has the distribution of one :func:`_draw_one` (steps 1–3 of the module docstring;
    ``kept`` is False where step 4 rejects the structure), from a different stream of numbers.
    """
    n = v.size
    rows = np.arange(count)
    size = rng.integers(_min_union(m), max_union + 1, size=count)
    position = np.argsort(np.argsort(rng.random((count, n)), axis=1), axis=1)
    union = position < size[:, None]  # a uniform size-u subset
    top = np.where(union, v, -np.inf).max(axis=1)
    is_max = union & (v >= top[:, None] - tol)
    kept = np.ones(count, dtype=bool)
    if str(m).startswith("A"):
        pick = np.argmax(np.where(is_max, rng.random((count, n)), -1.0), axis=1)
        robot_only = np.zeros((count, n), dtype=bool)
    else:
        robot_only = is_max  # every maximiser only in C_R
        rest = union & ~is_max
        kept &= rest.any(axis=1)
        second = np.where(rest, v, -np.inf).max(axis=1)
        cand = rest & (v >= second[:, None] - tol)
        pick = np.argmax(np.where(cand, rng.random((count, n)), -1.0), axis=1)
    both = np.zeros((count, n), dtype=bool)
    both[rows, pick] = True
    rest = union & ~both & ~robot_only
    allowed = _GROUPS[str(m)[1]]
    group = np.asarray(allowed)[rng.integers(len(allowed), size=(count, n))]
    both |= rest & (group == "I")
    robot_only = robot_only | (rest & (group == "R"))
    human_only = rest & (group == "H")
    for need in _NEEDS[str(m)[1]]:
        kept &= (robot_only if need == "R" else human_only).any(axis=1)
    return both | robot_only, both | human_only, kept


def sample_tuples(
    values: npt.ArrayLike,
    code: MisspecificationClass | str,
    size: int,
    rng: np.random.Generator,
    *,
    tol: float = 1e-9,
    max_union: int | None = None,
    symmetric: bool = False,
    exclude: Sequence[IndexPair] = (),
    method: Literal["sequential", "vectorised"] = "sequential",
) -> list[IndexPair]:
    """Draw ``size`` distinct tuples of one class over a master set (module docstring).

    Args:
        values: True rewards of the master set's choices, shape ``(n,)``, in master order.
        code: The class: A1, A2, A3, B2 or B3.
        size: How many distinct tuples.
        rng: The random generator (the only source of randomness).
        tol: Tie tolerance, as in :func:`~csmisspec_theory.classify` (1e-9 in experiments).
        max_union: Largest ``|C_R ∪ C_H|``; the master set's size by default.
        symmetric: Draw swap-closed halves: ``size/2`` tuples and their swaps, interleaved
            (A1 with A2 swaps are other classes, so this is for A3; ``size`` must be even).
        exclude: Tuples that must not be drawn (e.g. those of an earlier call).
        method: ``"sequential"`` draws one tuple at a time; ``"vectorised"`` draws many
            candidates at once with array operations, from the same distribution but a
            different stream of numbers (so other tuples from the same seed), far faster for
            thousands of tuples.

    Returns:
        ``size`` distinct tuples ``(C_R, C_H)`` of index tuples in master order.

    Raises:
        ImpossibleRequestError: When the master set cannot supply the request; the message says
            why (too few choices, no strictly better choice, or fewer distinct tuples exist).
        InvalidArgumentError: For a bad class, size, tolerance or ``max_union``, or a size
            over :data:`MAX_SEQUENTIAL_TUPLES` (sequential) or :data:`MAX_TUPLES` (vectorised),
            refused before any work.

    Examples:
        >>> rng = np.random.default_rng(0)
        >>> pairs = sample_tuples([3.0, 1.0, 2.0], "A1", 2, rng)
        >>> len(pairs), all(set(r) < set(h) for r, h in pairs)
        (2, True)
    """
    m = _paper_code(code)
    v = _values(values)
    if not isinstance(rng, np.random.Generator):
        raise InvalidTypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    if isinstance(size, bool) or not isinstance(size, int | np.integer) or size < 0:
        raise InvalidArgumentError(f"size must be a non-negative integer, got {size!r}")
    size = int(size)
    if not is_real(tol):
        raise InvalidTypeError(f"tol must be a real number, got {tol!r}")
    tol = float(tol)
    if not tol >= 0:
        raise InvalidArgumentError(f"tol must be non-negative, got {tol!r}")
    if max_union is not None and (
        isinstance(max_union, bool) or not isinstance(max_union, int | np.integer)
    ):
        raise InvalidTypeError(f"max_union must be an integer or None, got {max_union!r}")
    if not isinstance(method, str) or method not in ("sequential", "vectorised"):
        raise InvalidArgumentError(
            f"method must be 'sequential' or 'vectorised', got {method!r:.40}"
        )
    limit = MAX_SEQUENTIAL_TUPLES if method == "sequential" else MAX_TUPLES
    if size > limit:
        hint = (
            "use method='vectorised' (the same distribution, about 40 times faster)"
            if method == "sequential"
            else "draw in batches, passing the earlier tuples as exclude"
        )
        seconds = size * _MICROSECONDS_PER_TUPLE[method] // 10**6  # exact for any int size
        about = f"about {seconds:,} s" if seconds < 10**7 else "months"
        shown = f"{size:,}" if size < 10**15 else f"a {len(str(size))}-digit number"
        raise InvalidArgumentError(
            f"size = {shown} is over the limit of {limit:,} tuples for method={method!r} "
            f"({about} of work at 20 choices); {hint}"
        )
    if symmetric and (m is not M.A3 or size % 2):
        raise InvalidArgumentError(
            f"symmetric sampling needs class A3 and an even size, got {m} and {size}"
        )
    n = v.size
    cap = n if max_union is None else int(max_union)
    why = _feasible(m, v, tol)
    if why is None and cap < _min_union(m):
        why = f"{m} needs a union of at least {_min_union(m)} choices, max_union is {cap}"
    if why is not None:
        raise ImpossibleRequestError(f"cannot draw {size} {m} tuples: {why}")
    cap = min(cap, n)
    if method == "sequential":
        draws: Iterator[IndexPair | None] = (_draw_one(m, v, rng, tol, cap) for _ in count())
    else:
        draws = _vectorised_draws(m, v, rng, tol, cap, size)
    return _distinct(draws, m, n, size, symmetric=symmetric, exclude=exclude)


def _vectorised_draws(
    m: MisspecificationClass,
    v: npt.NDArray[np.float64],
    rng: np.random.Generator,
    tol: float,
    cap: int,
    size: int,
) -> Iterator[IndexPair | None]:
    """Draws of the procedure in batches (a fixed schedule of batch sizes: determinism)."""
    batch = min(max(64, 2 * size + 16), _MAX_BATCH)
    while True:
        robot, human, kept = _draw_batch(m, v, rng, tol, cap, batch)
        pairs = zip(_index_rows(robot), _index_rows(human), strict=True)
        for pair, keep in zip(pairs, kept.tolist(), strict=True):
            yield pair if keep else None


def _index_rows(masks: npt.NDArray[np.bool_]) -> list[tuple[int, ...]]:
    """Each row's member indices as a tuple, in increasing order (one ``nonzero`` per batch)."""
    flat = np.nonzero(masks)[1].tolist()
    ends = np.cumsum(masks.sum(axis=1)).tolist()
    out: list[tuple[int, ...]] = []
    start = 0
    for end in ends:
        out.append(tuple(flat[start:end]))
        start = end
    return out


def _distinct(
    draws: Iterator[IndexPair | None],
    m: MisspecificationClass,
    n: int,
    size: int,
    *,
    symmetric: bool,
    exclude: Sequence[IndexPair],
) -> list[IndexPair]:
    """Step 4: the first ``size`` distinct tuples of ``draws`` (with their swaps if symmetric)."""
    seen: set[IndexPair] = set(exclude)
    out: list[IndexPair] = []
    failures = 0
    while len(out) < size:
        pair = next(draws)
        new = pair is not None and pair not in seen
        if new and symmetric:
            assert pair is not None
            new = swap(pair) not in seen
        if not new:
            failures += 1
            if failures > _MAX_FAILURES:
                raise ImpossibleRequestError(
                    f"cannot draw {size} distinct {m} tuples from a master set of {n} choices: "
                    f"found {len(out)} after {_MAX_FAILURES} draws in a row that gave nothing "
                    "new; ask for fewer or use a larger master set"
                )
            continue
        assert pair is not None
        failures = 0
        out.append(pair)
        seen.add(pair)
        if symmetric:
            out.append(swap(pair))
            seen.add(swap(pair))
    return out


def sample_class_tuples(
    values: npt.ArrayLike,
    rng: np.random.Generator,
    *,
    per_class: int = 6,
    classes: Sequence[MisspecificationClass | str] = ("A1", "A2", "A3", "B2", "B3"),
    a2: Literal["mirror", "independent"] = "mirror",
    a3: Literal["independent", "symmetric"] = "independent",
    tol: float = 1e-9,
    max_union: int | None = None,
    method: Literal["sequential", "vectorised"] = "sequential",
) -> dict[MisspecificationClass, list[IndexPair]]:
    """Draw tuples for several classes over one master set, as in the paper's experiment.

    Classes are drawn in the order given, each from the same ``rng``. With ``a2="mirror"``
    (the paper's setting, "precisely symmetric") the A2 tuples are the swaps of the A1 tuples,
    in the same order, and A1 must be among the classes; ``"independent"`` draws A2 like any
    other class. ``a3="symmetric"`` draws A3 in swap-closed halves (SPEC claim C9).
    ``method`` is :func:`sample_tuples`' (``"vectorised"`` for thousands of tuples).

    Returns:
        A dict from class to its list of tuples.

    Raises:
        ImpossibleRequestError: When a class cannot be supplied (the message says why).
        InvalidArgumentError: For an unknown mode or class.
        InvalidTypeError: For classes that are not an ordered collection of class names.
    """
    if not isinstance(a2, str) or a2 not in ("mirror", "independent"):
        raise InvalidArgumentError(f"a2 must be 'mirror' or 'independent', got {a2!r:.40}")
    if not isinstance(a3, str) or a3 not in ("independent", "symmetric"):
        raise InvalidArgumentError(f"a3 must be 'independent' or 'symmetric', got {a3!r:.40}")
    codes = [_paper_code(c) for c in as_sequence(classes, "classes")]
    if a2 == "mirror" and M.A2 in codes and M.A1 not in codes:
        raise InvalidArgumentError("a2='mirror' draws A2 as the swaps of A1: include A1")
    out: dict[MisspecificationClass, list[IndexPair]] = {}
    for m in codes:
        if m is M.A2 and a2 == "mirror":
            continue
        out[m] = sample_tuples(
            values,
            m,
            per_class,
            rng,
            tol=tol,
            max_union=max_union,
            symmetric=(m is M.A3 and a3 == "symmetric"),
            method=method,
        )
    if M.A2 in codes and a2 == "mirror":
        out[M.A2] = [swap(p) for p in out[M.A1]]
    return {m: out[m] for m in codes}


def enumerate_pairs(n: int) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """Every ordered pair of non-empty subsets of ``{0, …, n−1}``, as masks.

    There are ``(2ⁿ − 1)²`` pairs (about a million for ``n = 10``), in a fixed order.

    Returns:
        ``(robot, human)`` boolean masks, each of shape ``((2ⁿ − 1)², n)``.

    Raises:
        InvalidArgumentError: For ``n`` outside ``1 … 12``.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or not 1 <= n <= 12:
        raise InvalidArgumentError(f"n must be an integer in 1..12, got {n!r}")
    codes = np.arange(1, 2**n, dtype=np.int64)
    subsets = ((codes[:, None] >> np.arange(n)) & 1).astype(bool)  # (2^n - 1, n)
    k = subsets.shape[0]
    ri, hi = np.divmod(np.arange(k * k), k)
    return subsets[ri], subsets[hi]
