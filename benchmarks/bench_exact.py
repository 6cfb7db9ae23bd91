"""Exact mode at scale: every ordered pair of subsets of a paper world's first n master elements.

Run: .venv/bin/python benchmarks/bench_exact.py
The third paper world under a K = 144 prior has 12 master trajectories, so n = 12 enumerates
(2¹² − 1)² ≈ 16.8 M ordered pairs. Target (issue 15): n = 12 in ≤ 10 s. Each row is a fresh
process (``python -c``), so the peak resident memory printed is that run's own; both DP
backends are shown when the ``compiled`` extra is installed (the numba one plans the ≈ 24,600
distinct (set, chosen) cases faster; the numbers are identical).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

CHILD = """
import json, resource, sys, time
import csmisspec_theory as cs
from csmisspec_theory.reproduction.exact import exact_enumeration
from csmisspec_theory.reproduction.setup import setup_world
n = int(sys.argv[1])
world = cs.paper_gridworlds()[2]
setup = setup_world("world 2", world, cs.circle_prior(144), cs.default_theta_star(144))
start = time.perf_counter()
ex = exact_enumeration(setup, 1.0, n)
seconds = time.perf_counter() - start
print(json.dumps({"seconds": seconds, "pairs": ex.pairs, "peak_mb":
    resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    "a1a2": ex.a1a2_expected_regret, "a3": ex.a3_expected_regret,
    "violations": ex.condition_violations, "b3_worst": ex.worst_by_class["B3"]}))
"""


def main() -> None:
    for backend in ("numpy", "numba"):
        for n in (8, 10, 12):
            env = {**os.environ, "CSMISSPEC_DP_BACKEND": backend}
            done = subprocess.run([sys.executable, "-c", CHILD, str(n)], env=env,
                                  capture_output=True, text=True)  # fmt: skip
            if done.returncode:
                last = (done.stderr.strip().splitlines() or ["failed"])[-1]
                print(f"DP backend {backend}: skipped ({last})")
                break
            r = json.loads(done.stdout)
            print(
                f"DP backend {backend:5s}, n = {n:2d}: {r['pairs']:>10,} pairs in "
                f"{r['seconds']:5.2f} s ({r['pairs'] / r['seconds'] / 1e6:.1f} M pairs/s), "
                f"peak {r['peak_mb']:.0f} MB; E[regret] A1∪A2 {r['a1a2']}, A3 {r['a3']}, "
                f"condition violations {r['violations']}, B3 worst-case pairs {r['b3_worst']:,}"
            )


if __name__ == "__main__":
    main()
