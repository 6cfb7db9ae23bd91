"""A sweep notices damage: task files verified against their records, one client a folder,
write errors naming the folder, config edge cases and size bounds (issue 25).

The reference is the same sweep run uninterrupted into a fresh folder: whatever is done to a
task file, a resumed run must give its rows exactly, every float bit for bit.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from csmisspec_theory.errors import InvalidArgumentError
from csmisspec_theory.sweeps import (
    SweepConfig,
    compute_task,
    load_config,
    load_results,
    plan_tasks,
    result_masks,
    run_sweep,
)
from csmisspec_theory.sweeps.cli import sweep, sweep_report_command
from csmisspec_theory.sweeps.config import MAX_SWEEP_K
from csmisspec_theory.sweeps.report import MAX_MASK_BYTES
from csmisspec_theory.sweeps.run import damage_lines
from csmisspec_theory.sweeps.storage import LOCK, check_task, lock_folder

pd = pytest.importorskip("pandas")
pa = pytest.importorskip("pyarrow")
pq = pytest.importorskip("pyarrow.parquet")


def small(out: Path, **kw: Any) -> SweepConfig:
    """World 0, classes A1 and B3, K = 12, 6 tuples a cell in tasks of 3: 4 tasks, 12 rows."""
    args: dict[str, Any] = {"worlds": (0,), "classes": ("A1", "B3"), "ks": (12,), "tuples": 6,
                            "tuples_per_task": 3, "output": str(out)}  # fmt: skip
    return SweepConfig(**{**args, **kw})


def same_rows(a: Any, b: Any) -> None:
    """Equal tables (load_results' fixed order), every float bit for bit."""
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind == "f":
            assert np.array_equal(x.view(np.int64), y.view(np.int64)), col
        else:
            assert (x == y).all(), col


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Any:
    out = tmp_path_factory.mktemp("ref") / "out"
    run = run_sweep(small(out), workers=0, progress="none")
    assert (run.computed, run.rows, run.damaged) == (4, 12, ())
    return load_results(out)


@pytest.fixture
def finished(tmp_path: Path) -> Path:
    out = tmp_path / "out"
    assert run_sweep(small(out), workers=0, progress="none").complete
    return out


def _truncate(p: Path) -> None:
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])


def _empty(p: Path) -> None:
    p.write_bytes(b"")


def _flip(p: Path) -> None:
    b = bytearray(p.read_bytes())
    b[len(b) // 2] ^= 0x10
    p.write_bytes(bytes(b))


def _random(p: Path) -> None:
    p.write_bytes(os.urandom(p.stat().st_size))


def _other_schema(p: Path) -> None:
    pq.write_table(pa.table({"x": [1, 2]}), p)


def _other_task(p: Path) -> None:  # a sound task file of the same sweep, under this name
    other = next(q for q in sorted(p.parent.glob("part-*.parquet")) if q != p)
    shutil.copyfile(other, p)


def _no_record(p: Path) -> None:
    _record(p).unlink()


def _garbage_record(p: Path) -> None:
    _record(p).write_text("{not json")


def _foreign_record(p: Path) -> None:
    _record(p).write_text(json.dumps({"task": "0" * 16, "rows": 3, "bytes": 1, "sha256": "x"}))


DAMAGE: dict[str, tuple[Callable[[Path], None], str]] = {
    "truncated": (_truncate, "bytes where"),
    "emptied": (_empty, "0 bytes where"),
    "bit-flipped": (_flip, "checksum differs"),
    "random bytes": (_random, "checksum differs"),
    "another schema": (_other_schema, "bytes where"),
    "another task's file": (_other_task, "bytes where|checksum differs"),
    "record deleted": (_no_record, "no record of its write"),
    "record garbage": (_garbage_record, "record is unreadable"),
    "record of another task": (_foreign_record, "not a task record"),
}
"""Ways to damage a task file (or its record), and what the refusal says."""


def _record(part: Path) -> Path:
    return part.parent.parent / "records" / f"{part.name[5:-8]}.json"


@pytest.mark.parametrize("which", [0, -1])
@pytest.mark.parametrize("kind", sorted(DAMAGE))
def test_a_damaged_task_file_is_refused_by_name_then_resume_repairs_it(
    finished: Path, reference: Any, kind: str, which: int
) -> None:
    damage, reason = DAMAGE[kind]
    part = sorted((finished / "data").glob("part-*.parquet"))[which]
    key = part.name[5:-8]
    damage(part)
    # The report refuses the file by name (the package's error, one line on the command line).
    with pytest.raises(InvalidArgumentError, match=f"task file data/{part.name} is damaged"):
        load_results(finished)
    result = CliRunner().invoke(sweep_report_command, [str(finished), "--no-figures"])
    assert result.exit_code == 1
    assert result.output.count("\n") == 1
    assert result.output.startswith("Error: ")
    assert part.name in result.output
    # Resuming names it and why, recomputes it alone, and gives the uninterrupted run's rows.
    stream = io.StringIO()
    run = run_sweep(small(finished), workers=0, progress="lines", stream=stream)
    assert (run.skipped, run.computed, run.remaining, run.rows) == (3, 1, 0, 3)
    assert [k for k, _ in run.damaged] == [key]
    assert re.search(reason, run.damaged[0][1])
    assert f"data/{part.name}: {run.damaged[0][1]}" in stream.getvalue()
    same_rows(load_results(finished), reference)
    assert check_task(finished, key, 3) is None


def test_every_part_damaged_at_once_is_every_part_recomputed(
    finished: Path, reference: Any
) -> None:
    parts = sorted((finished / "data").glob("part-*.parquet"))
    for p, kind in zip(parts, ["truncated", "emptied", "bit-flipped", "another schema"],
                       strict=True):  # fmt: skip
        DAMAGE[kind][0](p)
    result = CliRunner().invoke(sweep, [str(_toml(finished)), "--workers", "0"])
    assert result.exit_code == 0, result.output
    line = "4 tasks computed (12 rows; 4 of them redoing damaged files), 0 already done"
    assert line in result.output
    same_rows(load_results(finished), reference)


def _toml(out: Path) -> Path:
    """The small sweep as a TOML file beside ``out`` (writing into ``out``)."""
    path = out.parent / "sweep.toml"
    path.write_text(
        f'[sweep]\ntuples = 6\ntuples_per_task = 3\noutput = "{out.name}"\n'
        '[grid]\nworld = [0]\nclass = ["A1", "B3"]\nk = [12]\n'
    )
    return path


def test_a_part_of_another_schema_is_not_mixed_in_even_with_a_forged_record(
    finished: Path,
) -> None:
    """A foreign table whose record was forged to match is still refused: by its schema."""
    part = sorted((finished / "data").glob("part-*.parquet"))[1]
    pq.write_table(pa.table({"x": [1, 2, 3]}), part)
    size = part.stat().st_size
    digest = hashlib.sha256(part.read_bytes()).hexdigest()
    _record(part).write_text(json.dumps({"task": part.name[5:-8], "rows": 3, "bytes": size,
                                         "sha256": digest}))  # fmt: skip
    with pytest.raises(InvalidArgumentError, match=f"data/{part.name} has another schema"):
        load_results(finished)


def test_many_damaged_files_are_summarised() -> None:
    damaged = tuple((f"{i:016x}", "why") for i in range(7))
    lines = damage_lines(damaged)
    assert lines[0].startswith("sweep: 7 task file(s) failed verification")
    assert lines[1:6] == [f"  data/part-{i:016x}.parquet: why" for i in range(5)]
    assert lines[6:] == ["  … and 2 more"]
    assert damage_lines(()) == []


def test_killed_between_record_and_rename_is_recomputed(finished: Path, reference: Any) -> None:
    """The record is written before the file moves in: a file without its new record, or a
    record without its file, is a task to redo, never a task done."""
    parts = sorted((finished / "data").glob("part-*.parquet"))
    parts[0].unlink()  # record left, file gone: missing
    _record(parts[1]).unlink()  # file left, record gone: damaged (unrecorded)
    run = run_sweep(small(finished), workers=0, progress="none")
    assert (run.skipped, run.computed) == (2, 2)
    assert [k for k, _ in run.damaged] == [parts[1].name[5:-8]]
    same_rows(load_results(finished), reference)


def _make_legacy(out: Path) -> None:
    """Turn a finished folder into one written before records existed."""
    shutil.rmtree(out / "records")
    manifest = json.loads((out / "sweep.json").read_text())
    del manifest["integrity"]
    (out / "sweep.json").write_text(json.dumps(manifest))


def test_a_folder_from_before_records_is_verified_by_content_and_adopted(
    finished: Path, reference: Any
) -> None:
    _make_legacy(finished)
    with pytest.raises(InvalidArgumentError, match="by a version before records: run the sweep"):
        load_results(finished)
    parts = sorted((finished / "data").glob("part-*.parquet"))
    _truncate(parts[2])  # a legacy file that is not a table is recomputed, not adopted
    stream = io.StringIO()
    run = run_sweep(small(finished), workers=0, progress="lines", stream=stream)
    assert (run.skipped, run.computed, [k for k, _ in run.damaged]) == (3, 1, [parts[2].name[5:-8]])
    assert "sweep: 3 task file(s) of an older version without records verified" in stream.getvalue()
    same_rows(load_results(finished), reference)
    assert json.loads((finished / "sweep.json").read_text())["integrity"] == 1
    # From now on the folder is strict: an unrecorded file is damaged, not adopted.
    _no_record(parts[0])
    again = run_sweep(small(finished), workers=0, progress="none")
    assert [k for k, _ in again.damaged] == [parts[0].name[5:-8]]


def test_a_legacy_file_of_another_task_is_not_adopted(finished: Path, reference: Any) -> None:
    _make_legacy(finished)
    parts = sorted((finished / "data").glob("part-*.parquet"))
    shutil.copyfile(parts[0], parts[1])
    run = run_sweep(small(finished), workers=0, progress="none")
    assert run.damaged == (
        (parts[1].name[5:-8], "an unrecorded file whose rows are not the task's"),
    )
    same_rows(load_results(finished), reference)


# --------------------------------------------------------------------------------------------
# one client a folder


def test_a_second_client_on_a_folder_is_refused_naming_the_holder(tmp_path: Path) -> None:
    out = tmp_path / "out"
    refused = pytest.raises(InvalidArgumentError, match=r"in use by another sweep client \(pid ")
    with lock_folder(out), refused:
        run_sweep(small(out), workers=0, progress="none")
    assert sorted(p.name for p in out.iterdir()) == [LOCK]
    assert run_sweep(small(out), workers=0, progress="none").complete  # the lock is free again


def test_a_file_system_without_locks_runs_unlocked(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, reference: Any
) -> None:
    fcntl = pytest.importorskip("fcntl")

    def no_locks(fd: int, op: int) -> None:
        raise OSError(37, "No locks available")

    monkeypatch.setattr(fcntl, "flock", no_locks)
    out = tmp_path / "out"
    assert run_sweep(small(out), workers=0, progress="none").complete
    same_rows(load_results(out), reference)


def test_the_lock_of_a_killed_client_is_released(tmp_path: Path, reference: Any) -> None:
    """Another process holds the folder: refused; once it is killed (-9), the run goes on."""
    out = tmp_path / "out"
    code = (
        "import sys, time\n"
        "from pathlib import Path\n"
        "from csmisspec_theory.sweeps.storage import lock_folder\n"
        "with lock_folder(Path(sys.argv[1])):\n"
        "    print('locked', flush=True)\n"
        "    time.sleep(120)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(out)], stdout=subprocess.PIPE,
                            text=True)  # fmt: skip
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "locked"
        result = CliRunner().invoke(sweep, [str(_toml(out)), "--workers", "0"])
        assert result.exit_code == 1
        assert result.output.startswith("Error: ")
        assert result.output.count("\n") == 1
        assert f"pid {proc.pid} on " in result.output
    finally:
        proc.kill()
        proc.wait()
        if proc.stdout is not None:
            proc.stdout.close()
    assert run_sweep(small(out), workers=0, progress="none").complete
    same_rows(load_results(out), reference)


# --------------------------------------------------------------------------------------------
# write errors name the folder


def test_over_the_file_size_limit_names_the_folder(tmp_path: Path) -> None:
    """``ulimit -f`` (EFBIG): the error names the output folder and the limit, not a temp file."""
    code = (
        "import resource, sys\n"
        "from csmisspec_theory.errors import CsMisspecError\n"
        "from csmisspec_theory.sweeps import SweepConfig, run_sweep\n"
        "c = SweepConfig(worlds=(0,), classes=('A1',), ks=(12,), tuples=6, tuples_per_task=6,\n"
        "                output=sys.argv[1])\n"
        f"resource.setrlimit(resource.RLIMIT_FSIZE, (3000, {resource.RLIM_INFINITY}))\n"
        "try:\n"
        "    run_sweep(c, workers=0, progress='none')\n"
        "except CsMisspecError as exc:\n"
        "    sys.stderr.write(str(exc))\n"
    )
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True,
                          text=True, timeout=120)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert done.stderr.startswith(
        f"cannot write the sweep's results into {str(out)!r}: File too large (a file would "
    )
    assert "ulimit -f" in done.stderr
    assert ".tmp" not in done.stderr
    assert not list(out.rglob("*.tmp"))


def test_a_failed_write_names_the_folder_not_the_temporary_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """What a read-only folder gives (simulated: root may write anywhere)."""

    def refuse(table: Any, where: Any, **kw: Any) -> None:
        raise PermissionError(13, "Permission denied", str(where))

    monkeypatch.setattr(pq, "write_table", refuse)
    out = tmp_path / "out"
    with pytest.raises(InvalidArgumentError) as info:
        run_sweep(small(out), workers=0, progress="none")
    text = str(info.value)
    assert text.startswith(f"cannot write the sweep's results into {str(out)!r}: Permission")
    assert ".tmp" not in text
    assert "part-" not in text
    assert not list(out.rglob("*.tmp"))


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes anywhere")
def test_a_read_only_folder_names_the_folder(tmp_path: Path) -> None:
    out = tmp_path / "out"
    out.mkdir()
    out.chmod(0o555)
    try:
        with pytest.raises(InvalidArgumentError, match=f"into {str(out)!r}: Permission denied"):
            run_sweep(small(out), workers=0, progress="none")
    finally:
        out.chmod(0o755)


# --------------------------------------------------------------------------------------------
# config edge cases and size bounds


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "the config is empty"),
        ("# nothing\n[grid]\n[sweep]\n", "the config is empty"),
        ("[grid]\nbeta = " + "[" * 500 + "1.0" + "]" * 500 + "\n", "nested too deeply"),
        ("[grid]\nworld = ['missing.csv']\n", r"grid.world\[0\]: cannot read lava file"),
        ("[grid]\nworld = ['.']\n", r"grid.world\[0\]: cannot read lava file"),
        ("[grid]\nk = [1000000]\n", f"the limit is K = {MAX_SWEEP_K:,}"),
    ],
)
def test_config_edge_cases_are_refused_when_loaded(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "sweep.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InvalidArgumentError, match=message) as info:
        load_config(path)
    assert str(info.value).startswith(f"{path}: ")
    assert "\n" not in str(info.value)
    result = CliRunner().invoke(sweep, [str(path), "--workers", "0"])
    assert (result.exit_code, result.output.count("\n")) == (1, 1)
    assert sorted(tmp_path.iterdir()) == [path]


def test_the_k_limit_names_the_estimate_and_is_fast(tmp_path: Path) -> None:
    path = tmp_path / "sweep.toml"
    path.write_text("[grid]\nworld = [0]\nk = [1000000]\n")
    t0 = time.perf_counter()
    with pytest.raises(InvalidArgumentError, match=r"K = 1,000,000 needs ~200 s or more"):
        load_config(path)
    assert time.perf_counter() - t0 < 1.0
    assert SweepConfig(ks=(MAX_SWEEP_K,), output="o").ks == (MAX_SWEEP_K,)


def test_a_byte_order_mark_is_accepted(tmp_path: Path) -> None:
    body = '[grid]\nworld = [0]\nclass = ["A1"]\nk = [12]\n'
    plain, bom = tmp_path / "plain.toml", tmp_path / "bom.toml"
    plain.write_text(body, encoding="utf-8")
    bom.write_text(body, encoding="utf-8-sig")
    assert bom.read_bytes().startswith(b"\xef\xbb\xbf")
    assert load_config(bom) == load_config(plain)


def test_result_masks_refuse_what_they_cannot_hold_before_allocating() -> None:
    rows = {"robot": ["0 1"] * 10**5, "human": ["1"] * 10**5}
    t0 = time.perf_counter()
    with pytest.raises(InvalidArgumentError, match=r"need ~186.3 GiB of masks; the limit is 1 GiB"):
        result_masks(rows, 10**6)
    assert time.perf_counter() - t0 < 5.0
    # One byte over the limit (2 · P · n bytes) is refused; a sweep-sized call is not.
    over = {"robot": ["0"] * 1024, "human": ["0"] * 1024}
    with pytest.raises(InvalidArgumentError, match="the limit is 1 GiB"):
        result_masks(over, MAX_MASK_BYTES // 2048 + 1)
    r, h = result_masks({"robot": ["0 8"] * 10**5, "human": ["8"] * 10**5}, 9)
    assert r.shape == h.shape == (10**5, 9)
    assert r[:, [0, 8]].all()
    assert h.sum() == 10**5


# --------------------------------------------------------------------------------------------
# seeds: chunks of a cell draw different tuples


def _tuples(spec: Any) -> list[tuple[str, str]]:
    cols = compute_task(spec)
    return list(zip(cols["robot"], cols["human"], strict=True))


@given(
    world=st.integers(0, 3),
    cls=st.sampled_from(["A1", "A3", "B3"]),
    seed=st.integers(0, 3),
    chunks=st.lists(st.integers(0, 5), min_size=2, max_size=2, unique=True),
)
def test_two_chunks_of_one_cell_do_not_draw_the_same_tuples(
    world: int, cls: str, seed: int, chunks: list[int]
) -> None:
    """A task's seed includes its chunk index: two chunks of one cell are different draws (with
    the chunk index left out, every chunk of a cell would repeat the first one's tuples)."""
    config = SweepConfig(worlds=(world,), classes=(cls,), ks=(72,), seeds=(seed,), tuples=24,
                         tuples_per_task=4, output="o")  # fmt: skip
    specs = plan_tasks(config)
    assert [s.chunk for s in specs] == list(range(6))
    a, b = (_tuples(specs[c]) for c in chunks)
    assert set(a) != set(b)
    assert specs[chunks[0]].entropy() != specs[chunks[1]].entropy()


def test_chunks_and_seeds_do_not_alias() -> None:
    """Chunk 1 of seed 0 is not chunk 0 of seed 1 (a seed + chunk key would alias them)."""
    config = SweepConfig(worlds=(0,), classes=("A3",), ks=(72,), seeds=(0, 1), tuples=8,
                         tuples_per_task=4, output="o")  # fmt: skip
    by = {(s.seed, s.chunk): s for s in plan_tasks(config)}
    assert set(_tuples(by[0, 1])) != set(_tuples(by[1, 0]))
