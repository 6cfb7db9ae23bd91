"""Fuzz targets of a sweep's files (issue 25): damaged task files and junk config text.

* Any change to a task file's bytes (flips, truncation, overwritten or inserted slices) makes
  :func:`~csmisspec_theory.sweeps.load_results` refuse the file by name with the package's
  error, and a resumed run restore the uninterrupted run's rows exactly.
* Any config text is a config or the package's error, never a raw exception.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from csmisspec_theory.errors import CsMisspecError, InvalidArgumentError
from csmisspec_theory.sweeps import SweepConfig, load_config, load_results, run_sweep

pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

_GRID: dict[str, Any] = {
    "worlds": (0,),
    "classes": ("A1", "B3"),
    "ks": (12,),
    "tuples": 4,
    "tuples_per_task": 2,
}


def _config(out: Path) -> SweepConfig:
    return SweepConfig(**_GRID, output=str(out))


@pytest.fixture(scope="module")
def template(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    """A finished sweep of 4 tasks (8 rows) and its rows."""
    out = tmp_path_factory.mktemp("template") / "out"
    assert run_sweep(_config(out), workers=0, progress="none").complete
    return out, load_results(out)


def _mutated(data: bytes, draw: Callable[[st.SearchStrategy[Any]], Any]) -> bytes:
    kind = draw(st.sampled_from(["flip", "truncate", "overwrite", "insert", "append"]))
    n = len(data)
    if kind == "flip":
        i = draw(st.integers(0, n - 1))
        bit = draw(st.integers(0, 7))
        return data[:i] + bytes([data[i] ^ (1 << bit)]) + data[i + 1 :]
    if kind == "truncate":
        return data[: draw(st.integers(0, n - 1))]
    junk: bytes = draw(st.binary(min_size=1, max_size=64))
    if kind == "append":
        return data + junk
    i = draw(st.integers(0, n - 1))
    if kind == "insert":
        return data[:i] + junk + data[i:]
    out = data[:i] + junk + data[i + len(junk) :]
    return out if out != data else data[:i] + bytes([data[i] ^ 1]) + data[i + 1 :]


@given(which=st.integers(0, 3), data=st.data())
def test_any_change_to_a_part_is_refused_by_name_and_repaired(
    template: tuple[Path, Any], which: int, data: st.DataObject
) -> None:
    source, reference = template
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "out"
        shutil.copytree(source, out)
        part = sorted((out / "data").glob("part-*.parquet"))[which]
        before = part.read_bytes()
        after = _mutated(before, data.draw)
        assert after != before
        part.write_bytes(after)
        with pytest.raises(InvalidArgumentError, match=f"task file data/{part.name} is damaged"):
            load_results(out)
        run = run_sweep(_config(out), workers=0, progress="none")
        assert (run.computed, [k for k, _ in run.damaged]) == (1, [part.name[5:-8]])
        rows = load_results(out)
        assert part.read_bytes() == before  # the same bytes: the write is deterministic
        for col in rows.columns:
            x, y = rows[col].to_numpy(), reference[col].to_numpy()
            assert (
                np.array_equal(x, y)
                if x.dtype.kind != "f"
                else np.array_equal(x.view(np.int64), y.view(np.int64))
            ), col


_PIECES = st.sampled_from(
    ["[grid]\n", "[sweep]\n", "world = [0]\n", "k = [12]\n", "class = ['A1']\n", "tuples = 2\n",
     "beta = [", "]", "[", "1.0", ", ", "\n", "\ufeff", "inf", "'x.csv'", "k = [", "seed = [-1]\n",
     "world = ['.']\n", "output = ''\n", "= ", "#", '"', "\x00"]
)  # fmt: skip


_TEXT = st.text(st.characters(exclude_categories=["Cs"]), max_size=200)


@given(text=st.one_of(st.lists(_PIECES, max_size=30).map("".join), _TEXT),
       depth=st.integers(0, 1200))  # fmt: skip
def test_any_config_text_is_a_config_or_the_packages_error(text: str, depth: int) -> None:
    """Junk, and arrays nested up to 1,200 deep: a config or a ``CsMisspecError``."""
    if depth:
        text = f"[grid]\nbeta = {'[' * depth}1.0{']' * depth}\n" + text
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "sweep.toml"
        path.write_text(text, encoding="utf-8")
        result: object
        try:
            result = load_config(path)
        except CsMisspecError as exc:
            result = exc
    if isinstance(result, CsMisspecError):
        assert "\n" not in str(result)
    else:
        assert isinstance(result, SweepConfig)
