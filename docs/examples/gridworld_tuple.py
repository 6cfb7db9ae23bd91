"""Tutorial, part 2: demonstrations, the master set, one misspecified tuple, evaluated and plotted.

Writes ``gridworld_tuple.png`` into the current directory. The figure needs matplotlib, the
``figures`` extra: without it the script stops with one line naming the extra.
"""

import sys

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.errors import MissingExtraError, require

try:
    require("matplotlib", "figures", "this example's figure")
except MissingExtraError as missing:
    sys.exit(f"gridworld_tuple.py: {missing}")

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

# --8<-- [start:world]
# 1. A world of the paper: 20 x 20, lava in [0, 1], start upper left, goal lower right.
world = cs.paper_gridworlds()[0]
prior = cs.circle_prior()  # 72 points (w_lava, 2.0, w_alive) on the unit circle
theta_star = cs.default_theta_star()  # (-sqrt(1/2), 2, -sqrt(1/2)): lava and living cost
print(world.shape, world.start, world.goal, world.horizon)

# --8<-- [end:world]

# --8<-- [start:demo]
# 2. A demonstration is the optimal trajectory for some parameters (exact finite-horizon DP).
demo = cs.optimal_trajectory(world, theta_star)
print("optimal demonstration:", demo.length, "moves, features (lava, goal, alive) =", demo.features)

# --8<-- [end:demo]

# --8<-- [start:master]
# 3. The master choice set: every trajectory that is optimal for some theta in the prior.
master = cs.master_choice_set(world, prior)
print(len(master), "distinct trajectories in the master set")

# --8<-- [end:master]

# --8<-- [start:tuple]
# 4. Build one B3 tuple by its definition. Rank the master set by true return;
#    the robot's set holds the best trajectory and the human's choice, the human's set holds
#    the human's choice and a worse one the robot does not consider.
ranked = sorted(master, key=lambda t: -t.return_under(theta_star))
best, c_h, worse = ranked[0], ranked[1], ranked[-1]
keep_order = {t: i for i, t in enumerate(master)}  # experiments keep master-set order


def in_master_order(trajectories):
    """Sort trajectories by their position in the master set."""
    return sorted(trajectories, key=keep_order.__getitem__)


robot = in_master_order([best, c_h])
human = in_master_order([c_h, worse])
result = cs.evaluate_pair(world, robot, human, theta_star, prior, beta=1.0)
print(
    "class",
    result.classification.code,
    "entropy change",
    round(result.entropy_change, 4),
    "regret",
    round(result.regret, 4),
)

# --8<-- [end:tuple]


# --8<-- [start:plot]
# 5. The two beliefs, for the plot: B_H from the human's real set, B_R from the robot's.
def belief(choice_set):
    """The posterior after the human's choice, assuming ``choice_set``."""
    feats = np.array([t.features for t in choice_set])
    return cs.posterior(feats, choice_set.index(c_h), prior, beta=1.0)


b_h, b_r = belief(human), belief(robot)
scale = 0.8 / max(b_h.probs.max(), b_r.probs.max())  # the larger peak sticks out by 0.8

fig, (ax_world, ax_belief) = plt.subplots(1, 2, figsize=(10, 4.6))
ax_world.imshow(world.lava, cmap="Reds", vmin=0.0, vmax=1.0)
for traj, colour, label in (
    (best, "tab:blue", "best (robot only)"),
    (worse, "tab:gray", "worse (human only)"),
    (c_h, "black", "human's choice c_H"),
):
    rows, cols = zip(*traj.cells, strict=True)
    ax_world.plot(cols, rows, color=colour, lw=2, label=label)
ax_world.set_title(f"{result.classification.code}: C_R = {{best, c_H}}, C_H = {{c_H, worse}}")
ax_world.legend(loc="lower left", fontsize=8)
ax_world.set_xticks([])
ax_world.set_yticks([])

w_lava, w_alive = prior.thetas[:, 0], prior.thetas[:, 2]
for b, colour, label in (
    (b_h, "tab:green", "B_H (correct)"),
    (b_r, "tab:orange", "B_R (misspecified)"),
):
    radius = 1.0 + scale * b.probs  # probability drawn as height above the unit circle
    ax_belief.plot(
        np.append(w_lava * radius, w_lava[0] * radius[0]),
        np.append(w_alive * radius, w_alive[0] * radius[0]),
        color=colour,
        label=label,
    )
ax_belief.plot(
    np.cos(np.linspace(0, 2 * np.pi, 200)),
    np.sin(np.linspace(0, 2 * np.pi, 200)),
    color="lightgray",
    lw=1,
)
ax_belief.scatter(
    [theta_star[0]],
    [theta_star[2]],
    marker="*",
    s=150,
    color="black",
    label="true theta*",
    zorder=3,
)
ax_belief.set_xlabel("w_lava")
ax_belief.set_ylabel("w_alive")
ax_belief.set_aspect("equal")
ax_belief.legend(loc="upper right", fontsize=8)
ax_belief.set_title(f"beliefs; entropy change {result.entropy_change:+.3f} nats")
fig.tight_layout()
fig.savefig("gridworld_tuple.png", dpi=90)
print("wrote gridworld_tuple.png")
# --8<-- [end:plot]
