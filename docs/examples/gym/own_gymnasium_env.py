"""Use your own gymnasium environment: a table P in, the paper's measures out (the gym extra)."""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import csmisspec_theory as cs
from csmisspec_theory.feedback.demonstration import evaluate_paper_setting
from csmisspec_theory.worlds.ecosystem import FeatureMap, as_gymnasium_env, from_toy_text
from csmisspec_theory.worlds.setup import pair_masks, setup_world


class Corridor(gym.Env):
    """Seven cells in a row: start in the middle, a pit at the left end, a goal at the right.

    Like gymnasium's toy-text environments it publishes its dynamics as P[s][a] =
    [(probability, next state, reward, terminated)]; action 0 steps left, 1 steps right.
    """

    def __init__(self):
        self.observation_space, self.action_space = spaces.Discrete(7), spaces.Discrete(2)
        self.P = {s: {a: [self._move(s, a)] for a in (0, 1)} for s in range(7)}

    def _move(self, s, a):
        t = min(max(s + (1 if a else -1), 0), 6)
        return (1.0, t, {0: -10.0, 6: 1.0}.get(t, -0.1), t in (0, 6))

    def reset(self, *, seed=None, options=None):
        """Start in the middle cell."""
        super().reset(seed=seed)
        self.s = 3
        return self.s, {}

    def step(self, a):
        """One move, read from the table."""
        _, self.s, r, done = self.P[self.s][a][0]
        return self.s, r, done, False, {}


# Features of a move, in the paper's prior's order (hazard, goal, alive).
features = FeatureMap(
    names=("pit", "goal", "alive"),
    features=lambda env, s, a, t, r, done: (float(t == 0), float(t == 6), 1.0),
    env_theta=(-9.9, 1.1, -0.1),  # θ·φ gives back the environment's own reward
)
world = from_toy_text(Corridor(), horizon=8, feature_map=features)
print(world)

prior = cs.circle_prior(24)
setup = setup_world("corridor", world, prior, cs.default_theta_star(24))
for traj in setup.master:
    print(traj.states, traj.features.tolist())

# The human chose from both master trajectories; the robot assumes only the second was on offer.
robot, human = pair_masks([((1,), (0, 1))], len(setup.master))
res = evaluate_paper_setting(setup.problem, robot, human, 1.0)
print(res.classification.classes()[0], float(res.entropy_change[0]), float(res.regret[0]))

# And back out: the tabular world as a gymnasium environment, reward θ*·φ.
env = as_gymnasium_env(world, cs.default_theta_star(24))
state, _ = env.reset(seed=0)
state, reward, terminated, truncated, _ = env.step(np.int64(1))
print(int(state), round(reward, 4), terminated, truncated)
