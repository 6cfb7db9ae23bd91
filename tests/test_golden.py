"""Goldens that travel: the reproduction's outputs against the committed ones, by meaning.

``tests/goldens/default`` and ``tests/goldens/smoke`` hold every CSV, Markdown and JSON file
``csmisspec reproduce`` writes (figures off; ``metadata.json`` holds times and versions), as
recorded by ``scripts/record_goldens.py``. SPEC §4's promise is what is tested:

* across machines, :func:`~csmisspec_theory.reproduction.compare.compare_folders`: integers,
  strings, classes, counts and every part of every claim verdict equal, floats within a
  relative 1e-9 (absolute floor 1e-12), Markdown numbers within one unit of their last printed
  digit; a mismatch names the file, row, column and both values;
* on one machine, in one test session: two runs are byte-identical.

A change to the recorded numbers comes in a commit that says which numbers changed and why
and reruns ``scripts/record_goldens.py``. CI reruns this file at every lower numpy SIMD
dispatch level of its machine (``NPY_DISABLE_CPU_FEATURES``, see ``csmisspec_theory.simd``).
"""

from __future__ import annotations

import dataclasses
import json
import lzma
import shutil
from pathlib import Path

import pytest

from csmisspec_theory import ReproductionConfig, reproduce
from csmisspec_theory.reproduction.compare import compare_folders, floats_agree

GOLDENS = Path(__file__).parent / "goldens"


def _run(config: ReproductionConfig, out: Path) -> Path:
    reproduce(dataclasses.replace(config, figures=False), out)
    return out


@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _run(ReproductionConfig.smoke(), tmp_path_factory.mktemp("smoke") / "results")


@pytest.mark.parametrize("name", ["default", "smoke"])
def test_reproduction_outputs_equal_the_recorded_ones_by_meaning(
    tmp_path: Path, smoke_run: Path, name: str
) -> None:
    out = smoke_run if name == "smoke" else _run(ReproductionConfig(), tmp_path / "results")
    mismatches = compare_folders(GOLDENS / name, out)
    assert not mismatches, "\n".join(str(m) for m in mismatches)


def test_two_runs_in_one_session_are_byte_identical(tmp_path: Path, smoke_run: Path) -> None:
    again = _run(ReproductionConfig.smoke(), tmp_path / "again")
    names = sorted(p.name for p in smoke_run.iterdir() if p.name != "metadata.json")
    assert names == sorted(p.name for p in again.iterdir() if p.name != "metadata.json")
    differing = [n for n in names if (smoke_run / n).read_bytes() != (again / n).read_bytes()]
    assert differing == []


def test_goldens_hold_every_text_output(smoke_run: Path) -> None:
    written = {p.name for p in smoke_run.iterdir() if p.suffix in (".csv", ".md", ".json")}
    recorded = {p.name.removesuffix(".xz") for p in (GOLDENS / "smoke").iterdir()}
    assert written - {"metadata.json"} == recorded
    assert {p.name.removesuffix(".xz") for p in (GOLDENS / "default").iterdir()} == recorded


# The comparison itself: a check that can fail, on planted changes of each kind.


@pytest.fixture
def copy(tmp_path: Path) -> Path:
    target = tmp_path / "copy"
    shutil.copytree(GOLDENS / "smoke", target)
    return target


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def _first_float_cell(path: Path) -> tuple[str, str, int]:
    header, *rows = path.read_text(encoding="utf-8").splitlines()
    column = header.split(",").index("entropy_change")
    return rows[0], rows[0].split(",")[column], column


def test_a_float_within_the_tolerance_passes_and_beyond_it_fails(copy: Path) -> None:
    row, text, _ = _first_float_cell(copy / "samples.csv")
    value = float(text)
    _edit(copy / "samples.csv", row, row.replace(text, repr(value * (1 + 4e-10)), 1))
    assert compare_folders(GOLDENS / "smoke", copy) == []
    row2 = (copy / "samples.csv").read_text(encoding="utf-8").splitlines()[1]
    moved = repr(value * (1 + 3e-9))
    _edit(copy / "samples.csv", row2, row2.replace(row2.split(",")[6], moved, 1))
    (mismatch,) = compare_folders(GOLDENS / "smoke", copy)
    assert (mismatch.file, mismatch.where, mismatch.actual) == (
        "samples.csv",
        "row 1, column 'entropy_change'",
        moved,
    )


def test_a_changed_class_or_count_fails(copy: Path) -> None:
    lines = (copy / "samples.csv").read_text(encoding="utf-8").splitlines()
    fields = lines[1].split(",")
    assert fields[3] == "A1"
    _edit(copy / "samples.csv", lines[1], ",".join([*fields[:3], "A3", *fields[4:]]))
    assert [str(m) for m in compare_folders(GOLDENS / "smoke", copy)] == [
        "samples.csv, row 1, column 'class': expected A1, got A3"
    ]


def test_every_part_of_a_verdict_is_compared(copy: Path) -> None:
    claims = json.loads((copy / "claims.json").read_text(encoding="utf-8"))
    part = next(iter(claims["C4"]["parts"]))
    claims["C4"]["parts"][part] = not claims["C4"]["parts"][part]
    (copy / "claims.json").write_text(json.dumps(claims, indent=2), encoding="utf-8")
    (mismatch,) = compare_folders(GOLDENS / "smoke", copy)
    assert mismatch.where == f"C4.parts.{part}"


def test_markdown_numbers_may_round_the_other_way_in_their_last_digit(copy: Path) -> None:
    path = copy / "table2_entropy.md"
    text = path.read_text(encoding="utf-8")
    line = next(ln for ln in text.splitlines() if ln.startswith("| A1"))
    number = line.split("|")[2].strip()
    digits = len(number.partition(".")[2])
    bumped = f"{float(number.replace('−', '-')) + 10.0**-digits:.{digits}f}".replace("-", "−")
    if "−" not in number:
        bumped = bumped.replace("−", "-")
    _edit(path, line, line.replace(number, bumped, 1))
    assert compare_folders(GOLDENS / "smoke", copy) == []
    _edit(path, bumped, f"{float(bumped.replace('−', '-')) + 3 * 10.0**-digits:.{digits}f}")
    assert [m.file for m in compare_folders(GOLDENS / "smoke", copy)] == ["table2_entropy.md"]


def test_a_missing_file_and_a_compressed_file_are_handled(copy: Path) -> None:
    (copy / "goal_bias.md").unlink()
    (copy / "samples.csv.xz").write_bytes(lzma.compress((copy / "samples.csv").read_bytes()))
    (copy / "samples.csv").unlink()
    assert [(m.file, m.where) for m in compare_folders(GOLDENS / "smoke", copy)] == [
        ("goal_bias.md", "(file)")
    ]


def test_floats_agree_is_relative_with_a_floor() -> None:
    assert floats_agree(1e6, 1e6 * (1 + 9e-10))
    assert not floats_agree(1e6, 1e6 * (1 + 2e-9))
    assert floats_agree(3e-17, -1e-17)
    assert not floats_agree(0.0, 1e-6)
    assert not floats_agree(float("inf"), 1e308)
