"""The command line in a real process: SIGTERM and SIGINT leave nothing behind; piped progress.

Commands start through ``_csmisspec_cli`` (what the installed ``csmisspec`` runs), whose signal
handlers are in place before the package is imported.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ENV = {**os.environ, "MPLBACKEND": "Agg"}


def _command(*args: str) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "_csmisspec_cli", *args]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)


def _start(out: Path, *extra: str) -> subprocess.Popen[str]:
    return _command("reproduce", "--out", str(out), *extra)


def _wait_for_staging(proc: subprocess.Popen[str], folder: Path, out: Path) -> None:
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(f".{out.name}.partial-") for p in folder.iterdir()):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the run never started staging"
        time.sleep(0.02)


def _assert_one_line_and_nothing_left(proc: subprocess.Popen[str], folder: Path) -> None:
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) <= 1, err
    assert list(folder.iterdir()) == []  # no partial folder, no lock, no output folder


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_mid_run_leaves_no_partial_output(tmp_path: Path, sig: signal.Signals) -> None:
    out = tmp_path / "results"
    proc = _start(out, "--samples", "4000")  # long enough to be caught mid-run
    _wait_for_staging(proc, tmp_path, out)
    proc.send_signal(sig)
    _assert_one_line_and_nothing_left(proc, tmp_path)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_mid_experiment_leaves_no_partial_output(
    tmp_path: Path, sig: signal.Signals
) -> None:
    out = tmp_path / "biases"
    proc = _command("experiment", "biases", "--smoke", "--out", str(out))
    _wait_for_staging(proc, tmp_path, out)
    proc.send_signal(sig)
    _assert_one_line_and_nothing_left(proc, tmp_path)


@pytest.mark.parametrize(
    ("sig", "module"),
    [
        (signal.SIGINT, "numpy"),  # while the package is being imported
        (signal.SIGINT, "click"),  # while the command line is being imported
        (signal.SIGINT, "csmisspec_theory.models.robust"),  # while the experiment loads
        (signal.SIGTERM, "numpy"),
        (signal.SIGTERM, "csmisspec_theory.models.robust"),
    ],
    ids=lambda v: getattr(v, "name", v),
)
def test_a_signal_during_start_up_is_one_line(
    tmp_path: Path, sig: signal.Signals, module: str
) -> None:
    # -X importtime reports each import as it finishes: the signal is sent when `module` has
    # been imported, i.e. in the middle of the import that needed it (deterministic, unlike a
    # delay, which may land in the interpreter's own initialisation).
    out = tmp_path / "robust"
    cmd = [sys.executable, "-X", "importtime", "-m", "_csmisspec_cli", "experiment",
           "robust-inference", "--smoke", "--out", str(out)]  # fmt: skip
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    assert proc.stderr is not None
    for line in proc.stderr:
        if line.startswith("import time:") and line.rsplit("|", 1)[-1].strip() == module:
            break
    else:
        pytest.fail(f"{module} was never imported")
    proc.send_signal(sig)
    _, rest = proc.communicate(timeout=60)
    err = "".join(line for line in rest.splitlines(True) if not line.startswith("import time:"))
    assert proc.returncode == 128 + sig, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert list(tmp_path.iterdir()) == []


def test_a_run_killed_by_sigkill_is_cleaned_up_by_the_next_run(tmp_path: Path) -> None:
    out = tmp_path / "results"
    proc = _start(out, "--samples", "4000")
    _wait_for_staging(proc, tmp_path, out)
    proc.kill()  # no clean-up can run: the staging folder and the lock file stay
    proc.communicate(timeout=60)
    assert sorted(p.name.split("-")[0] for p in tmp_path.iterdir()) == [
        ".results.lock", ".results.partial",
    ]  # fmt: skip
    again = _start(out, "--smoke", "--no-figures")
    _, err = again.communicate(timeout=120)
    assert again.returncode == 0, err
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


def test_a_second_writer_into_the_same_folder_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "results"
    first = _start(out, "--samples", "4000")
    try:
        _wait_for_staging(first, tmp_path, out)
        second = _start(out, "--smoke", "--no-figures")
        _, err = second.communicate(timeout=120)
        assert second.returncode == 1
        assert err.count("\n") == 1
        assert f"another run (PID {first.pid}) is writing into the output folder" in err
        assert str(out) in err
    finally:
        first.kill()
        first.communicate(timeout=60)


def test_piped_progress_names_each_stage(tmp_path: Path) -> None:
    proc = _start(tmp_path / "r", "--smoke", "--no-figures")
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    lines = [line for line in err.splitlines() if line.startswith("[")]
    assert [line.split("] ")[1].rsplit(" done", 1)[0] for line in lines] == [
        "master sets", "paper run", "large run", "goal bias", "exact enumeration",
        "tables and claims",
    ]  # fmt: skip


def test_a_closed_pipe_ends_quietly_with_status_0() -> None:
    cmd = (
        f"{sys.executable} -m csmisspec_theory demo | head -1 > /dev/null; exit ${{PIPESTATUS[0]}}"
    )
    proc = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, env=ENV)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""


def test_an_unwritable_output_folder_is_named_as_given(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder", encoding="utf-8")
    out = blocker / "results"  # its parent is a file: the folder cannot be made
    proc = _start(out, "--smoke", "--no-figures")
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 1
    assert err.count("\n") == 1
    assert str(out) in err
    assert "partial" not in err


def test_the_command_list_shows_whole_help_lines() -> None:
    proc = subprocess.run([sys.executable, "-m", "csmisspec_theory", "--help"], capture_output=True,
                          text=True, env=ENV, check=True)  # fmt: skip
    commands = proc.stdout.split("Commands:")[1]
    assert "..." not in commands
    assert {"demo", "experiment", "reproduce", "sweep", "sweep-report", "verify"} <= {
        line.split()[0]
        for line in commands.splitlines()
        if line.startswith("  ") and line[2] != " "
    }
