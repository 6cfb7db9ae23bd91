"""One worked example per cell of the paper's Table 1 (the Classification page), checked."""

import csmisspec_theory as cs

v = {"a": 4.0, "b": 3.0, "c": 2.0, "d": 1.0}  # the true reward: a is best, d worst

cases = [  # (C_R, C_H, expected code, expected human choice)
    (["a", "b"], ["a", "b", "c"], "A1", "a"),
    (["a", "b", "c"], ["a", "b"], "A2", "a"),
    (["a", "b"], ["a", "c"], "A3", "a"),
    (["a", "b", "c"], ["b", "c"], "B2", "b"),
    (["a", "b"], ["b", "c"], "B3", "b"),
    (["a", "b"], ["a", "b"], "EXACT", "a"),
    (["b"], ["a", "b"], "DETECTABLE", "a"),
]
for robot, human, code, choice in cases:
    c = cs.classify(robot, human, v)
    assert (str(c.code), c.human_choice) == (code, choice), (robot, human, c)
    print(f"{code:10s} C_R={robot!s:17s} C_H={human!s:17s} c_H={c.human_choice} c*={c.best}")

# An explicit, sub-optimal human choice inside C_R with the optimum only in C_H \ C_R:
# Table 1 has no cell for it.
print(cs.classify(["b", "c"], ["a", "b", "c"], v, human_choice="b").code)  # UNCLASSIFIED
