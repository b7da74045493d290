"""Executing a sweep's runs: one run measured, a run that fails as an error row, and the executors
(serial, local processes, Dask) giving the same rows."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import pytest

from helpers import TINY_SWEEP as TINY
from pinforce.errors import PinforceError
from pinforce.simulation.metrics import METRICS
from pinforce.study import cluster, executors, pool
from pinforce.study.spec import load_spec
from pinforce.study.sweep import run_sweep
from pinforce.study.table import CSV_NAME, format_value
from pinforce.study.tasks import RunTask, expand

GRID_ONLY = TINY.split('[[part]]\nname = "noise"')[0]


def _tasks(tmp_path: Path, text: str = TINY) -> list[RunTask]:
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return expand(load_spec(path))


def test_execute_measures_one_run(tmp_path: Path) -> None:
    task = _tasks(tmp_path)[0]
    row = executors.execute(task)
    assert list(row) == [*METRICS, "message", "_wall_time_s"]
    assert row["status"] == "completed" and row["message"] == "" and row["_wall_time_s"] > 0.0
    assert row["duration_s"] == pytest.approx(0.1) and row["condition_10_holds"] is True


def test_a_run_that_fails_while_built_is_an_error_row(tmp_path: Path) -> None:
    """A gain of the wrong shape passes the load checks (its shape needs the robot) and fails in build."""
    task = _tasks(tmp_path)[0]
    task.table["controller"]["Kp"] = [300.0, 500.0, 600.0]
    row = executors.execute(task)
    assert row["status"] == "error" and set(row) == {"status", "message", "_wall_time_s"}
    assert row["message"].startswith("gain Kp has shape (3,); expected 2 diagonal entries")


def test_a_run_refused_by_its_precondition_is_an_error_row(tmp_path: Path) -> None:
    task = _tasks(tmp_path)[0]
    task.table["simulation"]["allow_unstable"] = False
    task.table["environment"]["delta_Ke"] = [250.0, 50.0]  # Kp − Ke − ΔKe has the eigenvalue −50
    row = executors.execute(task)
    assert row["status"] == "error" and row["message"].startswith("condition (10) is broken")


def test_serial_yields_each_task_with_its_row_in_order(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path, GRID_ONLY)
    runs = list(executors.serial(tasks))
    assert [task for task, _ in runs] == tasks
    assert all(row["status"] == "completed" for _, row in runs)


def _cells(row: dict) -> dict:
    """The row as the table writes it (NaN compares equal as "nan"), without the wall time."""
    return {k: format_value(v) for k, v in row.items() if k != "_wall_time_s"}


def test_local_processes_give_the_rows_of_serial(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path, GRID_ONLY)
    serial = {task.index: _cells(row) for task, row in executors.serial(tasks)}
    parallel = {task.index: _cells(row) for task, row in pool.local_processes(tasks, 2)}
    assert parallel == serial


def test_dask_local_cluster_gives_the_same_rows(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    path = tmp_path / "spec.toml"
    path.write_text(GRID_ONLY)
    spec = load_spec(path)
    run_sweep(spec, tmp_path / "serial", serial=True, progress=False, report=False)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as c:
        outcome = run_sweep(
            spec, tmp_path / "dask", scheduler=c.scheduler_address, progress=False, report=False
        )
    assert outcome.executor == "dask" and len(outcome.rows) == 4
    assert (tmp_path / "dask" / CSV_NAME).read_text() == (tmp_path / "serial" / CSV_NAME).read_text()


def test_a_server_that_is_not_a_dask_scheduler_fails_within_the_timeout() -> None:
    """distributed.Client alone waits forever on a peer that never answers its handshake."""

    with socket.socket() as mute:
        mute.bind(("127.0.0.1", 0))
        mute.listen()  # connections are accepted by the kernel, and never answered
        start = time.monotonic()
        with pytest.raises(PinforceError, match=r"no Dask scheduler answers at tcp://127\.0\.0\.1:"):
            cluster.check_scheduler(f"tcp://127.0.0.1:{mute.getsockname()[1]}", timeout=1.0)
        assert time.monotonic() - start < 30.0  # a guard against waiting forever, not a timing


def test_a_closed_port_fails_within_the_timeout() -> None:

    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]  # free once closed
    start = time.monotonic()
    with pytest.raises(PinforceError, match="no Dask scheduler answers"):
        cluster.check_scheduler(f"tcp://127.0.0.1:{port}", timeout=1.0)
    assert time.monotonic() - start < 30.0  # a guard against waiting forever, not a timing
