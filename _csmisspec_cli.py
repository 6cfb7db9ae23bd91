"""The ``csmisspec`` command's entry point: a top-level module, so that it runs first.

Importing ``csmisspec_theory`` takes a noticeable part of a second; a Ctrl-C or a SIGTERM in that
time must still end the command with one line and a non-zero status, not a traceback, so the
handlers are in place before the package is imported. The command itself is
:func:`csmisspec_theory.__main__.main`.
"""

from __future__ import annotations

import os
import signal
import sys
from types import FrameType


def _terminate(signum: int, frame: FrameType | None) -> None:
    os.write(2, b"csmisspec: terminated (SIGTERM)\n")
    raise SystemExit(128 + signum)


def main() -> None:
    """Run ``csmisspec``: set the signal handlers, then import and run the command line."""
    signal.signal(signal.SIGTERM, _terminate)
    try:
        from csmisspec_theory.__main__ import main as command
    except KeyboardInterrupt:
        sys.stderr.write("csmisspec: interrupted (SIGINT)\n")
        raise SystemExit(128 + signal.SIGINT) from None
    command()


if __name__ == "__main__":
    main()
