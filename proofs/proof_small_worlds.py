"""Exact certificates on tiny gridworlds: E_D[Regret] = 0 with no floating point in any decision.

Run: ``python -m csmisspec_theory.proofs.proof_small_worlds`` (or ``pytest proofs``). See
``proof_small_worlds.md`` for the statement, the method and why each step is exact.

Unlike parts 1-5 this module uses the package: it builds the worlds with `Gridworld`, takes the
master set from `master_choice_set`, draws tuples with `sample_tuples` and `swap`, and compares
its exact values with `evaluate_pairs`. Every *decision* (feature counts, the human's choice,
the class codes, the robot's plans, the zero) is made here with exact numbers: rationals, and
polynomials in ``E = e^{1/q}`` whose signs are certified by rational enclosures of ``E``.
"""

from __future__ import annotations

import itertools
import math
import sys
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from fractions import Fraction
from functools import cache

import mpmath
import numpy as np
import sympy as sp

from csmisspec_theory.core.beliefs import Prior
from csmisspec_theory.core.masks import classify_masks
from csmisspec_theory.core.sampling import sample_tuples, swap
from csmisspec_theory.feedback import evaluate_pairs
from csmisspec_theory.models import OptimalHuman
from csmisspec_theory.worlds.gridworld import Gridworld, master_choice_set

try:
    from ._common import (
        Check,
        all_tuples,
        check_true,
        classify,
        labelled,
        nonempty_subsets,
        optimal_human_choice,
        report,
    )
except ImportError:  # run as a script: python proofs/proof_small_worlds.py
    # _common is top-level only then; mypy checks the package import above
    from _common import (  # type: ignore[no-redef, import-not-found]
        Check,
        all_tuples,
        check_true,
        classify,
        labelled,
        nonempty_subsets,
        optimal_human_choice,
        report,
    )

RESULT = "Tiny gridworlds, exact RRiC posteriors: E_D[Regret] = 0 exactly for symmetric A1/A2 D"
METHOD = (
    "rational episode enumeration; posteriors as polynomials in E = e^{1/q}; plan signs "
    "certified by dyadic enclosures of E (exact ties: zero polynomial); exact sums; package "
    "cross-check"
)

R = sp.Rational
Cell = tuple[int, int]
IndexSet = tuple[int, ...]
Pair = tuple[IndexSet, IndexSet]  # (C_R, C_H), index tuples into the master set, master order

T = sp.Symbol("t", positive=True)
"""Stands for ``E = e^{1/q}``: every ``exp(β θ·φ)`` of a world is an integer power of it."""

BETA = sp.Integer(1)
W_GOAL = sp.Integer(2)
DIAMOND = [(1, 0), (R(1, 2), R(1, 2)), (0, 1), (R(-1, 2), R(1, 2))]
DIAMOND += [(-a, -b) for a, b in DIAMOND]
THETAS: tuple[tuple[sp.Rational, sp.Rational, sp.Rational], ...] = tuple(
    (sp.Rational(a), W_GOAL, sp.Rational(b)) for a, b in DIAMOND
)
"""K = 8 points of the rational "circle" ``|w_lava| + |w_alive| = 1`` at 45° steps, w_goal = 2."""
WEIGHTS: tuple[int, ...] = (2, 1, 2, 1, 2, 1, 2, 1)
"""Prior weights (unnormalised; the package normalises them, the exact posterior cancels them)."""
THETA_STAR = THETAS[5]
"""θ* = (−1/2, 2, −1/2), the 225° point (SPEC §2.4: k = 5K/8): lava and living both costly."""
THETA_SCALE = 2  # 2·θ_k is an integer vector

# SPEC §3, written out again here (not read from the package): N NE E SE S SW W NW.
MOVES: tuple[Cell, ...] = ((-1, 0), (-1, 1), (0, 1), (1, 1), (1, 0), (1, -1), (0, -1), (-1, -1))

WORLD_SPECS: tuple[tuple[str, tuple[tuple[sp.Rational, ...], ...], int], ...] = (
    ("3x3, horizon 4", ((0, R(1, 2), 0), (0, 1, R(1, 4)), (R(1, 4), 0, 0)), 4),
    ("3x4, horizon 5", ((0, R(1, 4), R(1, 2), 0), (R(1, 2), 1, R(1, 4), 0), (0, R(1, 2), 0, 0)), 5),
    ("3x3, horizon 5", ((0, 1, 0), (R(1, 2), R(3, 4), 0), (0, 0, 0)), 5),
)
"""Lava maps with exact binary fractions (so the package's floats hold them exactly)."""

BASE_BITS = 128  # first precision of the enclosure of E; refined where a sign is not decided
MAX_BITS = 1 << 14
PACKAGE_TOL = 1e-9


# --------------------------------------------------------------------------------------------
# Worlds, episodes and the master set, exactly
# --------------------------------------------------------------------------------------------


def _dot(theta: Sequence[sp.Expr], phi: Sequence[sp.Expr]) -> sp.Expr:
    return sp.Add(*[sp.sympify(a) * b for a, b in zip(theta, phi, strict=True)])


@dataclass(frozen=True)
class Episode:
    """One trajectory: its cells ``(s_0, …, s_T)`` and exact features ``(lava, goal, alive)``."""

    cells: tuple[Cell, ...]
    features: tuple[sp.Rational, sp.Rational, sp.Rational]


@dataclass(frozen=True)
class TinyWorld:
    """A tiny world, its exact episodes and the package's master set in exact form.

    Attributes:
        name: A label.
        lava: The exact lava map.
        world: The package's `Gridworld` built from ``lava`` as floats.
        episodes: One episode per distinct feature count, the lexicographically first action
            sequence (action order N … NW) with that count, in that lexicographic order.
        master: The package's master set, each element with exactly converted features.
        q: ``β θ_k·φ(m)`` lies in ``(1/q)ℤ`` for every prior point and master element.
    """

    name: str
    lava: tuple[tuple[sp.Rational, ...], ...]
    world: Gridworld
    episodes: tuple[Episode, ...]
    master: tuple[Episode, ...]
    q: int


def _enumerate_episodes(lava: Sequence[Sequence[sp.Rational]], horizon: int) -> list[Episode]:
    """All episodes from (0, 0) to the lower-right goal, deduplicated by exact feature count.

    Depth-first in action order, so the first sequence met with a given count is the
    lexicographically first one (SPEC §3 dynamics, written out independently of the package).
    """
    rows, cols = len(lava), len(lava[0])
    goal = (rows - 1, cols - 1)
    seen: dict[tuple[sp.Rational, ...], Episode] = {}

    def walk(cells: tuple[Cell, ...], lava_sum: sp.Rational) -> None:
        here = cells[-1]
        moves = len(cells) - 1
        if moves and (here == goal or moves == horizon):
            feats = (lava_sum, sp.Integer(int(here == goal)), sp.Integer(moves))
            seen.setdefault(feats, Episode(cells, feats))
            return
        for dr, dc in MOVES:
            r, c = here[0] + dr, here[1] + dc
            nxt = (r, c) if 0 <= r < rows and 0 <= c < cols else here
            walk((*cells, nxt), lava_sum + lava[nxt[0]][nxt[1]])

    walk(((0, 0),), sp.Integer(0))
    return list(seen.values())


def _exact_features(
    lava: Sequence[Sequence[sp.Rational]], cells: Sequence[Cell]
) -> tuple[sp.Rational, sp.Rational, sp.Rational]:
    goal = (len(lava) - 1, len(lava[0]) - 1)
    body = cells[1:]
    return (
        sp.Add(*[lava[r][c] for r, c in body]),
        sp.Integer(sum(cell == goal for cell in body)),
        sp.Integer(len(body)),
    )


def package_prior() -> Prior:
    """The package's `Prior` holding the same grid as floats (binary fractions: exact)."""
    return Prior(np.array(THETAS, dtype=np.float64), weights=np.array(WEIGHTS, dtype=np.float64))


@cache
def tiny_worlds() -> tuple[TinyWorld, ...]:
    """Build the worlds with the package and convert its master sets to exact form."""
    out = []
    for name, lava, horizon in WORLD_SPECS:
        world = Gridworld(np.array(lava, dtype=np.float64), horizon=horizon)
        master = tuple(
            Episode(t.cells, tuple(sp.Rational(float(x)) for x in t.features))
            for t in master_choice_set(world, package_prior())
        )
        dens = [sp.fraction(BETA * _dot(th, m.features))[1] for th in THETAS for m in master]
        q = math.lcm(*[int(d) for d in dens])
        out.append(
            TinyWorld(name, lava, world, tuple(_enumerate_episodes(lava, horizon)), master, q)
        )
    return tuple(out)


# --------------------------------------------------------------------------------------------
# Certified signs of polynomials at E = e^{1/q}
# --------------------------------------------------------------------------------------------


@cache
def enclosure(q: int, bits: int) -> tuple[int, int]:
    """Integers ``lo, hi`` with ``lo / 2^bits ≤ e^{1/q} ≤ hi / 2^bits`` (certified).

    Taylor: with ``x = 1/q ≤ 1`` and ``S_N = Σ_{n ≤ N} x^n / n!``, Lagrange's remainder gives
    ``S_N ≤ e^x ≤ S_N + e^x x^{N+1}/(N+1)! ≤ S_N + 3 x^{N+1}/(N+1)!``; both ends are rounded
    outwards to multiples of ``2^-bits``. Pure rational arithmetic.
    """
    x = Fraction(1, q)
    term, total, n = Fraction(1), Fraction(1), 0
    while True:
        n += 1
        term *= x / n
        total += term
        remainder = 3 * term * x / (n + 1)
        if remainder * 2 ** (bits + 1) < 1:
            break
    scale = 1 << bits
    lo = math.floor(total * scale)
    hi = math.ceil((total + remainder) * scale)
    return lo, hi


def _horner(coeffs: Sequence[int], a: int, bits: int) -> int:
    """``Σ_n c_n a^n 2^{bits(d−n)}`` for ``coeffs = (c_d, …, c_0)``: ``2^{bits·d} P(a/2^bits)``.

    Homogeneous Horner in integers: no rational (let alone floating-point) arithmetic.
    """
    acc = coeffs[0]
    for i, c in enumerate(coeffs[1:], start=1):
        acc = acc * a + (c << (bits * i))
    return acc


def _bounds(coeffs: Sequence[int], q: int, bits: int) -> tuple[int, int]:
    """Integers ``[l, u]`` enclosing ``2^{bits·d} P(E)`` (``d = len(coeffs) − 1``).

    ``P = P⁺ − P⁻`` with non-negative coefficients; each part is increasing on ``t > 0``, so
    ``P⁺(lo) − P⁻(hi) ≤ P(E) ≤ P⁺(hi) − P⁻(lo)``.
    """
    lo, hi = enclosure(q, bits)
    pos = [max(c, 0) for c in coeffs]
    neg = [max(-c, 0) for c in coeffs]
    return (
        _horner(pos, lo, bits) - _horner(neg, hi, bits),
        _horner(pos, hi, bits) - _horner(neg, lo, bits),
    )


def _degree(poly: sp.Poly) -> int:
    return 0 if poly.is_zero else int(poly.degree())


def _padded(poly: sp.Poly, degree: int) -> list[int]:
    coeffs = [int(c) for c in poly.all_coeffs()]
    return [0] * (degree + 1 - len(coeffs)) + coeffs


def certified_sign(poly: sp.Poly, q: int, stats: Counter[str] | None = None) -> int:
    """The sign of ``P(e^{1/q})`` for an integer polynomial ``P``, decided exactly.

    ``0`` exactly when ``P`` is the zero polynomial: ``e^{1/q}`` is transcendental
    (Lindemann-Weierstrass), so a non-zero rational polynomial never vanishes there. Otherwise
    the enclosure is refined until ``[l, u]`` excludes 0 (it must, as ``P(E) ≠ 0``).

    Raises:
        RuntimeError: If ``MAX_BITS`` do not suffice (never observed; a proof failure).
    """
    stats = stats if stats is not None else Counter()
    if poly.is_zero:
        stats["exact ties"] += 1
        return 0
    coeffs = _padded(poly, _degree(poly))
    bits = BASE_BITS
    while bits <= MAX_BITS:
        low, high = _bounds(coeffs, q, bits)
        if low > 0 or high < 0:
            stats[f"decided at {bits} bits"] += 1
            return 1 if low > 0 else -1
        bits *= 2
    raise RuntimeError(f"sign of {poly} at e^(1/{q}) not decided with {MAX_BITS} bits")


# --------------------------------------------------------------------------------------------
# Exact posteriors: polynomials in E
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ExactBelief:
    r"""``B(θ_k | c, C) = N_k(E) / den(E)`` and ``θ̄ = A(E) / (THETA_SCALE · den(E))`` exactly.

    With ``n_k(x) = q β θ_k·φ(x)`` (integers), ``m_k = min_{x ∈ C} n_k(x)``,
    ``Z'_k = Σ_{x ∈ C} E^{n_k(x) − m_k}`` and ``e_k = n_k(c) − m_k ≥ 0``:
    ``N_k = p_k E^{e_k} Π_{j ≠ k} Z'_j``, ``den = Σ_k N_k`` and
    ``A_i = Σ_k (THETA_SCALE θ_{k,i}) N_k`` — Eq. 1-2 multiplied through by the positive
    ``Π_j Z'_j E^{m_j}``. All are integer polynomials; ``den`` has non-negative coefficients.
    """

    numerators: tuple[sp.Poly, ...]
    den: sp.Poly
    mean_num: tuple[sp.Poly, sp.Poly, sp.Poly]


def _exponent(tw: TinyWorld, k: int, x: int) -> int:
    n = tw.q * BETA * _dot(THETAS[k], tw.master[x].features)
    assert n.is_Integer, n
    return int(n)


@cache
def exact_belief(w: int, choice_set: IndexSet, choice: int) -> ExactBelief:
    """The exact posterior of world ``w`` after ``choice`` from ``choice_set`` (master indices)."""
    tw = tiny_worlds()[w]
    zs, shifts = [], []
    for k in range(len(THETAS)):
        exps = [_exponent(tw, k, x) for x in choice_set]
        low = min(exps)
        zs.append(sp.Poly(sp.Add(*[T ** (e - low) for e in exps]), T, domain=sp.ZZ))
        shifts.append(_exponent(tw, k, choice) - low)
    prefix = [sp.Poly(1, T, domain=sp.ZZ)]
    for z in zs:
        prefix.append(prefix[-1] * z)
    suffix = [sp.Poly(1, T, domain=sp.ZZ)]
    for z in reversed(zs):
        suffix.append(suffix[-1] * z)
    suffix.reverse()
    nums = tuple(
        sp.Poly(WEIGHTS[k] * T ** shifts[k], T, domain=sp.ZZ) * prefix[k] * suffix[k + 1]
        for k in range(len(THETAS))
    )
    den = sum(nums[1:], nums[0])
    mean_num = tuple(
        sum(
            (nums[k] * int(THETA_SCALE * THETAS[k][i]) for k in range(1, len(THETAS))),
            nums[0] * int(THETA_SCALE * THETAS[0][i]),
        )
        for i in range(3)
    )
    return ExactBelief(nums, den, mean_num)


def exp_form(w: int, choice_set: IndexSet, choice: int) -> list[sp.Expr]:
    """Eq. 1-2 literally, with ``exp`` of exact rationals (the form the brief names)."""
    tw = tiny_worlds()[w]
    unnorm = []
    for k, theta in enumerate(THETAS):
        z = sp.Add(*[sp.exp(BETA * _dot(theta, tw.master[x].features)) for x in choice_set])
        unnorm.append(WEIGHTS[k] * sp.exp(BETA * _dot(theta, tw.master[choice].features)) / z)
    total = sp.Add(*unnorm)
    return [u / total for u in unnorm]


# --------------------------------------------------------------------------------------------
# Exact planning: the first-action rule of SPEC §3 by enumeration
# --------------------------------------------------------------------------------------------


def plan(tw: TinyWorld, mean_num: Sequence[sp.Poly], stats: Counter[str]) -> int:
    """Index into ``tw.episodes`` of ``ξ*(θ)`` for ``θ ∝ mean_num(E)`` (positive factor).

    Episodes are scanned in lexicographic order of their first action sequence and the best is
    replaced only on a certified strict improvement, so the result is the lexicographically
    first optimal action sequence: what the DP's rollout with "first action within the best"
    produces when the values are exact.
    """
    degree = max(_degree(p) for p in mean_num)
    coeffs = [_padded(p, degree) for p in mean_num]
    bounds = [_bounds(c, tw.q, BASE_BITS) for c in coeffs]
    best = 0
    for j in range(1, len(tw.episodes)):
        delta = [
            a - b for a, b in zip(tw.episodes[j].features, tw.episodes[best].features, strict=True)
        ]
        scale = math.lcm(*[int(sp.fraction(d)[1]) for d in delta])
        ints = [int(d * scale) for d in delta]
        low = sum(d * (lo if d >= 0 else hi) for d, (lo, hi) in zip(ints, bounds, strict=True))
        high = sum(d * (hi if d >= 0 else lo) for d, (lo, hi) in zip(ints, bounds, strict=True))
        if low > 0:
            stats[f"decided at {BASE_BITS} bits"] += 1
            best = j
        elif high >= 0:  # not decided by the three bounds: decide the combination itself
            combo = sum(
                (p * d for p, d in zip(mean_num[1:], ints[1:], strict=True)), mean_num[0] * ints[0]
            )
            if certified_sign(combo, tw.q, stats) > 0:
                best = j
        else:
            stats[f"decided at {BASE_BITS} bits"] += 1
    return best


def constant_mean(theta: Sequence[sp.Rational]) -> tuple[sp.Poly, ...]:
    """``mean_num`` for a rational parameter vector (degree-0 polynomials)."""
    return tuple(sp.Poly(int(THETA_SCALE * t), T, domain=sp.ZZ) for t in theta)


def true_values(tw: TinyWorld) -> dict[int, sp.Rational]:
    """``v(m) = θ*·φ(m)`` for each master index, exact."""
    return {i: _dot(THETA_STAR, m.features) for i, m in enumerate(tw.master)}


@cache
def _robot_plan(w: int, choice_set: IndexSet, choice: int) -> tuple[int, Counter[str]]:
    tw = tiny_worlds()[w]
    stats: Counter[str] = Counter()
    return plan(tw, exact_belief(w, choice_set, choice).mean_num, stats), stats


def robot_plan(w: int, choice_set: IndexSet, choice: int) -> int:
    """Episode index of ``ξ*(θ̄)`` for the posterior after ``choice`` from ``choice_set``."""
    return _robot_plan(w, choice_set, choice)[0]


def plan_statistics(w: int, pairs: Sequence[Pair]) -> Counter[str]:
    """How the sign decisions behind the plans of ``pairs`` were made (each ``(C, c)`` once)."""
    cases = {(s, classified_pairs(w)[p][1]) for p in pairs for s in p}
    return sum((_robot_plan(w, s, c)[1] for s, c in cases), Counter())


def robot_return(w: int, choice_set: IndexSet, choice: int) -> sp.Rational:
    """``R(C, c) = θ*·φ(ξ*(θ̄))``, an exact rational."""
    tw = tiny_worlds()[w]
    return _dot(THETA_STAR, tw.episodes[robot_plan(w, choice_set, choice)].features)


# --------------------------------------------------------------------------------------------
# Pairs, classes and the distribution D
# --------------------------------------------------------------------------------------------


@cache
def classified_pairs(w: int) -> dict[Pair, tuple[str, int]]:
    """Every ordered pair ``(C_R, C_H)`` of non-empty master subsets: ``(code, c_H)``, exactly.

    Codes from the naive SPEC §2.2 classifier of ``_common`` with exact rewards (tol = 0).
    """
    tw = tiny_worlds()[w]
    v = true_values(tw)
    out = {}
    for robot, human in itertools.product(nonempty_subsets(len(tw.master)), repeat=2):
        choice = optimal_human_choice(robot, human, v)
        out[robot, human] = (classify(robot, human, v, choice), choice)
    return out


def support(w: int, codes: Sequence[str]) -> list[Pair]:
    """The pairs of world ``w`` whose exact code is in ``codes``, in enumeration order."""
    return [p for p, (code, _) in classified_pairs(w).items() if code in codes]


def regret(w: int, pair: Pair) -> sp.Rational:
    """``Regret = R(C_H, c_H) − R(C_R, c_H)`` (SPEC §2.5), exact."""
    robot, human = pair
    choice = classified_pairs(w)[pair][1]
    return robot_return(w, human, choice) - robot_return(w, robot, choice)


def symmetric_weight(pair: Pair) -> sp.Symbol:
    """One positive symbol per unordered pair ``{C_x, C_y}``, so ``D(x, y) = D(y, x)``."""
    key = sorted(pair)
    name = "|".join("".join(map(str, s)) for s in key)
    return sp.Symbol(f"D[{name}]", positive=True)


def expectation(
    w: int, pairs: Sequence[Pair], *, symbolic: bool = False
) -> tuple[sp.Expr, sp.Expr]:
    """``(Σ D(x,y) m(x,y) with symbolic symmetric D, the uniform mean)`` for ``m = regret``.

    With ``symbolic``, ``m`` is ``R[C_H,c] − R[C_R,c]`` with one real symbol per
    ``(C, c)``: the identity then holds for any planner.
    """
    terms, uniform = [], []
    for pair in pairs:
        if symbolic:
            robot, human = pair
            c = classified_pairs(w)[pair][1]
            m = _r_symbol(human, c) - _r_symbol(robot, c)
        else:
            m = regret(w, pair)
        terms.append(symmetric_weight(pair) * m)
        uniform.append(m)
    return sp.Add(*terms), sp.Add(*uniform) / max(len(pairs), 1)


def _r_symbol(choice_set: IndexSet, choice: int) -> sp.Symbol:
    return sp.Symbol(f"R[{''.join(map(str, choice_set))},{choice}]", real=True)


# --------------------------------------------------------------------------------------------
# Checks
# --------------------------------------------------------------------------------------------


def check_exact_inputs() -> Check:
    """Lava, prior and master feature counts are exact binary fractions; E is enclosed."""
    problems = []
    for tw in tiny_worlds():
        for (r, c), x in np.ndenumerate(tw.world.lava):
            if sp.Rational(float(x)) != tw.lava[r][c]:
                problems.append(f"{tw.name}: lava{(r, c)} = {x!r}")
        for m in tw.master:
            if m.features != _exact_features(tw.lava, m.cells):
                problems.append(f"{tw.name}: features of {m.cells} = {m.features}")
        if set(tw.master) - set(tw.episodes):
            problems.append(f"{tw.name}: a master element is not a lex-first episode")
    prior = package_prior()
    exact_prior = [[sp.Rational(float(x)) for x in row] for row in prior.thetas]
    if exact_prior != [list(t) for t in THETAS]:
        problems.append("prior grid not exact")
    for q in sorted({tw.q for tw in tiny_worlds()}):
        lo, hi = enclosure(q, BASE_BITS)
        e = sp.exp(sp.Rational(1, q))
        if not (sp.Rational(lo, 2**BASE_BITS) < e < sp.Rational(hi, 2**BASE_BITS)):
            problems.append(f"enclosure of e^(1/{q}) wrong")
    qs = [tw.q for tw in tiny_worlds()]
    return check_true(
        "inputs exact: lava and prior floats are the intended rationals, master feature counts "
        "are the exact sums over their cells, rational enclosures of e^{1/q} are valid",
        "sympy.Rational(float) round-trip; rational recomputation; sympy comparison with exp",
        not problems,
        f"q = {qs}; episodes (distinct feature counts) = "
        f"{[len(tw.episodes) for tw in tiny_worlds()]}; master sizes = "
        f"{[len(tw.master) for tw in tiny_worlds()]}; problems: {problems or 'none'}",
    )


def check_sign_procedure() -> Check:
    """The sign procedure decides known signs, detects zero, and survives a near-root."""
    q = 8
    e_q = sp.Poly(T**q, T, domain=sp.ZZ)  # E^q = e
    # 2^-300-close rational approximation of e from below: e - a/b is tiny and positive.
    lo, _ = enclosure(1, 300)
    near = sp.Poly(T**q * 2**300 - lo, T, domain=sp.ZZ)
    cases = {
        "e - 3 < 0": (e_q - 3, -1),
        "e - 2 > 0": (e_q - 2, 1),
        "(E^8 - 2)(E - 1) - (E^9 - E^8 - 2E + 2) = 0": (
            (e_q - 2) * sp.Poly(T - 1, T) - sp.Poly(T**9 - T**8 - 2 * T + 2, T),
            0,
        ),
        "e - (a 300-bit lower bound of e) > 0": (near, 1),
        "(a 300-bit lower bound of e) - e < 0": (-near, -1),
    }
    stats: Counter[str] = Counter()
    results = {name: certified_sign(p, q, stats) for name, (p, _) in cases.items()}
    ok = all(results[name] == expected for name, (_, expected) in cases.items())
    refined = sum(n for key, n in stats.items() if key != f"decided at {BASE_BITS} bits")
    return check_true(
        "certified sign of P(e^{1/q}): known signs, an exact zero, a root 2^-300 from E",
        "dyadic enclosure of E from Taylor bounds, integer Horner, refinement",
        ok and stats["exact ties"] == 1 and refined >= 3,
        f"{results}; decisions {dict(stats)}",
    )


def check_master_set() -> Check:
    """The exact planner (brute force + first-action rule) reproduces the package's master set."""
    mismatches = []
    for tw in tiny_worlds():
        stats: Counter[str] = Counter()
        kept: list[Episode] = []
        for theta in THETAS:
            ep = tw.episodes[plan(tw, constant_mean(theta), stats)]
            if all(ep.features != other.features for other in kept):
                kept.append(ep)
        if [e.cells for e in kept] != [m.cells for m in tw.master]:
            mismatches.append(tw.name)
    return check_true(
        "exact planning (all episodes, rational θ_k, SPEC §3 tie rule) gives the package's "
        "master set, element by element and in order",
        "enumeration of every action sequence with rational returns vs master_choice_set",
        not mismatches,
        f"worlds {[tw.name for tw in tiny_worlds()]}; mismatches: {mismatches or 'none'}",
    )


def check_posterior_forms() -> Check:
    """``exp`` form of Eq. 1-2 equals the polynomial form (E = e^{1/q}); den > 0 on t > 0."""
    residuals, compared, bad_den = [], 0, 0
    for w, tw in enumerate(tiny_worlds()):
        for pair in support(w, ("A1", "A2")):
            for choice_set in pair:
                choice = classified_pairs(w)[pair][1]
                belief = exact_belief(w, choice_set, choice)
                bad_den += any(c < 0 for c in belief.den.all_coeffs()) or belief.den.is_zero
        for choice_set in nonempty_subsets(len(tw.master)):
            if len(choice_set) > 2:
                continue
            choice = choice_set[-1]
            belief = exact_belief(w, choice_set, choice)
            for b, num in zip(exp_form(w, choice_set, choice), belief.numerators, strict=True):
                # exp(r) -> t^{qr}; sympy writes exp(1) as the constant E, not as an exp.
                rewritten = b.replace(sp.exp, lambda a, q=tw.q: T ** (q * a)).subs(sp.E, T**tw.q)
                residuals.append(sp.cancel(rewritten - num.as_expr() / belief.den.as_expr()))
                compared += 1
    ok = all(r == 0 for r in residuals) and bad_den == 0
    return check_true(
        "the exact posteriors: Eq. 1-2 with exp(β θ_k·φ) of rationals equals N_k(E)/den(E), "
        "and den has non-negative coefficients (so den(E) > 0)",
        "exp(r) -> E^{qr}, sympy cancel to exactly 0; coefficient signs",
        ok,
        f"{compared} posterior entries compared (every C with |C| ≤ 2), non-zero residuals: "
        f"{sum(r != 0 for r in residuals)}; dens with a negative coefficient: {bad_den}",
    )


Laurent = dict[int, int]
"""An integer Laurent polynomial in ``E``: exponent ↦ coefficient (no zero coefficients)."""


def _laurent_mul(a: Laurent, b: Laurent) -> Laurent:
    out: dict[int, int] = {}
    for ea, ca in a.items():
        for eb, cb in b.items():
            out[ea + eb] = out.get(ea + eb, 0) + ca * cb
    return {e: c for e, c in out.items() if c}


def _laurent_add(a: Laurent, b: Laurent) -> Laurent:
    out = dict(a)
    for e, c in b.items():
        out[e] = out.get(e, 0) + c
    return {e: c for e, c in out.items() if c}


def _laurent_of(poly: sp.Poly) -> Laurent:
    return {int(e): int(c) for (e,), c in poly.terms() if c}


def eq12_cross_multiplied(w: int, choice_set: IndexSet, choice: int) -> list[bool]:
    """Whether ``N_k / den`` equals Eq. 1-2 for each ``k``, by exact cross-multiplication.

    Eq. 1-2 with ``e^{β θ_k·φ(x)} = E^{n_k(x)}`` (``n_k`` integers, ``E = e^{1/q}``) read
    ``B_k = (p_k E^{a_k} / Z_k) / Σ_j (p_j E^{a_j} / Z_j)``, ``Z_k = Σ_{x ∈ C} E^{n_k(x)}``,
    ``a_k = n_k(c)``, with no shift and no common factor taken out. Multiplying ``B_k =
    N_k / den`` through by the non-zero ``den · Π_j Z_j · Σ_j (p_j E^{a_j} / Z_j)`` gives
    ``p_k E^{a_k} Π_{j ≠ k} Z_j · den = N_k · Σ_j p_j E^{a_j} Π_{i ≠ j} Z_i``, an identity of
    integer Laurent polynomials, compared coefficient by coefficient; two rational functions
    are equal exactly when it holds.
    """
    tw = tiny_worlds()[w]
    n_theta = len(THETAS)
    zs: list[Laurent] = []
    for k in range(n_theta):
        z: Laurent = {}
        for x in choice_set:
            z = _laurent_add(z, {_exponent(tw, k, x): 1})
        zs.append(z)
    others: list[Laurent] = []  # Π_{j ≠ k} Z_j
    for k in range(n_theta):
        prod: Laurent = {0: 1}
        for j in range(n_theta):
            if j != k:
                prod = _laurent_mul(prod, zs[j])
        others.append(prod)
    scaled = [
        _laurent_mul({_exponent(tw, k, choice): WEIGHTS[k]}, others[k]) for k in range(n_theta)
    ]
    total: Laurent = {}
    for term in scaled:
        total = _laurent_add(total, term)
    belief = exact_belief(w, choice_set, choice)
    den = _laurent_of(belief.den)
    return [
        _laurent_mul(scaled[k], den) == _laurent_mul(_laurent_of(belief.numerators[k]), total)
        for k in range(n_theta)
    ]


def used_beliefs(w: int) -> set[tuple[IndexSet, int]]:
    """Every ``(C, c)`` whose exact posterior a certificate of this module uses in world ``w``.

    The exact regrets, plans and the package comparison use the posteriors of both sets of
    every A1, A2 and A3 pair with its ``c_H`` (the sampled tuples are among these pairs).
    """
    out: set[tuple[IndexSet, int]] = set()
    for pair in support(w, ("A1", "A2", "A3")):
        choice = classified_pairs(w)[pair][1]
        out.update((choice_set, choice) for choice_set in pair)
    return out


def check_posterior_all_sizes() -> Check:
    """The exact posterior formula equals Eq. 1-2 on every (C, c) used, every set size."""
    failures, compared, sizes_used, sizes_checked = [], 0, set(), set()
    for w, tw in enumerate(tiny_worlds()):
        cases = used_beliefs(w)
        sizes_used |= {len(c) for c, _ in cases}
        # every (C, c) a certificate uses, and one (C, c) of every size up to |master|
        for size in range(1, len(tw.master) + 1):
            choice_set = tuple(range(size))
            cases.add((choice_set, choice_set[-1]))
        for choice_set, choice in sorted(cases):
            oks = eq12_cross_multiplied(w, choice_set, choice)
            compared += len(oks)
            sizes_checked.add(len(choice_set))
            if not all(oks):
                failures.append(f"{tw.name} C={choice_set} c={choice}")
    return check_true(
        "the exact posteriors equal Eq. 1-2 on every (C, c) the certificates use, every set "
        "size (exact cross-multiplication)",
        "integer Laurent polynomials in E = e^{1/q}, coefficient by coefficient",
        not failures and sizes_used <= sizes_checked,
        f"{compared} posterior entries compared; set sizes used {sorted(sizes_used)}, checked "
        f"{sorted(sizes_checked)}; mismatches: {failures[:5] or 'none'}",
    )


def check_swap_closed() -> Check:
    """The A1 ∪ A2 support is swap-closed (A1 ↔ A2) and c_H is the same in both orientations."""
    bad, sizes = [], []
    for w in range(len(tiny_worlds())):
        table = classified_pairs(w)
        pairs = support(w, ("A1", "A2"))
        sizes.append((len(support(w, ("A1",))), len(support(w, ("A2",)))))
        members = set(pairs)
        for pair in pairs:
            code, c = table[pair]
            code_s, c_s = table[swap(pair)]
            if swap(pair) not in members or {code, code_s} != {"A1", "A2"} or c != c_s:
                bad.append((w, pair))
    return check_true(
        "the A1 ∪ A2 pairs of each world are closed under swap, A1 ↔ A2, same c_H both ways",
        "exact classification of every ordered pair of master subsets (naive SPEC §2.2)",
        not bad and all(a > 0 for a, _ in sizes),
        f"(#A1, #A2) per world = {sizes}; violations: {bad[:5] or 'none'}",
    )


def check_identity_any_planner() -> Check:
    """With R(C, c) arbitrary symbols, E_D[Regret] on each support is identically 0."""
    residuals, controls = [], []
    for w in range(len(tiny_worlds())):
        for codes in (("A1", "A2"), ("A3",)):
            weighted, _ = expectation(w, support(w, codes), symbolic=True)
            residuals.append(sp.expand(weighted))
        one_sided, _ = expectation(w, support(w, ("A1",)), symbolic=True)
        controls.append(sp.expand(one_sided))
    ok = all(r == 0 for r in residuals) and all(c != 0 for c in controls)
    return check_true(
        "Σ D(x,y)(R[C_H,c] − R[C_R,c]) expands to 0 for symbolic symmetric D and symbolic R "
        "(any planner) on A1∪A2 and on A3; on A1 alone it does not",
        "sympy expand to exactly 0; control: non-zero polynomial",
        ok,
        f"residuals {residuals}; A1-only controls: "
        f"{[len(sp.Add.make_args(c)) for c in controls]} terms",
    )


def _zero_regret_check(codes: tuple[str, ...], label: str) -> Check:
    residuals, uniforms, nonzero, controls = [], [], [], []
    stats: Counter[str] = Counter()
    for w in range(len(tiny_worlds())):
        pairs = support(w, codes)
        stats += plan_statistics(w, pairs)
        weighted, uniform = expectation(w, pairs)
        residuals.append(sp.expand(weighted))
        uniforms.append(uniform)
        nonzero.append(sum(regret(w, p) != 0 for p in pairs))
        half = [p for p in pairs if classified_pairs(w)[p][0] == codes[0]]
        controls.append(expectation(w, half)[1])
    ok = all(r == 0 for r in residuals) and all(u == 0 for u in uniforms) and sum(nonzero) > 0
    if codes == ("A1", "A2"):
        ok = ok and any(c != 0 for c in controls)
    return check_true(
        f"E_D[Regret] = 0 exactly on {label} with the exactly computed plans "
        "(symbolic symmetric D and uniform D); individual regrets not all zero",
        "exact rational regrets from certified plans; sympy expand / Rational == 0",
        ok,
        f"pairs {[len(support(w, codes)) for w in range(len(tiny_worlds()))]}, non-zero "
        f"regrets {nonzero}; residuals {residuals}; uniform means {uniforms}; "
        f"{codes[0]}-only means (control) {controls}; plan sign decisions {dict(stats)}",
    )


def check_zero_expected_regret() -> Check:
    """C3 on the tiny worlds: symmetric A1/A2 mixtures have exactly zero expected regret."""
    return _zero_regret_check(("A1", "A2"), "every A1 ∪ A2 pair")


def check_zero_expected_regret_a3() -> Check:
    """C9 on the tiny worlds: the (swap-closed) A3 pairs have exactly zero expected regret."""
    return _zero_regret_check(("A3",), "every A3 pair (C9)")


def check_sampled_support() -> Check:
    """Package-sampled A1 tuples with their swaps: exact codes A1/A2, exact zero mean regret."""
    rng = np.random.default_rng(20200706)
    means, codes_ok, sizes = [], True, []
    for w, tw in enumerate(tiny_worlds()):
        values = [float(v) for v in true_values(tw).values()]
        n_a1 = len(support(w, ("A1",)))
        a1 = sample_tuples(values, "A1", min(3, n_a1), rng)
        pairs = [*a1, *[swap(p) for p in a1]]
        sizes.append(len(pairs))
        codes_ok &= all(classified_pairs(w)[p][0] == "A1" for p in a1)
        codes_ok &= all(classified_pairs(w)[swap(p)][0] == "A2" for p in a1)
        means.append(sp.Add(*[regret(w, p) for p in pairs]))
    return check_true(
        "uniform D on sample_tuples(…, 'A1') plus their swaps: exact codes A1/A2, Σ Regret = 0",
        "package sampler, exact classification and exact regrets",
        codes_ok and all(m == 0 for m in means),
        f"support sizes {sizes}; sums {means}",
    )


def _belief_values(
    w: int, choice_set: IndexSet, choice: int
) -> tuple[list[mpmath.mpf], list[mpmath.mpf]]:
    """Posterior and mean as mpmath numbers from certified rational enclosures (2^-128)."""
    tw = tiny_worlds()[w]
    belief = exact_belief(w, choice_set, choice)
    degree = _degree(belief.den)
    den_lo, den_hi = _bounds(_padded(belief.den, degree), tw.q, BASE_BITS)
    den = mpmath.mpf(den_lo + den_hi) / 2
    probs = [
        mpmath.mpf(sum(_bounds(_padded(n, degree), tw.q, BASE_BITS))) / 2 / den
        for n in belief.numerators
    ]
    mean = [
        mpmath.mpf(sum(_bounds(_padded(a, degree), tw.q, BASE_BITS))) / 2 / den / THETA_SCALE
        for a in belief.mean_num
    ]
    return probs, mean


def _entropy(probs: Sequence[mpmath.mpf]) -> mpmath.mpf:
    return -mpmath.fsum(p * mpmath.log(p) for p in probs if p > 0)


def check_package_agreement() -> Check:
    """evaluate_pairs agrees with the exact values: codes, c_H, plans, regrets, ΔH, θ̄."""
    mismatches: list[str] = []
    worst = {"regret": 0.0, "entropy change": 0.0, "mean": 0.0}
    count = 0
    with mpmath.workdps(40):
        for w, tw in enumerate(tiny_worlds()):
            pairs = support(w, ("A1", "A2", "A3"))
            evals = evaluate_pairs(
                tw.world,
                master_choice_set(tw.world, package_prior()),
                pairs,
                np.array(THETA_STAR, dtype=np.float64),
                package_prior(),
                beta=float(BETA),
            )
            for pair, ev in zip(pairs, evals, strict=True):
                count += 1
                robot, human = pair
                code, c = classified_pairs(w)[pair]
                plans = (
                    tw.episodes[robot_plan(w, human, c)].cells,
                    tw.episodes[robot_plan(w, robot, c)].cells,
                )
                probs_h, mean_h = _belief_values(w, human, c)
                probs_r, mean_r = _belief_values(w, robot, c)
                d_regret = abs(float(regret(w, pair)) - ev.regret)
                d_entropy = abs(float(_entropy(probs_h) - _entropy(probs_r)) - ev.entropy_change)
                d_mean = max(
                    abs(float(a) - b)
                    for a, b in zip([*mean_h, *mean_r], [*ev.mean_h, *ev.mean_r], strict=True)
                )
                for key, d in (
                    ("regret", d_regret),
                    ("entropy change", d_entropy),
                    ("mean", d_mean),
                ):
                    worst[key] = max(worst[key], d)
                same = (
                    str(ev.classification.code) == code
                    and ev.human_choice_index == c
                    and (ev.plan_h.cells, ev.plan_r.cells) == plans
                    and max(d_regret, d_entropy, d_mean) <= PACKAGE_TOL
                )
                if not same:
                    mismatches.append(f"{tw.name} {pair}")
    return check_true(
        "the package's evaluate_pairs matches the exact computation on every A1, A2, A3 pair: "
        "code, c_H, both plans (cells), regret, ΔH and θ̄ within 1e-9",
        "evaluate_pairs (floats) vs exact values (certified enclosures, mpmath for ln)",
        not mismatches and count > 0,
        f"{count} pairs; largest deviations "
        f"{ {k: f'{v:.1e}' for k, v in worst.items()} }; mismatches: {mismatches[:5] or 'none'}",
    )


CLASSIFIER_UNIVERSE = 4


def check_package_classifier() -> Check:
    """The package's optimal human and classifier agree with SPEC §2.2 on every tie pattern."""
    mismatches, count = [], 0
    for n in range(1, CLASSIFIER_UNIVERSE + 1):
        tuples = list(all_tuples(n))
        by_v: dict[tuple[int, ...], list[tuple[tuple[int, ...], tuple[int, ...]]]] = {}
        for v, robot, human in tuples:
            by_v.setdefault(v, []).append((robot, human))
        for v, pairs in by_v.items():
            robot_masks = np.zeros((len(pairs), n), dtype=bool)
            human_masks = np.zeros((len(pairs), n), dtype=bool)
            for p, (robot, human) in enumerate(pairs):
                robot_masks[p, list(robot)] = True
                human_masks[p, list(human)] = True
            values = np.array(v, dtype=np.float64)
            chosen = OptimalHuman().choose(values, robot_masks, human_masks)
            classes = classify_masks(values, robot_masks, human_masks).classes()
            for p, (robot, human) in enumerate(pairs):
                count += 1
                choice = optimal_human_choice(robot, human, v)
                code = classify(robot, human, v, choice)
                if int(chosen[p]) != choice or str(classes[p]) != code:
                    mismatches.append(f"v={v} C_R={robot} C_H={human}")
    return check_true(
        "the package's OptimalHuman and classify_masks give the SPEC §2.2 choice (tie rule: "
        "prefer C_R, then master order) and code on every weak ordering × set pair",
        f"package vs the naive transcription of _common, universes 1..{CLASSIFIER_UNIVERSE}",
        not mismatches and count > 0,
        f"{count} tuples; mismatches: {mismatches[:3] or 'none'}",
    )


EVIDENCE: tuple[tuple[Callable[[], Check], str], ...] = (
    (check_exact_inputs, "instance certificate (three tiny worlds)"),
    (check_sign_procedure, "instance certificate (three tiny worlds)"),
    (check_master_set, "instance certificate (three tiny worlds)"),
    (check_posterior_forms, "instance certificate (three tiny worlds)"),
    (check_posterior_all_sizes, "instance certificate (three tiny worlds)"),
    (check_swap_closed, "instance certificate (three tiny worlds)"),
    (check_identity_any_planner, "instance certificate (three tiny worlds)"),
    (check_zero_expected_regret, "instance certificate (three tiny worlds)"),
    (check_zero_expected_regret_a3, "instance certificate (three tiny worlds)"),
    (check_sampled_support, "instance certificate (three tiny worlds)"),
    (check_package_agreement, "instance certificate (three tiny worlds)"),
    (
        check_package_classifier,
        "checked exhaustively within universes of n ≤ 4 elements "
        "(all weak orderings × set pairs, the package's classifier)",
    ),
)
"""Each check of `verify`, with how far it establishes its result (see ``_common.Check``)."""


def verify() -> list[Check]:
    """Run every check of this module; a check that raises is reported as failed."""
    return [labelled(evidence, check) for check, evidence in EVIDENCE]


def test_exact_inputs() -> None:
    check = check_exact_inputs()
    assert check.passed, check.detail


def test_sign_procedure() -> None:
    check = check_sign_procedure()
    assert check.passed, check.detail


def test_master_set() -> None:
    check = check_master_set()
    assert check.passed, check.detail


def test_posterior_forms() -> None:
    check = check_posterior_forms()
    assert check.passed, check.detail


def test_posterior_all_sizes() -> None:
    check = check_posterior_all_sizes()
    assert check.passed, check.detail


def test_swap_closed() -> None:
    check = check_swap_closed()
    assert check.passed, check.detail


def test_identity_any_planner() -> None:
    check = check_identity_any_planner()
    assert check.passed, check.detail


def test_zero_expected_regret() -> None:
    check = check_zero_expected_regret()
    assert check.passed, check.detail


def test_zero_expected_regret_a3() -> None:
    check = check_zero_expected_regret_a3()
    assert check.passed, check.detail


def test_sampled_support() -> None:
    check = check_sampled_support()
    assert check.passed, check.detail


def test_package_agreement() -> None:
    check = check_package_agreement()
    assert check.passed, check.detail


def test_package_classifier() -> None:
    check = check_package_classifier()
    assert check.passed, check.detail


if __name__ == "__main__":
    sys.exit(report(RESULT, METHOD, verify()))
