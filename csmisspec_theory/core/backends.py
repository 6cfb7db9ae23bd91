"""The kernel backends and the default choice of every kernel with a compiled twin.

``"numpy"`` is the reference; ``"numba"`` (the ``compiled`` extra) runs the same operations
compiled and gives the same bits. :func:`default_backend` is the one choice for the gridworld
DP, the correction tube's DP and the posterior kernel.
"""

from __future__ import annotations

import functools
import os
import sys

__all__ = ["BACKENDS", "BACKEND_VARIABLE", "default_backend"]

BACKEND_VARIABLE = "CSMISSPEC_DP_BACKEND"
"""The environment variable that selects every compiled kernel (``numpy`` or ``numba``)."""

BACKENDS = ("numpy", "numba")
"""The kernel backends: ``"numpy"`` (the reference) and ``"numba"`` (compiled, the same bits)."""


def default_backend() -> str:
    """The backend of the compiled kernels: ``$CSMISSPEC_DP_BACKEND``, else numba, else numpy.

    The environment variable when set; else numba when it imports (the ``compiled`` extra); else the
    numpy reference. One choice for every kernel with a compiled twin: the gridworld DP, the
    correction tube's DP and the posterior kernel. Both backends give the same bits;
    numba's compiled code is cached on disk, so only the first process compiles.
    ``CSMISSPEC_DP_BACKEND=numpy`` forces the reference.

    Examples:
        >>> default_backend() in BACKENDS
        True
    """
    name = os.environ.get(BACKEND_VARIABLE, "")
    if name:
        return name
    return "numba" if _numba_imports() else "numpy"


def _numba_imports() -> bool:
    """Whether ``import numba`` works (tried once per process).

    A ``None`` in ``sys.modules``, as a test sets to hide numba, counts as absent.
    """
    if "numba" in sys.modules:
        return sys.modules["numba"] is not None
    return _try_numba()


@functools.cache
def _try_numba() -> bool:
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True
