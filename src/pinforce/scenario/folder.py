"""Run folders: one run's files each, never two runs' mixed, never two writers at once.

- Without ``--out``, each run gets a fresh folder ``runs/<scenario>/<time>-<pid>``,
  and ``runs/<scenario>/latest`` points at the newest.
- ``--out DIR`` writes exactly into DIR. A DIR that holds another run is refused
  unless ``overwrite``, which first removes pinforce's files there.
- A lock file (``.pinforce.lock``, holding the writer's PID) makes a second live
  writer fail; a lock left by a dead process is taken over, with a note.

The folder is prepared, checked writable and locked before the run is built, so a
bad ``--out`` costs no simulation.
"""

from __future__ import annotations

import os
import re
import sys
import time
from pathlib import Path
from types import TracebackType

from pinforce.errors import PinforceError
from pinforce.simulation.result import ARRAYS_FILE, SUMMARY
from pinforce.viewing.recording import RECORDING

LOCK = ".pinforce.lock"
FIGURES = ("fig1_path.png", "fig2_control.png", "fig3_error_force.png", "fig4_joints.png")
MONITOR_FIGURE = "fig5_monitor.png"  # with [monitor] or [passivity] on
ORIENTATION_FIGURE = "fig6_orientation.png"  # for a pose task ([robot] rotation_axes)
# What a run writes; --overwrite removes these and nothing else.
RUN_FILES = (SUMMARY, ARRAYS_FILE, *FIGURES, MONITOR_FIGURE, ORIENTATION_FIGURE, RECORDING)
SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._+-]*$")


def check_name(name: str, what: str) -> str:
    """``name`` if it can name a folder under ``runs/``: not empty, no path separator, no ``..``."""
    if not SAFE_NAME.match(name) or name in (".", ".."):
        raise PinforceError(
            f"{what} {name!r} cannot name a run folder; use letters, digits and . _ + - "
            "(no path separators, not empty)"
        )
    return name


class RunFolder:
    """The folder a run writes into, locked while it writes. Use as a context manager.

    Args:
        out: the folder asked for (``--out``), or None for a fresh one under ``runs/<name>/``.
        name: the scenario's name (checked by :func:`check_name` when ``out`` is None).
        overwrite: replace the files of a run already in ``out``.
        root: where fresh folders go (``runs``).
    """

    def __init__(
        self, out: Path | None, name: str, *, overwrite: bool = False, root: Path = Path("runs")
    ) -> None:
        self.fresh = out is None
        if out is None:
            stem = (
                root / check_name(name, "scenario name") / f"{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}"
            )
            out, k = stem, 1
            while out.exists():
                k += 1
                out = stem.with_name(f"{stem.name}-{k}")
        self.path = Path(out)
        self.overwrite = overwrite
        self._lock = FolderLock(self.path)

    def __enter__(self) -> RunFolder:
        self.open()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def open(self) -> None:
        """Create the folder, check it is writable, lock it, and clear it if allowed."""
        path = self.path
        if path.exists() and not path.is_dir():
            raise PinforceError(f"--out {path} is a file, not a folder")
        self._made = [p for p in (path, *path.parents) if not p.exists()]
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PinforceError(f"cannot create the run folder {path}: {exc.strerror}") from None
        self._lock.acquire()
        try:
            self._clear()
        except BaseException:
            self._lock.release()
            raise

    def _clear(self) -> None:
        present = [name for name in RUN_FILES if (self.path / name).exists()]
        if not present:
            return
        if not self.overwrite:
            raise PinforceError(
                f"{self.path} holds another run ({', '.join(present)}); pass --overwrite to replace it, "
                "or choose another --out"
            )
        for name in present:
            (self.path / name).unlink()

    def close(self) -> None:
        """Release the lock; point ``latest`` at a fresh folder that holds a run, and remove the
        folders this run made if it wrote nothing (a run refused while it was built)."""
        if not self._lock.release():
            return
        for made in self._made:
            try:
                made.rmdir()  # only if empty
            except OSError:
                break
        if self.fresh and (self.path / "summary.json").exists():
            _point(self.path.parent / "latest", self.path.name)


class FolderLock:
    """A lock file in a folder holding the writer's PID: a second live writer is refused
    (naming the first one's PID), a lock left by a dead process is taken over with a note."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.held = False

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def acquire(self) -> None:
        lock = self.folder / LOCK
        for _ in range(2):
            try:
                fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                owner = _pid_in(lock)
                if owner is not None and _alive(owner):
                    raise PinforceError(
                        f"another run (PID {owner}) is writing {self.folder}; "
                        "wait for it or choose another --out"
                    ) from None
                print(
                    f"pinforce: note: taking over the stale lock of {self.folder} (PID {owner} is gone)",
                    file=sys.stderr,
                )
                lock.unlink(missing_ok=True)
                continue
            except OSError as exc:
                raise PinforceError(f"the folder {self.folder} is not writable: {exc.strerror}") from None
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(f"{os.getpid()}\n")
            self.held = True
            return
        raise PinforceError(f"cannot lock the folder {self.folder}; another run keeps taking it")

    def release(self) -> bool:
        """Remove the lock file if this object holds it; whether it did."""
        if not self.held:
            return False
        self.held = False
        (self.folder / LOCK).unlink(missing_ok=True)
        return True


def _pid_in(lock: Path) -> int | None:
    try:
        return int(lock.read_text(encoding="utf-8").split()[0])
    except (OSError, ValueError, IndexError):
        return None


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, someone else's
        return True
    return True


def _point(link: Path, target: str) -> None:
    """Make ``link`` a symbolic link to ``target``, atomically."""
    tmp = link.with_name(f".{link.name}.{os.getpid()}")
    tmp.unlink(missing_ok=True)
    try:
        tmp.symlink_to(target, target_is_directory=True)
        os.replace(tmp, link)
    except OSError:  # a filesystem without symbolic links: the folders are still there
        tmp.unlink(missing_ok=True)
