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
from typing import Any, TypeGuard

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError

__all__ = [
    "TIE_TOL",
    "as_int",
    "check_beta",
    "check_index",
    "check_rng",
    "check_tol",
    "float_array",
    "is_real",
    "readonly",
]

TIE_TOL = 1e-9
"""The package's one tie tolerance.

Values within it of the best count as ties: ``β = +inf`` maximisers, the planner's action tie
rule, the master set's de-duplication and the classification in pair evaluation (feature counts
are float sums whose last digit depends on summation order; SPEC §2.3, §2.5, §3).
"""


def is_real(value: object) -> TypeGuard[numbers.Real]:
    """Whether ``value`` is a real number, excluding ``bool``.

    ``int``, ``float``, numpy scalars and ``Fraction`` are real; ``True`` or ``"2"`` is a
    mistake, not a number.
    """
    return not isinstance(value, bool) and isinstance(value, numbers.Real)


def as_int(value: object, name: str) -> int:
    """Return ``value`` as a Python int, rejecting bools, floats and non-numbers."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidTypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    return int(value)


def check_beta(beta: object, name: str = "beta") -> float:
    """A rationality ``β``: a real ``≥ 0`` or ``+inf``."""
    if not is_real(beta):
        raise InvalidTypeError(f"{name} must be a real number, got {beta!r}")
    b = float(beta)
    if math.isnan(b) or b < 0:
        raise InvalidArgumentError(f"{name} must be a non-negative number or +inf, got {beta!r}")
    return b


def check_tol(tol: object, name: str = "tol") -> float:
    """A tie tolerance: a finite or infinite real ``≥ 0`` (not NaN)."""
    if not is_real(tol):
        raise InvalidTypeError(f"{name} must be a real number, got {tol!r}")
    t = float(tol)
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


def float_array(value: Any, name: str, ndim: int) -> npt.NDArray[np.float64]:
    """Convert to a float64 array of the given rank, rejecting non-numeric and non-finite."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidTypeError(f"{name} must be an array of real numbers, got {value!r}") from None
    if arr.ndim != ndim:
        raise InvalidArgumentError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidArgumentError(f"{name} must be finite; it holds NaN or infinite values")
    return arr


def readonly(arr: npt.NDArray[Any]) -> npt.NDArray[Any]:
    """A read-only float64 copy of ``arr``."""
    out: npt.NDArray[Any] = np.array(arr, dtype=np.float64, copy=True)
    out.setflags(write=False)
    return out
