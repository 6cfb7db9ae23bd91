"""Type checks shared by the validators at the package's boundaries."""

from __future__ import annotations

import numbers
from typing import TypeGuard

__all__ = ["is_real"]


def is_real(value: object) -> TypeGuard[numbers.Real]:
    """Whether ``value`` is a real number, excluding ``bool``.

    ``int``, ``float``, numpy scalars and ``Fraction`` are real; ``True`` or ``"2"`` is a
    mistake, not a number.
    """
    return not isinstance(value, bool) and isinstance(value, numbers.Real)
