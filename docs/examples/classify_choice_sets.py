"""Tutorial, part 1: classify your own choice sets and infer a reward from one choice."""

import numpy as np

import csmisspec_theory as cs

# --8<-- [start:classify]
# 1. Choices are any hashable values; a reward is a mapping (or a callable).
#    Here: routes a delivery robot could be shown, scored by the human's true reward.
reward = {"highway": 5.0, "backroad": 3.0, "toll": 4.0, "detour": 1.0}

# The robot assumes the human considered every route; the human never thinks of the toll road.
robot = ["highway", "backroad", "toll", "detour"]
human = ["highway", "backroad", "detour"]
c = cs.classify(robot, human, reward)
print(c.code, c.relation, c.optimum, c.human_choice)  # A2 SUPERSET BOTH highway

# --8<-- [end:classify]

# --8<-- [start:table]
# 2. Every cell of the paper's Table 1, with one tuple each.
examples = {
    "A1": (["highway", "backroad"], ["highway", "backroad", "detour"]),
    "A2": (["highway", "backroad", "detour"], ["highway", "backroad"]),
    "A3": (["highway", "toll"], ["highway", "backroad"]),
    "B2": (["toll", "backroad", "detour"], ["backroad", "detour"]),
    "B3": (["toll", "backroad"], ["backroad", "detour"]),
}
for expected, (r, h) in examples.items():
    got = cs.classify(r, h, reward)
    assert str(got.code) == expected, (expected, got)
    print(f"{expected}: C_R={r}, C_H={h}, human picks {got.human_choice!r}, best {got.best!r}")

# Outside Table 1: no misspecification, and a choice the robot thought impossible.
print(cs.classify(robot, robot, reward).code)  # EXACT
print(cs.classify(["backroad"], ["highway", "backroad"], reward).code)  # DETECTABLE

# --8<-- [end:table]

# --8<-- [start:infer]
# 3. Infer a reward from one choice (Boltzmann-rational, RRiC). Give each choice features
#    (time saved, cost saved); the reward is linear, theta . phi.
phi = {
    "highway": [1.0, 0.2],
    "backroad": [0.4, 1.0],
    "toll": [0.9, 0.0],
    "detour": [0.0, 0.6],
}
angles = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)
prior = cs.Prior(np.stack([np.cos(angles), np.sin(angles)], axis=1))  # 16 directions, uniform

#    Take the B3 tuple: the human picked "backroad" from C_H; the robot assumes C_R.
robot, human = examples["B3"]
choice = cs.classify(robot, human, reward).human_choice  # "backroad"
for name, choice_set in (("B_H, from C_H", human), ("B_R, from C_R", robot)):
    feats = [phi[x] for x in choice_set]
    belief = cs.posterior(feats, chosen=choice_set.index(choice), prior=prior, beta=2.0)
    print(f"{name}: entropy {belief.entropy():.3f} nats, mean theta {belief.mean().round(3)}")

# --8<-- [end:infer]

# --8<-- [start:measures]
# 4. The paper's two measures for this tuple.
b_h = cs.posterior([phi[x] for x in human], human.index(choice), prior, beta=2.0)
b_r = cs.posterior([phi[x] for x in robot], robot.index(choice), prior, beta=2.0)
options = list(phi.values())  # the robot acts by picking any route
theta_true = np.array([np.cos(0.3), np.sin(0.3)])
print("entropy change", round(cs.entropy_change(b_h, b_r), 4))
print("regret", round(cs.regret(b_h, b_r, theta_true, cs.choice_planner(options)), 4))
# --8<-- [end:measures]
