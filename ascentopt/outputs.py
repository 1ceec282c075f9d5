"""Output folders written safely: checked before a run starts, locked while it runs, and every file
in them replaced whole.

- :func:`check_output_folder`: ``--out`` must be (or become) a folder this process can write in;
  a file in its place, a path under a file or a folder that refuses a new file is an
  :class:`OutputError` before any work is done.
- :class:`OutputLock`: an exclusive ``flock`` on ``DIR/.ascentopt.lock`` held for the run, so a
  second run into the same folder is refused instead of mixing its files with the first's. The
  kernel releases the lock when the process ends, however it ends: the lock file a killed run
  leaves behind blocks nothing. A clean release removes the file (and a folder the run made and
  left empty).
- :func:`replacing`: a temporary name in the target's folder, renamed over the target when the
  writer finishes (``os.replace``), removed when it fails: a reader never sees half a file.
"""

from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import secrets
from collections.abc import Iterator
from pathlib import Path

__all__ = ["LOCK_NAME", "OutputError", "OutputLock", "check_output_folder", "claim_output_folder", "replacing"]

#: the lock file of an output folder
LOCK_NAME = ".ascentopt.lock"


class OutputError(Exception):
    """An output folder that cannot be used: one line, exit status 2."""


def check_output_folder(folder: str | Path, option: str = "--out") -> list[Path]:
    """Make ``folder`` (and its missing parents) and check that a file can be created in it;
    return the folders made, outermost first. :class:`OutputError` names ``option``, the folder and
    why: a file in its place or above it, no permission, a read-only or virtual file system."""
    if not str(folder).strip():
        raise OutputError(f"{option}: is empty; give the folder to write into")
    path = Path(folder)
    where = f"{option} {folder}"
    if path.exists() and not path.is_dir():
        raise OutputError(f"{where}: is a file, not a folder")
    missing = []
    ancestor = path
    while not ancestor.exists() and ancestor != ancestor.parent:
        missing.append(ancestor)
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(f"{where}: {ancestor} is a file, so no folder can be made under it")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{where}: the folder cannot be made ({_reason(exc)})") from None
    probe = path / f".ascentopt-probe-{os.getpid()}-{secrets.token_hex(4)}"
    try:
        os.close(os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
        probe.unlink()
    except OSError as exc:
        _remove_empty(list(reversed(missing)))
        raise OutputError(f"{where}: no file can be written in it ({_reason(exc)})") from None
    return list(reversed(missing))


class OutputLock:
    """The exclusive lock of one output folder for one run (a context manager).

    :meth:`acquire` raises :class:`OutputError` when another run holds it, naming the folder and,
    when it can be read, the process id of that run."""

    def __init__(self, folder: str | Path, option: str = "--out", made: list[Path] | None = None):
        self.folder = Path(folder)
        self.path = self.folder / LOCK_NAME
        self.option = option
        self.made = made or []
        self._fd: int | None = None

    def acquire(self) -> OutputLock:
        for _ in range(10):      # the file may be replaced between open and flock: try the new one
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            except OSError as exc:
                raise OutputError(f"{self.option} {self.folder}: cannot make the lock file {self.path} "
                                  f"({_reason(exc)})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                holder = _read_pid(fd)
                os.close(fd)
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                    raise OutputError(f"{self.option} {self.folder}: cannot lock {self.path} "
                                      f"({_reason(exc)})") from None
                who = f" (process {holder})" if holder else ""
                raise OutputError(f"{self.option} {self.folder}: another ascentopt run{who} is writing into "
                                  f"this folder (it holds {self.path}); wait for it to finish or choose "
                                  f"another folder") from None
            if _same_file(fd, self.path):
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode())
                self._fd = fd
                return self
            os.close(fd)          # a release removed the file we locked: lock the new one
        raise OutputError(f"{self.option} {self.folder}: the lock file {self.path} keeps changing")

    def release(self) -> None:
        if self._fd is None:
            return
        with contextlib.suppress(OSError):
            self.path.unlink()       # while still locked: a waiting run then locks a new file
        fcntl.flock(self._fd, fcntl.LOCK_UN)
        os.close(self._fd)
        self._fd = None
        _remove_empty(self.made)

    def __enter__(self) -> OutputLock:
        return self if self._fd is not None else self.acquire()

    def __exit__(self, *exc_info) -> None:
        self.release()


def claim_output_folder(folder: str | Path, option: str = "--out") -> OutputLock:
    """:func:`check_output_folder` and the folder's :class:`OutputLock`, acquired: use as
    ``with claim_output_folder(args.out): ...`` around the whole run."""
    made = check_output_folder(folder, option)
    try:
        return OutputLock(folder, option, made).acquire()
    except OutputError:
        _remove_empty(made)
        raise


@contextlib.contextmanager
def replacing(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix, so writers that go by it still do) to write
    the whole file to; renamed over ``path`` when the block ends, removed when it raises. The file
    gets the permissions of a plain ``open`` (0666 less the umask)."""
    path = Path(path)
    temporary = path.with_name(f".{path.stem}.{secrets.token_hex(4)}.tmp{path.suffix}")
    os.close(os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    try:
        yield temporary
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def _reason(exc: OSError) -> str:
    return exc.strerror or str(exc)


def _read_pid(fd: int) -> int | None:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None


def _same_file(fd: int, path: Path) -> bool:
    try:
        on_disk = os.stat(path)
    except OSError:
        return False
    mine = os.fstat(fd)
    return (mine.st_dev, mine.st_ino) == (on_disk.st_dev, on_disk.st_ino)


def _remove_empty(folders: list[Path]) -> None:
    """Remove the folders (innermost first) that are empty; a folder holding anything stays."""
    for folder in reversed(folders):
        try:
            folder.rmdir()
        except OSError:
            return
