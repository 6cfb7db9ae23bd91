"""The 60-second example: classify the paper's supermarket, then infer from one choice."""

import csmisspec_theory as cs

# The human only noticed the flashy pack; the robot assumes both packs were considered.
reward = {"flashy": 1.0, "cheap": 3.0}  # the human's true reward
result = cs.classify(robot=["flashy", "cheap"], human=["flashy"], reward=reward)
print(result.code, result.relation, result.optimum)  # B2 SUPERSET ROBOT_ONLY
print("human chose", result.human_choice, "- best overall", result.best)

# Infer a reward from that one choice. Features (taste, flashiness) per option;
# a prior over two hypotheses: "values taste" and "values flashiness".
features = [[1.0, 0.0], [0.3, 1.0]]  # rows: cheap, flashy
prior = cs.Prior([[1.0, 0.0], [0.0, 1.0]])
robot_belief = cs.posterior(features, chosen=1, prior=prior, beta=3.0)  # C_R = {cheap, flashy}
print("P(values flashiness) =", robot_belief.probs[1].round(3))  # the robot's wrong conclusion
