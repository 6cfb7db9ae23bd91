"""Validation at the package's boundaries: one home for every argument check.

Each checker takes the value and the argument's name, and returns the value in the form the
package computes with, or raises the package's own error
(:class:`~csmisspec_theory.errors.InvalidTypeError` for a wrong type,
:class:`~csmisspec_theory.errors.InvalidArgumentError` for a value outside what is accepted)
with a message that names the argument, the bad value and what is expected.

This module also holds the package's one tie tolerance, :data:`TIE_TOL`.
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable, Mapping, Set
from pathlib import Path
from typing import Any, TypeGuard, cast

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError

__all__ = [
    "MAX_MAGNITUDE",
    "TIE_TOL",
    "as_array",
    "as_indices",
    "as_int",
    "as_path",
    "as_sequence",
    "bool_mask",
    "check_beta",
    "check_flag",
    "check_index",
    "check_instance",
    "check_method",
    "check_pair_masks",
    "check_real",
    "check_rng",
    "check_size",
    "check_tol",
    "float_array",
    "index_array",
    "is_real",
    "log_array",
    "readonly",
]

TIE_TOL = 1e-9
"""The package's one tie tolerance.

Values within it of the best count as ties: ``β = +inf`` maximisers, the planner's action tie
rule, the master set's de-duplication and the classification in pair evaluation (feature counts
are float sums whose last digit depends on summation order; SPEC §2.3, §2.5, §3).
"""


MAX_MAGNITUDE = 1e100
"""The magnitude cap of the boundaries whose products and sums could overflow float64.

Where a value is multiplied and summed further (a gridworld's ``θ`` summed over a horizon, the
reward of a choice), a cap of ``1e100`` keeps every result finite (float64 ends near
``1.8e308``), so an accepted input never gives an ``inf`` or ``NaN`` result. Larger values are
refused with :class:`~csmisspec_theory.errors.InvalidArgumentError`; rescale the problem
instead (the classification and the argmax are invariant to a positive scale). Boundaries that
guard their own arithmetic (the prior's weights, the log-space posterior) accept any finite
float.
"""


def is_real(value: object) -> TypeGuard[numbers.Real]:
    """Whether ``value`` is a real number, excluding ``bool``.

    ``int``, ``float``, numpy scalars and ``Fraction`` are real; ``True`` or ``"2"`` is a
    mistake, not a number.
    """
    return not isinstance(value, bool) and isinstance(value, numbers.Real)


def as_int(value: object, name: str) -> int:
    """Return ``value`` as a Python int, rejecting bools, floats and non-numbers.

    Raises:
        InvalidTypeError: If ``value`` is not an integer (``True`` and ``2.0`` are not).
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidTypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    return int(value)


def check_size(value: object, name: str, *, low: int = 1, limit: int) -> int:
    """An integer count in ``low..limit``: a size with a stated limit.

    Sizes that allocate memory or time in proportion (a grid of ``k`` parameters, ``n``
    samples, a horizon) are capped so that a typo fails at once with a clear message instead
    of a ``MemoryError`` or a run that never ends.

    Raises:
        InvalidTypeError: If ``value`` is not an integer.
        InvalidArgumentError: If it is outside ``low..limit``.

    Examples:
        >>> check_size(8, "k", limit=10)
        8
    """
    n = as_int(value, name)
    if n < low:
        raise InvalidArgumentError(f"{name} must be at least {low}, got {n}")
    if n > limit:
        raise InvalidArgumentError(
            f"{name} = {n} is over the limit of {limit:,} (the cost grows with {name}); "
            f"use at most {limit:,}"
        )
    return n


def check_real(
    value: object,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    allow_inf: bool = False,
    max_magnitude: float | None = None,
) -> float:
    """A real number (not ``bool``, not NaN), optionally capped in magnitude.

    Args:
        value: The number.
        name: The argument's name, for messages.
        low: The smallest accepted value, if any (inclusive).
        high: The largest accepted value, if any (inclusive).
        allow_inf: Whether ``±inf`` is accepted (then only the bounds apply to it).
        max_magnitude: The largest accepted finite magnitude, if any (e.g.
            :data:`MAX_MAGNITUDE`).

    Returns:
        ``value`` as a float.

    Raises:
        InvalidTypeError: If ``value`` is not a real number.
        InvalidArgumentError: If it is NaN, infinite (unless allowed), over ``max_magnitude``,
            too large for a float, or outside ``low..high``.

    Examples:
        >>> check_real(2, "x", low=0)
        2.0
    """
    if not is_real(value):
        raise InvalidTypeError(
            f"{name} must be a real number, got {value!r} ({type(value).__name__})"
        )
    try:
        x = float(value)
    except OverflowError:
        raise InvalidArgumentError(f"{name} is too large for a float; rescale it") from None
    if math.isnan(x):
        raise InvalidArgumentError(f"{name} must be finite, got NaN")
    if math.isinf(x):
        if not allow_inf:
            raise InvalidArgumentError(f"{name} must be finite, got {x}")
    elif max_magnitude is not None and abs(x) > max_magnitude:
        raise InvalidArgumentError(f"{name} = {x:g} is over {max_magnitude:g} in magnitude")
    if low is not None and x < low:
        raise InvalidArgumentError(f"{name} must be at least {low:g}, got {value!r}")
    if high is not None and x > high:
        raise InvalidArgumentError(f"{name} must be at most {high:g}, got {value!r}")
    return x


def as_sequence(value: object, name: str, *, allow_empty: bool = True) -> tuple[Any, ...]:
    """An ordered collection (list, tuple, array, generator...) as a tuple.

    Strings, bytes, mappings and sets are refused: a string is not a sequence of items here, a
    mapping iterates over its keys and a set has no reliable order.

    Raises:
        InvalidTypeError: If ``value`` is not an ordered iterable.
        InvalidArgumentError: If it is empty and ``allow_empty`` is false.

    Examples:
        >>> as_sequence([1, 2], "pairs")
        (1, 2)
    """
    if isinstance(value, str | bytes | bytearray | Mapping | Set) or value is None:
        raise InvalidTypeError(
            f"{name} must be an ordered collection (a list or tuple), got {type(value).__name__}"
        )
    if isinstance(value, np.ndarray):
        if value.ndim == 0:
            raise InvalidTypeError(f"{name} must be an ordered collection, got a 0-d array")
        items: tuple[Any, ...] = tuple(value)
    else:
        try:
            items = tuple(cast(Iterable[Any], value))
        except TypeError:
            raise InvalidTypeError(
                f"{name} must be an ordered collection (a list or tuple), got "
                f"{type(value).__name__}"
            ) from None
    if not items and not allow_empty:
        raise InvalidArgumentError(f"{name} is empty; it needs at least one item")
    return items


def as_path(value: object, name: str = "path") -> Path:
    """A file-system path (``str`` or ``os.PathLike``) as a :class:`~pathlib.Path`.

    Raises:
        InvalidTypeError: If ``value`` is not a string or path-like.
        InvalidArgumentError: If it is the empty string or holds a NUL character.
    """
    if isinstance(value, bool) or not isinstance(value, str | os.PathLike):
        raise InvalidTypeError(
            f"{name} must be a path (str or os.PathLike), got {type(value).__name__}"
        )
    text = os.fspath(value)
    if isinstance(text, bytes):
        raise InvalidTypeError(f"{name} must be a text path, got bytes")
    if not text or "\x00" in text:
        raise InvalidArgumentError(f"{name} must be a non-empty path without NUL, got {text!r}")
    return Path(text)


def check_beta(beta: object, name: str = "beta") -> float:
    """A rationality ``β``: a real ``≥ 0`` or ``+inf``.

    Raises:
        InvalidTypeError: If ``beta`` is not a real number.
        InvalidArgumentError: If it is NaN or negative.
    """
    if not is_real(beta):
        raise InvalidTypeError(f"{name} must be a real number, got {beta!r}")
    try:
        b = float(beta)
    except OverflowError:
        b = math.nan
    if math.isnan(b) or b < 0:
        raise InvalidArgumentError(f"{name} must be a non-negative number or +inf, got {beta!r}")
    return b


def check_tol(tol: object, name: str = "tol") -> float:
    """A tie tolerance: a finite or infinite real ``≥ 0`` (not NaN)."""
    if not is_real(tol):
        raise InvalidTypeError(f"{name} must be a real number, got {tol!r}")
    try:
        t = float(tol)
    except OverflowError:
        t = math.inf
    if math.isnan(t) or t < 0:
        raise InvalidArgumentError(f"{name} must be a non-negative number, got {tol!r}")
    return t


def check_index(chosen: Any, n: int, name: str = "chosen") -> int:
    """An index into ``n`` elements, ``0 ≤ chosen < n``."""
    if isinstance(chosen, bool) or not isinstance(chosen, int | np.integer):
        raise InvalidTypeError(f"{name} must be an integer index, got {chosen!r}")
    if not 0 <= int(chosen) < n:
        raise InvalidArgumentError(f"{name} must be in 0..{n - 1}, got {chosen}")
    return int(chosen)


def check_rng(rng: object, name: str = "rng") -> np.random.Generator:
    """A :class:`numpy.random.Generator` (the only source of randomness)."""
    if not isinstance(rng, np.random.Generator):
        raise InvalidTypeError(
            f"{name} must be a numpy.random.Generator, got {type(rng).__name__}; "
            "create one with numpy.random.default_rng(seed)"
        )
    return rng


def float_array(
    value: Any,
    name: str,
    ndim: int,
    *,
    max_magnitude: float | None = None,
    allow_inf: bool = False,
) -> npt.NDArray[np.float64]:
    """Convert to a float64 array of the given rank, rejecting non-real and non-finite entries.

    Accepted entries are real numbers (ints, floats, numpy numbers, bools of a numeric array):
    strings (``"1.5"``), complex numbers, ``None`` and other objects are refused rather than
    parsed or truncated, and so are magnitudes over ``max_magnitude`` when it is given
    (:data:`MAX_MAGNITUDE` where the values are summed further). ``allow_inf`` accepts
    ``±inf`` entries (scores, log-probabilities); NaN is always refused.

    Raises:
        InvalidTypeError: For a non-numeric entry, a string or a complex number.
        InvalidArgumentError: For a ragged nesting, the wrong rank, a NaN, an infinity or a
            magnitude over ``max_magnitude``.

    Examples:
        >>> float_array([[1, 2]], "x", 2)
        array([[1., 2.]])
    """
    if isinstance(value, np.ndarray):
        raw = value
    else:
        if isinstance(value, str | bytes):
            raise InvalidTypeError(f"{name} must be an array of real numbers, got {value!r}")
        try:
            raw = np.asarray(value)
        except (TypeError, ValueError, OverflowError):
            raise InvalidArgumentError(
                f"{name} must be a regular (non-ragged) array of real numbers"
            ) from None
    kind = raw.dtype.kind
    if kind == "O":
        flat = raw.ravel()
        bad = next((x for x in flat if not (is_real(x) or isinstance(x, bool | np.bool_))), None)
        if bad is not None or (flat.size == 0 and raw.ndim == 0):
            raise InvalidTypeError(
                f"{name} must be an array of real numbers; it holds {bad!r} ({type(bad).__name__})"
            )
        try:
            arr = raw.astype(np.float64)
        except OverflowError:
            raise InvalidArgumentError(
                f"{name} holds a number too large for float64; rescale it"
            ) from None
        except (TypeError, ValueError):
            raise InvalidTypeError(f"{name} must be an array of real numbers") from None
    elif kind in "biuf":
        arr = np.asarray(raw, dtype=np.float64)
    else:
        raise InvalidTypeError(
            f"{name} must be an array of real numbers, got dtype {raw.dtype} "
            "(strings and complex numbers are not accepted)"
        )
    if arr.ndim != ndim:
        raise InvalidArgumentError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if allow_inf:
        if bool(np.any(np.isnan(arr))):
            raise InvalidArgumentError(f"{name} must not hold NaN")
    elif not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(f"{name} must be finite; it holds NaN or infinite values")
    finite = arr[np.isfinite(arr)] if allow_inf else arr
    if max_magnitude is not None and finite.size and float(np.max(np.abs(finite))) > max_magnitude:
        raise InvalidArgumentError(
            f"{name} holds a magnitude over {max_magnitude:g}; rescale it (the argmax and the "
            "classification are invariant to a positive scale)"
        )
    return arr


def log_array(value: Any, name: str, ndim: int) -> npt.NDArray[np.float64]:
    """A float64 array of log-probabilities: real, no NaN, no ``+inf`` (``-inf`` is log 0).

    Raises:
        InvalidTypeError: For a non-numeric entry, a string or a complex number.
        InvalidArgumentError: For a ragged nesting, the wrong rank, a NaN or a ``+inf``.

    Examples:
        >>> log_array([[0.0, -math.inf]], "loglik", 2).tolist()
        [[0.0, -inf]]
    """
    arr = float_array(value, name, ndim, allow_inf=True)
    if bool(np.any(arr == np.inf)):
        raise InvalidArgumentError(f"{name} must hold log-probabilities; it holds +inf")
    return arr


def bool_mask(
    value: Any, name: str, shape: tuple[int | None, ...], *, allow_01: bool = False
) -> npt.NDArray[np.bool_]:
    """A boolean membership mask of the given shape (``None``: any length on that axis).

    ``allow_01`` also accepts an integer array of zeros and ones (``[[1, 1, 0]]``).

    Raises:
        InvalidTypeError: For a mask that is not boolean (or 0/1 when allowed).
        InvalidArgumentError: For a ragged nesting or another shape.

    Examples:
        >>> bool_mask([[True, False]], "robot", (None, 2)).shape
        (1, 2)
    """
    arr = as_array(value, name)
    if arr.dtype != np.bool_:
        zero_one = arr.dtype.kind in "iu" and bool(np.isin(arr, (0, 1)).all())
        if not (allow_01 and zero_one):
            raise InvalidTypeError(
                f"{name} must be a boolean membership mask, got dtype {arr.dtype}"
            )
        arr = arr.astype(bool)
    fits = arr.ndim == len(shape) and all(
        want is None or got == want for got, want in zip(arr.shape, shape, strict=True)
    )
    if not fits:
        wanted = "(" + ", ".join("*" if w is None else str(w) for w in shape) + ")"
        raise InvalidArgumentError(f"{name} must have shape {wanted}, got {arr.shape}")
    return arr


def index_array(value: Any, name: str, n: int, *, ndim: int = 1) -> npt.NDArray[np.intp]:
    """Integer indices into ``n`` elements (``0 ≤ i < n``) as an ``intp`` array of rank ``ndim``.

    An empty list is accepted (zero indices); floats, bools and strings are refused.

    Raises:
        InvalidTypeError: For entries that are not integers.
        InvalidArgumentError: For a ragged nesting, the wrong rank or an index out of range.

    Examples:
        >>> index_array([2, 0], "chosen", 3).tolist()
        [2, 0]
    """
    arr = as_array(value, name)
    if arr.size == 0 and arr.dtype.kind in "fO":
        arr = arr.astype(np.intp)  # [] has dtype float64
    if arr.dtype.kind not in "iu":
        raise InvalidTypeError(f"{name} must hold integer indices, got dtype {arr.dtype}")
    if arr.ndim != ndim:
        raise InvalidArgumentError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if arr.size and (int(arr.min()) < 0 or int(arr.max()) >= n):
        raise InvalidArgumentError(f"{name} must hold indices in 0..{n - 1}, got {arr.tolist()}")
    return arr.astype(np.intp)


def as_indices(value: object, name: str, *, allow_empty: bool = True) -> list[int]:
    """An ordered collection of integers (pool indices, stop times...) as a list of ints.

    Raises:
        InvalidTypeError: If ``value`` is not an ordered collection or holds a non-integer.
        InvalidArgumentError: If it is empty and ``allow_empty`` is false.

    Examples:
        >>> as_indices((0, 2), "shown")
        [0, 2]
    """
    items = as_sequence(value, name, allow_empty=allow_empty)
    return [as_int(i, f"{name}[{j}]") for j, i in enumerate(items)]


def check_instance(value: Any, kind: type | tuple[type, ...], name: str) -> Any:
    """``value`` itself when it is an instance of ``kind``, else :class:`InvalidTypeError`."""
    if not isinstance(value, kind):
        kinds = kind if isinstance(kind, tuple) else (kind,)
        expected = " or ".join(k.__name__ for k in kinds)
        raise InvalidTypeError(f"{name} must be a {expected}, got {type(value).__name__}")
    return value


def check_method(value: Any, name: str, *methods: str) -> Any:
    """``value`` itself when it has every named method (a protocol: a human or robot model).

    Raises:
        InvalidTypeError: Naming the argument and the missing method (arrays, numbers and
            strings are data, never models, whatever methods they have).
    """
    data = isinstance(value, np.ndarray | numbers.Number | str | bytes)
    for method in methods:
        if data or not callable(getattr(value, method, None)):
            raise InvalidTypeError(
                f"{name} must have a {method}(...) method, got {type(value).__name__}"
            )
    return value


def check_flag(value: object, name: str) -> bool:
    """A yes/no option: ``True`` or ``False`` (or a numpy bool), never a truthy stand-in.

    ``1``, ``"no"`` or an array is an :class:`InvalidTypeError`.
    """
    if not isinstance(value, bool | np.bool_):
        raise InvalidTypeError(f"{name} must be True or False, got {value!r:.40}")
    return bool(value)


def as_array(value: Any, name: str) -> npt.NDArray[Any]:
    """``numpy.asarray(value)``, with a ragged nesting refused by the package's error.

    Raises:
        InvalidArgumentError: If ``value`` is a ragged nesting (rows of different lengths).
    """
    try:
        return np.asarray(value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidArgumentError(
            f"{name} must be a regular (non-ragged) array, got {value!r:.80}"
        ) from None


def check_pair_masks(
    robot: Any, human: Any, n: int
) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
    """``C_R`` and ``C_H`` membership masks over a master set of ``n``: boolean, both ``(P, n)``.

    Raises:
        InvalidTypeError: For masks that are not boolean.
        InvalidArgumentError: For ragged masks or masks of other shapes.

    Examples:
        >>> r, h = check_pair_masks([[True, False]], [[True, True]], 2)
        >>> r.shape, h.dtype
        ((1, 2), dtype('bool'))
    """
    r = as_array(robot, "robot")
    h = as_array(human, "human")
    if r.dtype != np.bool_ or h.dtype != np.bool_:
        raise InvalidTypeError("robot and human must be boolean membership masks")
    if r.ndim != 2 or r.shape != h.shape or r.shape[1] != n:
        raise InvalidArgumentError(
            f"robot and human masks must both have shape (P, {n}); got {r.shape} and {h.shape}"
        )
    return r, h


def readonly(arr: npt.NDArray[Any]) -> npt.NDArray[Any]:
    """A read-only float64 copy of ``arr``."""
    out: npt.NDArray[Any] = np.array(arr, dtype=np.float64, copy=True)
    out.setflags(write=False)
    return out
