"""Results as DataFrames and a reproduction folder loaded back (issue 16)."""

from __future__ import annotations

import csv
import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

import csmisspec_theory as cs
from csmisspec_theory.errors import CsMisspecError, MissingExtraError, MissingFileError
from csmisspec_theory.reproduction import ReproductionConfig, reproduce
from csmisspec_theory.reproduction.loading import load_results
from csmisspec_theory.reproduction.report import claims_json

pd = pytest.importorskip("pandas")


def _batch() -> cs.EvaluationBatch:
    """Three tuples over two options ``v = (0, 1)``: EXACT, then B2 and A2 (by hand)."""
    prior = cs.Prior([[1.0], [-1.0]])
    options = [[0.0], [1.0]]
    problem = cs.ChoiceProblem(
        values=cs.linear_rewards(prior.thetas, options),
        true_values=np.array([0.0, 1.0]),
        prior=prior,
        theta_star=np.array([1.0]),
        planner=cs.choice_planner(options),
    )
    robot = np.array([[True, True], [True, True], [True, True]])
    human = np.array([[True, True], [True, False], [False, True]])
    return cs.evaluate(
        problem, robot, human, human_model=cs.OptimalHuman(), robot_model=cs.BoltzmannRobot(1.0)
    )


def test_to_frame_holds_the_batchs_numbers_row_for_row() -> None:
    batch = _batch()
    frame = batch.to_frame()
    assert len(frame) == len(batch)
    for column in ("entropy_change", "regret", "return_h", "return_r", "entropy_h"):
        np.testing.assert_array_equal(frame[column].to_numpy(), getattr(batch, column))
    assert frame["code"].tolist() == [str(c) for c in batch.classification.classes()]
    assert frame["code"].tolist() == ["EXACT", "B2", "A2"]
    assert frame["robot"].tolist() == [(0, 1), (0, 1), (0, 1)]
    assert frame["human"].tolist() == [(0, 1), (0,), (1,)]
    np.testing.assert_array_equal(frame["mean_h_0"].to_numpy(), batch.mean_h[:, 0])


def test_to_frame_pins_the_exact_tuple_by_hand() -> None:
    """``C_R = C_H``: the two beliefs are one belief, so ΔH = 0 and regret = 0 (SPEC §2)."""
    frame = _batch().to_frame()
    exact = frame[frame["code"] == "EXACT"]
    assert len(exact) == 1
    assert exact["entropy_change"].iloc[0] == 0.0
    assert exact["regret"].iloc[0] == 0.0
    assert exact["relation"].iloc[0] == "EQUAL"


def test_to_frame_without_pandas_is_a_one_line_missing_extra_error(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(MissingExtraError, match=r"pip install 'csmisspec-theory\[tables\]'") as e:
        _batch().to_frame()
    assert "\n" not in str(e.value)


@pytest.fixture(scope="module")
def smoke_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run") / "results"
    reproduce(dataclasses.replace(ReproductionConfig.smoke(), figures=False), out)
    return out


def test_load_results_round_trips_the_claims_to_the_same_bytes(smoke_folder: Path) -> None:
    """Loaded claims, written again by the reproduction's own writer, are claims.json exactly."""
    loaded = load_results(smoke_folder)
    assert sorted(loaded.claims) == [f"C{i}" for i in range(1, 10)]
    text = (smoke_folder / "claims.json").read_text(encoding="utf-8")
    assert claims_json(list(loaded.claims.values())) == text


def test_load_results_reads_every_table_to_the_last_bit(smoke_folder: Path) -> None:
    loaded = load_results(smoke_folder)
    assert {p.stem for p in smoke_folder.glob("*.csv")} == set(loaded.tables)
    with (smoke_folder / "samples.csv").open(newline="", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    samples = loaded.samples
    assert len(samples) == len(rows)
    for column in ("entropy_change", "regret", "mean_h_lava"):
        assert [repr(float(x)) for x in samples[column]] == [repr(float(r[column])) for r in rows]
    assert loaded.metadata["config"]["seed"] == ReproductionConfig.smoke().seed


@pytest.mark.parametrize(
    ("make", "error"),
    [
        (lambda p: p / "missing", MissingFileError),
        (lambda p: (p / "file.txt").write_text("x") and p / "file.txt", cs.InvalidArgumentError),
        (lambda p: p, MissingFileError),  # a folder without claims.json
        (lambda p: (p / "claims.json").write_bytes(b"\xff\xfe") and p, cs.InvalidArgumentError),
        (lambda p: (p / "claims.json").write_text("[1, 2]") and p, cs.InvalidArgumentError),
        (lambda p: (p / "claims.json").write_text('{"C1": 3}') and p, cs.InvalidArgumentError),
        (lambda p: None, cs.InvalidTypeError),
    ],
)
def test_load_results_refuses_what_is_not_a_reproduction_folder(
    tmp_path: Path, make: object, error: type[CsMisspecError]
) -> None:
    with pytest.raises(error):
        load_results(make(tmp_path))  # type: ignore[operator]
