"""Throughput of evaluate_pairs on a paper world: random non-DETECTABLE tuples.

Run: .venv/bin/python benchmarks/bench_evaluation.py
Tuples are drawn from the master set of K = 72 (paper setting) and of a K = 720 prior, with
C_H a random subset and C_R a random subset that contains the human's choice.
"""

from __future__ import annotations

import os
import time

import numpy as np
import numpy.typing as npt

from csmisspec_theory.errors import MissingExtraError
from csmisspec_theory.feedback import evaluate_masks, evaluate_pairs
from csmisspec_theory.worlds.gridworld import (
    Trajectory,
    circle_prior,
    default_theta_star,
    master_choice_set,
    paper_gridworlds,
)


def random_pairs(
    master: list[Trajectory],
    theta_star: npt.NDArray[np.float64],
    count: int,
    rng: np.random.Generator,
) -> list[tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]]:
    values = np.array([t.return_under(theta_star) for t in master])
    n = len(master)
    pairs: list[tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_]]] = []
    while len(pairs) < count:
        human = rng.random(n) < 0.5
        if not human.any():
            continue
        robot = rng.random(n) < 0.5
        robot[np.flatnonzero(human)[np.argmax(values[human])]] = True
        pairs.append((robot, human))
    return pairs


def main() -> None:
    world = paper_gridworlds()[0]
    prior = circle_prior()
    theta_star = default_theta_star()
    for k in (72, 720, 7200):
        master = master_choice_set(world, circle_prior(k))
        pairs = random_pairs(master, theta_star, 20000, np.random.default_rng(0))
        evaluate_pairs(world, master, pairs[:100], theta_star, prior)
        start = time.perf_counter()
        evaluate_pairs(world, master, pairs, theta_star, prior)
        seconds = time.perf_counter() - start
        print(
            f"master of K = {k:5d} ({len(master):2d} trajectories): {len(pairs)} pairs in "
            f"{seconds:.2f} s = {len(pairs) / seconds:,.0f} pairs/s (evaluate_pairs, objects)"
        )
        robot = np.array([r for r, _ in pairs])
        human = np.array([h for _, h in pairs])
        for backend in ("numpy", "numba"):
            os.environ["CSMISSPEC_DP_BACKEND"] = backend
            try:
                evaluate_masks(world, master, robot[:100], human[:100], theta_star, prior)
            except MissingExtraError:
                continue
            start = time.perf_counter()
            evaluate_masks(world, master, robot, human, theta_star, prior, keep_probs=False)
            seconds = time.perf_counter() - start
            print(
                f"    evaluate_masks (arrays, the pipeline), DP backend {backend}: "
                f"{len(pairs) / seconds:,.0f} pairs/s"
            )
        os.environ.pop("CSMISSPEC_DP_BACKEND")


if __name__ == "__main__":
    main()
