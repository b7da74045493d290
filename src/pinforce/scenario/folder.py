"""Run folders: one run's files each, never two runs' mixed, never two writers at once.

- Without ``--out``, each run gets a fresh folder ``runs/<scenario>/<time>-<pid>``,
  and ``runs/<scenario>/latest`` points at the newest.
- ``--out DIR`` writes exactly into DIR. A DIR that holds another run is refused
  unless ``overwrite``.
- A run writes its files beside the folder, into a staging folder on the same
  filesystem (:attr:`RunFolder.files`), and :meth:`RunFolder.commit` moves them in,
  by renames, once they are all written. Until then a previous run in the folder
  stays whole: a run refused, failed, diverged or interrupted never costs it. A run
  that is incomplete (diverged or interrupted) does not replace a previous run: it is
  kept beside it, in ``DIR.partial``.
- The folder is locked (:class:`pinforce.lock.FolderLock`) while a run writes it.

The folder is prepared, checked writable and locked before the run is built, so a
bad ``--out`` costs no simulation.
"""

from __future__ import annotations

import os
import re
import shutil
import time
from pathlib import Path
from types import TracebackType

from pinforce import signals
from pinforce.errors import PinforceError
from pinforce.files import UnwritableFolder
from pinforce.lock import LOCK, FolderLock
from pinforce.plants.franka.approach import APPROACH_FILE  # a robot's move to the start
from pinforce.simulation.result import ARRAYS_FILE, SUMMARY
from pinforce.viewing.recording import RECORDING

__all__ = ["LOCK", "RUN_FILES", "FolderLock", "RunFolder", "check_name"]

FIGURES = ("fig1_path.png", "fig2_control.png", "fig3_error_force.png", "fig4_joints.png")
MONITOR_FIGURE = "fig5_monitor.png"  # with [monitor] or [passivity] on
ORIENTATION_FIGURE = "fig6_orientation.png"  # for a pose task ([robot] rotation_axes)
# What a run writes; a run replacing another replaces these and nothing else.
RUN_FILES = (SUMMARY, ARRAYS_FILE, *FIGURES, MONITOR_FIGURE, ORIENTATION_FIGURE, RECORDING, APPROACH_FILE)
SAFE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._+-]*$")
STAGING = ".pinforce-new-"  # the staging folder: .<name>.pinforce-new-<pid> beside the run folder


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
        overwrite: replace the files of a run already in ``out`` (once the new run is complete).
        root: where fresh folders go (``runs``).

    Attributes:
        path: the run folder.
        files: where the run writes its files until :meth:`commit`: a staging folder once opened.
        previous: the files of the run already in ``path`` (replaced at :meth:`commit`).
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
        self.files = self.path
        self.overwrite = overwrite
        self.previous: list[str] = []
        self.committed: Path | None = None
        self._staging: Path | None = None
        self._made: list[Path] = []
        self._lock = FolderLock(self.path)

    def __enter__(self) -> RunFolder:
        self.open()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def open(self) -> None:
        """Create the folder, check it is writable, lock it, check a run there may be replaced, and
        make the staging folder."""
        path = self.path
        if path.exists() and not path.is_dir():
            raise PinforceError(f"--out {path} is a file, not a folder")
        self._made = [p for p in (path, *path.parents) if not p.exists()]
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise PinforceError(f"cannot create the run folder {path}: {exc.strerror}") from None
        try:
            self._lock.acquire()
        except BaseException:
            self._remove_made()
            raise
        try:
            self.previous = self._check_previous()
            self._remove_stale_staging()
            self._staging = self.files = self._stage()
        except BaseException:
            self.close()
            raise

    def _check_previous(self) -> list[str]:
        present = [name for name in RUN_FILES if (self.path / name).exists()]
        if present and not self.overwrite:
            raise PinforceError(
                f"{self.path} holds another run ({', '.join(present)}); pass --overwrite to replace it, "
                "or choose another --out"
            )
        return present

    def _stage(self) -> Path:
        """A fresh staging folder beside the run folder, on its filesystem; inside it if the parent
        folder cannot take one (not writable, or another filesystem)."""
        beside = self.path.absolute().parent / f".{self.path.absolute().name}{STAGING}{os.getpid()}"
        try:
            beside.mkdir()
            if beside.stat().st_dev == self.path.stat().st_dev:
                return beside
            beside.rmdir()
        except OSError:
            pass
        inside = self.path / f"{STAGING}{os.getpid()}"
        try:
            inside.mkdir()
        except OSError as exc:
            raise PinforceError(f"the folder {self.path} is not writable: {exc.strerror}") from None
        return inside

    def _remove_stale_staging(self) -> None:
        """Staging folders of this folder's earlier writers (killed before they ended): this one holds
        the lock, so none of them is live."""
        name = re.escape(self.path.absolute().name)
        staging = re.escape(STAGING)
        places = ((self.path.absolute().parent, rf"^\.{name}{staging}\d+$"), (self.path, rf"^{staging}\d+$"))
        for parent, pattern in places:
            try:
                entries = list(parent.iterdir())
            except OSError:  # a parent folder that cannot be listed holds none of ours
                continue
            for entry in entries:
                if re.match(pattern, entry.name) and entry.is_dir() and not entry.is_symlink():
                    shutil.rmtree(entry, ignore_errors=True)

    def commit(self, complete: bool = True) -> Path:
        """Make the staged files the folder's run; returns the folder that holds them.

        The previous run's files are moved aside (summary.json first), then each new file is renamed
        in (summary.json last): a folder with a summary.json holds one whole run, never parts of two,
        and if a rename fails, what was moved is moved back. An incomplete run (``complete`` False: it
        diverged or was interrupted) does not replace a previous run: its staging folder becomes
        ``<path>.partial`` (or ``.partial-2``, ...). Raises :class:`UnwritableFolder` if a rename fails.
        """
        staging = self._staging
        if staging is None:
            raise RuntimeError("RunFolder.commit: the folder is not open, or its run is committed")
        try:
            with signals.deferred():  # the renames are not cut short by a signal either
                where = self._move_in(staging, complete)
        except OSError as exc:
            raise UnwritableFolder(
                f"cannot move the run's files into {self.path}: {exc.strerror}; free some space "
                "or choose another --out"
            ) from None
        self._staging, self.files, self.committed = None, where, where
        signals.wrote(where)
        return where

    def _move_in(self, staging: Path, complete: bool) -> Path:
        if self.previous and not complete:
            where = _fresh(self.path.with_name(f"{self.path.name}.partial"))
            os.rename(staging, where)
            return where
        old = staging / ".previous"  # the previous run's files, until the new ones are all in
        old.mkdir()
        moved: list[tuple[Path, Path]] = []  # (from, to), to undo if a rename fails
        try:
            for name in sorted(self.previous, key=lambda n: n != SUMMARY):  # summary.json first: no run
                os.rename(self.path / name, old / name)
                moved.append((self.path / name, old / name))
            for name in sorted((p.name for p in staging.iterdir() if p != old), key=lambda n: n == SUMMARY):
                os.replace(staging / name, self.path / name)  # summary.json last: a run, the new one
                moved.append((staging / name, self.path / name))
        except OSError:
            for back, here in reversed(moved):
                os.rename(here, back)
            raise
        shutil.rmtree(staging)
        return self.path

    def discard(self) -> None:
        """Remove the staged files (a write that failed): the folder keeps what it held."""
        if self._staging is not None:
            shutil.rmtree(self._staging, ignore_errors=True)
            self._staging, self.files = None, self.path
            signals.forget_written()

    def close(self) -> None:
        """Discard files never committed, release the lock, point ``latest`` at a fresh folder that
        holds a run, and remove the folders this run made if it wrote nothing. A signal meanwhile is
        noted (:func:`pinforce.signals.held`), for the run's exit status to act on."""
        with signals.held():
            self.discard()
            if not self._lock.release():
                return
            self._remove_made()
            if self.fresh and (self.path / SUMMARY).exists():
                _point(self.path.parent / "latest", self.path.name)

    def _remove_made(self) -> None:
        for made in self._made:
            try:
                made.rmdir()  # only if empty
            except OSError:
                break


def _fresh(path: Path) -> Path:
    """``path``, or ``path-2``, ``path-3``, ... : the first that does not exist."""
    candidate, k = path, 1
    while candidate.exists():
        k += 1
        candidate = path.with_name(f"{path.name}-{k}")
    return candidate


def _point(link: Path, target: str) -> None:
    """Make ``link`` a symbolic link to ``target``, atomically."""
    tmp = link.with_name(f".{link.name}.{os.getpid()}")
    tmp.unlink(missing_ok=True)
    try:
        tmp.symlink_to(target, target_is_directory=True)
        os.replace(tmp, link)
    except OSError:  # a filesystem without symbolic links: the folders are still there
        tmp.unlink(missing_ok=True)
