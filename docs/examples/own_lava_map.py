"""How-to: load your own lava map, build a world from it and compute its master set.

Writes ``my_lava.csv`` (an example map) into the current directory, then loads it.
"""

import numpy as np

import csmisspec_theory as cs
from csmisspec_theory.worlds.gridworld import load_lava, save_lava

# A map is an (H, W) grid of lava intensities in [0, 1]. As text: one row per line, values
# separated by commas or spaces, '#' starts a comment line. A .npy array works too.
rows = [
    "# a 6 x 8 map: a lava river with one shallow ford",
    "0.0, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 0.0",
    "0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0",
    "0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.0",
    "0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0",
    "0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0",
    "0.0, 0.0, 0.0, 0.9, 0.0, 0.0, 0.0, 0.0",
]
with open("my_lava.csv", "w", encoding="utf-8") as f:
    f.write("\n".join(rows) + "\n")

lava = load_lava("my_lava.csv")  # validated: finite, in [0, 1], rectangular
print(lava.shape)

# Start, goal and horizon are yours to choose (defaults: upper left, lower right, 35).
world = cs.Gridworld(lava, horizon=12, start=(0, 0), goal=(5, 7))
prior = cs.circle_prior(36)
master = cs.master_choice_set(world, prior)
crossing = [t for t in master if t.ends_at_goal]
print(len(master), "trajectories in the master set;", len(crossing), "reach the goal")
for t in crossing:
    print(" ", t.length, "moves, lava", round(float(t.features[0]), 2), t.action_names)

# Round trip: save_lava writes .npy or text, chosen by the suffix.
save_lava("my_lava.npy", lava)
assert np.array_equal(load_lava("my_lava.npy"), lava)
