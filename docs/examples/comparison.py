"""Tutorial: classify and evaluate a comparison (best-of-K) whose choice set is misspecified."""

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.feedback.comparison import (
    comparison_problem,
    evaluate_comparisons,
    inattention_masks,
    stay_put,
    unshown_masks,
)

# --8<-- [start:pool]
# 1. A pool of trajectories a query can show: the master set of a paper world, plus the
#    option of declining everything (zero moves, zero features).
world = cs.paper_gridworlds()[0]
prior = cs.circle_prior(24)
theta_star = cs.default_theta_star(24)
pool = [*cs.master_choice_set(world, prior), stay_put(world)]
problem = comparison_problem(world, pool, prior, theta_star)
values = problem.true_values  # θ*·φ(ξ) of every pool element
ranked = sorted(range(len(pool) - 1), key=lambda i: -values[i])  # master trajectories, best first
best, second, third = ranked[:3]
print(f"pool of {len(pool)}; true returns of the three best: {values[best]:.3f}, "
      f"{values[second]:.3f}, {values[third]:.3f}")  # fmt: skip
# --8<-- [end:pool]

# --8<-- [start:inattention]
# 2. The robot shows three trajectories; the human only looked at the second and third best.
#    C_R = shown, C_H = attended: the best shown option is only in the robot's set (B2).
shown = sorted([best, second, third])
robot, human = inattention_masks(len(pool), shown, [second, third])
batch = evaluate_comparisons(problem, robot, human, beta=1.0)
print("inattention:", batch.classification.classes()[0],
      f"human picked {int(batch.human_choice[0])} (second best is {second})",
      f"ΔH = {batch.entropy_change[0]:.4f}, regret = {batch.regret[0]:.4f}")  # fmt: skip
# --8<-- [end:inattention]

# --8<-- [start:swap]
# 3. The swap: the robot shows the two the human attended to, and the human also weighs the
#    third (an option not shown). Its measures are the exact negatives whenever the human
#    picks the same option in both orientations (the symmetry theorem's condition).
robot_2, human_2 = unshown_masks(len(pool), [second, third], [best])
try:
    evaluate_comparisons(problem, robot_2, human_2)
except cs.UndefinedMeasureError as err:  # the human picks `best`, which the robot never showed
    print("swap:", str(err).split(":")[0], "(the human chose an option the robot did not show)")
robot_3, human_3 = unshown_masks(len(pool), [best, second], [third])
both = evaluate_comparisons(
    problem, np.vstack([robot_3, human_3]), np.vstack([human_3, robot_3]), beta=1.0
)
print("unshown worse option and its swap:", [str(c) for c in both.classification.classes()],
      "regret negated exactly:", bool(both.regret[0] == -both.regret[1]),
      "ΔH negated exactly:", bool(both.entropy_change[0] == -both.entropy_change[1]))  # fmt: skip
# --8<-- [end:swap]
