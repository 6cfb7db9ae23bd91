"""Robust posterior under independent availability: K = 720, |C| = 10 (SPEC §6.4).

Run: .venv/bin/python benchmarks/bench_robust.py
Random value matrices U (720 × 10) with β·U gaps of a few units, one observation per case
(the chosen element and a full set of 10), availability p = 0.9 for every element (so all nine
others are uncertain: the integral's worst case) and, for scale, a mixture over a 4-point grid
of p. The ordinary posterior (posterior_values_batch) on the same cases is the baseline.
"""

from __future__ import annotations

import time

import numpy as np

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.inference import posterior_values_batch
from csmisspec_theory.models import AvailabilityRobot, MarginalAvailabilityRobot


def per_observation(fn: object, cases: int, repeat: int = 3) -> float:
    """Best-of-``repeat`` seconds per observation of ``fn()`` over ``cases`` observations."""
    assert callable(fn)
    fn()  # warm-up
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return float(best / cases)


def main() -> None:
    rng = np.random.default_rng(0)
    k, n, cases = 720, 10, 50
    angles = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
    prior = Prior(np.stack([np.cos(angles), np.sin(angles)], axis=1))
    features = rng.normal(size=(n, 2)) * 2.0
    u = prior.thetas @ features.T  # (720, 10)
    members = np.ones((cases, n), dtype=bool)
    chosen = rng.integers(n, size=cases).astype(np.intp)
    ordinary = per_observation(lambda: posterior_values_batch(u, members, chosen, prior), cases)
    print(f"K = {k}, |C| = {n}, {cases} observations")
    print(f"ordinary posterior:            {ordinary * 1e6:9.1f} µs per observation")
    for name, robot in (
        ("availability p = 0.9", AvailabilityRobot(0.9)),
        ("marginal over 4 values of p", MarginalAvailabilityRobot((0.5, 0.7, 0.9, 1.0))),
    ):
        t = per_observation(lambda r=robot: r.beliefs(u, members, chosen, prior), cases)
        print(f"{name:30s} {t * 1e6:9.1f} µs per observation ({t / ordinary:,.0f}× the ordinary)")


if __name__ == "__main__":
    main()
