"""A compiled posterior kernel (numba, the ``compiled`` extra; issue 15).

:func:`~csmisspec_theory.core.inference.posterior_values_batch` and its public pieces use it
with ``backend="numba"`` (or ``CSMISSPEC_DP_BACKEND=numba``, the variable that selects every
compiled kernel of the package). The numpy reference masks every case to a ``(P, K, n)`` block;
the compiled loops visit only the members of each set, in element order, and compute the same
floating-point operations in the same order (a maximum, a subtraction, the same sequential
sums). The transcendental steps (``exp``, ``log``) are left to numpy, on contiguous buffers of
the same numbers, because numpy's vectorised ``exp`` and ``log`` and the C library's (what
compiled code calls) differ in the last bit on some inputs. So every posterior is bit-identical
to the reference: a non-member contributes ``exp(−inf) = 0`` to the reference's sums, and
``s + 0.0`` is ``s``. The compiled code is cached on disk (``cache=True``), so a second process
does not compile again.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import require

require("numba", "compiled", "the compiled posterior kernels")

import numba  # noqa: E402

__all__ = [
    "argmax_likelihoods",
    "boltzmann_log_likelihoods",
    "normalise_likelihoods",
    "normalise_log_likelihoods",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


@numba.njit(cache=True, nogil=True)
def _member_columns(members: BoolArray) -> tuple[IntArray, IntArray]:
    """The members of every set: flat columns in element order and each set's start."""
    count, n = members.shape
    starts = np.zeros(count + 1, dtype=np.intp)
    for p in range(count):
        size = 0
        for c in range(n):
            if members[p, c]:
                size += 1
        starts[p + 1] = starts[p] + size
    cols = np.empty(starts[count], dtype=np.intp)
    for p in range(count):
        i = starts[p]
        for c in range(n):
            if members[p, c]:
                cols[i] = c
                i += 1
    return cols, starts


@numba.njit(cache=True, nogil=True)
def _shifted(xt: FloatArray, cols: IntArray, starts: IntArray) -> tuple[FloatArray, FloatArray]:
    """``top[p, k] = max_{c∈C_p} x[k, c]`` and the members' ``x[k, c] − top[p, k]``.

    ``xt`` is ``x`` transposed, ``(n, K)``; the differences are laid out member by member,
    ``K`` contiguous values each, so every loop runs over the parameters innermost.
    """
    count, n_k = starts.shape[0] - 1, xt.shape[1]
    top = np.empty((count, n_k))
    diff = np.empty(starts[count] * n_k)
    for p in range(count):
        lo, hi = starts[p], starts[p + 1]
        t = top[p]
        first = xt[cols[lo]]
        for k in range(n_k):
            t[k] = first[k]
        for i in range(lo + 1, hi):
            row = xt[cols[i]]
            for k in range(n_k):
                if row[k] > t[k]:
                    t[k] = row[k]
        for i in range(lo, hi):
            row = xt[cols[i]]
            base = i * n_k
            for k in range(n_k):
                diff[base + k] = row[k] - t[k]
    return top, diff


@numba.njit(cache=True, nogil=True)
def _set_sums(terms: FloatArray, starts: IntArray, n_k: int) -> FloatArray:
    """Sums over each set's members, sequential from ``0.0`` in element order, ``(P, K)``."""
    count = starts.shape[0] - 1
    out = np.zeros((count, n_k))
    for p in range(count):
        s = out[p]
        for i in range(starts[p], starts[p + 1]):
            base = i * n_k
            for k in range(n_k):
                s[k] += terms[base + k]
    return out


@numba.njit(cache=True, nogil=True)
def _chosen_minus(xt: FloatArray, chosen: IntArray, top: FloatArray, log_total: FloatArray) -> None:
    """``log_total ← x[:, chosen].T − top − log_total`` in place (the reference's order)."""
    count, n_k = top.shape
    for p in range(count):
        row = xt[chosen[p]]
        for k in range(n_k):
            log_total[p, k] = (row[k] - top[p, k]) - log_total[p, k]


def boltzmann_log_likelihoods(x: FloatArray, members: BoolArray, chosen: IntArray) -> FloatArray:
    """``log P(c_p | θ_k, C_p)``, ``(P, K)``: the reference's bits, members only."""
    cols, starts = _member_columns(np.ascontiguousarray(members))
    xt = np.ascontiguousarray(x.T)
    top, diff = _shifted(xt, cols, starts)
    with np.errstate(under="ignore"):
        np.exp(diff, out=diff)
        total = _set_sums(diff, starts, xt.shape[1])
        log_total: FloatArray = np.log(total)
    _chosen_minus(xt, np.ascontiguousarray(chosen, dtype=np.intp), top, log_total)
    return log_total


@numba.njit(cache=True, nogil=True)
def _centred(loglik: FloatArray, logw: FloatArray) -> FloatArray:
    """``(loglik + logw) − max_k (loglik + logw)`` per row."""
    count, n_k = loglik.shape
    out = np.empty((count, n_k))
    for p in range(count):
        for k in range(n_k):
            out[p, k] = loglik[p, k] + logw[k]
        t = out[p, 0]
        for k in range(1, n_k):
            if out[p, k] > t:
                t = out[p, k]
        for k in range(n_k):
            out[p, k] = out[p, k] - t
    return out


@numba.njit(cache=True, nogil=True)
def _divide_by_row_sums(unnorm: FloatArray) -> FloatArray:
    """``unnorm / row_sum(unnorm)`` in place (the sum sequential from ``0.0``); the sums."""
    count, n_k = unnorm.shape
    totals = np.empty(count)
    for p in range(count):
        s = 0.0
        for k in range(n_k):
            s += unnorm[p, k]
        totals[p] = s
        if s > 0:
            for k in range(n_k):
                unnorm[p, k] = unnorm[p, k] / s
    return totals


def normalise_log_likelihoods(loglik: FloatArray, logw: FloatArray) -> FloatArray:
    """Posterior rows ``∝ exp(loglik + logw)`` ``(P, K)``, the reference's bits."""
    centred = _centred(np.ascontiguousarray(loglik), np.ascontiguousarray(logw))
    with np.errstate(under="ignore"):
        np.exp(centred, out=centred)
        _divide_by_row_sums(centred)
    return centred


@numba.njit(cache=True, nogil=True)
def _argmax(
    rewards: FloatArray, cols: IntArray, starts: IntArray, chosen: IntArray, tol: float
) -> FloatArray:
    """``1/m`` or 0 per (set, parameter), ``m`` the members within ``tol`` of the best."""
    count, n_k = starts.shape[0] - 1, rewards.shape[0]
    lik = np.empty((count, n_k))
    for p in range(count):
        lo, hi = starts[p], starts[p + 1]
        for k in range(n_k):
            row = rewards[k]
            t = row[cols[lo]]
            for i in range(lo + 1, hi):
                if row[cols[i]] > t:
                    t = row[cols[i]]
            floor = t - tol
            m = 0
            for i in range(lo, hi):
                if row[cols[i]] >= floor:
                    m += 1
            lik[p, k] = 1.0 / m if row[chosen[p]] >= floor else 0.0
    return lik


def argmax_likelihoods(
    rewards: FloatArray, members: BoolArray, chosen: IntArray, tol: float
) -> FloatArray:
    """``β = +inf``: ``1/m`` when the chosen element is one of the ``m`` maximisers, ``(P, K)``."""
    cols, starts = _member_columns(np.ascontiguousarray(members))
    out: FloatArray = _argmax(
        np.ascontiguousarray(rewards), cols, starts, np.ascontiguousarray(chosen), float(tol)
    )
    return out


@numba.njit(cache=True, nogil=True)
def _weighted(lik: FloatArray, weights: FloatArray) -> FloatArray:
    """``lik[p, k] · weights[k]``."""
    count, n_k = lik.shape
    out = np.empty((count, n_k))
    for p in range(count):
        for k in range(n_k):
            out[p, k] = lik[p, k] * weights[k]
    return out


def normalise_likelihoods(lik: FloatArray, weights: FloatArray) -> tuple[FloatArray, FloatArray]:
    """``lik · p_k`` normalised per row, and the row totals (a row of total 0 is left as is)."""
    unnorm = _weighted(np.ascontiguousarray(lik), np.ascontiguousarray(weights))
    with np.errstate(under="ignore"):
        totals: FloatArray = _divide_by_row_sums(unnorm)
    return unnorm, totals
