"""The folder of compiled libraries, and what it trusts before it loads one.

Loading a shared library runs its code (its constructors run at ``dlopen``), and a
truncated library crashes the process on first use (SIGBUS). So a library is loaded
only if all of these hold, each checked before it is opened by the loader:

- it lives in the user's cache folder, ``$PINFORCE_CACHE_DIR``, else
  ``$XDG_CACHE_HOME/pinforce``, else ``~/.cache/pinforce``, created 0700, owned by the
  user and not writable by group or others; a folder that fails this is not used: the
  process compiles into a private temporary folder of its own (0700), with one line of
  notice saying why and how to fix it;
- the library and its record (``NAME.so.sha256``, beside it, in the ``sha256sum``
  format) are regular files, not symbolic links, owned by the user and not writable by
  group or others;
- the SHA-256 of the library's bytes equals the record, written when it was built.

Anything else (missing, corrupt, replaced, foreign) is rebuilt, never loaded. A
library and its record are built in a temporary folder inside the cache folder and
renamed into place, the library first. Temporary folders left by a killed compile
(``tmp-PID@HOST-*``) are removed at the next use: when PID is dead on this host, or
when they are older than :data:`STALE_AFTER`.
"""

from __future__ import annotations

import atexit
import contextlib
import hashlib
import hmac
import os
import shutil
import socket
import stat
import sys
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

STALE_AFTER = 1800.0  # [s] a temporary folder this old is left over: a build times out after 600 s
MISSING = "is not in the cache"
_notified: set[str] = set()
_private: dict[str, Path] = {}  # refused cache folder -> this process's private folder


def notice(message: str) -> None:
    """Say ``message`` once per process on stderr, one line."""
    if message not in _notified:
        _notified.add(message)
        print(f"pinforce: {message}", file=sys.stderr)


def cache_dir() -> Path:
    """Where compiled libraries are kept (see the module)."""
    if os.environ.get("PINFORCE_CACHE_DIR"):
        return Path(os.environ["PINFORCE_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "pinforce"


def untrusted(info: os.stat_result) -> str:
    """Why a file or folder of these stats is not the user's alone ("" if it is)."""
    if info.st_uid != os.geteuid():
        return f"is owned by uid {info.st_uid}, not by you (uid {os.geteuid()})"
    if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"is writable by group or others (mode {stat.S_IMODE(info.st_mode):o})"
    return ""


def folder() -> Path | None:
    """The cache folder, created 0700 if missing; this process's private folder if the cache folder
    cannot be made or is not the user's alone (one line of notice); None if neither can be made."""
    path = cache_dir()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with contextlib.suppress(FileExistsError):
            path.mkdir(mode=0o700)
        info = path.stat()
        reason = "is not a folder" if not stat.S_ISDIR(info.st_mode) else untrusted(info)
    except OSError as exc:
        reason = f"cannot be made ({exc.strerror or exc})"
    if not reason:
        clean_stale(path)
        return path
    if str(path) not in _private:
        try:
            _private[str(path)] = _private_folder()
        except OSError:
            notice(
                f"the compile cache {path} {reason} and no temporary folder can be made; "
                "the compiled backend runs in CasADi's interpreter, slower"
            )
            return None
    where = _private[str(path)]
    fix = "chmod 700 it, or set" if "writable" in reason else "set"
    notice(
        f"the compile cache {path} {reason}, so nothing in it is loaded; compiling into {where} "
        f"for this process ({fix} PINFORCE_CACHE_DIR to a folder of yours alone)"
    )
    return where


def _private_folder() -> Path:
    """A fresh 0700 folder under the system's temporary folder, removed at exit (or, if this
    process is killed, by the next process's :func:`clean_stale` of that folder)."""
    base = Path(tempfile.gettempdir())
    clean_stale(base, "pinforce-cache-tmp", max_age=None)  # a live process's folder stays, however old
    path = Path(tempfile.mkdtemp(prefix=f"pinforce-cache-{_owner()}-", dir=base))
    atexit.register(shutil.rmtree, path, ignore_errors=True)
    return path


def _owner() -> str:
    return f"tmp-{os.getpid()}@{socket.gethostname()}"


@contextlib.contextmanager
def scratch(where: Path) -> Iterator[Path]:
    """A temporary folder in ``where``, named by this process (``tmp-PID@HOST-*``), removed after."""
    path = Path(tempfile.mkdtemp(prefix=f"{_owner()}-", dir=where))
    try:
        yield path
    finally:
        shutil.rmtree(path, ignore_errors=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # it exists, under another user
        return True
    return True


def clean_stale(where: Path, prefix: str = "tmp", max_age: float | None = STALE_AFTER) -> list[Path]:
    """Remove the user's temporary folders in ``where`` whose name starts with ``prefix`` and whose
    process (``...tmp-PID@HOST-...``) is dead on this host, or that are older than ``max_age`` [s];
    the removed folders."""
    removed: list[Path] = []
    now, host = time.time(), socket.gethostname()
    try:
        entries = list(os.scandir(where))
    except OSError:
        return removed
    for entry in entries:
        if not entry.name.startswith(prefix):
            continue
        try:
            info = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        if not stat.S_ISDIR(info.st_mode) or info.st_uid != os.geteuid():
            continue
        pid, _, rest = entry.name.partition("tmp-")[2].partition("@")
        dead = (
            pid.isdigit() and rest.startswith(f"{host}-") and int(pid) != os.getpid() and not _alive(int(pid))
        )
        if dead or (max_age is not None and now - info.st_mtime > max_age):
            shutil.rmtree(entry.path, ignore_errors=True)
            removed.append(Path(entry.path))
    return removed


def record_of(library: Path) -> Path:
    return library.with_name(library.name + ".sha256")


def _open(path: Path) -> tuple[int, str]:
    """An open descriptor of ``path`` if it is a regular file of the user's alone, and ""; else -1, why."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC | os.O_NONBLOCK)  # a FIFO: no wait
    except FileNotFoundError:
        return -1, MISSING
    except OSError as exc:
        return -1, "is a symbolic link" if os.path.islink(path) else f"cannot be read ({exc.strerror})"
    info = os.fstat(fd)
    reason = "is not a regular file" if not stat.S_ISREG(info.st_mode) else untrusted(info)
    if reason:
        os.close(fd)
        return -1, reason
    return fd, ""


def check(library: Path) -> str:
    """Why ``library`` must not be loaded ("" if it may be; :data:`MISSING` if it or its record is
    not there): see the module."""
    fd, reason = _open(library)
    if reason:
        return reason
    actual = hashlib.sha256()
    with os.fdopen(fd, "rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            actual.update(block)
    record = record_of(library)
    fd, reason = _open(record)
    if reason:
        return MISSING if reason == MISSING else f"has a record {record.name} that {reason}"
    with os.fdopen(fd, "rb") as file:
        words = file.read(4096).split()
    expected = words[0].decode("ascii", "replace") if words else ""
    if not hmac.compare_digest(actual.hexdigest(), expected):
        return "does not match the SHA-256 recorded when it was built (corrupt or replaced)"
    return ""


def write_record(built: Path) -> Path:
    """The record of the library ``built`` (``sha256sum`` format), written beside it; its path."""
    record = record_of(built)
    record.write_text(f"{hashlib.sha256(built.read_bytes()).hexdigest()}  {built.name}\n", encoding="utf-8")
    return record
