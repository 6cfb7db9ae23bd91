"""The sensitivity study (issue 27): the sweep's ``setting`` factor, the study's report."""

from __future__ import annotations

import json
import math
import runpy
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

import csmisspec_theory as cs
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError
from csmisspec_theory.reproduction.config import PAPER
from csmisspec_theory.reproduction.sensitivity_report import dimension, study_rows
from csmisspec_theory.sweeps import SweepConfig, parse_config, plan_tasks
from csmisspec_theory.sweeps.sensitivity import Setting, parse_setting, setting_setup
from csmisspec_theory.worlds.gridworld import seeded_gridworld

ROOT = Path(__file__).resolve().parent.parent


def test_settings_parse_to_their_fields() -> None:
    s = parse_setting("blobs=16; radius=2-4 ;floor=0;levels=binary;theta=-90;horizon=45;"
                      "master=dense")  # fmt: skip
    assert s == Setting(blobs=16, radius=(2.0, 4.0), floor=0.0, binary=True, theta_deg=270.0,
                        horizon=45, dense_master=True)  # fmt: skip
    assert parse_setting("paper") == Setting()
    assert parse_setting("radius=3").radius == (3.0, 3.0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("colour=red", "unknown key 'colour'"),
        ("blobs", "is not key=value"),
        ("blobs=2.5", "blobs must be a whole number"),
        ("radius=4-2", "radius must be LO-HI"),
        ("floor=1", r"floor must be in \[0, 1\)"),
        ("levels=many", "levels must be binary or continuous"),
        ("horizon=0", "horizon must be a whole number"),
        ("theta=nan", "must be finite"),
        ("master=big", "master must be prior or dense"),
        ("blobs=2;blobs=3", "key 'blobs' is given twice"),
    ],
)
def test_bad_settings_name_the_key_and_value(text: str, match: str) -> None:
    with pytest.raises(InvalidArgumentError, match=match):
        parse_setting(text)


def test_a_setting_that_is_not_text_is_a_type_error() -> None:
    with pytest.raises(InvalidTypeError, match="setting text"):
        parse_setting(3)
    with pytest.raises(InvalidArgumentError, match=r"grid.setting\[1\]: unknown key"):
        parse_config({"grid": {"setting": ["paper", "size=3"]}})


def test_the_baseline_setting_at_seed_0_is_the_paper_world() -> None:
    """The generator's defaults at map seed w + 4·0 are the package's paper worlds."""
    prior = cs.circle_prior(24)
    for w in (0, 3):
        setup = setting_setup("blobs=8", w, 0, 24, "x")
        paper = cs.paper_gridworlds()[w]
        assert np.array_equal(setup.world.lava, paper.lava)
        assert setup.world.horizon == paper.horizon
        assert setup.master == cs.master_choice_set(paper, prior)
        assert np.array_equal(setup.theta_star, cs.default_theta_star(24))
    other = setting_setup("blobs=8", 0, 1, 24, "x")  # seed 1: world 0 + 4 = the generator's seed 4
    assert np.array_equal(other.world.lava, seeded_gridworld(4).lava)


def test_settings_change_what_they_name() -> None:
    binary = setting_setup("levels=binary;horizon=20", 1, 0, 24, "x")
    assert set(np.unique(binary.world.lava).tolist()) <= {0.0, 1.0}
    assert binary.world.horizon == 20
    # lava where the continuous map has any, none elsewhere
    assert np.array_equal(binary.world.lava > 0, cs.paper_gridworlds()[1].lava > 0)
    theta = setting_setup("theta=180", 0, 0, 24, "x").theta_star
    assert theta.tolist() == pytest.approx([-1.0, 2.0, 0.0], abs=1e-12)  # cos 180°, sin 180°
    dense = setting_setup("master=dense", 0, 0, 24, "x")
    assert dense.master == cs.master_choice_set(dense.world, cs.circle_prior(96))
    assert dense.problem.prior.k == 24


def test_the_paper_setting_keeps_earlier_sweeps_fingerprints_and_keys() -> None:
    """Recorded on main before the factor existed (commit 5317166)."""
    c = SweepConfig(worlds=(0, 2), classes=("A1", "B3"), betas=(1.0, 2.0), tuples=10,
                    tuples_per_task=4, output="o")  # fmt: skip
    assert c.config_hash == "0e5ec0aaabad1b39d3b1741d7fb8b56def70a08ffc82a018b5069d060b531778"
    tasks = plan_tasks(c)
    assert [t.key for t in tasks[:3]] == ["c07dcdb84e6142a4", "fa94cb6662ce5250",
                                          "0c2924f1880eddfa"]  # fmt: skip
    assert tasks[0].entropy()[:2] == [47807771, 4449865]
    other = SweepConfig(worlds=(0, 2), classes=("A1", "B3"), betas=(1.0, 2.0), tuples=10,
                        tuples_per_task=4, output="o", settings=("blobs=8",))  # fmt: skip
    assert other.config_hash != c.config_hash
    assert {t.key for t in plan_tasks(other)}.isdisjoint(t.key for t in tasks)


def test_a_setting_with_a_lava_file_is_refused(tmp_path: Path) -> None:
    cs.save_lava(tmp_path / "w.txt", cs.paper_gridworlds()[0].lava)
    config = SweepConfig(worlds=("w.txt",), settings=("blobs=4",), base=tmp_path, output="o")
    with pytest.raises(InvalidArgumentError, match="builds its own maps"):
        plan_tasks(config)


def test_dimension_names_the_one_parameter_varied() -> None:
    assert dimension("blobs=8", 72, 1.0) == ("baseline", "")
    assert dimension("paper", 36, 1.0) == ("K", "36")
    assert dimension("radius=2-4", 72, 1.0) == ("radius", "2-4")
    assert dimension("levels=binary", 72, 1.0) == ("levels", "binary")
    assert dimension("theta=200", 72, 0.5) == ("joint", "theta=200; β=0.5")


def _frame(values: dict[str, dict[str, list[float]]], seeds: int = 2) -> object:
    """Rows of one setting: per class, the same ΔH and regret values on every seed and world."""
    pd = pytest.importorskip("pandas")
    rows = []
    for seed in range(seeds):
        for world in ("world 0", "world 1"):
            for cls, v in values.items():
                for dh, rg in zip(v["dh"], v["regret"], strict=True):
                    rows.append({"setting": "blobs=8", "k": 72, "beta": 1.0, "world": world,
                                 "seed": seed, "class": cls, "entropy_change": dh,
                                 "regret": rg})  # fmt: skip
    return pd.DataFrame(rows)


def test_study_verdicts_and_distance_on_hand_made_rows() -> None:
    """C4 under the opposite reading, C5 and C6 decided on values whose answers are known."""
    v = {
        "A1": {"dh": [-0.3, -0.2, -0.1], "regret": [0.0, 0.0, 1.0]},
        "A2": {"dh": [0.1, 0.2, 0.3], "regret": [-1.0, 0.0, 0.0]},
        "A3": {"dh": [-0.2, -0.1, 0.1], "regret": [0.0, 0.0, 2.0]},
        "B2": {"dh": [0.1, 0.3, 0.5], "regret": [0.0, 0.0, 3.0]},
        "B3": {"dh": [-0.5, 0.0, 0.5], "regret": [0.0, 0.0, 9.0]},
    }
    (rec,) = study_rows(_frame(v))
    assert rec["dimension"] == "baseline"
    assert rec["replicates"] == 2
    assert rec["tuples"] == 2 * 2 * 15
    assert rec["C4"] is False
    assert rec["C4 opposite sign"] is True  # A1, A3 medians < 0; A2, B2 > 0
    assert rec["C5"] is True  # every median regret is 0
    # p95 of [0,0,9]×4 (12 values, linear): 9 > p95 of [0,0,2]×4 and [0,0,3]×4
    assert rec["C6"] is True
    assert all(rec[f"{c} median ΔH opposite to paper"] for c in ("A1", "A2", "A3", "B2"))
    assert rec["entropy_change.A1.mean"] == pytest.approx(-0.2)
    assert rec["regret.B3.max"] == 9.0
    # Table 3's distance from its definition: z = (ours − paper) / the paper's std
    a1 = np.array([0.0, 0.0, 1.0] * 2)
    ours = {"mean": a1.mean(), "std": a1.std(ddof=1), "q1": 0.0, "q3": np.percentile(a1, 75)}
    a2 = {"mean": -ours["mean"], "std": ours["std"], "q1": -ours["q3"], "q3": 0.0}
    z = [(ours[s] - p) / 0.4906 for s, p in PAPER["table3_regret"]["A1"].items()]
    z += [(a2[s] - p) / 0.4906 for s, p in PAPER["table3_regret"]["A2"].items()]
    assert rec["rms_z table3_regret"] == pytest.approx(math.sqrt(np.mean(np.square(z))))


def test_the_smoke_study_runs_and_reports(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("pandas")
    out = tmp_path / "study"
    monkeypatch.setattr(sys, "argv", ["sensitivity.py", "--smoke", "--workers", "0", "--out",
                                      str(out), "--no-figures"])  # fmt: skip
    with pytest.raises(SystemExit) as done:
        runpy.run_path(str(ROOT / "experiments" / "sensitivity.py"), run_name="__main__")
    assert done.value.code == 0
    text = (out / "study.md").read_text(encoding="utf-8")
    assert "| baseline |" in text
    assert "### Per setting (6 settings)" in text  # 3 settings × 2 K
    assert "| C4 | 0 | 6 |" in text  # C4 as the paper states it holds nowhere, not even here


def test_the_figures_quoted_on_the_reproduction_page_are_the_committed_study() -> None:
    """Every number the page's sensitivity section quotes is computed here from study.csv."""
    from csmisspec_theory.reproduction.sensitivity_report import read_study

    rows = read_study(ROOT / "docs" / "reproduction" / "sensitivity" / "study.csv")
    page = " ".join((ROOT / "docs" / "reproduction" / "index.md").read_text("utf-8").split())
    base = next(r for r in rows if r["dimension"] == "baseline")
    assert len(rows) == 42

    def span(col: str, digits: int, sep: str = "–") -> str:
        lo, hi = min(r[col] for r in rows), max(r[col] for r in rows)
        return f"{lo:.{digits}f}{sep}{hi:.{digits}f}".replace("-", "−")

    def minus(text: str) -> str:
        return text.replace("-", "−")

    at180 = next(r for r in rows if r["dimension"] == "theta" and r["value"] == "180")
    best = min(rows, key=lambda r: r["rms_z table3_regret"])
    assert best is at180
    quoted = [
        f"A1 regret std is {span('regret.A1.std', 2)} (baseline {base['regret.A1.std']:.2f})",
        f"B2 regret std {span('regret.B2.std', 1)} against 0.64",
        f"Table 3's RMS z is {span('rms_z table3_regret', 2)[:4]}–"
        f"{max(r['rms_z table3_regret'] for r in rows):.1f}, Table 4's "
        f"{span('rms_z table4_regret', 1)} (baseline {base['rms_z table3_regret']:.2f} and "
        f"{base['rms_z table4_regret']:.2f})",
        f"B3's maximum (of 24) is {span('regret.B3.max', 1)}",
        f"B3's std {span('regret.B3.std', 1)}",
        f"({100 * min(r['regret.A1 share nonzero'] for r in rows):.0f}–"
        f"{100 * max(r['regret.A1 share nonzero'] for r in rows):.0f}% of A1 tuples",
        f"median nonzero A1 regret is {min(r['regret.A1 median |nonzero|'] for r in rows):.2f}–"
        f"{max(r['regret.A1 median |nonzero|'] for r in rows):.1f} (baseline "
        f"{base['regret.A1 median |nonzero|']:.2f})",
        minus(
            f"A1 is negative ({min(r['entropy_change.A1.median'] for r in rows):.2f} … "
            f"{max(r['entropy_change.A1.median'] for r in rows):.2f})"
        ),
        f"of A2 positive ({span('entropy_change.A2.median', 2, ' … ')})",
        f"of B2 positive ({span('entropy_change.B2.median', 2, ' … ')})",
        f"(RMS z {span('rms_z table2 opposite sign', 2)}; as measured "
        f"{span('rms_z table2_entropy', 2)})",
        f"(Table 3 RMS z {at180['rms_z table3_regret']:.2f}, against "
        f"{base['rms_z table3_regret']:.2f} at the baseline)",
        f"Table 4 stays at RMS z {at180['rms_z table4_regret']:.2f} (baseline "
        f"{base['rms_z table4_regret']:.2f}), Table 2 at {at180['rms_z table2_entropy']:.2f} "
        f"({base['rms_z table2_entropy']:.2f}), and C5 fails there",
        f"below RMS z {math.floor(min(r['rms_z table4_regret'] for r in rows))},",
        f"in {sum(abs(r['regret.A1 median |nonzero|'] - 8 * math.sqrt(2)) < 1e-9 for r in rows)} "
        "of the 42 settings",
    ]
    for text in quoted:
        assert " ".join(text.split()) in page, text
    counts = {v: sum(bool(r[v]) for r in rows) for v in ("C4", "C5", "C6", "C4 opposite sign")}
    assert "| 0 of 42 settings;" in page
    assert counts["C4"] == 0
    assert f"| {counts['C5']} of 42 (fails at" in page
    assert f"| {counts['C6']} of 42 as point estimates" in page
    assert (
        f"only where A3's median happens to fall below 0 ({counts['C4 opposite sign']} of 42)"
        in page
    )
    for c in ("A1", "A2", "B2"):
        assert all(r[f"{c} median ΔH opposite to paper"] for r in rows)
    assert not any(r["C5"] for r in rows if r is at180)
    assert max(abs(r["entropy_change.A3.median"]) for r in rows) < 0.045


def test_the_docs_draw_the_study_figures_from_the_committed_numbers(tmp_path: Path) -> None:
    pytest.importorskip("mkdocs")
    pytest.importorskip("matplotlib")
    hook = runpy.run_path(str(ROOT / "docs" / "hooks" / "reproduction.py"))
    lines = (ROOT / "docs" / "reproduction" / "sensitivity" / "study.csv").read_text("utf-8")
    small = tmp_path / "study.csv"  # the baseline and two settings: one panel, quick to draw
    small.write_text("\n".join(lines.splitlines()[:4]) + "\n", encoding="utf-8")
    hook["_write_study_figures"](tmp_path, small)
    index = (tmp_path / "sensitivity_figures.md").read_text(encoding="utf-8")
    assert index.count("<figure markdown>") == 6
    assert sorted(p.name for p in tmp_path.glob("*.png")) == [
        f"sensitivity_{n}.png" for n in range(6)
    ]
    missing = tmp_path / "none"
    hook["_write_study_figures"](missing, tmp_path / "absent.csv")  # a notice, not a failure
    assert "Not generated in this build" in (missing / "sensitivity_figures.md").read_text()


def test_task_files_from_before_the_setting_factor_still_load(tmp_path: Path) -> None:
    """A sweep folder written before the factor existed (no 'setting' column) still reports."""
    pq = pytest.importorskip("pyarrow.parquet")
    from csmisspec_theory.sweeps import load_results, run_sweep

    config = SweepConfig(worlds=(0,), classes=("A1", "B2"), ks=(24,), tuples=3, output="o",
                         base=tmp_path)  # fmt: skip
    run_sweep(config, workers=0, progress="none")
    files = sorted((tmp_path / "o").rglob("part-*.parquet"))
    old = pq.read_table(files[0])
    pq.write_table(old.drop(["setting"]), files[0])
    # a folder of that time also had no integrity records: its next run adopts the sound files
    shutil.rmtree(tmp_path / "o" / "records")
    manifest = json.loads((tmp_path / "o" / "sweep.json").read_text())
    del manifest["integrity"]
    (tmp_path / "o" / "sweep.json").write_text(json.dumps(manifest))
    again = run_sweep(config, workers=0, progress="none")
    assert again.damaged == ()
    assert "setting" not in pq.read_table(files[0]).column_names  # adopted, not recomputed
    rows = load_results(tmp_path / "o")
    assert list(rows["setting"]) == ["paper"] * 6
