"""Atomic writes: a file is written beside its final name, then renamed over it.

An interrupted or failed write leaves the previous file or the new one, never a broken
one (``os.replace`` is atomic within a filesystem), and never its temporary: a full
disk (ENOSPC) costs the file being written, not the one it would replace.
"""

from __future__ import annotations

import errno
import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pinforce.errors import PinforceError
from pinforce.signals import wrote

# errno values that say the disk or the folder cannot take the files, not that pinforce is wrong
DISK_ERRORS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.EFBIG})


class UnwritableFolder(PinforceError):
    """A folder cannot take a run's files (full disk, quota, read-only, permissions).

    ``exit_status`` is 2 (bad input: an unusable disk or folder), or 1 for a run that
    diverged before (the divergence is its first news)."""

    def __init__(self, message: str, exit_status: int = 2) -> None:
        super().__init__(message)
        self.exit_status = exit_status


@contextmanager
def atomic(path: str | Path) -> Iterator[Path]:
    """A temporary path in ``path``'s folder to write to; renamed to ``path`` if the block succeeds,
    removed if it fails. The temporary name keeps the suffix (savefig and savez read it)."""
    path = Path(path)
    fd, name = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; a result is as readable as any file
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    wrote(path.parent)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically, as UTF-8 whatever the locale."""
    with atomic(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
