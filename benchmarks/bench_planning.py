"""Batched exact DP against pymdptoolbox's FiniteHorizon on a 20 x 20, H = 35 paper world.

Run: .venv/bin/python benchmarks/bench_planning.py
Prints time per θ of the batched DP for M = 72, 720 and 7,200, pymdptoolbox (one θ at a time,
the same world and rewards, checked to give the same optimal values), the numba backend (per θ:
the whole-table DP, the same work as pymdptoolbox, and the planner, whose DP skips the cells the
start cannot reach before a table is read, then rolls out; and its first call with an empty
numba cache and with the cache of a previous process), and the master-set time.
"""

from __future__ import annotations

import contextlib
import functools
import io
import os
import warnings

import numpy as np
import numpy.typing as npt
from bench_evaluation import best_of, compile_times

from csmisspec_theory.core.beliefs import linear_rewards
from csmisspec_theory.worlds.gridworld import (
    Gridworld,
    circle_prior,
    master_choice_set,
    optimal_trajectories,
    optimal_values,
    paper_gridworlds,
)

PLANNER_SETUP = "world, thetas = cs.paper_gridworlds()[0], cs.circle_prior().thetas"


def mdptoolbox_model(world: Gridworld) -> npt.NDArray[np.float64]:
    """Transitions (A, S+1, S+1) with an absorbing end state after the goal."""
    succ = world.successor_table()
    n_states, goal = world.n_states, world.state_index(world.goal)
    end = n_states
    transitions = np.zeros((8, n_states + 1, n_states + 1))
    for a in range(8):
        transitions[a, np.arange(n_states), succ[:, a]] = 1.0
        transitions[a, goal, :] = 0.0
        transitions[a, goal, end] = 1.0
        transitions[a, end, end] = 1.0
    return transitions


def compiled_against(world: Gridworld, thetas: npt.NDArray[np.float64], baseline: float) -> None:
    """The numba DP backend (compiled extra) on the same parameters: compile, then per θ."""
    try:
        import numba  # noqa: F401
    except ImportError:
        print("numba backend: not installed (pip install 'csmisspec-theory[compiled]')")
        return
    from csmisspec_theory.worlds.gridworld.planning import GridworldPlanner

    planner = GridworldPlanner(world, backend="numba")
    planner.trajectories(thetas[:2])  # first call: compile (or load the on-disk cache)
    seconds = best_of(lambda: planner.trajectories(thetas))
    c = planner.chunk
    whole = best_of(lambda: [planner.solve(thetas[i : i + c]) for i in range(0, len(thetas), c)])
    reference = GridworldPlanner(world, backend="numpy")
    same = planner.trajectories(thetas) == reference.trajectories(thetas)
    print(
        f"numba backend: whole-table DP (every cell and step, as pymdptoolbox) "
        f"{whole / len(thetas) * 1e6:.1f} us per theta, {baseline / (whole / len(thetas)):.0f}x "
        f"pymdptoolbox; planner (the DP over the cells the start reaches in time, then the "
        f"rollout) {seconds / len(thetas) * 1e6:.1f} us per theta, "
        f"{baseline / (seconds / len(thetas)):.0f}x; same trajectories as numpy: {same}"
    )
    compile_times(PLANNER_SETUP, "cs.optimal_trajectories(world, thetas)")


def main() -> None:
    import mdptoolbox.mdp

    os.environ["CSMISSPEC_DP_BACKEND"] = "numpy"  # the reference's figures (numba: below)
    world = paper_gridworlds()[0]
    start = world.state_index(world.start)
    print(f"world: {world}")
    for m in (72, 720, 7200):
        thetas = circle_prior(m).thetas
        optimal_trajectories(world, thetas[:8])  # warm the cached tables
        seconds = best_of(functools.partial(optimal_trajectories, world, thetas))
        print(
            f"batched DP + rollout, M = {m:5d}: {seconds * 1e3:8.1f} ms, "
            f"{seconds / m * 1e6:7.1f} us per theta"
        )
    ours_per_theta = best_of(lambda: optimal_trajectories(world, circle_prior(7200).thetas)) / 7200

    transitions = mdptoolbox_model(world)
    thetas = circle_prior(72).thetas[:20]
    rewards = linear_rewards(thetas, world.features.reshape(-1, 3))
    succ = world.successor_table()
    goal = world.state_index(world.goal)
    values: list[npt.NDArray[np.float64]] = []

    def solve_all() -> None:
        values.clear()
        for r in rewards:
            table = np.zeros((world.n_states + 1, 8))
            table[: world.n_states] = r[succ]
            table[goal] = 0.0
            with warnings.catch_warnings(), contextlib.redirect_stdout(io.StringIO()):
                warnings.simplefilter("ignore")
                fh = mdptoolbox.mdp.FiniteHorizon(transitions, table, 1.0, world.horizon)
                fh.run()
            values.append(fh.V[start, 0])

    baseline = best_of(solve_all, repeat=2) / len(thetas)
    diff = np.max(np.abs(np.array(values) - optimal_values(world, thetas)))
    print(
        f"pymdptoolbox FiniteHorizon (dense, one theta at a time): "
        f"{baseline * 1e3:.2f} ms per theta; max |V - ours| = {diff:.1e}"
    )
    print(f"speed-up per theta (M = 7,200): {baseline / ours_per_theta:.0f}x")
    compiled_against(world, circle_prior(7200).thetas, baseline)
    prior = circle_prior()
    master_choice_set(world, prior)
    seconds = best_of(lambda: master_choice_set(world, prior), repeat=5)
    print(
        f"master set (K = 72): {seconds * 1e3:.1f} ms, "
        f"{len(master_choice_set(world, prior))} trajectories"
    )


if __name__ == "__main__":
    main()
