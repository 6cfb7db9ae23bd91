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
    """Sample tuples in one world; everything heavy is batched over the tuples."""
    world_index, n, seed = job
    rng = np.random.default_rng(seed)  # one generator per world: results do not depend on WORKERS
    world = cs.paper_gridworlds()[world_index]
    master = cs.master_choice_set(world, PRIOR)
    feats = np.array([t.features for t in master])  # (m, 3)
    values = feats @ THETA_STAR
    m = len(master)

    # Random pairs of non-empty subsets, as membership masks over the master set (master order).
    robot = rng.random((n, m)) < 0.5
    human = rng.random((n, m)) < 0.5
    robot[np.arange(n), rng.integers(m, size=n)] = True
    human[np.arange(n), rng.integers(m, size=n)] = True

    rows, keep_r, keep_h, chosen = [], [], [], []
    for r_mask, h_mask in zip(robot, human, strict=True):
        r_set = [master[i] for i in np.flatnonzero(r_mask)]
        h_set = [master[i] for i in np.flatnonzero(h_mask)]
        c = cs.classify(r_set, h_set, dict(zip(master, values, strict=True)), tol=1e-9)
        if not c.code.is_paper_class:
            continue  # EXACT or DETECTABLE: no misspecified inference to measure
        rows.append({"world": world_index, "code": str(c.code)})
        keep_r.append(r_mask)
        keep_h.append(h_mask)
        chosen.append(master.index(c.human_choice))

    # B_H and B_R for every kept tuple in two batched calls (bitwise equal to one at a time).
    b_h = cs.posterior_batch(feats, np.array(keep_h), np.array(chosen), PRIOR, BETA)
    b_r = cs.posterior_batch(feats, np.array(keep_r), np.array(chosen), PRIOR, BETA)
    # The robot plans with each belief's mean parameters: one batched DP for all of them.
    plans_h = cs.optimal_trajectories(world, b_h.means())
    plans_r = cs.optimal_trajectories(world, b_r.means())
    for row, dh, ph, pr in zip(
        rows, b_h.entropies() - b_r.entropies(), plans_h, plans_r, strict=True
    ):
        row["entropy_change"] = float(dh)
        row["regret"] = ph.return_under(THETA_STAR) - pr.return_under(THETA_STAR)
    return rows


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
