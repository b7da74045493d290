"""A real Dask cluster: a scheduler and two workers as separate processes on loopback, working
outside the checkout; the sweep's scenario folder deleted before the runs; a worker killed, and
the scheduler lost, mid-sweep."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from helpers import PAPER, PLANAR3, dump_toml, paper_table
from helpers import TINY_SWEEP as TINY
from pinforce.cli.main import main
from pinforce.errors import PinforceError
from pinforce.study import cluster as dask_executor
from pinforce.study import executors, pool
from pinforce.study.spec import load_spec
from pinforce.study.sweep import run_sweep
from pinforce.study.table import CSV_NAME, PARTIAL_NAME, format_value, read_table
from pinforce.study.tasks import RunTask, expand

DASK = Path(sys.executable).with_name("dask")
pytestmark = pytest.mark.skipif(not DASK.exists(), reason="needs the dask command of distributed")


class Cluster:
    """A scheduler and workers started here, each in its own process group, stopped by PID."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.file = folder / "scheduler.json"
        self.groups: list[subprocess.Popen[bytes]] = []

    def _start(self, *args: str) -> subprocess.Popen[bytes]:
        proc = subprocess.Popen(
            [str(DASK), *args],
            cwd=self.folder,  # outside the checkout
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        self.groups.append(proc)
        return proc

    def _start_python(self, code: str, name: str) -> subprocess.Popen[bytes]:
        """A worker ``name`` run by ``python -c code`` (in its own process: no nanny)."""
        proc = subprocess.Popen(
            [sys.executable, "-c", code, "--scheduler-file", str(self.file), "--nthreads", "1", "--no-nanny",
             "--no-dashboard", "--name", name, "--local-directory", str(self.folder / name),
             "--host", "127.0.0.1"],
            cwd=self.folder, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        )  # fmt: skip
        self.groups.append(proc)
        return proc

    def start_scheduler(self) -> subprocess.Popen[bytes]:
        self.file.unlink(missing_ok=True)
        proc = self._start(
            "scheduler",
            "--host",
            "127.0.0.1",
            "--port",
            "0",
            "--no-dashboard",
            "--scheduler-file",
            str(self.file),
        )
        deadline = time.monotonic() + 60
        while not self.file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        return proc

    def start_worker(self, name: str) -> subprocess.Popen[bytes]:
        return self._start(
            "worker",
            "--scheduler-file",
            str(self.file),
            "--nthreads",
            "1",
            "--no-dashboard",
            "--name",
            name,
            "--local-directory",
            str(self.folder / name),
            "--host",
            "127.0.0.1",
        )

    @property
    def address(self) -> str:
        import json

        return str(json.loads(self.file.read_text())["address"])

    def wait_for_workers(self, count: int) -> None:
        from distributed import Client

        with Client(self.address, timeout=30) as client:
            client.wait_for_workers(count, timeout=90)

    @staticmethod
    def kill(proc: subprocess.Popen[bytes]) -> None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(timeout=30)

    def stop(self) -> list[int]:
        """Kill every process group started here; the PIDs still alive after (none, one hopes)."""
        for proc in self.groups:
            self.kill(proc)
        deadline = time.monotonic() + 10
        while (left := [p.pid for p in self.groups if _group_alive(p.pid)]) and time.monotonic() < deadline:
            time.sleep(0.1)
        return left


def _group_alive(group: int) -> bool:
    """Whether a process of the group still runs (zombies waiting for their reaper do not)."""
    for status in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = status.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group and fields[0] != "Z":  # fields: state, ppid, pgrp, ...
            return True
    return False


@pytest.fixture
def scheduler(tmp_path: Path) -> Iterator[Cluster]:
    """A scheduler alone; a test starts the workers it needs."""
    folder = tmp_path / "cluster"
    folder.mkdir()
    started = Cluster(folder)
    try:
        started.start_scheduler()
        yield started
    finally:
        assert started.stop() == []  # scheduler and workers stopped by PID, none left


@pytest.fixture
def cluster(scheduler: Cluster) -> Cluster:
    """The scheduler with two workers."""
    scheduler.start_worker("w1")
    scheduler.start_worker("w2")
    scheduler.wait_for_workers(2)
    return scheduler


def _own_scenario_tasks(tmp_path: Path, text: str) -> list[RunTask]:
    """A sweep over a scenario with its own URDF in a folder of its own, expanded, then the folder deleted."""
    folder = tmp_path / "mine"
    folder.mkdir()
    shutil.copy(PLANAR3, folder / "arm.urdf")
    table = paper_table()
    table["robot"]["urdf"] = "arm.urdf"
    (folder / "scenario.toml").write_text(dump_toml(table) + "\n")
    (folder / "spec.toml").write_text(text.replace(PAPER.as_posix(), "scenario.toml"))
    tasks = expand(load_spec(folder / "spec.toml"))
    shutil.rmtree(folder)
    return tasks


def _rows(runs: executors.Runs) -> dict[int, dict]:
    """The table's cells of each run, by run index (each run once)."""
    rows: dict[int, dict] = {}
    for task, row in runs:
        assert task.index not in rows  # never twice
        rows[task.index] = {k: format_value(v) for k, v in row.items() if not k.startswith("_")}
    return rows


def test_a_sweep_on_a_real_cluster_needs_no_file_of_the_users_and_equals_local_processes(
    tmp_path: Path, cluster: Cluster
) -> None:
    tasks = _own_scenario_tasks(tmp_path, TINY)
    remote = _rows(dask_executor.dask_cluster(tasks, cluster.address))
    local = _rows(pool.local_processes(tasks, 2))
    assert sorted(remote) == list(range(len(tasks)))
    assert all(row["status"] == "completed" for row in remote.values()), remote
    assert remote == local


def test_a_worker_killed_mid_sweep_loses_no_row(tmp_path: Path, cluster: Cluster) -> None:
    slow = TINY.replace('"simulation.duration" = 0.1', '"simulation.duration" = 0.6').replace(
        "[0.0, 200.0]", "[0.0, 50.0, 100.0, 150.0, 200.0, 250.0]"
    )
    tasks = _own_scenario_tasks(tmp_path, slow)
    rows: dict[int, dict] = {}
    for task, row in dask_executor.dask_cluster(tasks, cluster.address):
        assert task.index not in rows
        rows[task.index] = row
        if len(rows) == 2:
            cluster.kill(cluster.groups[1])  # worker w1, with whatever it was running
    assert sorted(rows) == list(range(len(tasks)))  # every run, once
    assert all(r["status"] in ("completed", "error") for r in rows.values())
    errors = [r["message"] for r in rows.values() if r["status"] == "error"]
    assert all("cluster could not run it" in m for m in errors)


WITHOUT_PINFORCE = (  # a Dask worker in a process where pinforce cannot be imported
    "import sys; sys.modules['pinforce'] = None; from distributed.cli.dask_worker import main; main()"
)


def _spec(tmp_path: Path, text: str = TINY) -> Path:
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return path


def test_a_scheduler_without_workers_fails_within_the_worker_timeout(
    tmp_path: Path, scheduler: Cluster, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    argv = ["sweep", str(_spec(tmp_path)), "--out", str(out), "--scheduler", scheduler.address]
    start = time.monotonic()
    status = main([*argv, "--worker-timeout", "2", "--no-progress", "--backend", "python"])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert f"no worker able to run the sweep's tasks at the Dask scheduler {scheduler.address} for 2 s" in err
    assert "with 6 runs left" in err and "--worker-timeout" in err
    assert time.monotonic() - start < 30


def test_a_sweep_whose_only_worker_dies_fails_within_the_worker_timeout(
    tmp_path: Path, scheduler: Cluster
) -> None:
    worker = scheduler.start_worker("only")
    scheduler.wait_for_workers(1)
    seen: list[dict] = []

    def kill_the_worker(row: dict) -> None:
        seen.append(row)
        if len(seen) == 1:
            scheduler.kill(worker)

    spec = load_spec(_spec(tmp_path))
    with pytest.raises(
        PinforceError, match=r"no worker able to run .* \(the only one died, or none joined\)"
    ):
        run_sweep(
            spec, tmp_path / "out", scheduler=scheduler.address, progress=False, worker_timeout=2.0,
            on_row=kill_the_worker, backend="python",
        )  # fmt: skip
    kept = read_table(tmp_path / "out" / CSV_NAME)  # the rows before the death are kept
    assert 1 <= len(kept) < 6


def test_workers_without_pinforce_are_found_at_submission(tmp_path: Path, scheduler: Cluster) -> None:
    scheduler._start_python(WITHOUT_PINFORCE, "bare")
    scheduler.wait_for_workers(1)
    spec = load_spec(_spec(tmp_path))
    start = time.monotonic()
    with pytest.raises(
        PinforceError, match=r"no Dask worker at tcp://127\.0\.0\.1:\d+ can import pinforce \("
    ):
        run_sweep(spec, tmp_path / "out", scheduler=scheduler.address, progress=False, worker_timeout=60.0)
    assert time.monotonic() - start < 30  # at submission, not after the worker timeout


def test_a_lost_scheduler_is_one_line_of_pinforce_and_resume_finishes_the_sweep(
    tmp_path: Path, cluster: Cluster
) -> None:
    """The command ends in bounded time, keeps the finished rows, and prints none of Dask's own lines."""
    slow = TINY.replace('"simulation.duration" = 0.1', '"simulation.duration" = 0.6').replace(
        "[0.0, 200.0]", "[0.0, 50.0, 100.0, 150.0, 200.0, 250.0]"
    )
    out = tmp_path / "out"
    argv = ["sweep", str(_spec(tmp_path, slow)), "--out", str(out), "--scheduler", cluster.address]
    proc = subprocess.Popen(
        [sys.executable, "-m", "pinforce", *argv, "--no-progress", "--backend", "python"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline:
        partial = out / PARTIAL_NAME
        if partial.exists() and len(partial.read_text().splitlines()) >= 3:
            break
        time.sleep(0.05)
    cluster.kill(cluster.groups[0])
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, err
    assert err.strip().splitlines() == [err.strip()] and "lost the Dask scheduler" in err, err
    kept = read_table(out / CSV_NAME)  # there was no table: the finished rows make it
    assert len(kept) >= 2 and not (out / PARTIAL_NAME).exists()
    spec = load_spec(tmp_path / "spec.toml")
    done = run_sweep(spec, out, serial=True, resume=True, progress=False, report=False)
    assert [r["run"] for r in read_table(out / CSV_NAME)] == list(range(done.total))


def test_the_runs_go_to_the_workers_that_have_pinforce(tmp_path: Path, scheduler: Cluster) -> None:
    scheduler.start_worker("good")
    scheduler._start_python(WITHOUT_PINFORCE, "bare")
    scheduler.wait_for_workers(2)
    spec = load_spec(_spec(tmp_path))
    with pytest.warns(
        UserWarning, match=r"Dask workers without pinforce get no run: tcp://127\.0\.0\.1:\d+$"
    ):
        outcome = run_sweep(spec, tmp_path / "out", scheduler=scheduler.address, progress=False, report=False)
    assert [r["status"] for r in outcome.rows] == ["completed"] * 6
