"""The Boltzmann human and exact expectations over its choice (SPEC §6.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.core.measures import ChoicePlanner
from csmisspec_theory.core.pipeline import ChoiceProblem, evaluate
from csmisspec_theory.models import (
    BoltzmannHuman,
    BoltzmannRobot,
    GivenChoices,
    OptimalHuman,
    optimal_human_choices,
)
from csmisspec_theory.models.expectation import (
    detection_probability,
    expected_evaluation,
    monte_carlo_evaluation,
)
from csmisspec_theory.reproduction import WorldSetup, setup_world

N_SMALL = 5


@pytest.fixture(scope="module")
def world0() -> WorldSetup:
    prior = cs.circle_prior(24)
    return setup_world("world 0", cs.paper_gridworlds()[0], prior, cs.default_theta_star(24))


@pytest.fixture(scope="module")
def small(world0: WorldSetup) -> WorldSetup:
    return world0.head(N_SMALL)


def all_overlapping_pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Every ordered pair of non-empty subsets of ``n`` elements that intersect (swap-closed)."""
    subsets = [np.array([(m >> i) & 1 for i in range(n)], bool) for m in range(1, 2**n)]
    pairs = [(a, b) for a in subsets for b in subsets if (a & b).any()]
    return np.array([a for a, _ in pairs]), np.array([b for _, b in pairs])


class EpsilonGreedyHuman:
    """Optimal with probability 1 − ε, else uniform over C_H: a noisy human without Luce's axiom."""

    def __init__(self, eps: float) -> None:
        self.eps = eps

    def log_probabilities(self, values, robot, human):  # type: ignore[no-untyped-def]
        h = np.asarray(human)
        best = optimal_human_choices(values, robot, h, tol=1e-9)
        p = np.where(h, self.eps / h.sum(axis=1, keepdims=True), 0.0)
        p[np.arange(h.shape[0]), best] += 1 - self.eps
        with np.errstate(divide="ignore"):
            return np.log(p)


# --- the choice distribution -------------------------------------------------------------------

masks_and_values = st.integers(2, 7).flatmap(
    lambda n: st.tuples(
        st.lists(st.integers(-40, 40), min_size=n, max_size=n, unique=True),
        st.lists(st.booleans(), min_size=n, max_size=n).filter(any),
        st.lists(st.booleans(), min_size=n, max_size=n).filter(any),
    )
)


@given(masks_and_values)
def test_large_beta_is_the_optimal_human(case) -> None:  # type: ignore[no-untyped-def]
    """Distinct values 0.5 apart: at β_H = 200 the off-optimum mass is below e^-100."""
    vals, hm, rm = case
    v = 0.5 * np.array(vals, dtype=float)
    h, r = np.array([hm]), np.array([rm])
    p = BoltzmannHuman(200.0).probabilities(v, r, h)
    one_hot = np.zeros_like(p)
    one_hot[0, OptimalHuman().choose(v, r, h)[0]] = 1.0
    np.testing.assert_allclose(p, one_hot, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(BoltzmannHuman(math.inf).probabilities(v, r, h), one_hot)


@given(masks_and_values)
def test_beta_zero_is_uniform_over_the_human_set(case) -> None:  # type: ignore[no-untyped-def]
    vals, hm, rm = case
    h = np.array([hm])
    p = BoltzmannHuman(0.0).probabilities(np.array(vals, float), np.array([rm]), h)
    np.testing.assert_allclose(p[0], np.where(h[0], 1 / h.sum(), 0.0), rtol=0, atol=1e-15)


@given(masks_and_values, st.floats(0.0, 50.0))
def test_probabilities_are_the_softmax(case, beta: float) -> None:  # type: ignore[no-untyped-def]
    vals, hm, rm = case
    v = 0.1 * np.array(vals, dtype=float)
    p = BoltzmannHuman(beta).probabilities(v, np.array([rm]), np.array([hm]))[0]
    top = max(v[i] for i in range(v.size) if hm[i])
    z = sum(math.exp(beta * (v[i] - top)) for i in range(v.size) if hm[i])
    expect = [math.exp(beta * (v[i] - top)) / z if hm[i] else 0.0 for i in range(v.size)]
    np.testing.assert_allclose(p, expect, rtol=1e-12, atol=1e-300)


def test_huge_beta_and_values_do_not_overflow() -> None:
    m = np.ones((1, 3), bool)
    p = BoltzmannHuman(1e300).probabilities([1.0, 0.0, -1.0], m, m)
    np.testing.assert_array_equal(p, [[1.0, 0.0, 0.0]])


def test_sampling_is_seeded_and_matches_the_probabilities() -> None:
    human = BoltzmannHuman(1.0)
    v = np.array([0.0, 1.0, 2.0, 5.0])
    h = np.tile([True, True, True, False], (20000, 1))
    a = human.sample(v, h, h, np.random.default_rng(3))
    b = human.sample(v, h, h, np.random.default_rng(3))
    np.testing.assert_array_equal(a, b)
    assert not (a == 3).any()
    freq = np.bincount(a, minlength=4) / a.size
    p = human.probabilities(v, h[:1], h[:1])[0]
    se = np.sqrt(p * (1 - p) / a.size)
    assert np.all(np.abs(freq - p) <= 4 * se + 1e-15)


def test_sampled_human_is_a_pipeline_human(small: WorldSetup) -> None:
    r, h = np.ones((3, N_SMALL), bool), np.ones((3, N_SMALL), bool)
    model = BoltzmannHuman(1.0).sampler(np.random.default_rng(0))
    batch = evaluate(small.problem, r, h, human_model=model, robot_model=BoltzmannRobot())
    again = BoltzmannHuman(1.0).sample(small.values, r, h, np.random.default_rng(0))
    np.testing.assert_array_equal(batch.human_choice, again)


def test_finite_beta_choose_is_an_error() -> None:
    m = np.ones((1, 2), bool)
    with pytest.raises(cs.InvalidArgumentError, match="at random"):
        BoltzmannHuman(1.0).choose(np.zeros(2), m, m)
    assert BoltzmannHuman(math.inf).choose(np.array([0.0, 1.0]), m, m).tolist() == [1]


@pytest.mark.parametrize(
    ("kwargs", "error"),
    [({"beta": -1.0}, cs.InvalidArgumentError), ({"beta": "1"}, cs.InvalidTypeError),
     ({"tol": math.nan}, cs.InvalidArgumentError)],
)  # fmt: skip
def test_bad_parameters(kwargs: dict[str, object], error: type[Exception]) -> None:
    with pytest.raises(error):
        BoltzmannHuman(**kwargs)  # type: ignore[arg-type]


def test_bad_masks() -> None:
    with pytest.raises(cs.InvalidArgumentError, match="empty"):
        BoltzmannHuman().probabilities([0.0, 1.0], np.ones((1, 2), bool), np.zeros((1, 2), bool))
    with pytest.raises(cs.InvalidTypeError, match="boolean"):
        BoltzmannHuman().probabilities([0.0, 1.0], np.ones((1, 2)), np.ones((1, 2)))


# --- exact expectations ------------------------------------------------------------------------


def brute_force(
    problem: ChoiceProblem, r: np.ndarray, h: np.ndarray, beta_h: float
) -> tuple[np.ndarray, ...]:
    """One pipeline call per (tuple, choice), weights from math.exp: the definition, literally."""
    v = problem.true_values
    out = []
    for rr, hh in zip(r, h, strict=True):
        members = np.flatnonzero(hh)
        top = max(v[members])
        z = sum(math.exp(beta_h * (v[i] - top)) for i in members)
        pc = {int(i): math.exp(beta_h * (v[i] - top)) / z for i in members}
        inside = sum(p for i, p in pc.items() if rr[i])
        reg = dh = 0.0
        for i, p in pc.items():
            if rr[i]:
                one = evaluate(problem, rr[None], hh[None], human_model=GivenChoices(i),
                               robot_model=BoltzmannRobot(1.0))  # fmt: skip
                reg += p / inside * float(one.regret[0])
                dh += p / inside * float(one.entropy_change[0])
        out.append((1 - inside, reg, dh))
    return tuple(np.array(x) for x in zip(*out, strict=True))


@pytest.mark.parametrize("beta_h", [0.0, 0.3, 1.0, 4.0])
def test_exact_expectation_equals_brute_force(small: WorldSetup, beta_h: float) -> None:
    r, h = all_overlapping_pairs(N_SMALL)
    pick = np.random.default_rng(1).choice(len(r), size=60, replace=False)
    r, h = r[pick], h[pick]
    e = expected_evaluation(small.problem, r, h, human_model=BoltzmannHuman(beta_h),
                            robot_model=BoltzmannRobot(1.0))  # fmt: skip
    det, reg, dh = brute_force(small.problem, r, h, beta_h)
    np.testing.assert_allclose(e.detection, det, rtol=0, atol=1e-12)
    np.testing.assert_allclose(e.regret, reg, rtol=0, atol=1e-10)
    np.testing.assert_allclose(e.entropy_change, dh, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.bincount(e.tuple_of_row, e.weight), 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        e.detection, detection_probability(small.problem, r, h, BoltzmannHuman(beta_h)), atol=0
    )
    total = sum(e.class_probability(c) for c in cs.MisspecificationClass)
    np.testing.assert_allclose(total, 1.0, rtol=0, atol=1e-12)


def test_infinite_beta_is_the_pipeline_with_the_optimal_human(world0: WorldSetup) -> None:
    r, h = all_overlapping_pairs(N_SMALL)
    pad = np.zeros((len(r), world0.problem.size - N_SMALL), bool)
    r, h = np.hstack([r, pad]), np.hstack([h, pad])
    choice = OptimalHuman().choose(world0.values, r, h)
    ok = r[np.arange(len(r)), choice]
    r, h = r[ok], h[ok]
    ref = evaluate(world0.problem, r, h, human_model=OptimalHuman(),
                   robot_model=BoltzmannRobot(1.0))  # fmt: skip
    exact = expected_evaluation(world0.problem, r, h, human_model=BoltzmannHuman(math.inf),
                                robot_model=BoltzmannRobot(1.0))  # fmt: skip
    np.testing.assert_array_equal(exact.regret, ref.regret)
    np.testing.assert_array_equal(exact.entropy_change, ref.entropy_change)
    np.testing.assert_array_equal(exact.detection, 0.0)
    # A large finite β_H converges to the optimal human (the master values are well separated).
    v = world0.values
    gap = np.diff(np.sort(v)).min()
    big = expected_evaluation(world0.problem, r, h, human_model=BoltzmannHuman(60.0 / gap),
                              robot_model=BoltzmannRobot(1.0))  # fmt: skip
    np.testing.assert_allclose(big.regret, ref.regret, rtol=0, atol=1e-12)
    np.testing.assert_allclose(big.entropy_change, ref.entropy_change, rtol=0, atol=1e-12)
    np.testing.assert_allclose(big.detection, 0.0, rtol=0, atol=1e-12)


def test_monte_carlo_lies_within_its_standard_error(world0: WorldSetup) -> None:
    n = world0.problem.size
    rng = np.random.default_rng(7)
    h = rng.random((6, n)) < 0.7
    r = rng.random((6, n)) < 0.7
    h[:, 4] = r[:, 4] = True  # a shared element: every tuple is undetected with some chance
    human = BoltzmannHuman(0.1)  # every choice is drawn often enough for its variance
    exact = expected_evaluation(world0.problem, r, h, human_model=human,
                                robot_model=BoltzmannRobot(1.0))  # fmt: skip
    mc = monte_carlo_evaluation(world0.problem, r, h, human_model=human,
                                robot_model=BoltzmannRobot(1.0),
                                rng=np.random.default_rng(11), samples=4000)  # fmt: skip
    for name in ("regret", "entropy_change", "return_r"):
        err = np.abs(mc.mean[name] - getattr(exact, name))
        assert np.all(err <= 4 * mc.stderr[name] + 1e-12), (name, err, mc.stderr[name])
    se_det = np.sqrt(exact.detection * (1 - exact.detection) / mc.samples)
    assert np.all(np.abs(mc.detection - exact.detection) <= 4 * se_det + 1e-12)
    again = monte_carlo_evaluation(world0.problem, r, h, human_model=human,
                                   robot_model=BoltzmannRobot(1.0),
                                   rng=np.random.default_rng(11), samples=4000)  # fmt: skip
    np.testing.assert_array_equal(again.mean["regret"], mc.mean["regret"])


def test_monte_carlo_is_the_mean_over_its_draws_one_by_one(small: WorldSetup) -> None:
    """The estimate is the plain per-draw sample mean and standard error: draw each sample by
    the documented inverse CDF (uniforms of ``rng.random((P, s))``), evaluate every undetected
    draw as its own row, and average with plain Python floats."""
    n = small.problem.size
    h = np.ones((4, n), dtype=bool)
    r = h.copy()
    r[[1, 2, 3], [1, 2, 3]] = False  # the human's choice of that element is detected
    human, robot, s = BoltzmannHuman(0.5), BoltzmannRobot(1.0), 30
    mc = monte_carlo_evaluation(small.problem, r, h, human_model=human, robot_model=robot,
                                rng=np.random.default_rng(9), samples=s)  # fmt: skip
    probs = np.exp(human.log_probabilities(small.problem.true_values, r, h))
    u = np.random.default_rng(9).random((4, s))
    for i in range(4):
        cdf = np.cumsum(probs[i])
        last = max(j for j in range(n) if probs[i, j] > 0)
        draws = [min(int((cdf <= x * cdf[-1]).sum()), last) for x in u[i]]
        kept = [c for c in draws if r[i, c]]
        assert mc.accepted[i] == len(kept)
        assert mc.detection[i] == pytest.approx(1 - len(kept) / s, abs=1e-15)
        rows = evaluate(small.problem, r[[i] * len(kept)], h[[i] * len(kept)],
                        human_model=GivenChoices(tuple(kept)), robot_model=robot)  # fmt: skip
        x = [float(v) for v in rows.regret]
        mean = math.fsum(x) / len(x)
        var = math.fsum((v - mean) ** 2 for v in x) / (len(x) - 1)
        assert mc.mean["regret"][i] == pytest.approx(mean, rel=1e-12, abs=1e-12)
        assert mc.stderr["regret"][i] == pytest.approx(math.sqrt(var / len(x)), rel=1e-9, abs=1e-12)


def test_monte_carlo_memory_does_not_grow_with_samples_times_choices(
    small: WorldSetup, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Issue 25: 200 tuples × 10⁶ samples ran out of memory (a (P, s, n) comparison and P · s
    rows through the pipeline). Now the pipeline sees one row per drawn (tuple, choice) case."""
    from csmisspec_theory.models import expectation

    n = small.problem.size
    r = np.ones((3, n), dtype=bool)
    rows: list[int] = []

    def counted(problem: ChoiceProblem, robot: np.ndarray, *args: object, **kw: object) -> object:
        rows.append(len(robot))
        return evaluate(problem, robot, *args, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(expectation, "evaluate", counted)
    mc = monte_carlo_evaluation(small.problem, r, r, human_model=BoltzmannHuman(0.5),
                                robot_model=BoltzmannRobot(1.0), rng=np.random.default_rng(0),
                                samples=200_000)  # fmt: skip
    assert len(rows) == 1
    assert rows[0] <= 3 * n  # one row per drawn (tuple, choice), not 3 × 200,000
    assert mc.accepted.tolist() == [200_000] * 3


def test_certain_detection_is_an_undefined_measure(small: WorldSetup) -> None:
    r = np.array([[True, False, False, False, False]])
    h = np.array([[False, True, True, False, False]])
    with pytest.raises(cs.UndefinedMeasureError, match="certainty"):
        expected_evaluation(small.problem, r, h, human_model=BoltzmannHuman(1.0),
                            robot_model=BoltzmannRobot())  # fmt: skip
    assert detection_probability(small.problem, r, h, BoltzmannHuman(1.0)).tolist() == [1.0]


def test_bad_choice_distribution_is_rejected(small: WorldSetup) -> None:
    class Leaky:
        def log_probabilities(self, values, robot, human):  # type: ignore[no-untyped-def]
            return np.zeros(np.shape(human))

    r = h = np.array([[True, False, False, False, False]])
    with pytest.raises(cs.InvalidArgumentError, match="outside C_H"):
        expected_evaluation(small.problem, r, h, human_model=Leaky(), robot_model=BoltzmannRobot())


# --- the open question of SPEC §6.3: does Theorem 1 survive a noisy human? --------------------


def swap_index(r: np.ndarray, h: np.ndarray) -> np.ndarray:
    keys = {(a.tobytes(), b.tobytes()): i for i, (a, b) in enumerate(zip(r, h, strict=True))}
    return np.array([keys[(b.tobytes(), a.tobytes())] for a, b in zip(r, h, strict=True)])


@pytest.mark.parametrize("beta_h", [0.0, 0.5, 2.0, 10.0])
@pytest.mark.parametrize("beta_r", [0.5, 1.0, 3.0])
def test_noisy_boltzmann_human_keeps_zero_expected_regret(
    small: WorldSetup, beta_h: float, beta_r: float
) -> None:
    """Exact enumeration of every overlapping pair of a 5-element master set (781 ordered pairs,
    a swap-closed support): under the uniform symmetric D the conditional expected regret and
    ΔH are 0, and each tuple's expectations negate its swap's (Luce's choice axiom)."""
    r, h = all_overlapping_pairs(N_SMALL)
    e = expected_evaluation(small.problem, r, h, human_model=BoltzmannHuman(beta_h),
                            robot_model=BoltzmannRobot(beta_r))  # fmt: skip
    sw = swap_index(r, h)
    np.testing.assert_allclose(e.regret + e.regret[sw], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(e.entropy_change + e.entropy_change[sw], 0.0, rtol=0, atol=1e-12)
    d = cs.SymmetricDistribution([(tuple(np.flatnonzero(a)), tuple(np.flatnonzero(b)))
                                  for a, b in zip(r, h, strict=True)])  # fmt: skip
    index = {(a, b): i for i, (a, b) in enumerate(d.pairs)}
    expected = d.expectation(lambda x, y: float(e.regret[index[(tuple(x), tuple(y))]]))
    assert abs(expected) < 1e-12


def test_epsilon_greedy_human_breaks_the_theorem(small: WorldSetup) -> None:
    """A counterexample: a noisy human whose choice, conditioned on C_R ∩ C_H, depends on the
    rest of C_H (ε-greedy) gives non-zero expected regret under the same symmetric D."""
    r, h = all_overlapping_pairs(N_SMALL)
    e = expected_evaluation(small.problem, r, h, human_model=EpsilonGreedyHuman(0.3),
                            robot_model=BoltzmannRobot(1.0))  # fmt: skip
    assert abs(float(e.regret.mean())) > 1e-3
    assert abs(float(e.entropy_change.mean())) > 1e-3
    # A tuple and its swap no longer cancel; an exact (C_R = C_H) tuple still has zero regret.
    sw = swap_index(r, h)
    assert np.abs(e.regret + e.regret[sw]).max() > 1e-3
    np.testing.assert_array_equal(e.regret[(r == h).all(axis=1)], 0.0)


def test_joint_conditioning_over_d_breaks_the_theorem(small: WorldSetup) -> None:
    """The theorem is about each tuple's conditional expectation; conditioning the whole draw
    from D on non-detection weights a pair and its swap by different P(c ∈ C_R): not zero."""
    r, h = all_overlapping_pairs(N_SMALL)
    e = expected_evaluation(small.problem, r, h, human_model=BoltzmannHuman(1.0),
                            robot_model=BoltzmannRobot(1.0))  # fmt: skip
    q = 1 - e.detection
    joint = float((q * e.regret).sum() / q.sum())
    assert abs(joint) > 0.1
    assert abs(float(e.regret.mean())) < 1e-12


def test_optimal_human_needs_both_orientations_undetected(small: WorldSetup) -> None:
    """β_H = ∞ over the pairs whose two orientations are both undetected (SPEC's C9)."""
    r, h = all_overlapping_pairs(N_SMALL)
    choice = OptimalHuman().choose(small.values, r, h)
    ok = r[np.arange(len(r)), choice]
    sw = swap_index(r, h)
    both = ok & ok[sw]
    r, h = r[both], h[both]
    e = expected_evaluation(small.problem, r, h, human_model=BoltzmannHuman(math.inf),
                            robot_model=BoltzmannRobot(1.0))  # fmt: skip
    assert abs(float(e.regret.sum())) < 1e-9
    np.testing.assert_allclose(e.regret + e.regret[swap_index(r, h)], 0.0, atol=1e-12)


def test_expectation_of_a_two_option_problem_by_hand() -> None:
    """Options valued 0 and 1 under θ = +1 (θ* = +1), prior {+1, −1}; C_H = both, C_R = {0}."""
    opts = [[0.0], [1.0]]
    problem = ChoiceProblem.linear(opts, cs.Prior([[1.0], [-1.0]]), [1.0], ChoicePlanner(opts))
    r, h = np.array([[True, False]]), np.array([[True, True]])
    e = expected_evaluation(problem, r, h, human_model=BoltzmannHuman(1.0),
                            robot_model=BoltzmannRobot(1.0))  # fmt: skip
    # P(choose 1) = e/(1+e): detected. Otherwise c = 0: B_R = prior (one option), B_H ∝
    # (1/(1+e), e/(1+e)) leans to θ = −1, so θ̄_H < 0 plans option 0; θ̄_R = 0 ties to option 0.
    assert e.detection[0] == pytest.approx(math.e / (1 + math.e), abs=1e-15)
    b = np.array([1.0, math.e]) / (1 + math.e)
    assert e.entropy_change[0] == pytest.approx(-(b * np.log(b)).sum() - math.log(2), abs=1e-15)
    assert e.regret[0] == 0.0
