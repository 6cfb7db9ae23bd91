"""The ecosystem-worlds experiment: its exact populations against independent oracles, its CLI."""

from __future__ import annotations

import csv
import itertools
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import csmisspec_theory as cs
from csmisspec_theory.reproduction.ecosystem import (
    claim_rows,
    class_rows,
    world_findings,
)
from csmisspec_theory.worlds.gridworld import theta_star_at
from csmisspec_theory.worlds.setup import setup_world
from csmisspec_theory.worlds.tabular import tabular_from_gridworld


def _subsets(n: int) -> list[tuple[int, ...]]:
    return [s for r in range(1, n + 1) for s in itertools.combinations(range(n), r)]


def _features(trajectories: list[object]) -> np.ndarray:
    return np.stack([t.features for t in trajectories])  # type: ignore[attr-defined]


def test_exact_populations_match_the_formal_layer_pair_by_pair() -> None:
    prior = cs.circle_prior(24)
    setup = setup_world("t", tabular_from_gridworld(cs.paper_gridworlds()[0]), prior,
                        theta_star_at(prior))  # fmt: skip
    found = world_findings(setup, "paper", beta=1.0, exact_n=3, per_class=2,
                           rng=np.random.default_rng(0))  # fmt: skip
    # Oracle: cs.classify on every pair and cs.posterior's entropies, one pair at a time.
    master = setup.master[:3]
    value = {t: float(t.return_under(setup.theta_star)) for t in master}
    expected: dict[str, list[float]] = {}
    for r, h in itertools.product(_subsets(3), repeat=2):
        robot, human = [master[i] for i in r], [master[i] for i in h]
        c = cs.classify(robot, human, value, tol=1e-9)
        if str(c.code) in {"A1", "A2", "A3", "B2", "B3"}:
            b_h = cs.posterior(_features(human), human.index(c.human_choice), prior, 1.0)
            b_r = cs.posterior(_features(robot), robot.index(c.human_choice), prior, 1.0)
            expected.setdefault(str(c.code), []).append(b_h.entropy() - b_r.entropy())
    for code, pop in found.classes.items():
        want = np.sort(expected.get(code, []))
        np.testing.assert_allclose(np.sort(pop.entropy_change), want, rtol=1e-12, atol=1e-12)
    assert found.exact.n == 3
    assert sum(p.size for p in found.classes.values()) == sum(map(len, expected.values()))


def test_claims_read_the_findings() -> None:
    prior = cs.circle_prior(24)
    setup = setup_world("w", cs.paper_gridworlds()[1], prior, theta_star_at(prior))
    found = world_findings(setup, "paper", beta=1.0, exact_n=4, per_class=3,
                           rng=np.random.default_rng(1))  # fmt: skip
    rows = claim_rows([found])
    assert [r["claim"] for r in rows] == [f"C{i}" for i in range(1, 10)]
    verdict = {r["claim"]: r["verdict"] for r in rows}
    # The symmetry theorem is exact in every world: C1-C3 and C9 hold (0.0, not ~0).
    assert {verdict[c] for c in ("C1", "C2", "C3", "C9")} == {"holds"}
    assert found.exact.a1a2_expected_regret == 0.0
    table = class_rows([found])
    assert [r["class"] for r in table] == ["A1", "A2", "A3", "B2", "B3"]
    assert all(int(r["sampled"]) <= 3 for r in table)  # type: ignore[call-overload]


def test_bad_options_are_refused() -> None:
    prior = cs.circle_prior(8)
    setup = setup_world("w", cs.paper_gridworlds()[0], prior, theta_star_at(prior))
    rng = np.random.default_rng(0)
    with pytest.raises(cs.InvalidArgumentError, match="exact_n"):
        world_findings(setup, "paper", beta=1.0, exact_n=13, per_class=1, rng=rng)
    with pytest.raises(cs.InvalidArgumentError, match="per_class"):
        world_findings(setup, "paper", beta=1.0, exact_n=2, per_class=-1, rng=rng)


def test_smoke_run_writes_its_tables(tmp_path: Path) -> None:
    pytest.importorskip("gymnasium", reason="the gym extra (gymnasium) is not installed")
    pytest.importorskip("minigrid", reason="the gym extra (minigrid) is not installed")
    from csmisspec_theory.cli import main

    out = tmp_path / "eco"
    result = CliRunner().invoke(main, ["experiment", "ecosystem-worlds", "--smoke",
                                       "--out", str(out)])  # fmt: skip
    assert result.exit_code == 0, result.output
    with (out / "claims.csv").open() as f:
        claims = list(csv.DictReader(f))
    assert len(claims) == 5 * 9  # four ecosystem worlds and paper world 0, nine claims
    assert {r["verdict"] for r in claims if r["claim"] in ("C3", "C9")} == {"holds"}
    assert (out / "classes.md").read_text().startswith("| world |")
