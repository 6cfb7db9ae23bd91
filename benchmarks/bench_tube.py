"""The correction tube's log-partition on a 20 x 20, H = 35 paper world, for 720 θ at once.

Run: .venv/bin/python benchmarks/bench_tube.py
Prints, per radius and backend (numpy, the reference; numba, compiled, when installed), the
time per θ of the batched log-sum-exp DP over the time-expanded graph and of the max DP (best
of 3, in one run), the speed-up, the largest difference from the reference (relative to
``max(1, |log Z|)``; the max DP's must be 0), and the exact number of trajectories the
log-partition sums over (Python integers from the counting DP), a number no enumeration could
reach. Then the compiled tube DP's first-call time: a fresh process with an empty numba cache,
then a second process that loads it.
"""

from __future__ import annotations

import functools

import numpy as np
from bench_evaluation import best_of, compile_times

from csmisspec_theory.errors import MissingExtraError
from csmisspec_theory.feedback.correction import Tube, log_partition, tube_max
from csmisspec_theory.worlds.gridworld import (
    circle_prior,
    default_theta_star,
    optimal_trajectory,
    paper_gridworlds,
)

TUBE_SETUP = """
from csmisspec_theory.feedback.correction import Tube, log_partition, tube_max
world = cs.paper_gridworlds()[0]
tube = Tube(world, cs.optimal_trajectory(world, cs.default_theta_star()), 2)
thetas = cs.circle_prior().thetas
"""
TUBE_CALL = "log_partition(tube, thetas, 1.0); tube_max(tube, thetas)"


def main() -> None:
    world = paper_gridworlds()[0]
    prior = circle_prior(720)
    centre = optimal_trajectory(world, default_theta_star())
    try:
        log_partition(Tube(world, centre, 1), prior.thetas[:2], backend="numba")
        backends = ["numpy", "numba"]
    except MissingExtraError:
        backends = ["numpy"]
    print(f"world: {world!r}; centre: {centre!r}; M = {prior.k} θ")
    print(
        f"{'radius':>6} {'backend':>7} {'lse us/θ':>9} {'max us/θ':>9} {'speed-up':>9} "
        f"{'lse diff':>9} {'max diff':>8} {'trajectories':>13}"
    )
    for radius in (0, 1, 2, 3, 5, 19):
        tube = Tube(world, centre, radius)
        count = tube.count()
        ref = log_partition(tube, prior.thetas, 1.0, backend="numpy")
        ref_max = tube_max(tube, prior.thetas, backend="numpy")
        base = 0.0
        for backend in backends:
            lse = functools.partial(log_partition, tube, prior.thetas, 1.0, backend=backend)
            big = functools.partial(tube_max, tube, prior.thetas, backend=backend)
            t_lse, t_max = best_of(lse), best_of(big)
            base = base or t_lse
            diff = float(np.max(np.abs(lse() - ref) / np.maximum(1.0, np.abs(ref))))
            diff_max = float(np.max(np.abs(big() - ref_max)))
            print(
                f"{radius:>6} {backend:>7} {1e6 * t_lse / prior.k:>9.1f} "
                f"{1e6 * t_max / prior.k:>9.1f} {base / t_lse:>8.1f}x {diff:>9.1e} "
                f"{diff_max:>8.1e} {float(count):>13.3e}"
            )
    print("compiled tube DPs (numba):")
    compile_times(TUBE_SETUP, TUBE_CALL)


if __name__ == "__main__":
    main()
