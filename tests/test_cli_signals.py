"""The command line in a real process: SIGTERM and SIGINT leave nothing behind; piped progress."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ENV = {**os.environ, "MPLBACKEND": "Agg"}


def _start(out: Path, *extra: str) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "csmisspec_theory", "reproduce", "--out", str(out), *extra]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_mid_run_leaves_no_partial_output(tmp_path: Path, sig: signal.Signals) -> None:
    out = tmp_path / "results"
    proc = _start(out, "--samples", "4000")  # long enough to be caught mid-run
    deadline = time.monotonic() + 60
    while not any(p.name.startswith(".results.partial-") for p in tmp_path.iterdir()):
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the run never started staging"
        time.sleep(0.02)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode != 0
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []  # neither a partial folder nor a results folder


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
