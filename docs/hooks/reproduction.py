"""MkDocs hooks: generated reproduction outputs and the proof write-ups.

* ``on_pre_build``: the Reproduction page snippet-includes ``docs/reproduction/generated/``
  (``_summary.md`` and ``_claims.md``, which are ``summary.md`` and ``claims.md`` without their
  titles and with headings one level down, ``figures.md`` and the ``fig_*.png`` it shows).
  When those files are missing (a fresh clone), this hook fills the folder by running
  ``csmisspec reproduce`` (arguments from ``CSMISSPEC_DOCS_REPRODUCE_ARGS``, default none:
  the paper's full setting, a few seconds), so a plain ``mkdocs build --strict`` always builds
  from generated numbers. If the installed package has no ``reproduce`` command yet, it writes
  a notice instead; if the command exists and fails, the build fails.
  ``scripts/build_docs.sh`` always regenerates.
  ``figures.md`` is written here from the ``fig_*.png`` files unless the reproduction wrote one.
* ``on_page_markdown``: a line ``<!-- proof: NAME -->`` is replaced by ``proofs/NAME.md`` (in a
  collapsible block) when that write-up exists, otherwise by a pointer to the repository file.
"""

from __future__ import annotations

import logging
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any

from mkdocs.exceptions import PluginError

log = logging.getLogger("mkdocs.hooks.reproduction")

ROOT = Path(__file__).resolve().parents[2]
GENERATED = ROOT / "docs" / "reproduction" / "generated"
PROOFS = ROOT / "proofs"
REQUIRED = ("summary.md", "claims.md")

_PROOF = re.compile(r"^<!-- proof: (?P<name>[A-Za-z0-9_]+) -->$", re.MULTILINE)


def _write(path: Path, text: str) -> None:
    """Write only when the text changes, so ``mkdocs serve`` does not rebuild in a loop."""
    if not path.is_file() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


def _has_reproduce() -> bool:
    probe = subprocess.run(
        [sys.executable, "-m", "csmisspec_theory.cli", "reproduce", "--help"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=False,
    )
    return probe.returncode == 0


def generate(out: Path = GENERATED, args: str | None = None) -> bool:
    """Run ``csmisspec reproduce --out OUT ARGS``; return False if the command does not exist."""
    if not _has_reproduce():
        return False
    extra = shlex.split(
        args if args is not None else os.environ.get("CSMISSPEC_DOCS_REPRODUCE_ARGS", "")
    )
    out.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "csmisspec_theory.cli", "reproduce", "--out", str(out), *extra]
    log.info("generating the reproduction outputs: %s", " ".join(cmd))
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=False, env=env)
    if done.returncode != 0:
        raise PluginError(
            f"`{' '.join(cmd)}` failed with status {done.returncode}:\n{done.stderr[-4000:]}"
        )
    missing = [name for name in REQUIRED if not (out / name).is_file()]
    if missing:
        raise PluginError(f"`csmisspec reproduce` did not write {missing} into {out}")
    return True


_NOTICE = """!!! warning "Not generated in this build"

    This build found no `csmisspec reproduce` command, so the {what} could not be generated.
    Run `bash scripts/build_docs.sh` with a package that has it.
"""


CAPTIONS = {
    "fig_worlds.png": "The four randomised-experiment worlds and the goal-bias world, lava in red, "
    "with the size of each master set (the paper's Fig. 2, our seeded maps).",
    "fig_entropy_box.png": "Entropy change ΔH per class, paper run and large run; whiskers span "
    "the range, blue line the median (the paper's Fig. 4).",
    "fig_regret_box.png": "Regret per class, paper run and large run; whiskers at 1.5 IQR, "
    "outliers omitted, green line the mean (the paper's Fig. 5).",
    "fig_b2_b3_examples.png": "The B3 tuple of largest regret and its B2 counterpart "
    "⟨C_R3 ∪ C_H, C_H⟩: the human's set and choice, and the three beliefs over the θ circle "
    "(the paper's Figs. 3, 6–8).",
    "fig_goal_bias.png": "Goal bias in the fifth world: C_H (goal-ending trajectories), C_R (the "
    "master set; the robot-only trajectory in blue), the feedback and both beliefs (the paper's "
    "Figs. 9–10).",
}
"""What each figure of the reproduction shows (its caption on the Reproduction page)."""


def _write_figures_index(out: Path) -> None:
    """List every ``fig_*.png`` as a figure, unless the reproduction wrote ``figures.md``."""
    index = out / "figures.md"
    marker = "<!-- written by docs/hooks/reproduction.py -->"
    if index.is_file() and marker not in index.read_text(encoding="utf-8"):
        return
    figures = sorted(out.glob("fig_*.png"))
    lines = [marker, ""]
    if not figures:
        lines.append("*No figures were generated in this build.*")
    for fig in figures:
        title = fig.stem.removeprefix("fig_").replace("_", " ")
        caption = CAPTIONS.get(fig.name, title.capitalize() + ".")
        lines += [
            "<figure markdown>",
            f"  ![{title}](generated/{fig.name})",
            f"  <figcaption>{caption}</figcaption>",
            "</figure>",
            "",
        ]
    _write(index, "\n".join(lines) + "\n")


TUTORIAL_GENERATED = ROOT / "docs" / "tutorial" / "generated"


def run_tutorial_example(out: Path = TUTORIAL_GENERATED) -> None:
    """Run ``docs/examples/gridworld_tuple.py`` in ``out``: its printout and its figure.

    Writes ``gridworld_tuple.txt`` (what it printed) and ``gridworld_tuple.md`` (the figure,
    or a notice when the example cannot run yet because the package lacks a name it uses).
    """
    out.mkdir(parents=True, exist_ok=True)
    script = ROOT / "docs" / "examples" / "gridworld_tuple.py"
    env = dict(os.environ, MPLBACKEND="Agg")
    done = subprocess.run(
        [sys.executable, str(script)], cwd=out, capture_output=True, text=True, check=False, env=env
    )
    figure = out / "gridworld_tuple.png"
    if done.returncode == 0 and figure.is_file():
        _write(out / "gridworld_tuple.txt", done.stdout)
        _write(
            out / "gridworld_tuple.md",
            "<figure markdown>\n"
            "  ![The B3 tuple and its two beliefs](generated/gridworld_tuple.png)\n"
            "  <figcaption>Left: the world, the human's choice and the two other trajectories. "
            "Right: the correct belief B_H and the misspecified belief B_R over the prior "
            "circle (probability drawn as height above the circle).</figcaption>\n"
            "</figure>\n",
        )
        return
    if "AttributeError" not in done.stderr:
        raise PluginError(f"docs/examples/gridworld_tuple.py failed:\n{done.stderr[-4000:]}")
    log.info("docs/examples/gridworld_tuple.py cannot run yet: %s", done.stderr.strip()[-300:])
    _write(out / "gridworld_tuple.txt", "(not run in this build)\n")
    _write(
        out / "gridworld_tuple.md",
        '!!! warning "Not generated in this build"\n\n'
        "    The installed package does not export every gridworld name this example uses yet,\n"
        "    so its figure could not be drawn.\n",
    )


def _nest(out: Path) -> None:
    """Write ``_NAME.md`` for each required file: without its title, headings one level down.

    The summary's own claims table is left out (``claims.md`` has it, with the details).

    The Reproduction page includes these under its own ``##`` sections.
    """
    for name in REQUIRED:
        text = (out / name).read_text(encoding="utf-8")
        text = re.sub(r"\A\s*# [^\n]*\n", "", text)
        if name == "summary.md":
            # The claims table is shown once, from claims.md, in its own section.
            text = re.sub(r"^## Claims\b.*?(?=^## |\Z)", "", text, flags=re.MULTILINE | re.DOTALL)
        text = re.sub(r"^(#{1,5}) ", r"#\1 ", text, flags=re.MULTILINE)
        # Links to this very page (written for results/summary.md) become anchors on it.
        text = text.replace("](../docs/reproduction/index.md#", "](#")
        _write(out / f"_{name}", text)


STUDY = ROOT / "docs" / "reproduction" / "sensitivity" / "study.csv"

STUDY_CAPTION = (
    "{name} against each parameter varied alone (the baseline, 'base', in every panel): the "
    "mean over the study's 5 replicates (each 4 maps × 6 tuples per class, as the paper's "
    "run), bars the range over replicates; dashed red: the paper's value."
)


def _write_study_figures(out: Path = GENERATED, study: Path = STUDY) -> None:
    """Draw the sensitivity study's figures from its committed ``study.csv``.

    Writes ``sensitivity_*.png`` and ``sensitivity_figures.md`` into ``out`` (a notice
    instead when the study file or matplotlib is missing), so the figures come from the
    committed numbers and are never committed themselves. Figures newer than the study file
    are kept (``mkdocs serve`` must not rebuild in a loop).
    """
    index = out / "sensitivity_figures.md"
    out.mkdir(parents=True, exist_ok=True)
    try:
        os.environ.setdefault("MPLBACKEND", "Agg")
        from csmisspec_theory.reproduction.sensitivity_report import (
            HEADLINE,
            plot_study,
            read_study,
        )

        names = [f"sensitivity_{n}.png" for n in range(len(HEADLINE))]
        stale = [p for p in (out / n for n in names)
                 if not p.is_file() or p.stat().st_mtime < study.stat().st_mtime]  # fmt: skip
        if stale:
            names = plot_study(read_study(study), out)
    except (ImportError, OSError) as exc:  # a missing study file or extra: say so
        log.info("sensitivity figures not drawn: %s", exc)
        _write(index, _NOTICE.format(what="sensitivity figures"))
        return
    lines = []
    for name, title in zip(names, HEADLINE, strict=True):
        lines += [
            "<figure markdown>",
            f"  ![{title}](generated/{name})",
            f"  <figcaption>{STUDY_CAPTION.format(name=title)}</figcaption>",
            "</figure>",
            "",
        ]
    _write(index, "\n".join(lines) + "\n")


def on_pre_build(config: Any) -> None:
    """Make sure the generated files exist before MkDocs collects the files."""
    if not (TUTORIAL_GENERATED / "gridworld_tuple.png").is_file():
        run_tutorial_example()
    if not all((GENERATED / name).is_file() for name in REQUIRED) and not generate():
        log.info("no `csmisspec reproduce` command: writing notices into %s", GENERATED)
        GENERATED.mkdir(parents=True, exist_ok=True)
        _write(GENERATED / "summary.md", _NOTICE.format(what="summary tables"))
        _write(GENERATED / "claims.md", _NOTICE.format(what="claim checks"))
    _nest(GENERATED)
    _write_figures_index(GENERATED)
    _write_study_figures()


def _proof_block(match: re.Match[str]) -> str:
    name = match.group("name")
    path = PROOFS / f"{name}.md"
    script = PROOFS / f"{name}.py"
    checked = (
        f"machine-checked by `proofs/{name}.py` (collected by `pytest`, run by `csmisspec verify`)"
        if script.is_file()
        else f"the machine check belongs in `proofs/{name}.py`"
    )
    if not path.is_file():
        return f"*The write-up of this proof is `proofs/{name}.md` in the repository; {checked}.*"
    body = path.read_text(encoding="utf-8")
    # Headings become bold paragraphs: the write-up sits in a collapsed block and must not add
    # entries to the page's table of contents; its title line is the block's title.
    body = re.sub(r"\A\s*# [^\n]*\n", "", body)
    body = re.sub(r"^#{1,6} +(.+?) *#*$", r"**\1**", body, flags=re.MULTILINE)
    indented = "\n".join(("    " + line) if line.strip() else "" for line in body.splitlines())
    title = f"Proof write-up: proofs/{name}.md"
    return f'{checked[0].upper()}{checked[1:]}.\n\n??? abstract "{title}"\n\n{indented}\n'


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    """Insert the proof write-ups that exist; point to the repository for the others."""
    return _PROOF.sub(_proof_block, markdown)
