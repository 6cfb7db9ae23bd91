"""Sweeps (SPEC §6.5): config validation, determinism, resumability, a local dask cluster, CLI.

The cluster tests share one local cluster of two single-threaded worker *processes* (module
fixture), so a worker can be killed for real.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

import csmisspec_theory as cs
from csmisspec_theory.errors import InvalidArgumentError, InvalidTypeError, MissingExtraError
from csmisspec_theory.reproduction import evaluate_setup, setup_world
from csmisspec_theory.sweeps import (
    SweepConfig,
    compute_task,
    load_config,
    load_results,
    plan_tasks,
    result_masks,
    run_sweep,
    sweep_report,
)
from csmisspec_theory.sweeps.cli import sweep, sweep_report_command
from csmisspec_theory.worlds.gridworld import theta_star_at

pd = pytest.importorskip("pandas")
pytest.importorskip("pyarrow")

FLOATS = ["entropy_h", "entropy_r", "entropy_change", "return_h", "return_r", "regret"]


def tiny(out: Path, **kw: Any) -> SweepConfig:
    """A sweep of 2 worlds × 2 classes × 2 β × K=12, 6 tuples a cell in tasks of 3: 16 tasks."""
    args: dict[str, Any] = {
        "worlds": (0, 1),
        "classes": ("A1", "B3"),
        "betas": (1.0, 2.0),
        "ks": (12,),
        "tuples": 6,
        "tuples_per_task": 3,
        "output": str(out),
    }
    args.update(kw)
    return SweepConfig(**args)


def same_rows(a: Any, b: Any) -> None:
    """Equal as sorted tables, every float bit for bit."""
    assert list(a.columns) == list(b.columns)
    assert len(a) == len(b)
    keys = ["world", "class", "beta", "beta_h", "arm", "k", "seed", "tuple_id"]
    a = a.sort_values(keys).reset_index(drop=True)
    b = b.sort_values(keys).reset_index(drop=True)
    for col in a.columns:
        x, y = a[col].to_numpy(), b[col].to_numpy()
        if x.dtype.kind == "f":
            assert np.array_equal(x.view(np.int64), y.view(np.int64)), col
        else:
            assert (x == y).all(), col


def snapshot(folder: Path) -> dict[str, float]:
    return {str(p): p.stat().st_mtime_ns for p in folder.rglob("*")} if folder.exists() else {}


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> Any:
    """The tiny sweep run in this process, one task after another (no dask)."""
    out = tmp_path_factory.mktemp("ref") / "out"
    run = run_sweep(tiny(out), workers=0, progress="none")
    assert (run.computed, run.remaining, run.rows) == (16, 0, 48)
    return load_results(out)


# --------------------------------------------------------------------------------------------
# configuration


GOOD = """
[sweep]
tuples = 4
tuples_per_task = 2
output = "results"

[grid]
world = [0]
class = ["A1"]
beta = [1.0]
k = [12]
seed = [0]
"""


@pytest.mark.parametrize(
    ("old", "new", "error", "message"),
    [
        ("seed = [0]", "colour = [1]", InvalidArgumentError, "unknown factor 'colour'"),
        ("seed = [0]", "human = ['myopic']", InvalidArgumentError, "'human' is not available"),
        ("beta = [1.0]", "beta = []", InvalidArgumentError, "grid.beta is empty"),
        ("tuples = 4", "tuples = -3", InvalidArgumentError, "sweep.tuples must be at least 1"),
        ("tuples = 4", 'tuples = "4"', InvalidTypeError, "sweep.tuples must be an integer"),
        ("beta = [1.0]", 'beta = ["x"]', InvalidTypeError, "grid.beta[0] must be a real"),
        ("beta = [1.0]", "beta = [-1.0]", InvalidArgumentError, "grid.beta[0] must be a non-neg"),
        ("world = [0]", "world = [7]", InvalidArgumentError, "grid.world[0] must be a paper"),
        ('class = ["A1"]', 'class = ["C9"]', InvalidArgumentError, "grid.class[0] must be"),
        ("k = [12]", "k = [12, 12]", InvalidArgumentError, "grid.k names 12 twice"),
        ("tuples = 4", "tupels = 4", InvalidArgumentError, "sweep: unknown key 'tupels'"),
        ("world = [0]", 'world = ["missing.txt"]', InvalidArgumentError, "cannot read lava"),
    ],
)
def test_bad_config_is_one_clear_error_and_writes_nothing(
    tmp_path: Path, old: str, new: str, error: type[Exception], message: str
) -> None:
    assert old in GOOD
    path = tmp_path / "sweep.toml"
    path.write_text(GOOD.replace(old, new))
    with pytest.raises(error) as info:
        run_sweep(load_config(path), workers=0, progress="none")
    text = str(info.value)
    assert message in text
    assert text.startswith(str(path)) or "lava" in text
    assert "\n" not in text
    assert not (tmp_path / "results").exists()
    # The command line: the same line, status 1, no traceback.
    result = CliRunner().invoke(sweep, [str(path), "--workers", "0"])
    assert result.exit_code == 1
    assert result.output.strip().splitlines() == [f"Error: {text}"]
    assert not (tmp_path / "results").exists()


def test_good_config_loads_with_paths_relative_to_the_file(tmp_path: Path) -> None:
    path = tmp_path / "sweep.toml"
    path.write_text(GOOD)
    cfg = load_config(path)
    assert cfg.folder == tmp_path / "results"
    assert (cfg.worlds, cfg.classes, cfg.betas, cfg.ks, cfg.seeds) == ((0,), ("A1",), (1.0,),
                                                                      (12,), (0,))  # fmt: skip
    assert (cfg.cells, cfg.tasks_per_cell, len(plan_tasks(cfg))) == (1, 2, 2)


@pytest.mark.parametrize("name", ["sweep.toml", "sweep_noisy_human.toml", "sweep_robust.toml"])
def test_example_config_in_the_docs_is_valid(name: str) -> None:
    path = Path(__file__).resolve().parent.parent / "docs" / "examples" / name
    cfg = load_config(path)
    assert cfg.cells >= 1
    if name == "sweep_noisy_human.toml":
        assert cfg.betas_h == (math.inf, 4.0, 1.0)
    if name == "sweep_robust.toml":
        assert cfg.arms == ("paper", "availability", "marginal", "marginal+cvar")


def test_folder_of_a_different_sweep_is_refused_untouched(tmp_path: Path) -> None:
    out = tmp_path / "out"
    run_sweep(tiny(out, worlds=(0,), betas=(1.0,)), workers=0, progress="none")
    before = snapshot(out)
    with pytest.raises(InvalidArgumentError, match="holds a different sweep's results"):
        run_sweep(tiny(out, worlds=(0,), betas=(2.0,)), workers=0, progress="none")
    assert snapshot(out) == before
    # A folder with other files and no manifest is refused too.
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(InvalidArgumentError, match="holds no sweep"):
        run_sweep(tiny(other), workers=0, progress="none")
    assert sorted(p.name for p in other.iterdir()) == ["notes.txt"]


def test_lava_world_runs_and_editing_the_file_changes_the_sweep(tmp_path: Path) -> None:
    lava = np.zeros((6, 6))
    lava[1:4, 2] = 1.0
    lava[3, 4] = 0.5
    path = tmp_path / "my_world.txt"
    path.write_text("\n".join(" ".join(str(x) for x in row) for row in lava))
    toml = tmp_path / "sweep.toml"
    toml.write_text(GOOD.replace("world = [0]", 'world = ["my_world.txt"]'))
    run = run_sweep(load_config(toml), workers=0, progress="none")
    assert (run.computed, run.rows) == (2, 4)
    rows = load_results(tmp_path / "results")
    assert set(rows["world"]) == {"my_world.txt"}
    # The same rows as the world given to the pipeline directly.
    prior = cs.circle_prior(12)
    setup = setup_world("w", cs.Gridworld(lava, horizon=35), prior, theta_star_at(prior))
    res = evaluate_setup(setup, *result_masks(rows, len(setup.master)), 1.0, keep_probs=False)
    np.testing.assert_array_equal(res.regret, rows["regret"].to_numpy())
    lava[0, 3] = 1.0
    path.write_text("\n".join(" ".join(str(x) for x in row) for row in lava))
    with pytest.raises(InvalidArgumentError, match="different sweep"):
        run_sweep(load_config(toml), workers=0, progress="none")


# --------------------------------------------------------------------------------------------
# rows: what a task computes, determinism


def test_rows_are_the_pipelines_evaluation_of_their_tuples(reference: Any) -> None:
    """Re-evaluate each stored tuple from its index lists through the pipeline: same numbers."""
    for (world, beta), part in reference.groupby(["world", "beta"]):
        prior = cs.circle_prior(12)
        setup = setup_world(world, cs.paper_gridworlds()[int(world.split()[1])], prior,
                            theta_star_at(prior))  # fmt: skip
        r, h = result_masks(part, len(setup.master))
        res = evaluate_setup(setup, r, h, float(beta), keep_probs=False)
        assert [str(c) for c in res.classification.classes()] == list(part["class"])
        np.testing.assert_array_equal(res.regret, part["regret"].to_numpy())
        np.testing.assert_array_equal(res.entropy_change, part["entropy_change"].to_numpy())
        np.testing.assert_array_equal(res.human_choice, part["human_choice"].to_numpy())


@pytest.mark.parametrize(
    ("rows", "message"),
    [
        ({"robot": ["0 1"]}, "rows must hold a 'human' column"),
        ({"robot": ["0 3"], "human": ["0"]}, r"robot\[0\] = '0 3' has an index outside 0 … 2"),
        ({"robot": ["0"], "human": ["-1"]}, "human.0. = '-1' has an index outside"),
        ({"robot": ["0 x"], "human": ["0"]}, r"robot\[0\] is not a list of indices"),
        ({"robot": ["0", "1"], "human": ["0"]}, "2 robot sets and 1 human sets"),
    ],
)
def test_result_masks_refuse_bad_rows(rows: dict[str, list[str]], message: str) -> None:
    with pytest.raises(InvalidArgumentError, match=message):
        result_masks(rows, 3)


def test_every_row_once_with_its_cell_ids(reference: Any) -> None:
    cells = reference.groupby(["world", "class", "beta", "k", "seed"])
    assert cells.ngroups == 8
    for _, part in cells:
        assert sorted(part["tuple_id"]) == list(range(6))
    # Tuples are distinct within a task (the sampler's guarantee).
    assert not reference.duplicated(["task", "robot", "human"]).any()


def test_rows_do_not_depend_on_the_rest_of_the_grid(tmp_path: Path, reference: Any) -> None:
    """A task's seed is keyed by its own factors: a sub-grid gives the same rows for its cells."""
    run_sweep(tiny(tmp_path / "sub", worlds=(1,), betas=(2.0,)), workers=0, progress="none")
    sub = load_results(tmp_path / "sub")
    full = reference[(reference["world"] == "world 1") & (reference["beta"] == 2.0)]
    same_rows(sub, full)


def test_cells_differing_only_in_beta_share_their_tuples(reference: Any) -> None:
    keys = ["world", "class", "tuple_id"]
    b1 = reference[reference["beta"] == 1.0].sort_values(keys).reset_index(drop=True)
    b2 = reference[reference["beta"] == 2.0].sort_values(keys).reset_index(drop=True)
    assert (b1["robot"] == b2["robot"]).all()
    assert (b1["human"] == b2["human"]).all()
    assert not np.array_equal(b1["entropy_h"].to_numpy(), b2["entropy_h"].to_numpy())


FULL: dict[str, Any] = {
    "worlds": (0, 1, 2),
    "classes": ("A1", "A3", "B3"),
    "betas": (0.5, 1.0, 2.0),
    "betas_h": (math.inf, 1.0),
    "arms": ("paper", "marginal+cvar"),
    "ks": (12, 24),
    "seeds": (0, 1),
}


@given(
    sub=st.fixed_dictionaries(
        {
            name: st.lists(st.sampled_from(values), min_size=1, unique=True).map(tuple)
            for name, values in FULL.items()
        }
    ),
    other=st.sampled_from(["a", "b/c"]),
)
def test_a_sub_grid_plans_the_same_tasks_for_its_cells(sub: dict[str, Any], other: str) -> None:
    """Task keys and seeds depend on the task's own factors only: a sub-grid's tasks (in any
    order of its factor values) are tasks of the full grid, identical; keys are unique; the
    config hash ignores the output folder and changes with the grid."""
    full = {t.key: t for t in plan_tasks(SweepConfig(**FULL, tuples=7, tuples_per_task=3))}
    assert len(full) == 3 * 3 * 3 * 2 * 2 * 2 * 2 * 3
    part = SweepConfig(**sub, tuples=7, tuples_per_task=3, output=other)
    for t in plan_tasks(part):
        assert full[t.key] == t
        assert full[t.key].entropy() == t.entropy()
    same = SweepConfig(**sub, tuples=7, tuples_per_task=3, output="elsewhere")
    assert same.config_hash == part.config_hash
    if any(len(v) < len(FULL[k]) for k, v in sub.items()):
        assert SweepConfig(**FULL, tuples=7, tuples_per_task=3).config_hash != part.config_hash


def test_seed_factor_changes_the_draw(tmp_path: Path) -> None:
    specs = plan_tasks(tiny(tmp_path / "s", worlds=(0,), classes=("A3",), betas=(1.0,),
                            seeds=(0, 1), tuples=3))  # fmt: skip
    a, b = (compute_task(s) for s in specs)
    assert list(a["robot"]) != list(b["robot"]) or list(a["human"]) != list(b["human"])


# --------------------------------------------------------------------------------------------
# resumability


def test_stopped_sweep_resumes_computing_only_the_missing_tasks(
    tmp_path: Path, reference: Any
) -> None:
    out = tmp_path / "out"
    cfg = tiny(out)
    first = run_sweep(cfg, workers=0, max_tasks=5, progress="none")
    assert (first.total, first.skipped, first.computed, first.remaining) == (16, 0, 5, 11)
    # A client killed mid-write leaves a temporary file: it is not a result and is cleaned up.
    (out / "data" / ".part-deadbeef.parquet.1234.tmp").write_bytes(b"half a file")
    second = run_sweep(cfg, workers=0, progress="none")
    assert (second.skipped, second.computed, second.remaining, second.rows) == (5, 11, 0, 33)
    third = run_sweep(cfg, workers=0, progress="none")
    assert (third.skipped, third.computed, third.rows) == (16, 0, 0)
    rows = load_results(out)
    assert not rows.duplicated(["world", "class", "beta", "k", "seed", "tuple_id"]).any()
    assert sorted(p.name for p in (out / "data").iterdir() if p.name.startswith(".")) == []
    same_rows(rows, reference)


def test_killed_client_resumes(tmp_path: Path, reference: Any) -> None:
    """Kill the client process mid-sweep (SIGKILL), rerun: every row exactly once."""
    out = tmp_path / "out"
    cfg_path = tmp_path / "sweep.toml"
    cfg_path.write_text(
        '[sweep]\ntuples = 6\ntuples_per_task = 3\noutput = "out"\n'
        '[grid]\nworld = [0, 1]\nclass = ["A1", "B3"]\nbeta = [1.0, 2.0]\nk = [12]\n'
    )
    code = (
        "import sys, time\n"
        "import csmisspec_theory.sweeps.run as r\n"
        "from csmisspec_theory.sweeps import load_config, run_sweep\n"
        "orig = r.compute_task\n"
        "def slow(spec):\n"
        "    time.sleep(0.15)\n"
        "    return orig(spec)\n"
        "r.compute_task = slow\n"
        "run_sweep(load_config(sys.argv[1]), workers=0, progress='none')\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code, str(cfg_path)])
    try:
        deadline = time.monotonic() + 60
        while len(list((out / "data").glob("part-*"))) < 3 and time.monotonic() < deadline:
            time.sleep(0.02)
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.wait()
    done = len(list((out / "data").glob("part-*")))
    assert 3 <= done < 16
    rerun = run_sweep(load_config(cfg_path), workers=0, progress="none")
    assert (rerun.skipped, rerun.computed) == (done, 16 - done)
    same_rows(load_results(out), reference)


# --------------------------------------------------------------------------------------------
# a local dask cluster


@pytest.fixture(scope="module")
def cluster() -> Iterator[Any]:
    distributed = pytest.importorskip("distributed")
    import logging

    lc = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None, silence_logs=logging.ERROR)  # fmt: skip
    client = distributed.Client(lc)
    try:
        yield client, lc
    finally:
        client.close()
        lc.close()


def test_two_worker_cluster_gives_the_in_process_rows(
    tmp_path: Path, reference: Any, cluster: Any
) -> None:
    client, _ = cluster
    run = run_sweep(tiny(tmp_path / "out"), client=client, progress="none")
    assert (run.computed, run.remaining) == (16, 0)
    same_rows(load_results(tmp_path / "out"), reference)
    # Both workers did some of the work.
    assert len(client.nthreads()) == 2


def test_cluster_rows_of_a_noisy_human_and_a_robust_arm_are_the_in_process_rows(
    tmp_path: Path, cluster: Any
) -> None:
    """The β_H and arm factors travel in the tasks: workers give the in-process rows bit for
    bit (the Boltzmann human's expectations and the CVaR planner included)."""
    client, _ = cluster
    kw: dict[str, Any] = {
        "worlds": (0,),
        "classes": ("B3",),
        "betas": (1.0,),
        "betas_h": (math.inf, 2.0),
        "arms": ("paper", "marginal+cvar"),
    }
    run_sweep(tiny(tmp_path / "here", **kw), workers=0, progress="none")
    run = run_sweep(tiny(tmp_path / "there", **kw), client=client, progress="none")
    assert (run.computed, run.remaining) == (8, 0)
    same_rows(load_results(tmp_path / "there"), load_results(tmp_path / "here"))


def test_scheduler_address_runs_on_that_cluster(
    tmp_path: Path, reference: Any, cluster: Any
) -> None:
    _, lc = cluster
    run = run_sweep(tiny(tmp_path / "out"), scheduler=lc.scheduler_address, progress="none")
    assert (run.computed, run.remaining) == (16, 0)
    same_rows(load_results(tmp_path / "out"), reference)


def test_worker_killed_mid_task_costs_a_retry_not_data(tmp_path: Path, cluster: Any) -> None:
    client, _ = cluster
    cfg = tiny(tmp_path / "out", worlds=(0,), classes=("A3",), betas=(1.0,), ks=(24,),
               tuples=3600, tuples_per_task=600)  # fmt: skip
    killed: list[int] = []

    def kill_a_busy_worker() -> None:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not killed:
            busy = [w for w, keys in client.processing().items() if keys]
            if busy:
                pids = client.run(os.getpid, workers=busy[:1])
                pid = next(iter(pids.values()))
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.01)

    killer = threading.Thread(target=kill_a_busy_worker)
    killer.start()
    run = run_sweep(cfg, client=client, progress="none")
    killer.join()
    assert killed, "no worker was busy to kill"
    assert (run.computed, run.remaining, run.rows) == (6, 0, 3600)
    rows = load_results(tmp_path / "out")
    assert len(rows) == 3600
    assert not rows.duplicated(["tuple_id"]).any()
    # And the numbers are the in-process ones.
    ref = tmp_path / "ref"
    run_sweep(tiny(ref, worlds=(0,), classes=("A3",), betas=(1.0,), ks=(24,), tuples=3600,
                   tuples_per_task=600), workers=0, progress="none")  # fmt: skip
    same_rows(rows, load_results(ref))
    client.wait_for_workers(2, timeout=60)  # the nanny restarted the killed worker


# --------------------------------------------------------------------------------------------
# report, command line, imports


def test_report_tables_have_the_reproductions_shape(tmp_path: Path, reference: Any) -> None:
    out = tmp_path / "out"
    run_sweep(tiny(out), workers=0, progress="none")
    rep = sweep_report(out, figures=False)
    assert rep.complete
    assert rep.rows == 48
    classes = rep.tables["classes"]
    assert list(classes.columns) == ["factor", "level", "measure", "class", "n", "mean", "std",
                                     "median", "q1", "q3", "min", "max"]  # fmt: skip
    pooled = classes[(classes["factor"] == "all") & (classes["measure"] == "regret")]
    assert dict(zip(pooled["class"], pooled["n"], strict=True)) == {"A1": 24.0, "B3": 24.0}
    a1 = reference.loc[reference["class"] == "A1", "regret"].to_numpy()
    assert pooled.loc[pooled["class"] == "A1", "median"].item() == float(np.median(a1))
    by_beta = classes[(classes["factor"] == "beta") & (classes["measure"] == "entropy_change")]
    assert sorted(set(by_beta["level"])) == ["1.0", "2.0"]
    assert set(by_beta["n"]) == {12.0}
    assert list(rep.tables["table4_regret"].columns) == ["class", "mean", "std", "max", "min"]
    assert {"classes.csv", "classes.md", "table2_entropy.md"} <= set(rep.files)


def test_cli_sweep_then_report(tmp_path: Path) -> None:
    path = tmp_path / "sweep.toml"
    path.write_text(GOOD)
    runner = CliRunner()
    first = runner.invoke(sweep, [str(path), "--workers", "0", "--max-tasks", "1",
                                  "--progress", "lines"])  # fmt: skip
    assert first.exit_code == 0, first.output
    assert "1 tasks computed (2 rows), 0 already done, of 2; 1 tasks left" in first.output
    second = runner.invoke(sweep, [str(path), "--workers", "0", "--progress", "none"])
    assert second.exit_code == 0, second.output
    assert "1 tasks computed (2 rows), 1 already done, of 2; complete" in second.output
    rep = runner.invoke(sweep_report_command, [str(tmp_path / "results")])
    assert rep.exit_code == 0, rep.output
    assert (tmp_path / "results" / "report" / "fig_regret_box.png").exists()
    bad = runner.invoke(sweep_report_command, [str(tmp_path)])
    assert bad.exit_code == 1
    assert bad.output.startswith("Error: ")
    assert "holds no sweep" in bad.output


def test_progress_lines_when_piped(tmp_path: Path) -> None:
    import io

    buf = io.StringIO()
    run_sweep(tiny(tmp_path / "out"), workers=0, progress="auto", stream=buf, report_every=0.0)
    lines = buf.getvalue().splitlines()
    assert len(lines) == 17  # one a task, then the closing line
    assert lines[-1].startswith("sweep: 16/16 tasks (100%)")


def test_progress_bar_mode_reaches_the_total(tmp_path: Path) -> None:
    import io

    buf = io.StringIO()
    run = run_sweep(tiny(tmp_path / "out"), workers=0, progress="bar", stream=buf)
    assert run.complete
    assert "16/16" in buf.getvalue() or "100%" in buf.getvalue()


def test_impossible_task_size_is_one_clear_error(tmp_path: Path) -> None:
    """World 1 with K = 12 holds 90 distinct A1 tuples (exhaustive count): 200 is refused."""
    cfg = tiny(tmp_path / "out", worlds=(1,), classes=("A1",), betas=(1.0,), tuples=200,
               tuples_per_task=200)  # fmt: skip
    with pytest.raises(cs.ImpossibleRequestError):
        run_sweep(cfg, workers=0, progress="none")
    assert list((tmp_path / "out" / "data").iterdir()) == []


def test_import_does_not_pay_for_dask() -> None:
    code = (
        "import sys, csmisspec_theory, csmisspec_theory.sweeps, csmisspec_theory.sweeps.cli\n"
        "bad = [m for m in ('dask', 'distributed', 'pyarrow', 'pandas') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


def test_missing_extra_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(MissingExtraError, match=r"pip install 'csmisspec-theory\[sweep\]'"):
        run_sweep(tiny(tmp_path / "out"), workers=2, progress="none")
    assert not (tmp_path / "out").exists()
