"""Writing an output folder safely: one writer at a time, staged, moved into place on success.

:func:`staged_output` is what ``csmisspec reproduce`` and ``csmisspec experiment NAME`` write
through. For an output folder ``OUT`` it

1. takes a lock, ``.OUT.lock`` beside ``OUT`` (an ``flock`` on the file, which records the
   holder's PID): a second writer into the same folder at the same time is refused with
   :class:`~csmisspec_theory.errors.ImpossibleRequestError` naming the folder and that PID. The
   operating system releases the lock when its holder dies, even by ``kill -9``;
2. removes the staging folders ``.OUT.partial-*`` that earlier runs left behind (a run killed
   by ``kill -9`` cannot clean up): while the lock is held no other writer of ``OUT`` is
   alive, so every such folder is stale;
3. yields a fresh staging folder ``.OUT.partial-XXXX``; when the body returns, its entries are
   moved into ``OUT`` (created if needed; entries of the same names are replaced, others kept).
   When the body raises (an error, Ctrl-C, SIGTERM unwinding as ``SystemExit``), the staging
   folder is removed and ``OUT`` is left as it was.

The lock file is removed on release. Locking uses POSIX ``flock``; on Windows folders are still
staged, without the lock.
"""

from __future__ import annotations

import contextlib
import glob
import os
import shutil
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from csmisspec_theory.errors import ImpossibleRequestError

__all__ = ["lock_path", "staged_output"]


def lock_path(out: Path) -> Path:
    """The lock file of the output folder ``out``: ``.NAME.lock`` beside it."""
    return out.parent / f".{out.name}.lock"


def _holder(fd: int) -> str:
    """The PID a lock file records, as text for a message (``"?"`` if unreadable)."""
    with contextlib.suppress(OSError, ValueError):
        return str(int(os.pread(fd, 32, 0).decode("ascii").strip()))
    return "?"


@contextmanager
def _locked(out: Path) -> Iterator[None]:
    """Hold the lock of ``out`` for the body; refuse at once if another process holds it."""
    if sys.platform == "win32":  # pragma: no cover - no flock
        yield
        return
    import fcntl

    path = lock_path(out)
    fd = -1
    try:
        while True:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                pid = _holder(fd)
                os.close(fd)
                fd = -1
                raise ImpossibleRequestError(
                    f"another run (PID {pid}) is writing into the output folder {str(out)!r}; "
                    "wait for it to finish or choose another output folder"
                ) from None
            # The previous holder may have removed the file between our open and our lock:
            # then we hold a lock on a file nobody else sees, and must lock the current one.
            if _same_file(path, fd):
                break
            os.close(fd)
            fd = -1
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
        yield
    finally:
        if fd >= 0:
            _release(path, fd)


def _same_file(path: Path, fd: int) -> bool:
    try:
        return os.stat(path).st_ino == os.fstat(fd).st_ino
    except FileNotFoundError:
        return False


def _release(path: Path, fd: int) -> None:
    """Remove the lock file and close it, unless another process holds it.

    Locking again is a no-op when this descriptor holds the lock, so this is safe also when a
    signal arrived between taking the lock and knowing it was taken.
    """
    import fcntl

    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        if _same_file(path, fd):
            with contextlib.suppress(OSError):
                path.unlink()
    except BlockingIOError:  # another process holds it: its file, not ours to remove
        pass
    finally:
        os.close(fd)


def _remove_stale(out: Path) -> None:
    """Remove the staging folders of ``out`` left by earlier runs (call with the lock held)."""
    for name in glob.glob(glob.escape(f".{out.name}.partial-") + "*", root_dir=out.parent):
        stale = out.parent / name
        if stale.is_dir() and not stale.is_symlink():
            shutil.rmtree(stale, ignore_errors=True)


def _move_into(tmp: Path, out: Path) -> None:
    """Move every entry of ``tmp`` into ``out``, replacing entries of the same names."""
    out.mkdir(parents=True, exist_ok=True)
    for entry in sorted(tmp.iterdir()):
        target = out / entry.name
        if entry.is_dir() and target.is_dir() and not target.is_symlink():
            shutil.rmtree(target)
        os.replace(entry, target)


@contextmanager
def staged_output(out: str | os.PathLike[str]) -> Iterator[Path]:
    """A staging folder whose entries are moved into ``out`` when the body succeeds.

    Args:
        out: The output folder (need not exist; its parent folders are created).

    Yields:
        The staging folder, ``.NAME.partial-XXXX`` beside ``out``, to write into.

    Raises:
        ImpossibleRequestError: If another process is writing into ``out`` right now.
        OSError: If the folder cannot be written; the error names ``out``, not the staging
            folder.
    """
    out = Path(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _naming(out, exc) from None
    try:
        with _locked(out):
            _remove_stale(out)
            try:
                tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
                yield tmp
                _move_into(tmp, out)
            finally:
                # Every staging folder of ``out`` is this run's or stale while the lock is held;
                # removing them all also covers a signal between mkdtemp and its return.
                _remove_stale(out)
    except OSError as exc:  # name the user's folder, not the staging folder or the lock
        internal = f".{out.name}."
        if exc.filename is None or any(
            part.startswith(internal) for part in Path(str(exc.filename)).parts
        ):
            raise _naming(out, exc) from None
        raise


def _naming(out: Path, exc: OSError) -> OSError:
    """``exc`` told as a failure to write the user's folder ``out``."""
    return OSError(exc.errno, f"cannot write the output folder ({exc.strerror})", str(out))
