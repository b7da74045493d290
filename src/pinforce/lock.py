"""The lock of a folder that one process writes at a time (a run folder, a sweep's folder).

A kernel lock (``fcntl.flock``) on a lock file, ``.pinforce.lock``, in the folder: the
kernel grants it to one open file at a time and drops it when its holder exits, however
it exits. The file holds the holder's PID, only to name it in the refusal of another
writer: a lock file left by a killed process (its PID maybe reused since) is free, and
is taken over with a note.
"""

from __future__ import annotations

import errno
import fcntl
import os
import sys
from pathlib import Path

from pinforce.errors import PinforceError

LOCK = ".pinforce.lock"
TRIES = 20  # a lock file unlinked by its last holder between our open and our flock: open it again


class FolderLock:
    """The lock of ``folder`` (which must exist). Use as a context manager, or acquire/release.

    A second live writer is refused, naming the first one's PID; the lock file is removed
    on release, and the folder is then as before.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.held = False
        self._fd: int | None = None

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def acquire(self) -> None:
        """Take the lock, or raise PinforceError naming the live writer that holds it."""
        path = self.folder / LOCK
        for _ in range(TRIES):
            try:
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise PinforceError(f"the folder {self.folder} is not writable: {exc.strerror}") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                owner = _pid_in(fd)
                os.close(fd)
                if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                    who = f" (PID {owner})" if owner else ""
                    raise PinforceError(
                        f"another run{who} is writing {self.folder}; wait for it or choose another --out"
                    ) from None
                raise PinforceError(f"cannot lock the folder {self.folder}: {exc.strerror}") from None
            if not _is_file_at(fd, path):  # its holder removed it meanwhile: lock the file now there
                os.close(fd)
                continue
            stale = _pid_in(fd)
            try:
                os.ftruncate(fd, 0)
                os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
            except OSError as exc:
                os.close(fd)
                raise PinforceError(f"the folder {self.folder} is not writable: {exc.strerror}") from None
            if stale is not None and stale != os.getpid():
                print(
                    f"pinforce: note: taking over the lock of {self.folder} left by PID {stale}, "
                    "which no longer holds it",
                    file=sys.stderr,
                )
            self._fd, self.held = fd, True
            return
        raise PinforceError(f"cannot lock the folder {self.folder}; another run keeps taking it")

    def release(self) -> bool:
        """Remove the lock file and drop the lock if this object holds it; whether it did."""
        if not self.held or self._fd is None:
            return False
        self.held = False
        try:
            (self.folder / LOCK).unlink(missing_ok=True)  # while still locked: no one else's file
        finally:
            os.close(self._fd)
            self._fd = None
        return True


def _pid_in(fd: int) -> int | None:
    """The PID written in the lock file open as ``fd``, or None (empty, or not a number)."""
    try:
        return int(os.pread(fd, 32, 0).split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _is_file_at(fd: int, path: Path) -> bool:
    """Whether the file open as ``fd`` is still the one at ``path``."""
    try:
        here, there = os.fstat(fd), os.stat(path)
    except OSError:
        return False
    return (here.st_dev, here.st_ino) == (there.st_dev, there.st_ino)
