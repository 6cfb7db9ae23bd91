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
