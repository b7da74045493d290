"""The figure worker: a forked process that draws what it is sent, in two halves, and says whether it
did; any failure leaves the drawing to the parent; it never outlives its block."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from pinforce.viewing import worker as figure_worker_module
from pinforce.viewing.worker import DONE, FigureWorker, figure_worker

pytestmark = pytest.mark.skipif(
    not hasattr(os, "fork") or figure_worker_module.cpus() < 2, reason="a worker needs fork and two CPUs"
)


def _gone(pid: int) -> bool:
    """Whether ``pid`` was reaped (no zombie left): waitpid on it fails."""
    try:
        os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        return True
    return False


def _write_parts(task: tuple[str, int], part: int, parts: int) -> None:
    """Write part ``part`` of ``parts`` of a task (folder, count): one file per item, with its pid."""
    folder, count = task
    for i in range(part, count, parts):
        Path(folder, f"{i}.txt").write_text(f"{part} {os.getpid()}")


def test_it_draws_every_item_in_two_other_processes(tmp_path: Path) -> None:
    with figure_worker(lambda: None, _write_parts) as worker:
        assert worker is not None
        assert worker.send((str(tmp_path), 5))
        assert worker.wait()
        pid = worker.pid
    written = {p.name: p.read_text().split() for p in tmp_path.iterdir()}
    assert set(written) == {f"{i}.txt" for i in range(5)}
    assert [written[f"{i}.txt"][0] for i in range(5)] == ["0", "1", "0", "1", "0"]  # every other item
    pids = {int(pid_text) for _, pid_text in written.values()}
    assert len(pids) == 2 and os.getpid() not in pids  # drawn beside each other, not here
    assert pid == 0 or _gone(pid)


def _fails_in_one_half(task: tuple[str, int], part: int, parts: int) -> None:
    if part == 1:
        raise RuntimeError("a figure that cannot be drawn")
    _write_parts(task, part, parts)


@pytest.mark.parametrize("draw", [_fails_in_one_half, lambda task, part, parts: os._exit(9)])
def test_a_failure_in_either_process_is_answered_as_not_drawn(tmp_path: Path, draw) -> None:
    with figure_worker(lambda: None, draw) as worker:
        assert worker is not None and worker.send((str(tmp_path), 4))
        assert not worker.wait()


def test_a_task_that_does_not_pickle_is_not_sent(tmp_path: Path) -> None:
    with figure_worker(lambda: None, _write_parts) as worker:
        assert worker is not None
        assert not worker.send(lambda: None)
        assert not worker.wait()
    assert not list(tmp_path.iterdir())


def test_an_unused_worker_is_ended_and_reaped_with_its_block() -> None:
    with figure_worker(lambda: None, _write_parts) as worker:
        assert worker is not None
        pid = worker.pid
        os.kill(pid, 0)  # alive meanwhile
    assert _gone(pid)


def test_a_killed_worker_is_answered_as_not_drawn(tmp_path: Path) -> None:
    """A worker that dies (here killed, as the OOM killer would) gives no answer: the parent draws."""
    import signal

    worker = FigureWorker.start(lambda: None, _write_parts)
    assert worker is not None
    os.kill(worker.pid, signal.SIGKILL)
    worker.send((str(tmp_path), 2))
    assert not worker.wait(timeout=30.0)
    assert worker.pid == 0


def test_a_worker_that_does_not_answer_in_time_is_killed(tmp_path: Path) -> None:
    import time

    worker = FigureWorker.start(lambda: None, lambda task, part, parts: time.sleep(60))
    assert worker is not None
    pid = worker.pid
    assert worker.send((str(tmp_path), 2))
    started = time.perf_counter()
    assert not worker.wait(timeout=0.5)
    assert time.perf_counter() - started < 30.0 and _gone(pid)


def test_no_worker_where_it_cannot_help(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(figure_worker_module, "cpus", lambda: 1)
    assert FigureWorker.start(lambda: None, _write_parts) is None
    with figure_worker(lambda: None, _write_parts) as worker:
        assert worker is None


def test_the_answer_codes_differ() -> None:
    assert DONE != figure_worker_module.FAILED


@pytest.mark.skipif(not os.path.exists("/proc/self/stat"), reason="reads the process table in /proc")
def test_the_second_process_of_a_killed_worker_ends_with_it(tmp_path: Path) -> None:
    """The half drawn beside the worker: the kernel ends it when the worker is killed (no orphan that
    would write into the run's folder later)."""
    import time

    def sleep_and_note(task: tuple[str, int], part: int, parts: int) -> None:
        Path(task[0], f"{part}.pid").write_text(str(os.getpid()))
        time.sleep(60)

    worker = FigureWorker.start(lambda: None, sleep_and_note)
    assert worker is not None and worker.send((str(tmp_path), 2))
    second = tmp_path / "1.pid"
    deadline = time.perf_counter() + 30.0
    while not second.exists() and time.perf_counter() < deadline:
        time.sleep(0.01)
    assert not worker.wait(timeout=0.2)
    pid = int(second.read_text())
    while not _ended(pid) and time.perf_counter() < deadline:
        time.sleep(0.01)
    assert _ended(pid)


def _ended(pid: int) -> bool:
    """Whether process ``pid`` has ended: gone from /proc, or a zombie its new parent has yet to reap."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except (OSError, IndexError):
        return True


def test_a_worker_that_does_not_take_its_task_in_time_is_given_up(tmp_path: Path) -> None:
    """A worker stuck before reading (here in its preparation): a task larger than the pipe is not sent
    within the time allowed, and the worker is ended."""
    import time

    worker = FigureWorker.start(lambda: time.sleep(60), _write_parts)
    assert worker is not None
    pid = worker.pid
    started = time.perf_counter()
    assert not worker.send((str(tmp_path), 2, b"x" * (1 << 22)), timeout=0.5)  # 4 MiB: more than a pipe holds
    assert not worker.wait()
    assert time.perf_counter() - started < 30.0 and _gone(pid)


def test_a_large_task_is_sent_whole(tmp_path: Path) -> None:
    def write_size(task: tuple[str, bytes], part: int, parts: int) -> None:
        Path(task[0], f"{part}.size").write_text(str(len(task[1])))

    with figure_worker(lambda: None, write_size) as worker:
        assert worker is not None
        assert worker.send((str(tmp_path), bytes(range(256)) * (1 << 15)))  # 8 MiB
        assert worker.wait()
    assert {p.read_text() for p in tmp_path.iterdir()} == {str(1 << 23)}
