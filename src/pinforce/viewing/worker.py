"""Figures drawn beside the simulation: a process forked once a run is built (issue 22, point 7).

Importing matplotlib and drawing a run's figures took most of a run's wall time after its simulation.
The worker is forked (POSIX ``fork``, so it holds the built run as the parent does) before the
simulation starts, imports matplotlib meanwhile (``prepare``), and waits for the result. Once sent it
(:meth:`FigureWorker.send`), it forks once more and the two processes draw every other figure each
(``draw(task, part, parts)`` with part 0 and 1 of 2), on two cores at once, while the parent writes the
arrays and the summary; :meth:`FigureWorker.wait` says whether every figure was written.

The worker collects no garbage while it imports, then freezes what the import made (``gc.freeze``), so
that the collections while drawing look at the figures' objects only: 11-13 % less CPU for the import
and for each half, interleaved runs against a worker that collects as usual.

It is only a shortcut. Where it cannot help (no ``fork``, a single CPU) none is started; if it fails in
any way (an exception in a figure, a process killed, no answer within ``timeout``) the parent draws the
figures itself, so that the files, and any error, are those of a run without a worker. The worker
ignores SIGINT, SIGTERM and SIGHUP (the parent acts on them, :mod:`pinforce.signals`), exits when the
parent closes its pipe unused, and always by ``os._exit`` (nothing of the parent's runs twice).
"""

from __future__ import annotations

import gc
import os
import pickle
import select
import signal
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from pinforce.signals import SIGNALS

TIMEOUT_S = 300.0  # [s] the longest wait for the figures before they are drawn in the parent instead
DONE, FAILED = b"1", b"0"


def cpus() -> int:
    """The CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class FigureWorker:
    """The parent's side of a worker process: its pid and the two pipes (the task out, the answer in)."""

    def __init__(self, pid: int, task_fd: int, answer_fd: int) -> None:
        self.pid = pid
        self._task_fd: int | None = task_fd
        self._answer_fd: int | None = answer_fd
        self.sent = False
        self._answer: bytes | None = None

    @classmethod
    def start(
        cls, prepare: Callable[[], None], draw: Callable[[Any, int, int], object]
    ) -> FigureWorker | None:
        """Fork a worker that runs ``prepare()`` at once and ``draw(task, part, 2)`` once sent a task;
        None where a worker cannot help (no ``fork``, fewer than two CPUs)."""
        if not hasattr(os, "fork") or cpus() < 2:
            return None
        task_r, task_w = os.pipe()
        answer_r, answer_w = os.pipe()
        for stream in (sys.stdout, sys.stderr):
            stream.flush()
        pid = os.fork()
        if pid == 0:  # the worker
            code = 1
            try:
                os.close(task_w)
                os.close(answer_r)
                code = _serve(task_r, answer_w, prepare, draw)
            finally:
                os._exit(code)
        os.close(task_r)
        os.close(answer_w)
        return cls(pid, task_w, answer_r)

    def send(self, task: Any, timeout: float = TIMEOUT_S) -> bool:
        """Hand the worker its task (pickled), waiting up to ``timeout`` [s] for it to take it; False if
        it could not (then :meth:`wait` is False too)."""
        if self._task_fd is None:
            return False
        try:
            self.sent = _write_all(
                self._task_fd, pickle.dumps(task, protocol=pickle.HIGHEST_PROTOCOL), timeout
            )
        except Exception:  # a worker gone (EPIPE), or a task that does not pickle: the parent draws
            self.sent = False
        os.close(self._task_fd)
        self._task_fd = None
        return self.sent

    def wait(self, timeout: float = TIMEOUT_S) -> bool:
        """Whether the worker drew and wrote every figure of its task (waiting up to ``timeout`` [s]);
        the worker is ended and reaped either way."""
        if self._answer is None and self.sent and self._answer_fd is not None:
            try:
                ready, _, _ = select.select([self._answer_fd], [], [], timeout)
                self._answer = os.read(self._answer_fd, 1) if ready else b""
            except OSError:
                self._answer = b""
        self.close()
        return self._answer == DONE

    def close(self) -> None:
        """End and reap the worker: an answered one exits by itself, an unused one is killed (it holds
        nothing but its imports), one still drawing is waited for (its files must not land after the
        parent's) up to :data:`TIMEOUT_S`, then killed."""
        if self._answer is None and self.sent:
            self.wait()
            return
        for fd in (self._task_fd, self._answer_fd):
            if fd is not None:
                os.close(fd)
        self._task_fd = self._answer_fd = None
        if self.pid:
            if self._answer not in (DONE, FAILED):  # unused (it holds only its imports), or not answering
                _kill(self.pid)
            _reap(self.pid)
            self.pid = 0


@contextmanager
def figure_worker(
    prepare: Callable[[], None], draw: Callable[[Any, int, int], object], enabled: bool = True
) -> Iterator[FigureWorker | None]:
    """A worker (:meth:`FigureWorker.start`) for the block, or None; ended and reaped when it ends."""
    worker = FigureWorker.start(prepare, draw) if enabled else None
    try:
        yield worker
    finally:
        if worker is not None:
            worker.close()


def _serve(
    task_fd: int, answer_fd: int, prepare: Callable[[], None], draw: Callable[[Any, int, int], object]
) -> int:
    """The worker's life: prepare, wait for a task, draw half of it while a second process draws the
    other half, answer DONE or FAILED; its exit status."""
    for s in SIGNALS:
        signal.signal(s, signal.SIG_IGN)
    gc.disable()  # importing matplotlib makes objects to keep, not garbage: no collection meanwhile
    prepare()
    gc.freeze()  # and collections while drawing look at the figures' objects only (11-13 % less CPU)
    gc.enable()
    data = _read_all(task_fd)
    if not data:  # closed unused
        return 0
    task = pickle.loads(data)
    worker = os.getpid()
    other = os.fork()
    if other == 0:
        code = 1
        try:
            _die_with(worker)
            draw(task, 1, 2)
            code = 0
        finally:
            os._exit(code)
    try:
        draw(task, 0, 2)
        drawn = True
    except Exception:  # the parent draws them again, and meets the error itself
        drawn = False
    _, status = os.waitpid(other, 0)
    drawn = drawn and os.waitstatus_to_exitcode(status) == 0
    os.write(answer_fd, DONE if drawn else FAILED)
    return 0


def _die_with(parent: int) -> None:
    """Have the kernel kill this process if ``parent`` ends first (Linux's PR_SET_PDEATHSIG), so that a
    worker killed by the run (:meth:`FigureWorker.close`) takes its second process with it; elsewhere
    nothing is asked. Exits if ``parent`` has ended already."""
    if sys.platform.startswith("linux"):
        import ctypes

        PR_SET_PDEATHSIG = 1
        try:
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:
        os._exit(1)


def _write_all(fd: int, data: bytes, timeout: float) -> bool:
    """Write ``data`` to the pipe ``fd``; False if the reader has not taken it all within ``timeout``
    [s] (a worker that hangs)."""
    deadline = time.monotonic() + timeout
    os.set_blocking(fd, False)
    view = memoryview(data)
    while view:
        try:
            view = view[os.write(fd, view) :]
            continue
        except BlockingIOError:  # the pipe is full: wait until the worker reads
            pass
        remaining = deadline - time.monotonic()
        if remaining <= 0.0 or not select.select([], [fd], [], remaining)[1]:
            return False
    return True


def _read_all(fd: int) -> bytes:
    chunks = []
    while chunk := os.read(fd, 1 << 20):
        chunks.append(chunk)
    return b"".join(chunks)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def _reap(pid: int) -> None:
    try:
        os.waitpid(pid, 0)
    except ChildProcessError:
        pass
