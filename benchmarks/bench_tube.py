"""The correction tube's log-partition on a 20 x 20, H = 35 paper world, for 720 θ at once.

Run: .venv/bin/python benchmarks/bench_tube.py
Prints, per radius, the time per θ of the batched log-sum-exp DP over the time-expanded graph
(best of 3), the time of the max DP, and the exact number of trajectories the log-partition
sums over (Python integers from the counting DP), a number no enumeration could reach.
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable

from csmisspec_theory.feedback.correction import Tube, log_partition, tube_max
from csmisspec_theory.worlds.gridworld import (
    circle_prior,
    default_theta_star,
    optimal_trajectory,
    paper_gridworlds,
)


def best_of(fn: Callable[[], object], repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    world = paper_gridworlds()[0]
    prior = circle_prior(720)
    centre = optimal_trajectory(world, default_theta_star())
    print(f"world: {world!r}; centre: {centre!r}; M = {prior.k} θ")
    print(f"{'radius':>6} {'lse ms/θ':>9} {'max ms/θ':>9} {'trajectories':>14}  exact count")
    for radius in (0, 1, 2, 3, 5, 19):
        tube = Tube(world, centre, radius)
        t_lse = best_of(functools.partial(log_partition, tube, prior.thetas, 1.0))
        t_max = best_of(functools.partial(tube_max, tube, prior.thetas))
        count = tube.count()
        print(
            f"{radius:>6} {1e3 * t_lse / prior.k:>9.4f} {1e3 * t_max / prior.k:>9.4f} "
            f"{float(count):>14.3e}  {count}"
        )


if __name__ == "__main__":
    main()
