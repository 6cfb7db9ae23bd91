r"""The independent-availability integral, accurate relative to its size (SPEC §6.4).

:func:`~csmisspec_theory.models.robust.availability_log_likelihoods` needs, per parameter
``θ_k``, the logarithm of

.. math::

    J = \int_0^\infty F(t)\, dt, \qquad
    F(t) = e^{-t} \prod_j \bigl(q_j + p_j e^{-b_j t}\bigr), \quad q_j = 1 - p_j,

over the elements ``j`` whose availability ``p_j`` is strictly between 0 and 1, with
``b_j = e^{\beta r_j} / \sum_{\text{certain}} e^{\beta r_l} > 0``. ``J`` lies in
``(Π_j q_j, 1]`` and can be far smaller than 1 (several near-sure options far better than the
choice): a rule accurate in absolute terms then loses the answer. This module computes
``log J`` to a *relative* accuracy of about ``1e-11`` or better for every accepted input.

**First, the trapezoid rule** in ``u = log t`` on ``[−37, 3.7]`` with step ``1/4`` (163 nodes):
the integrand is analytic and bounded in the strip ``|Im u| < π/2``, where
``∫ |G(x + iy)| dx ≤ 1 / cos y``, so the rule's error is below ``2 e^{−2πd/h} / cos d ≈ 2e-15``
(``d = π/2 − 0.1``), plus tails ``e^{−37}`` and ``e^{−40}``: about ``3e-15`` in absolute terms,
a relative ``3e-11`` when ``J ≥ 10^{-4}``. Those rows keep it (it is fast, and it is what
earlier versions computed). **Every other row** goes to the adaptive rule:

* **Variable.** ``u = log t``; the integrand ``G(u) = e^{u} F(e^{u})`` is returned as its log,
  ``u − e^u + log Π_j (q_j + p_j e^{−b_j e^u})``: each factor is summed in linear space (both
  terms positive), and the factors' logs are added instead of the factors multiplied when
  ``Π_j q_j`` could underflow, so no product underflows, whatever ``n`` and ``q_j``.
* **Range, with rigorous tails.** ``F`` is decreasing from ``F(0) = 1``. On ``[0, ε]`` with
  ``ε (1 + Σ_j b_j) = 10^{-16}``, ``∫_0^ε F = ε F(ε) (1 + O(10^{-16}))`` (added exactly). Beyond
  ``T = 40``, ``∫_T^∞ F ≤ e^{-T} Π_j f_j(T) ≤ e^{-T} J / (1 − e^{-T})``: dropped. And as
  ``G(u) ≤ e^u``, nothing left of ``log J_lo − 42`` matters, where ``J_lo = max t F(t) ≤ J``
  over a node beside each factor's step: the window starts there when that is later than
  ``log ε``.
* **Pruning by a bound.** The window ``[log ε, log 40]`` is cut into panels of width 2 in ``u``.
  As ``F`` decreases, a panel ``[a, b]`` holds at most ``F(e^a)(e^b − e^a)``, and
  ``J ≥ t F(t)`` at every node ``t``; panels whose bound is below ``e^{-40}`` times that lower
  bound are dropped (at most ``10^{-14}`` of ``J`` in all, for the at most ``10^4`` panels an
  accepted input makes). Gaps of thousands of nats thus cost only the panels near the
  integrand's mass.
* **Adaptive Gauss–Kronrod.** Each kept panel is integrated by the 15-point Kronrod rule with
  the embedded 7-point Gauss rule as its error estimate; a panel whose estimate exceeds
  ``10^{-15}`` of the lower bound is halved, all panels of all ``θ`` at once.

The tests hold it against the exact sum over the ``2^n`` availability subsets (``n ≤ 12``) and
against mpmath at 50 digits in the extreme regimes, within ``1e-9`` in ``log J`` (the documented
contract: every log-likelihood within ``1e-9`` absolute, so every probability within a relative
``1e-9``).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

__all__ = ["log_availability_integral"]

FloatArray = npt.NDArray[np.float64]

# Gauss–Kronrod 7/15 on [-1, 1] (QUADPACK's qk15): Kronrod nodes (positive half, 0 last), their
# weights, and the 7-point Gauss weights of the odd-indexed nodes.
_XK = np.array(
    [
        0.991455371120812639206854697526329,
        0.949107912342758524526189684047851,
        0.864864423359769072789712788640926,
        0.741531185599394439863864773280788,
        0.586087235467691130294144845693013,
        0.405845151377397166906606412076961,
        0.207784955007898467600689403773245,
        0.0,
    ]
)
_WK = np.array(
    [
        0.022935322010529224963732008058970,
        0.063092092629978553290700663189204,
        0.104790010322250183839876322541518,
        0.140653259715525918745189590510238,
        0.169004726639267902826583426598550,
        0.190350578064785409913256402421014,
        0.204432940075298892414161999234649,
        0.209482141084727828012999174891714,
    ]
)
_WG = np.array(
    [
        0.129484966168869693270611432679082,
        0.279705391489276667901467771423780,
        0.381830050505118944950369775488975,
        0.417959183673469387755102040816327,
    ]
)
NODES: FloatArray = np.concatenate([-_XK[:-1], _XK[::-1]])  # 15 nodes, ascending
KRONROD: FloatArray = np.concatenate([_WK[:-1], _WK[::-1]])
GAUSS: FloatArray = np.zeros(15)
GAUSS[[1, 3, 5, 13, 11, 9]] = np.concatenate([_WG[:3], _WG[:3]])
GAUSS[7] = _WG[3]
for _a in (NODES, KRONROD, GAUSS):
    _a.flags.writeable = False

_LOG_EPS = float(np.log(1e-16))  # ε (1 + Σ b_j) = 1e-16
_U_HI = float(np.log(40.0))  # T = 40
_PANEL = 2.0
_DROP = 40.0  # a panel is dropped below e^{-40} of the lower bound
_TOL = 1e-11  # a panel's error estimate, relative to the lower bound
_MAX_LEVELS = 60
# The trapezoid rule in u = log t on [−37, 3.7] with step 1/4 (163 nodes): the integrand is
# analytic and bounded in the strip |Im u| < π/2 with ∫|G(x + iy)| dx ≤ 1 / cos y, so its error
# is below 2 e^{−2π d/h} / cos d ≈ 2e-15 (d = π/2 − 0.1) plus tails e^{−37} and e^{−40}:
# about 3e-15 in absolute terms. Relative to J ≥ 1e-4 that is 3e-11; smaller J goes adaptive.
_NODES_U: FloatArray = np.arange(-37.0, 3.7 + 1e-12, 0.25)
_T_NODES: FloatArray = np.exp(_NODES_U)
_KERNEL: FloatArray = 0.25 * np.exp(_NODES_U - _T_NODES)
for _a in (_NODES_U, _T_NODES, _KERNEL):
    _a.flags.writeable = False
_TRAPEZOID_FLOOR = 1e-4
_BLOCK = 1 << 22  # elements of one (rows, J, nodes) block: 32 MiB of float64
_EXP_CLIP = 700.0  # b e^u past e^700 makes e^{-b t} exactly 0 already


def _log_integrand(u: FloatArray, log_b: FloatArray, p: FloatArray, q: FloatArray) -> FloatArray:
    """``log G(u)`` for rows of ``u`` ``(L, M)`` with their ``log b`` ``(L, J)``: ``(L, M)``.

    Each factor ``q_j + p_j e^{-b_j t}`` lies in ``[q_j, 1]`` and is summed in linear space
    (both terms positive: relative error ``1e-16``); the factors multiply in linear space for
    the rows whose product cannot underflow (``Σ_j log q_j > −600``), else their logs add.
    """
    t = np.exp(u)  # (L, M), t ≤ 40
    with np.errstate(under="ignore"):
        b = np.exp(np.minimum(log_b, _EXP_CLIP))  # (L, J); b t ≤ 40 e^700 stays finite
        factors = q[None, :, None] + p[None, :, None] * np.exp(-b[:, :, None] * t[:, None, :])
    safe = float(np.log(q).sum()) > -600.0
    log_f = np.log(np.prod(factors, axis=1)) if safe else np.log(factors).sum(axis=1)
    out: FloatArray = u - t + log_f
    return out


def _log_integrand_rows(
    u: FloatArray, log_b: FloatArray, p: FloatArray, q: FloatArray
) -> FloatArray:
    """:func:`_log_integrand` in row blocks of at most ``_BLOCK`` elements ``(rows, J, M)``."""
    step = max(1, _BLOCK // max(1, log_b.shape[1] * u.shape[1]))
    if u.shape[0] <= step:
        return _log_integrand(u, log_b, p, q)
    parts = [
        _log_integrand(u[i : i + step], log_b[i : i + step], p, q)
        for i in range(0, u.shape[0], step)
    ]
    return np.concatenate(parts)


def log_availability_integral(log_b: npt.ArrayLike, p: npt.ArrayLike) -> FloatArray:
    r"""``log J`` for each row of ``log b``: the integral of the module docstring, ``(K,)``.

    Args:
        log_b: ``log b_j`` ``(K, J)``, finite (one row per parameter ``θ_k``, ``J ≥ 1``).
        p: Availabilities ``p_j`` ``(J,)``, each strictly between 0 and 1.

    Returns:
        ``log J`` ``(K,)``, within about ``1e-12`` of the exact value (relative in ``J``).

    Example:
        One element, ``J = ∫ e^{-t}(q + p e^{-bt}) dt = q + p / (1 + b)``:

        >>> float(np.exp(log_availability_integral([[0.0]], [0.5])[0]))  # b = 1: 1/2 + 1/4
        0.75
    """
    lb = np.asarray(log_b, dtype=np.float64)
    pj = np.asarray(p, dtype=np.float64)
    with np.errstate(under="ignore"):
        decay = np.exp(-np.exp(np.minimum(lb, _EXP_CLIP))[:, :, None] * _T_NODES[None, None, :])
        total = np.prod((1.0 - pj)[None, :, None] + pj[None, :, None] * decay, axis=1) @ _KERNEL
    out: FloatArray = np.log(total)
    small = np.flatnonzero(~(total >= _TRAPEZOID_FLOOR))
    if small.size:
        out[small] = _adaptive(lb[small], pj)
    return out


def _adaptive(log_b: npt.ArrayLike, p: npt.ArrayLike) -> FloatArray:
    """``log J`` by pruned adaptive Gauss–Kronrod in ``u = log t``: any ``J``, ``(K,)``."""
    lb = np.asarray(log_b, dtype=np.float64)
    pj = np.asarray(p, dtype=np.float64)
    qj = 1.0 - pj  # exact for p >= 1/2 (Sterbenz), as in the trapezoid rule
    K = lb.shape[0]
    top = lb.max(axis=1)
    log_sum_b = top + np.log(np.exp(lb - top[:, None]).sum(axis=1))
    u_lo = _LOG_EPS - np.logaddexp(0.0, log_sum_b)  # (K,)
    # G(u) ≤ e^u, so nothing left of log(J_lo) − 42 matters; J_lo from a node per transition
    probes = np.clip(np.concatenate([-lb - 1.0, np.zeros((K, 1))], axis=1), u_lo[:, None], _U_HI)
    first = _log_integrand_rows(probes, lb, pj, qj).max(axis=1)
    u_lo = np.maximum(u_lo, first - (_DROP + 2.0))
    count = int(np.ceil((_U_HI - float(u_lo.min())) / _PANEL))
    edges = np.minimum(u_lo[:, None] + _PANEL * np.arange(count + 1)[None, :], _U_HI)  # (K, P+1)
    g_edges = _log_integrand_rows(edges, lb, pj, qj)
    shift = g_edges.max(axis=1)  # log of the lower bound max_t t F(t) ≤ J
    a, b = edges[:, :-1], edges[:, 1:]
    live = b > a
    with np.errstate(divide="ignore"):
        # F(e^a) (e^b − e^a) = e^{g(a) − a} e^b (1 − e^{a − b})
        log_bound = g_edges[:, :-1] - a + b + np.log(-np.expm1(np.where(live, a - b, -1.0)))
    keep = live & (log_bound > shift[:, None] - _DROP)
    rows, cols = np.nonzero(keep)
    lo, hi = a[rows, cols], b[rows, cols]
    # the piece [0, e^{u_lo}]: ε F(ε) = e^{g(u_lo)} when u_lo = log ε; else below e^{-42} J_lo
    total = np.exp(g_edges[:, 0] - shift)
    for _ in range(_MAX_LEVELS):
        if rows.size == 0:
            break
        half = 0.5 * (hi - lo)
        u = 0.5 * (hi + lo)[:, None] + half[:, None] * NODES[None, :]  # (L, 15)
        # panels of one row share that row's log b; gather per panel
        values = np.exp(_log_integrand_rows(u, lb[rows], pj, qj) - shift[rows, None])
        kronrod = half * (values @ KRONROD)
        error = np.abs(kronrod - half * (values @ GAUSS))
        done = error <= _TOL
        np.add.at(total, rows[done], kronrod[done])
        rows, lo, hi = rows[~done], lo[~done], hi[~done]
        mid = 0.5 * (lo + hi)
        rows = np.concatenate([rows, rows])
        lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
    if rows.size:  # not reached for accepted inputs; keep the last estimate rather than lose it
        half = 0.5 * (hi - lo)
        u = 0.5 * (hi + lo)[:, None] + half[:, None] * NODES[None, :]
        values = np.exp(_log_integrand_rows(u, lb[rows], pj, qj) - shift[rows, None])
        np.add.at(total, rows, half * (values @ KRONROD))
    out: FloatArray = shift + np.log(total)
    assert out.shape == (K,)
    return out
