"""The successor structure of a gridworld, arranged for the exact Bellman backup (private).

:class:`Kernel` is what a DP backend of :mod:`~csmisspec_theory.worlds.gridworld.planning`
receives: the successor table, the features of entering each state, each state's fewest
moves from the start, and the numpy reference's slices for :func:`backup`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from csmisspec_theory.worlds.gridworld.world import Gridworld

__all__ = ["Kernel", "backup", "depths", "kernel_of"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]


@dataclass(frozen=True)
class Kernel:
    """The successor structure of a world, arranged for a fast exact Bellman backup.

    Everything is derived from the state graph. For each action ``a`` the most common
    successor offset ``o_a`` (``T(s, a) = s + o_a``) is found; a *regular* cell follows the
    offset of every action, so its backup is eight in-place maxima over shifted contiguous
    slices. The remaining *irregular* cells (at the border, where off-grid moves stay put) are
    backed up by gathering their distinct successors, read from the graph's out-edges.
    """

    succ: IntArray  # (S, 8) successor table
    features: FloatArray  # (S, 3) features of entering each state
    depth: IntArray  # (S,) fewest moves from the start (what a rollout can reach in time)
    offsets: tuple[tuple[int, int, int], ...]  # (o_a, lo_a, hi_a) for each action
    irregular: IntArray  # (I,) irregular cells
    irregular_succ: tuple[IntArray, ...]  # distinct successors of the irregular cells, by column


def kernel_of(world: Gridworld) -> Kernel:
    """The world's successor structure for the backup (the planner computes it once)."""
    succ = world.successor_table()
    n_states = succ.shape[0]
    n_cols = world.shape[1]
    index = np.arange(n_states)
    regular = np.ones(n_states, dtype=bool)
    offsets = []
    for a in range(succ.shape[1]):
        delta = succ[:, a] - index
        values, counts = np.unique(delta, return_counts=True)
        o = int(values[np.argmax(counts)])
        regular &= delta == o
        offsets.append((o, max(0, -o), min(n_states, n_states - o)))
    irregular = np.flatnonzero(~regular)
    distinct = [
        [tr * n_cols + tc for _, (tr, tc) in world.graph.out_edges(divmod(int(s), n_cols))]
        for s in irregular
    ]
    width = max((len(d) for d in distinct), default=0)
    table = np.array([d + [d[0]] * (width - len(d)) for d in distinct], dtype=np.intp)
    columns = tuple(np.ascontiguousarray(table[:, j]) for j in range(width))
    return Kernel(
        succ,
        np.ascontiguousarray(world.features.reshape(n_states, 3)),
        depths(world),
        tuple(offsets),
        irregular,
        columns,
    )


def depths(world: Gridworld) -> IntArray:
    """The fewest moves from the start to each state (breadth first over the state graph).

    A state the start never reaches gets ``world.n_states``, beyond every reach.
    """
    import networkx as nx  # on first use: ``import csmisspec_theory`` does not pay for it

    lengths = nx.single_source_shortest_path_length(world.graph, world.start)
    depth = np.full(world.n_states, world.n_states, dtype=np.intp)
    for cell, d in lengths.items():
        depth[world.state_index(cell)] = d
    return depth


def backup(kernel: Kernel, entry: FloatArray, out: FloatArray) -> None:
    """``out[s] = max_a entry[T(s, a)]`` for every state (exact: a max of the same values)."""
    (o0, lo0, hi0), *rest = kernel.offsets
    out[:lo0] = 0.0  # cells outside the first slice are irregular and overwritten below
    out[hi0:] = 0.0
    out[lo0:hi0] = entry[lo0 + o0 : hi0 + o0]
    for o, lo, hi in rest:
        view = out[lo:hi]
        np.maximum(view, entry[lo + o : hi + o], out=view)
    if kernel.irregular.size:
        first, *others = kernel.irregular_succ
        acc = entry[first]
        for col in others:
            np.maximum(acc, entry[col], out=acc)
        out[kernel.irregular] = acc
