"""A sweep's runs on local worker processes: a dead worker costs one error row, and no worker
outlives the sweep.

Each worker records, in memory shared with the sweep, the run it is executing. If one dies
(SIGKILL, a segfault, a plug-in's ``os._exit``), :class:`concurrent.futures.ProcessPoolExecutor`
breaks and fails every unfinished job: the run the dead worker was executing becomes an error
row naming how it died, and the other unfinished runs go to a fresh pool.

A worker dies with the sweep: on Linux the kernel sends it SIGKILL when its parent dies
(``prctl(PR_SET_PDEATHSIG)``), and everywhere a thread of its own exits it once its parent
is gone (the parent PID changes), within :data:`PARENT_POLL_S`.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from dataclasses import replace
from typing import Any

from pinforce.errors import PinforceError
from pinforce.study.batches import Job
from pinforce.study.executors import Runs, error_row, jobs_of, run_task
from pinforce.study.tasks import RunTask

WORKER_STOP_S = 1.0  # [s] a worker has to stop once terminated, before it is killed
PARENT_POLL_S = 0.5  # [s] between a worker's looks at its parent PID
PR_SET_PDEATHSIG = 1  # <linux/prctl.h>

_slots: Any = None  # in a worker: the shared array of (pid, run index) pairs, one per worker
_slot = -1  # in a worker: its pair in _slots


def _init_worker(sweep: int, slots: Any, count: Any) -> None:
    """A worker leaves Ctrl-C to the sweep, which stops it, dies of SIGTERM and SIGHUP at once, and
    dies with its parent (the sweep, process ``sweep``, or under forkserver the server it started);
    it takes a free pair of ``slots`` to record its runs in."""
    global _slots, _slot
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for signum in (signal.SIGTERM, getattr(signal, "SIGHUP", None)):
        if signum is not None:
            signal.signal(signum, signal.SIG_DFL)
    die_with_parent(os.getppid())
    try:
        os.kill(sweep, 0)
    except ProcessLookupError:  # the sweep died before the parent was read
        os._exit(1)
    with count.get_lock():
        _slot, count.value = count.value, count.value + 1
    _slots = slots
    if _slot < len(slots) // 2:
        slots[2 * _slot] = os.getpid()


def die_with_parent(parent: int) -> None:
    """Exit this process when process ``parent`` (its parent now) is gone: PR_SET_PDEATHSIG on Linux,
    and a daemon thread watching os.getppid() everywhere (PR_SET_PDEATHSIG follows the parent's
    thread that forked, not the process)."""
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - a libc without prctl
            pass
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), name="pinforce-parent", daemon=True).start()


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(PARENT_POLL_S)
    os._exit(1)


def _run_job(job: Job) -> list[dict[str, Any]]:
    """:func:`pinforce.study.executors.run_job`, each run's index recorded in the worker's pair first."""
    rows = []
    record = _slots is not None and 0 <= _slot < len(_slots) // 2
    for task in job.tasks:
        if record:
            _slots[2 * _slot + 1] = task.index
        rows.append(run_task(task, job))
    if record:
        _slots[2 * _slot + 1] = -1
    return rows


class _Pool:
    """A ProcessPoolExecutor whose workers record their runs (see the module) and are stopped by PID."""

    def __init__(self, workers: int) -> None:
        self.slots = multiprocessing.Array("q", [0, -1] * workers, lock=False)
        count = multiprocessing.Value("i", 0)
        self.executor = ProcessPoolExecutor(
            max_workers=workers, initializer=_init_worker, initargs=(os.getpid(), self.slots, count)
        )
        self.processes: dict[int, Any] = {}

    def submit(self, jobs: list[Job]) -> dict[Future[list[dict[str, Any]]], Job]:
        futures = {self.executor.submit(_run_job, job): job for job in jobs}
        self.processes = dict(getattr(self.executor, "_processes", None) or {})
        return futures

    def stop(self) -> None:
        """Stop the workers now: on Ctrl-C or an error the pool would otherwise finish the queued runs
        before exiting (shutdown() forgets its processes, so take them first)."""
        self.processes.update(getattr(self.executor, "_processes", None) or {})
        self.executor.shutdown(wait=False, cancel_futures=True)
        for process in self.processes.values():
            process.terminate()
        for process in self.processes.values():
            process.join(WORKER_STOP_S)
            if process.is_alive():
                process.kill()
                process.join()

    def deaths(self) -> dict[int, str]:
        """After :meth:`stop`: the run each worker was executing, by run index, and how it died; only the
        workers that died of something else than the SIGTERM of the pool's stop if there are any."""
        running: dict[int, str] = {}
        for pid, index in zip(self.slots[0::2], self.slots[1::2], strict=True):
            process = self.processes.get(pid)
            if index >= 0 and process is not None and process.exitcode is not None:
                running[index] = _how(process.exitcode)
        killed = {i: how for i, how in running.items() if how != _how(-signal.SIGTERM)}
        return killed or running


def _how(exitcode: int) -> str:
    if exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    return f"exit status {exitcode}"


def local_processes(tasks: list[RunTask], workers: int, jobs: list[Job] | None = None) -> Runs:
    """The runs on ``workers`` local processes; a run whose worker died is an error row (see the module)."""
    queue = jobs_of(tasks, jobs)
    for _ in range(len(tasks) + 1):  # each broken pool ends at least one run
        pool, broken = _Pool(workers), []
        try:
            futures = pool.submit(queue)
            for future in as_completed(futures):
                job = futures[future]
                try:
                    rows = future.result()
                except BrokenProcessPool:
                    broken.append(job)
                    continue
                yield from zip(job.tasks, rows, strict=True)
        finally:
            pool.stop()
        if not broken:
            return
        deaths = pool.deaths()
        queue = []
        for job in broken:
            for task in job.tasks:
                if task.index in deaths:
                    message = f"its worker process died ({deaths[task.index]}); the sweep went on"
                    yield task, error_row(message)
            rest = tuple(task for task in job.tasks if task.index not in deaths)
            if rest:
                queue.append(replace(job, tasks=rest))
        if not queue:
            return
    raise PinforceError(f"the sweep's worker processes kept dying ({workers} workers); see the error rows")
