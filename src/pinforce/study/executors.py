"""Executing a sweep's runs: one run, and the executors that run many (serial here, local processes in
:mod:`pinforce.study.pool`, Dask in :mod:`pinforce.study.cluster`).

Each executor yields ``(task, row)`` as runs finish; closing the generator stops it
and its workers.
"""

from __future__ import annotations

import time
from collections.abc import Generator
from typing import Any

from pinforce.errors import PinforceError
from pinforce.scenario.build import build
from pinforce.scenario.load import Scenario
from pinforce.scenario.run import run_simulation
from pinforce.simulation.metrics import run_metrics
from pinforce.simulation.result import INTERRUPTED
from pinforce.study.batches import Job, execute_compiled
from pinforce.study.plugins import guarded
from pinforce.study.tasks import RunTask

Runs = Generator[tuple[RunTask, dict[str, Any]], None, None]


def execute(task: RunTask) -> dict[str, Any]:
    """Build, simulate and measure one run; the row of the table (without the parameters).

    A run refused while it is built or simulated (for example gains that a grid value
    makes invalid), or whose plug-in raised (:mod:`pinforce.study.plugins`), gets status
    ``error`` and its message, not an exception.
    Raises KeyboardInterrupt if the simulation was interrupted.
    """
    start = time.perf_counter()
    scenario: list[Scenario] = []
    try:
        with guarded(task.table, lambda: scenario[0] if scenario else None):
            scenario.append(task.scenario())
            setup = build(scenario[0])
            result = run_simulation(setup)
    except PinforceError as exc:
        return error_row(str(exc), time.perf_counter() - start)
    if result.status == INTERRUPTED:
        raise KeyboardInterrupt
    row = run_metrics(result, setup, task.divergence_error_m)
    row["message"] = result.message
    row["_wall_time_s"] = time.perf_counter() - start
    return row


def error_row(message: str, wall_time_s: float | None = None) -> dict[str, Any]:
    """The row of a run that did not give a result, and why."""
    row: dict[str, Any] = {"status": "error", "message": message}
    if wall_time_s is not None:
        row["_wall_time_s"] = wall_time_s
    return row


def run_task(task: RunTask, job: Job) -> dict[str, Any]:
    """The row of one of a job's runs: compiled if the job is, else (or if it cannot be) on the Python
    path (:func:`execute`)."""
    row = None
    if job.compiled:
        try:
            with guarded(task.table):
                row = execute_compiled(task, job.group)
        except PinforceError as exc:  # a plug-in that raised while its group was built or run
            return error_row(str(exc))
    return execute(task) if row is None else row


def run_job(job: Job) -> list[dict[str, Any]]:
    """The rows of a job's runs, in order (:func:`run_task`)."""
    return [run_task(task, job) for task in job.tasks]


def jobs_of(tasks: list[RunTask], jobs: list[Job] | None) -> list[Job]:
    """The jobs given, or one run per job on the Python path."""
    return jobs if jobs is not None else [Job((task,), False) for task in tasks]


def serial(tasks: list[RunTask], jobs: list[Job] | None = None) -> Runs:
    """The runs in this process; ``jobs`` (:func:`pinforce.study.batches.plan`) say how to group them."""
    for job in jobs_of(tasks, jobs):
        yield from zip(job.tasks, run_job(job), strict=True)
