"""``python -m csmisspec_theory`` and the ``csmisspec`` command: the command line.

The command line needs the ``cli`` extra (click and rich); without it, one line says so.
"""

from __future__ import annotations

import sys


def main() -> None:
    """Run the ``csmisspec`` command line, or say in one line which extra it needs."""
    try:
        from csmisspec_theory.cli import main as cli_main
    except ImportError as exc:  # click or rich missing
        sys.stderr.write(
            f"csmisspec: the command line needs {exc.name or 'click and rich'}: "
            "pip install 'csmisspec-theory[cli]'\n"
        )
        raise SystemExit(1) from None
    cli_main()


if __name__ == "__main__":
    main()
