"""The folder lock: one holder among many contenders, a lock file left by a dead or unrelated PID is free."""

from __future__ import annotations

import multiprocessing
import os
import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from pinforce.lock import LOCK, FolderLock

CONTENDERS = 12
ROUNDS = 5
WAIT_S = 60.0  # generous: only a broken test waits this long


def _contend(folder: Path, start: object, results: object, done: object) -> None:
    """One contender: wait for the start, try the lock, report, and hold it (if taken) until done."""
    lock = FolderLock(folder)
    start.wait(WAIT_S)  # type: ignore[attr-defined]
    try:
        lock.acquire()
    except pinforce.PinforceError as exc:
        results.put(("refused", str(exc)))  # type: ignore[attr-defined]
        return
    results.put(("held", os.getpid()))  # type: ignore[attr-defined]
    done.wait(WAIT_S)  # type: ignore[attr-defined]
    lock.release()


def _round(folder: Path) -> list[tuple[str, object]]:
    context = multiprocessing.get_context("fork")  # the children start with pinforce imported: together
    start, done, results = context.Barrier(CONTENDERS), context.Event(), context.Queue()
    procs = [context.Process(target=_contend, args=(folder, start, results, done)) for _ in range(CONTENDERS)]
    for p in procs:
        p.start()
    outcomes = [results.get(timeout=WAIT_S) for _ in procs]  # every contender has tried
    done.set()
    for p in procs:
        p.join(WAIT_S)
        assert p.exitcode == 0
    return outcomes


@pytest.mark.parametrize("stale", [False, True], ids=["no lock file", "a stale lock file"])
def test_of_twelve_contenders_started_together_exactly_one_holds_the_lock(
    tmp_path: Path, stale: bool
) -> None:
    folder = tmp_path / "out"
    folder.mkdir()
    for _ in range(ROUNDS):
        if stale:  # left by a killed run whose PID is now an unrelated live process's
            (folder / LOCK).write_text(f"{os.getppid()}\n")
        outcomes = _round(folder)
        held = [who for what, who in outcomes if what == "held"]
        assert len(held) == 1, outcomes
        refusals = [str(why) for what, why in outcomes if what == "refused"]
        assert all(f"is writing {folder}; wait for it" in why for why in refusals), refusals
        assert not (folder / LOCK).exists()  # the holder removed it


def test_a_lock_file_naming_a_live_unrelated_process_does_not_refuse(tmp_path: Path, capsys) -> None:
    """A PID reused by another process (here our parent) is no owner: only the kernel lock counts."""
    (tmp_path / LOCK).write_text(f"{os.getppid()}\n")
    with FolderLock(tmp_path):
        assert (tmp_path / LOCK).read_text() == f"{os.getpid()}\n"
    err = capsys.readouterr().err
    assert f"taking over the lock of {tmp_path} left by PID {os.getppid()}, which no longer holds it" in err
    assert not (tmp_path / LOCK).exists()


def test_a_live_holder_is_refused_by_name_and_its_death_frees_the_lock(tmp_path: Path) -> None:
    code = (
        "import sys\nfrom pathlib import Path\nfrom pinforce.lock import FolderLock\n"
        "lock = FolderLock(Path(sys.argv[1])); lock.acquire()\n"
        "print('held', flush=True)\nsys.stdin.read()\n"
    )
    holder = subprocess.Popen(
        [sys.executable, "-c", code, str(tmp_path)], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    assert holder.stdout is not None and holder.stdout.readline() == "held\n"
    with pytest.raises(pinforce.PinforceError, match=rf"another run \(PID {holder.pid}\) is writing"):
        FolderLock(tmp_path).acquire()
    holder.kill()  # no release: the lock file stays, and the kernel drops the lock
    holder.wait(WAIT_S)
    assert (tmp_path / LOCK).exists()
    with FolderLock(tmp_path) as lock:
        assert lock.held
    assert not (tmp_path / LOCK).exists()


def test_an_unwritable_folder_is_one_error(tmp_path: Path) -> None:
    with pytest.raises(pinforce.PinforceError, match="is not writable"):
        FolderLock(tmp_path / "missing").acquire()


def test_release_is_safe_twice() -> None:
    lock = FolderLock(Path("."))
    assert lock.release() is False
