"""A compiled DP backend for the gridworld planner (numba, the ``compiled`` extra; issue 15).

``GridworldPlanner(world, backend="numba")`` (or ``CSMISSPEC_DP_BACKEND=numba``) uses it. The
loop runs over states and actions outside and over parameters inside (``θ`` contiguous), and
computes the same floating-point operations as the numpy reference (a maximum of the same
values, then one addition), so the value tables are the same numbers and the shared rollout
gives the same trajectories under SPEC §3's tie rule. Both stop early, exactly, once a value
table repeats (the values are then stationary). The compiled code is cached on disk
(``cache=True``), so a second process does not compile again.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import require

require("numba", "compiled", "the compiled DP backend")

import numba  # noqa: E402

__all__ = ["numba_dp", "numba_rollout"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _dp(
    succ: IntArray, reward: FloatArray, goal: int, entry: FloatArray, value: FloatArray
) -> None:
    horizon, n_states, m = entry.shape
    n_actions = succ.shape[1]
    entry[0, :, :] = reward
    for k in range(1, horizon + 1):
        prev = entry[k - 1]
        for s in range(n_states):
            row = value[s]
            first = prev[succ[s, 0]]
            for j in range(m):
                row[j] = first[j]
            for a in range(1, n_actions):
                src = prev[succ[s, a]]
                for j in range(m):
                    row[j] = max(row[j], src[j])  # a maximum of the same values: exact
        if k < horizon:
            nxt = entry[k]
            same = True
            for s in range(n_states):
                out, r, v, before = nxt[s], reward[s], value[s], prev[s]
                if s == goal:
                    for j in range(m):
                        out[j] = r[j]
                else:
                    for j in range(m):
                        out[j] = r[j] + v[j]
                if same:
                    for j in range(m):
                        if out[j] != before[j]:
                            same = False
                            break
            if same:  # stationary (exact, as in the numpy reference): copy the rest
                for later in range(k + 1, horizon):
                    entry[later, :, :] = nxt
                return


def numba_dp(
    kernel: object, reward: FloatArray, goal: int, entry: FloatArray, value: FloatArray
) -> None:
    """The numba backend, with the interface of ``DP_BACKENDS`` (fills the tables in place)."""
    succ = np.ascontiguousarray(kernel.succ, dtype=np.intp)  # type: ignore[attr-defined]
    _dp(succ, np.ascontiguousarray(reward), int(goal), entry, value)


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
    kernel: object, entry: FloatArray, start: int, goal: int, tol: float
) -> tuple[IntArray, IntArray]:
    """The compiled rollout, with the same tie rule as the numpy one (first action within tol)."""
    succ = np.ascontiguousarray(kernel.succ, dtype=np.intp)  # type: ignore[attr-defined]
    out: tuple[IntArray, IntArray] = _rollout(succ, entry, int(start), int(goal), float(tol))
    return out
