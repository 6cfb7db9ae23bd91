"""Compiled DPs of the gridworld (numba, the ``compiled`` extra; issue 15): the planner, the tube.

``GridworldPlanner(world, backend="numba")`` uses it, as does every planner by default when numba
imports (``CSMISSPEC_DP_BACKEND=numpy`` forces the reference). One fused pass per step runs over
states outside and parameters inside (``θ`` contiguous), and computes the same floating-point
operations as the numpy reference (the rewards in ``linear_rewards``' order, a maximum of the same
values, then one addition), so the value tables are the same numbers and the shared rollout gives
the same trajectories under SPEC §3's tie rule. Both stop early, exactly, once a value table repeats
(the values are then stationary). For a rollout (``reach``) it skips the cells the start cannot
reach in time.

:func:`tube_forward` is the correction tube's DP over the time-expanded graph
(:func:`~csmisspec_theory.feedback.correction.log_partition`, ``tube_max``): its max programme
computes the reference's operations (a maximum, then one addition), so its values are the same
numbers; its log-sum-exp sums in a sequential order with the C library's ``exp`` and ``log``,
equal to the reference within a few units in the last place. The compiled code is cached on
disk (``cache=True``), so a second process does not compile again.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from csmisspec_theory.core.beliefs import linear_rewards
from csmisspec_theory.errors import InvalidArgumentError, require
from csmisspec_theory.worlds.gridworld._kernel import Kernel

require("numba", "compiled", "the compiled DP backend")

import math  # noqa: E402

import numba  # noqa: E402

__all__ = ["numba_dp", "numba_rollout", "tube_forward"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
IntArray = npt.NDArray[np.intp]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _rewards(features: FloatArray, thetas: FloatArray, out: FloatArray) -> bool:
    """``out[s, j] = θ_j·φ_s`` summed from ``+0.0`` in feature order, as ``linear_rewards``.

    Returns:
        Whether every reward is finite (``False``: an overflow, for the caller to report).
    """
    ok = True
    for s in range(out.shape[0]):
        for j in range(out.shape[1]):
            v = 0.0
            for d in range(features.shape[1]):
                v = v + thetas[j, d] * features[s, d]
            out[s, j] = v
            ok = ok and math.isfinite(v)
    return ok


@numba.njit(cache=True, nogil=True, error_model="numpy", boundscheck=False)
def _dp(
    succ: IntArray,
    reward: FloatArray,
    goal: int,
    entry: FloatArray,
    value: FloatArray,
    depth: IntArray,
) -> None:
    """One pass per step: ``entry[k][s] = reward[s] + max_a entry[k − 1][T(s, a)]``, fused.

    The maximum (of the 8 moves in action order: exact) and the addition go straight into the
    next table, over the parameters innermost, with a cell's successors read once outside that
    loop so it vectorises (written out: a helper function here halves the speed). The maxima
    are kept only for the last step, in ``value``. Only cells with ``depth[s] ≤ horizon − k``
    are computed at step ``k`` (all of them for a depth of zeros), and ``value`` where the
    depth is 0.

    Early stop, exact: if ``entry[k]`` equals ``entry[k − 1]`` on the cells computed at step
    ``k``, every later step's cells (fewer, whose successors are among them) back up the same
    numbers, so the later tables are copies.
    """
    horizon, n_states, m = entry.shape
    for k in range(1, horizon):
        prev, limit = entry[k - 1], horizon - k
        for s in range(n_states):
            if depth[s] > limit:
                continue
            if s == goal:
                for j in range(m):
                    entry[k, s, j] = reward[s, j]
                continue
            a0, a1, a2, a3 = succ[s, 0], succ[s, 1], succ[s, 2], succ[s, 3]
            a4, a5, a6, a7 = succ[s, 4], succ[s, 5], succ[s, 6], succ[s, 7]
            for j in range(m):
                entry[k, s, j] = reward[s, j] + max(
                    max(max(max(prev[a0, j], prev[a1, j]), prev[a2, j]), prev[a3, j]),
                    max(max(max(prev[a4, j], prev[a5, j]), prev[a6, j]), prev[a7, j]),
                )
        if _stationary(entry[k], prev, depth, limit):
            for later in range(k + 1, horizon):
                entry[later, :, :] = entry[k]
            break
    _maxima(succ, entry[horizon - 1], value, depth)


@numba.njit(cache=True, nogil=True, error_model="numpy", boundscheck=False)
def _maxima(succ: IntArray, prev: FloatArray, value: FloatArray, depth: IntArray) -> None:
    """``value[s] = max_a prev[T(s, a)]`` (V_horizon) where ``depth[s] = 0``."""
    for s in range(value.shape[0]):
        if depth[s] > 0:
            continue
        a0, a1, a2, a3 = succ[s, 0], succ[s, 1], succ[s, 2], succ[s, 3]
        a4, a5, a6, a7 = succ[s, 4], succ[s, 5], succ[s, 6], succ[s, 7]
        for j in range(value.shape[1]):
            value[s, j] = max(
                max(max(max(prev[a0, j], prev[a1, j]), prev[a2, j]), prev[a3, j]),
                max(max(max(prev[a4, j], prev[a5, j]), prev[a6, j]), prev[a7, j]),
            )


@numba.njit(cache=True, nogil=True)
def _stationary(now: FloatArray, before: FloatArray, depth: IntArray, limit: int) -> bool:
    """``now`` equals ``before`` on every cell of depth at most ``limit``."""
    for s in range(now.shape[0]):
        if depth[s] <= limit:
            for j in range(now.shape[1]):
                if now[s, j] != before[s, j]:
                    return False
    return True


def numba_dp(
    kernel: Kernel,
    thetas: FloatArray,
    goal: int,
    entry: FloatArray,
    value: FloatArray,
    reach: bool = False,
) -> None:
    """The numba backend, with the interface of ``DP_BACKENDS`` (fills the tables in place).

    With ``reach`` it computes only the cells the start reaches in time (``kernel.depth``).
    """
    succ = np.ascontiguousarray(kernel.succ, dtype=np.intp)
    if succ.shape[1] != 8:
        raise InvalidArgumentError(f"the compiled DP takes 8 moves a cell, got {succ.shape[1]}")
    depth = kernel.depth if reach else np.zeros(succ.shape[0], dtype=np.intp)
    features = kernel.features
    t = np.ascontiguousarray(thetas, dtype=np.float64)
    if not _rewards(features, t, entry[0]):
        linear_rewards(t, features)  # raises the reference's error for the overflow
    _dp(succ, entry[0], int(goal), entry, value, depth)


@numba.njit(cache=True, nogil=True)
def _rollout(
    succ: IntArray, entry: FloatArray, start: int, goal: int, tol: float
) -> tuple[IntArray, IntArray]:
    horizon, _, m = entry.shape
    n_actions = succ.shape[1]
    states = np.empty((m, horizon + 1), dtype=np.intp)
    lengths = np.full(m, horizon, dtype=np.intp)
    for j in range(m):
        current = start
        states[j, 0] = start
        t_end = horizon
        for t in range(1, horizon + 1):
            table = entry[horizon - t]
            best = table[succ[current, 0], j]
            for a in range(1, n_actions):
                best = max(best, table[succ[current, a], j])
            chosen = succ[current, 0]
            for a in range(n_actions):  # the first action within tol of the best (SPEC §3)
                if table[succ[current, a], j] >= best - tol:
                    chosen = succ[current, a]
                    break
            current = chosen
            states[j, t] = current
            if current == goal:
                t_end = t
                break
        lengths[j] = t_end
        for t in range(t_end + 1, horizon + 1):
            states[j, t] = current
    return states, lengths


def numba_rollout(
    kernel: Kernel, entry: FloatArray, start: int, goal: int, tol: float
) -> tuple[IntArray, IntArray]:
    """The compiled rollout, with the same tie rule as the numpy one (first action within tol)."""
    succ = np.ascontiguousarray(kernel.succ, dtype=np.intp)
    out: tuple[IntArray, IntArray] = _rollout(succ, entry, int(start), int(goal), float(tol))
    return out


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _tube_step(
    alpha: FloatArray, preds: IntArray, reward: FloatArray, out: FloatArray, use_max: bool
) -> None:
    """``out = max`` (or ``log Σ exp``) of the predecessors' ``alpha`` rows, plus ``reward``."""
    m = out.shape[0]
    top = np.empty(m)
    first = alpha[preds[0]]
    for j in range(m):
        top[j] = first[j]
    for i in range(1, preds.shape[0]):
        src = alpha[preds[i]]
        for j in range(m):
            if src[j] > top[j]:
                top[j] = src[j]
    if use_max:
        for j in range(m):
            out[j] = top[j] + reward[j]
        return
    for j in range(m):  # the reference's safe shift: 0 where every predecessor is −inf
        if not math.isfinite(top[j]):
            top[j] = 0.0
    total = np.zeros(m)
    for i in range(preds.shape[0]):
        src = alpha[preds[i]]
        for j in range(m):
            total[j] += math.exp(src[j] - top[j])
    for j in range(m):
        out[j] = (top[j] + math.log(total[j]) if total[j] > 0 else -np.inf) + reward[j]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _tube(
    table: IntArray, allowed: BoolArray, reward: FloatArray, goal: int, start: int, use_max: bool
) -> FloatArray:
    n_states = table.shape[0]
    horizon, m = allowed.shape[0] - 1, reward.shape[1]
    alpha = np.full((n_states + 1, m), -np.inf)  # the last row stays −inf (the padding)
    nxt = np.full((n_states + 1, m), -np.inf)
    alpha[start, :] = 0.0
    pool = np.empty((horizon + n_states - 1, m))
    for t in range(1, horizon + 1):
        alpha[goal, :] = -np.inf  # an episode that entered the goal has ended
        for s in range(n_states):
            if allowed[t, s]:
                _tube_step(alpha, table[s], reward[s], nxt[s], use_max)
            else:
                nxt[s, :] = -np.inf
        alpha, nxt = nxt, alpha
        pool[t - 1, :] = alpha[goal]
    i = horizon
    for s in range(n_states):
        if s != goal:
            pool[i, :] = alpha[s]
            i += 1
    out = np.empty(m)
    for j in range(m):
        top = pool[0, j]
        for i in range(1, pool.shape[0]):
            if pool[i, j] > top:
                top = pool[i, j]
        if use_max:
            out[j] = top
            continue
        safe = top if math.isfinite(top) else 0.0
        total = 0.0
        for i in range(pool.shape[0]):
            total += math.exp(pool[i, j] - safe)
        out[j] = safe + math.log(total) if total > 0 else -np.inf
    return out


_MIN_NORMAL = 2.2250738585072014e-308
_LN2_HI = 6.93147180369123816490e-01  # ln 2 in 32 bits: k · _LN2_HI is exact for |k| < 2**21
_LN2_LO = 1.90821492927058770002e-10  # ln 2 − _LN2_HI


@numba.njit(cache=True, nogil=True)
def _log_value(e: float, exps: float, steps: int, shift: float) -> float:
    """``log(e · 2**exps · exp(steps · shift))``, the power of two's logarithm split in two."""
    return (exps * _LN2_HI + steps * shift) + (math.log(e) + exps * _LN2_LO)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _scaled_step(
    table: IntArray, allowed: BoolArray, reach: BoolArray, e: FloatArray, weight: FloatArray,
    out: FloatArray, reach_out: BoolArray, top: FloatArray, low: FloatArray,
) -> None:  # fmt: skip
    """One step in linear space: ``out[s] = weight[s] · Σ_{p→s} e[p]``; the top and the low."""
    top[:] = 0.0
    low[:] = np.inf
    for s in range(table.shape[0]):
        row = out[s]
        ok = False
        if allowed[s]:
            for i in range(table.shape[1]):
                ok = ok or reach[table[s, i]]
        reach_out[s] = ok
        if not ok:
            row[:] = 0.0
            continue
        first = e[table[s, 0]]
        for j in range(row.shape[0]):
            row[j] = first[j]
        for i in range(1, table.shape[1]):
            src = e[table[s, i]]
            for j in range(row.shape[0]):
                row[j] += src[j]
        w = weight[s]
        for j in range(row.shape[0]):
            v = row[j] * w[j]
            row[j] = v
            top[j] = max(top[j], v)
            low[j] = min(low[j], v)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _tube_scaled(
    table: IntArray, allowed: BoolArray, weight: FloatArray, shift: FloatArray, goal: int,
    start: int,
) -> tuple[FloatArray, BoolArray, FloatArray]:  # fmt: skip
    """The log-sum-exp DP in linear space, rescaled by a power of two at every step.

    A cell's value is ``e · 2**exps · exp(t · shift)`` with ``weight = exp(β r − shift)``, so a
    step is sums and one product per cell, no ``exp``; the power-of-two rescale is exact. A
    parameter for which a reachable cell's value leaves the normal range (it would lose
    precision) is flagged, for the caller to recompute in log space.

    Returns:
        The log-values to combine ``(horizon + 1, M)``, the flags ``(M,)`` and the size of the
        largest log-scale term ``(M,)`` (a result far below it has cancelled).
    """
    n_states = table.shape[0]
    horizon, m = allowed.shape[0] - 1, weight.shape[1]
    e, nxt = np.zeros((n_states + 1, m)), np.zeros((n_states + 1, m))  # row S: the padding
    e[start, :] = 1.0
    reach, reach_next = np.zeros(n_states + 1, np.bool_), np.zeros(n_states + 1, np.bool_)
    reach[start] = True
    exps, top, low, scale, peak = np.zeros(m), np.empty(m), np.empty(m), np.empty(m), np.zeros(m)
    pool = np.full((horizon + 1, m), -np.inf)  # log-values of the ends, then of the rest
    bad = np.zeros(m, dtype=np.bool_)
    for t in range(1, horizon + 1):
        e[goal, :] = 0.0  # an episode that entered the goal has ended
        reach[goal] = False
        _scaled_step(table, allowed[t], reach, e, weight, nxt, reach_next, top, low)
        for j in range(m):
            power = math.frexp(top[j])[1] - 1 if top[j] > 0 else 0  # the top in [1, 2)
            exps[j] += power
            peak[j] = max(peak[j], abs(exps[j]) * _LN2_HI + t * abs(shift[j]))
            scale[j] = math.ldexp(1.0, -power)
            bad[j] = bad[j] or min(low[j], low[j] * scale[j]) < _MIN_NORMAL
        for s in range(n_states):
            if reach_next[s]:
                row = nxt[s]
                for j in range(m):
                    row[j] *= scale[j]  # exact: a power of two, within the normal range
        e, nxt = nxt, e
        reach, reach_next = reach_next, reach
        if reach[goal]:
            for j in range(m):
                pool[t - 1, j] = _log_value(e[goal, j], exps[j], t, shift[j])
    for j in range(m):
        total = 0.0
        for s in range(n_states):
            if s != goal and reach[s]:
                total += e[s, j]
        if total > 0:
            pool[horizon, j] = _log_value(total, exps[j], horizon, shift[j])
    return pool, bad, peak


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _logsumexp_columns(pool: FloatArray) -> FloatArray:
    """``log Σ_i exp(pool[i, j])`` per column; ``−inf`` for a column of ``−inf``."""
    out = np.empty(pool.shape[1])
    for j in range(pool.shape[1]):
        top = pool[0, j]
        for i in range(1, pool.shape[0]):
            top = max(top, pool[i, j])
        if not math.isfinite(top):
            out[j] = top
            continue
        total = 0.0
        for i in range(pool.shape[0]):
            total += math.exp(pool[i, j] - top)
        out[j] = top + math.log(total)
    return out


def tube_forward(
    table: IntArray,
    allowed: BoolArray,
    reward: FloatArray,
    goal: int,
    start: int,
    *,
    use_max: bool,
) -> FloatArray:
    """The correction tube's DP, compiled: ``(M,)`` log-partitions (or best returns).

    The max programme is the reference's operations in log space (the same numbers). The
    log-sum-exp runs in linear space with exact power-of-two rescaling (:func:`_tube_scaled`,
    no ``exp`` per cell and step); a parameter whose values would leave the normal float
    range there (rewards spread by more than about 700 / β), or whose result is below 1 or
    cancels, is recomputed in log space (the reference's operations, the C library's ``exp``).

    Args:
        table: ``(S, P_max)`` distinct predecessors, padded with ``S``
            (:func:`~csmisspec_theory.feedback.correction.pred_table`).
        allowed: ``(horizon + 1, S)``: may a member be at cell ``s`` at step ``t``.
        reward: ``(M, S)`` ``β θ·φ(s)`` of entering each cell.
        goal: The goal's state index.
        start: The start's state index.
        use_max: The max programme (best returns) instead of log-sum-exp.

    Returns:
        ``(M,)`` values, ``−inf`` where the tube holds no episode.
    """
    t = np.ascontiguousarray(table, dtype=np.intp)
    a = np.ascontiguousarray(allowed, dtype=np.bool_)
    r = np.ascontiguousarray(reward.T)  # (S, M): the parameters innermost
    g, s0 = int(goal), int(start)
    if use_max:
        best: FloatArray = _tube(t, a, r, g, s0, True)
        return best
    shift = r[a.any(axis=0)].max(axis=0)
    with np.errstate(under="ignore", invalid="ignore", over="ignore"):
        weight = np.exp(r - shift)
    pool, bad, peak = _tube_scaled(t, a, weight, shift, g, s0)
    out: FloatArray = _logsumexp_columns(pool)
    # Log space where the linear path loses relative accuracy: out of the normal range, or a
    # result below 1 or far below its largest term (cancelled; tiny rewards round away in
    # exp(β r − shift)). Its absolute error is a few units in the last place of ``peak``.
    bad |= ~np.isfinite(shift) | ~(np.abs(out) >= 1.0 + 1e-2 * peak)
    if bad.any():
        out[bad] = _tube(t, a, np.ascontiguousarray(r[:, bad]), g, s0, False)
    return out
