"""``python -m csmisspec_theory`` and the ``csmisspec`` command: the command line.

The command line needs the ``cli`` extra (click and rich); without it, one line says so.
"""

from __future__ import annotations

import os
import signal
import sys
from types import FrameType


def _terminate(signum: int, frame: FrameType | None) -> None:
    """SIGTERM unwinds like an exception, so a run's clean-up (its staging folder) still runs."""
    os.write(2, b"csmisspec: terminated (SIGTERM)\n")
    raise SystemExit(128 + signum)


def main() -> None:
    """Run the ``csmisspec`` command line, or say in one line which extra it needs.

    SIGTERM and SIGINT unwind the stack (SystemExit, KeyboardInterrupt), so an interrupted
    ``reproduce`` or ``experiment`` leaves no partial output behind; either prints one line
    (no traceback, also while the command line is still starting) and exits non-zero.
    """
    signal.signal(signal.SIGTERM, _terminate)
    try:
        try:
            from csmisspec_theory.cli import main as cli_main
        except ImportError as exc:  # click or rich missing
            sys.stderr.write(
                f"csmisspec: the command line needs {exc.name or 'click and rich'}: "
                "pip install 'csmisspec-theory[cli]'\n"
            )
            raise SystemExit(1) from None
        try:
            cli_main()
        finally:
            _flush_quietly()
    except KeyboardInterrupt:
        sys.stderr.write("csmisspec: interrupted (SIGINT)\n")
        raise SystemExit(128 + signal.SIGINT) from None


def _flush_quietly() -> None:
    """Flush stdout; a reader that went away (``| head``) is not an error: exit 0 quietly."""
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # the interpreter's own final flush stays quiet
        raise SystemExit(0) from None


if __name__ == "__main__":
    main()
