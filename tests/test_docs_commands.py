"""Every command the README, the docs' index, the tutorial and the how-tos give works as written.

Walks their fenced ``python`` and shell blocks and their inline code:

* a self-contained ``python`` block runs in a fresh interpreter (warnings as errors); blocks
  that include an example file (``--8<--``) are run by ``tests/test_docs.py``;
* a ``csmisspec …`` line parses as the command line would parse it (the command, its options,
  an experiment's own options); ``NAME``-style placeholders are filled with a real value;
* ``python experiments/NAME.py …`` names an existing script whose options parse;
* ``pip install`` names only extras that ``pyproject.toml`` defines;
* ``bash scripts/…`` and every repository path a page names exist.

Nothing here runs a long job; the whole file takes seconds.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

import click
import pytest

from csmisspec_theory.cli import main
from csmisspec_theory.experiments import NAMES, experiment_module

ROOT = Path(__file__).resolve().parents[1]
PAGES = [
    ROOT / "README.md",
    ROOT / "docs" / "index.md",
    *sorted((ROOT / "docs" / "tutorial").glob("*.md")),
    *sorted((ROOT / "docs" / "how-to").glob("*.md")),
]
EXTRAS = set(
    tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))["project"]["optional-dependencies"]
)
SHELLS = {"bash", "sh", "shell", "console"}
# Python blocks that are not self-contained, each with the reason.
NOT_SELF_CONTAINED = {
    "from csmisspec_theory.sweeps import load_results, sweep_report": "reads a sweep's results",
    "from csmisspec_theory.models import log_bayes_factor, rank_check": "continues the block above",
    "from csmisspec_theory.reproduction.compare import compare_folders": "reads a run's results",
}
# Placeholders in command lines, and a real value for each.
PLACEHOLDERS = {"NAME": "biases", "CONFIG": "docs/examples/sweep.toml", "FOLDER": "results",
                "N": "10"}  # fmt: skip
TOP_LEVEL = ("scripts/", "docs/", "experiments/", "csmisspec_theory/", "proofs/", "benchmarks/",
             "tests/")  # fmt: skip
# Paths that are not the repository's: folders commands create, a file of the reader's project.
CREATED = {"docs/examples/sweep-results", "docs/examples/sweep-noisy-human",
           "docs/reproduction/generated/", "docs/tutorial/generated/",
           "tests/test_my_learner.py"}  # fmt: skip


@dataclass(frozen=True)
class Snippet:
    page: Path
    line: int
    text: str

    def __str__(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}: {self.text.splitlines()[0][:70]}"


def _blocks(lang: set[str]) -> list[Snippet]:
    out = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for m in re.finditer(r"^```(\w*)[^\n]*\n(.*?)^```", text, flags=re.S | re.M):
            if m.group(1) in lang:
                out.append(Snippet(page, text.count("\n", 0, m.start()) + 2, m.group(2)))
    return out


def _command_lines() -> list[Snippet]:
    """Shell lines of fenced blocks and inline code spans that are commands."""
    out = []
    for block in _blocks(SHELLS):
        for i, line in enumerate(block.text.splitlines()):
            line = line.removeprefix("$ ").split(" #")[0].strip()
            if line and not line.startswith("#"):
                out.append(Snippet(block.page, block.line + i, line))
    starts = ("csmisspec ", "pip install", "bash scripts/", "python experiments/", ".venv/bin/")
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for m in re.finditer(r"`([^`\n]+)`", text):
            if m.group(1).startswith(starts) or m.group(1) == "csmisspec experiment":
                out.append(Snippet(page, text.count("\n", 0, m.start()) + 1, m.group(1)))
    return out


def _words(line: str) -> list[str]:
    """The line's words after environment assignments and a ``.venv/bin/`` prefix."""
    words = shlex.split(line.split(" && ")[0])
    while words and re.fullmatch(r"[A-Z_]+=.*", words[0]):
        words = words[1:]
    if words:
        words[0] = words[0].removeprefix(".venv/bin/")
    return words


def _fill(words: list[str]) -> list[str]:
    """Placeholders replaced; optional ``[--option VALUE]`` parts and ``[OPTIONS]`` dropped."""
    text = " ".join(words)
    text = re.sub(r"\[(--[a-z-]+)( [A-Z]+)?\]", "", text).replace("[OPTIONS]", "")
    words = [PLACEHOLDERS.get(w, w) for w in text.split()]
    return [w.replace("NAME", "biases") if "/" in w else w for w in words]


def _parse_csmisspec(args: list[str]) -> None:
    """Parse ``csmisspec ARGS`` as click would, without running the command."""
    if not args or args[0].startswith("-"):  # the group's own --help, --version
        assert set(args) <= {"--help", "-h", "--version"}, args
        return
    ctx = click.Context(main, info_name="csmisspec")
    command = main.get_command(ctx, args[0])
    assert command is not None, f"no command {args[0]!r}"
    if "--help" in args[1:]:
        return
    with command.make_context(args[0], args[1:], parent=ctx) as inner:
        if args[0] == "experiment" and inner.params["name"] is not None:
            parser = experiment_module(inner.params["name"]).parser()
            _parse_argparse(parser, list(inner.params["args"]))


def _parse_argparse(parser: object, args: list[str]) -> None:
    try:
        parser.parse_args(args)  # type: ignore[attr-defined]
    except SystemExit as exc:  # argparse's way to refuse
        pytest.fail(f"the options {args} do not parse (exit {exc.code})")


COMMANDS = _command_lines()


@pytest.mark.parametrize("snippet", COMMANDS, ids=str)
def test_a_command_line_works_as_written(snippet: Snippet) -> None:
    words = _words(snippet.text)
    program, args = words[0], _fill(words[1:])
    if program == "csmisspec":
        try:
            _parse_csmisspec(args)
        except click.ClickException as exc:
            pytest.fail(f"{snippet}: {exc.format_message()}")
    elif program == "python" and args and args[0].startswith("experiments/"):
        script = ROOT / args[0]
        assert script.is_file(), f"{snippet}: no such script"
        stem = script.stem.replace("_", "-")
        if stem in NAMES:
            _parse_argparse(experiment_module(stem).parser(), args[1:])
        else:  # a repository-only script (experiments/sensitivity.py): its own --help runs
            done = subprocess.run(
                [sys.executable, str(script), "--help"], capture_output=True, text=True, cwd=ROOT
            )
            assert done.returncode == 0, f"{snippet}: {done.stderr.strip()[-300:]}"
    elif program in ("pip", "python") and "install" in args:
        for requirement in args[args.index("install") + 1 :]:
            match = re.search(r"\[([a-z,]+)\]", requirement)
            for extra in match.group(1).split(",") if match else ():
                assert extra in EXTRAS, f"{snippet}: no extra {extra!r} in pyproject.toml"
    elif program == "bash":
        assert (ROOT / args[0]).is_file(), f"{snippet}: no such script"
        if args[0] == "scripts/reproduce":  # its options are `csmisspec reproduce`'s
            _parse_csmisspec(["reproduce", *args[1:]])
    for word in args:
        if word.startswith(TOP_LEVEL) and word not in CREATED:
            assert (ROOT / word).exists(), f"{snippet}: no such path {word}"


def test_the_walk_sees_the_commands_that_matter() -> None:
    seen = {" ".join(_words(s.text)[:2]) for s in COMMANDS}
    assert {"bash scripts/reproduce", "bash scripts/test", "csmisspec experiment",
            "csmisspec reproduce", "pip install"} <= seen  # fmt: skip
    assert {n for s in COMMANDS for n in NAMES if n in s.text} >= {"goal-bias"}


def test_every_path_a_page_names_exists() -> None:
    missing = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        for m in re.finditer(r"`((?:" + "|".join(TOP_LEVEL) + r")[\w./-]*)`", text):
            path = m.group(1)
            if path not in CREATED and "NAME" not in path and not (ROOT / path).exists():
                missing.append(f"{page.relative_to(ROOT)}: {path}")
    assert missing == []


PYTHON = [b for b in _blocks({"python", "py"}) if "--8<--" not in b.text]


@pytest.mark.parametrize("snippet", PYTHON, ids=str)
def test_a_python_block_runs(snippet: Snippet, tmp_path: Path) -> None:
    first = snippet.text.splitlines()[0]
    if first in NOT_SELF_CONTAINED:
        pytest.skip(NOT_SELF_CONTAINED[first])
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONWARNINGS="error")
    done = subprocess.run([sys.executable, "-c", snippet.text], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=120, check=False)  # fmt: skip
    assert done.returncode == 0, f"{snippet} failed:\n{done.stderr[-3000:]}"
