"""How-to: run a large experiment: many random tuples per world, batched inference and planning.

Usage: ``python large_experiment.py [N_PER_WORLD] [WORKERS]`` (defaults 2000 and 2). Writes
``large_experiment.csv`` (one row per tuple) into the current directory.
"""

import csv
import sys
from collections import Counter
from concurrent.futures import ProcessPoolExecutor

import numpy as np

import csmisspec_theory as cs

PRIOR = cs.circle_prior()
THETA_STAR = cs.default_theta_star()
BETA = 1.0


def run_world(job):
    """Sample tuples in one world and evaluate them in one call of the pipeline."""
    world_index, n, seed = job
    rng = np.random.default_rng(seed)  # one generator per world: results do not depend on WORKERS
    world = cs.paper_gridworlds()[world_index]
    master = cs.master_choice_set(world, PRIOR)
    problem = cs.demonstration_problem(world, master, PRIOR, THETA_STAR)
    m = len(master)

    # Random pairs of non-empty subsets, as membership masks over the master set (master order).
    robot = rng.random((n, m)) < 0.5
    human = rng.random((n, m)) < 0.5
    robot[np.arange(n), rng.integers(m, size=n)] = True
    human[np.arange(n), rng.integers(m, size=n)] = True

    # Keep the misspecified tuples (not EXACT, not DETECTABLE): one vectorised classification.
    classes = cs.classify_masks(problem.true_values, robot, human, tol=cs.TIE_TOL).classes()
    keep = np.array([c.is_paper_class for c in classes])
    # The pipeline: optimal human -> B_H, B_R in one batched posterior -> one batched DP.
    batch = cs.evaluate(
        problem,
        robot[keep],
        human[keep],
        human_model=cs.OptimalHuman(),
        robot_model=cs.BoltzmannRobot(BETA),
        keep_probs=False,
    )
    return [
        {"world": world_index, "code": str(c), "entropy_change": float(dh), "regret": float(rg)}
        for c, dh, rg in zip(
            batch.classification.classes(), batch.entropy_change, batch.regret, strict=True
        )
    ]


def main(n_per_world=2000, workers=2):
    """Run the four worlds in parallel, write the table and print a summary per class."""
    jobs = [(x, n_per_world, 1000 + x) for x in range(4)]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        rows = [row for part in pool.map(run_world, jobs) for row in part]
    with open("large_experiment.csv", "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=["world", "code", "entropy_change", "regret"])
        writer.writeheader()
        writer.writerows(rows)
    print(
        f"{len(rows)} misspecified tuples:", dict(sorted(Counter(r["code"] for r in rows).items()))
    )
    for code in ("A1", "A2", "A3", "B2", "B3"):
        reg = np.array([r["regret"] for r in rows if r["code"] == code])
        if reg.size:
            print(f"{code}: n={reg.size:5d}  mean regret {reg.mean():+.4f}  max {reg.max():.4f}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
