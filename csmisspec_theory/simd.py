"""numpy's SIMD dispatch levels on this machine, to test results below the machine's own level.

numpy compiles its kernels for a *baseline* (``X86_V2`` on x86-64, ``NEON`` on ARM64) and
dispatches at run time to versions for higher CPU features it finds (``X86_V3``: AVX2 and FMA;
``X86_V4`` and ``AVX512_*``: AVX-512; ``ASIMDHP``, ``ASIMDDP``, ``SVE`` on ARM). The environment
variable ``NPY_DISABLE_CPU_FEATURES`` (read when numpy is imported) turns dispatched features
off, so one machine can run what a machine without them runs. The last bit of ``exp``, ``log``
or a reduction may then move (which is why goldens are compared by meaning, SPEC §4), but no
verdict, class or count may.

Names that numpy did not dispatch must not be given (numpy warns), so the list is computed here
from numpy's own tables: :func:`lower_levels` gives one ``NPY_DISABLE_CPU_FEATURES`` value per
level below the machine's, highest first, the last one leaving only the baseline.

Run as ``python -m csmisspec_theory.simd`` to print them, one a line (CI loops over them).
"""

from __future__ import annotations

__all__ = ["baseline_features", "dispatched_features", "lower_levels"]


def _tables() -> tuple[list[str], list[str], dict[str, bool]]:
    import importlib

    try:
        umath = importlib.import_module("numpy._core._multiarray_umath")
    except ImportError:  # numpy < 2
        umath = importlib.import_module("numpy.core._multiarray_umath")
    return (
        list(umath.__cpu_baseline__),
        list(umath.__cpu_dispatch__),
        dict(umath.__cpu_features__),
    )


def baseline_features() -> list[str]:
    """The features numpy was compiled for: every build path runs them.

    Example:
        >>> isinstance(baseline_features(), list)
        True
    """
    return _tables()[0]


def dispatched_features() -> list[str]:
    """The features above the baseline that numpy dispatches to on this machine, in its order.

    Only features this CPU has (and numpy has not been told to disable) are listed.
    """
    _, dispatch, found = _tables()
    return [name for name in dispatch if found.get(name, False)]


def lower_levels() -> list[str]:
    """``NPY_DISABLE_CPU_FEATURES`` values for every dispatch level below this machine's own.

    The i-th value disables the last ``i + 1`` dispatched features (numpy lists them from the
    lowest group to the highest), so the values go down one level at a time and the last one
    leaves only the baseline. Empty on a machine at the baseline.

    Example:
        >>> levels = lower_levels()
        >>> all(isinstance(level, str) and level for level in levels)
        True
    """
    found = dispatched_features()
    return [" ".join(found[i:]) for i in range(len(found) - 1, -1, -1)]


if __name__ == "__main__":  # pragma: no cover - exercised by .ci/run
    for level in lower_levels():
        print(level)
