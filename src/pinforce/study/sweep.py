"""Sweeps: the runs of a spec (:mod:`pinforce.study.spec`), executed serially, on local
processes or on a Dask cluster (:mod:`pinforce.study.executors`), one CSV row per run.

Rows are written as runs finish (Ctrl-C keeps them) and sorted by run index at
the end, so the same spec gives the same table whatever the executor.
"""

from __future__ import annotations

import csv
import json
import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from pinforce import signals
from pinforce.compiled.choose import BACKENDS
from pinforce.errors import PinforceError, SweepError
from pinforce.files import write_text
from pinforce.scenario.build import build
from pinforce.scenario.folder import FolderLock
from pinforce.study import cluster, executors, pool
from pinforce.study.batches import plan
from pinforce.study.outcome import SweepOutcome
from pinforce.study.plugins import guarded
from pinforce.study.report import write_report
from pinforce.study.spec import SweepSpec, spec_error
from pinforce.study.table import (
    CSV_NAME,
    PARTIAL_NAME,
    columns_of,
    done_rows,
    format_value,
    row_of,
    write_table,
)
from pinforce.study.tasks import RunTask, describe_params, expand

INFO_NAME = "sweep.json"


def check_builds(spec: SweepSpec, tasks: list[RunTask]) -> None:
    """Build the first run of each part, so a bad robot or gain stops the sweep before it starts."""
    seen: set[str] = set()
    for task in tasks:
        if task.part in seen:
            continue
        seen.add(task.part)
        try:
            with guarded(task.table):
                build(task.scenario())
        except PinforceError as exc:
            raise spec_error(
                spec.path, f"part '{task.part}', run {task.index} ({describe_params(task.params)}): {exc}"
            ) from None


def run_sweep(
    spec: SweepSpec,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    serial: bool = False,
    resume: bool = False,
    progress: bool = True,
    report: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
    backend: str | None = None,
    worker_timeout: float | None = None,
) -> SweepOutcome:
    """Run every run of the spec and write ``runs.csv``, ``sweep.json`` and ``report.html`` into out_dir.

    Executor: serial if asked (or with one worker), a Dask cluster if a scheduler
    address is given, else ``workers`` local processes (default: os.cpu_count()).
    Rows go to ``runs.partial.csv`` as runs finish; the sorted table replaces
    ``runs.csv`` when the sweep is done, or, if it is interrupted, only where it
    loses no row (there was no table, or ``resume`` kept its rows); the same for a sweep that
    ends with an error (a lost cluster, a full disk, a bug). With ``resume``,
    runs whose key is in the folder's tables are not run again. On Ctrl-C
    KeyboardInterrupt propagates once the tables are written.

    On a Dask cluster, ``worker_timeout`` [s] without a worker able to run a task ends the sweep
    (:func:`pinforce.study.cluster.dask_cluster`; None: :data:`~pinforce.study.cluster.WORKER_TIMEOUT_S`).
    A dead local worker costs the run it was executing (an error row) and the sweep goes on
    (:mod:`pinforce.study.pool`).

    Backend (:func:`pinforce.study.batches.plan`): ``"compiled"`` or ``"python"``; None is the
    compiled backend if every run supports it, else the Python path (with a one-line notice).
    """
    if backend is not None and backend not in BACKENDS:
        raise PinforceError(f"unknown backend '{backend}'; choose one of {', '.join(BACKENDS)}")
    worker_timeout = cluster.WORKER_TIMEOUT_S if worker_timeout is None else worker_timeout
    if not worker_timeout > 0.0:  # NaN too
        raise SweepError(f"--worker-timeout must be > 0 s, got {worker_timeout:g}")
    tasks = expand(spec)
    check_builds(spec, tasks)
    if scheduler:
        cluster.check_scheduler(scheduler)
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PinforceError(f"cannot create the sweep folder {out}: {exc.strerror}") from None
    with FolderLock(out):
        return _run(
            spec,
            tasks,
            out,
            workers,
            scheduler,
            serial,
            resume,
            progress,
            report,
            on_row,
            backend,
            worker_timeout,
        )


def _run(
    spec: SweepSpec,
    tasks: list[RunTask],
    out: Path,
    workers: int | None,
    scheduler: str | None,
    serial: bool,
    resume: bool,
    progress: bool,
    report: bool,
    on_row: Callable[[dict[str, Any]], None] | None,
    backend: str | None,
    worker_timeout: float,
) -> SweepOutcome:
    columns = columns_of(tasks)
    done = done_rows(out, tasks) if resume else {}
    todo = [t for t in tasks if t.key not in done]
    n_workers = 1 if serial else (workers or os.cpu_count() or 1)
    jobs, notices = plan(todo, backend, n_workers)
    for notice in notices:
        print(f"pinforce: {notice}", file=sys.stderr)
    compiled = sum(len(job.tasks) for job in jobs if job.compiled)
    runs: executors.Runs
    if scheduler:
        executor, runs = "dask", cluster.dask_cluster(todo, scheduler, jobs, worker_timeout)
    elif n_workers <= 1:
        executor, runs = "serial", executors.serial(todo, jobs)
    else:
        executor, runs = "processes", pool.local_processes(todo, n_workers, jobs)
    rows: list[dict[str, Any]] = list(done.values())
    finished, lost = False, None
    start = time.perf_counter()
    bar = _progress(len(tasks), spec.name, progress, initial=len(done))
    partial = out / PARTIAL_NAME
    try:
        with _Partial(out, columns, rows) as table:
            for task, metrics in runs:
                row = row_of(task, metrics)
                rows.append(row)
                table.append(row)
                bar.update(1)
                if on_row is not None:
                    on_row(row)
        finished = True
    except KeyboardInterrupt:
        pass
    except PinforceError as exc:  # the cluster went away, or the disk is full: keep the rows so far
        lost = exc
    finally:
        with signals.deferred():
            runs.close()  # stops the executor (and its workers) now, not at garbage collection
            bar.close()
            wall = time.perf_counter() - start
            rows.sort(key=lambda r: int(r["run"]))
            info = {
                "name": spec.name,
                "spec": spec.path.name,
                "runs": len(tasks),
                "completed": len(rows),
                "resumed": len(done),
                "interrupted": not finished,
                "executor": executor,
                "workers": n_workers if executor != "dask" else None,
                "scheduler": scheduler,
                "compiled_runs": compiled,
                "python_runs": len(todo) - compiled,
                "wall_time_s": wall,
            }
            try:
                with _writes(out):
                    _write_tables(out, columns, rows, finished, resume)
                    write_text(out / INFO_NAME, json.dumps(info, indent=2) + "\n")
            except PinforceError as exc:
                lost = lost or exc
                _drop_if_rowless(partial)
    outcome = SweepOutcome(rows, len(tasks), wall, executor, n_workers, out, not finished, columns)
    if lost is not None:
        raise lost
    if not finished:
        raise KeyboardInterrupt
    if report:
        with _writes(out):
            write_report(spec, outcome)
    return outcome


def _write_tables(
    out: Path, columns: list[str], rows: list[dict[str, Any]], finished: bool, resume: bool
) -> None:
    """The sorted rows to ``runs.csv``, unless that would lose rows: a sweep that did not finish (interrupted,
    its cluster lost, a bug) leaves a complete table whole, and its rows in ``runs.partial.csv``."""
    table, partial = out / CSV_NAME, out / PARTIAL_NAME
    if finished or resume or not table.exists():  # resume: the rows include the table's
        write_table(table, columns, rows)
        partial.unlink(missing_ok=True)
        return
    write_table(partial, columns, rows)
    print(
        f"pinforce: the {len(rows)} finished runs are in {partial}; {table} is kept "
        "(pinforce sweep --resume goes on from both)",
        file=sys.stderr,
    )


class _Partial:
    """``runs.partial.csv``, a row appended and flushed as each run finishes; its write errors, and only
    those, are bad input naming the folder (:func:`_writes`)."""

    def __init__(self, out: Path, columns: list[str], rows: list[dict[str, Any]]) -> None:
        self.out, self.columns = out, columns
        with _writes(out):
            self.fh = (out / PARTIAL_NAME).open("w", newline="", encoding="utf-8")
        self.writer = csv.DictWriter(self.fh, fieldnames=columns)
        try:
            with _writes(out):
                self.writer.writeheader()
                for row in rows:
                    self.writer.writerow({k: format_value(row.get(k)) for k in columns})
                self.fh.flush()
        except PinforceError:
            self.__exit__()
            raise

    def append(self, row: dict[str, Any]) -> None:
        with _writes(self.out):
            self.writer.writerow({k: format_value(row.get(k)) for k in self.columns})
            self.fh.flush()

    def __enter__(self) -> _Partial:
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the file; a failing last flush is an error only if no other is on its way."""
        try:
            with _writes(self.out):
                self.fh.close()
        except PinforceError:
            if not exc or exc[0] is None:
                raise


@contextmanager
def _writes(out: Path) -> Iterator[None]:
    """An OSError meanwhile (a full disk, a folder made read-only) is bad input naming the folder (exit 2)."""
    try:
        yield
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise PinforceError(
            f"cannot write the sweep's tables in {out}: {reason}; free space there or give another --out "
            "(pinforce sweep --resume goes on from the rows kept)"
        ) from None


def _drop_if_rowless(partial: Path) -> None:
    """Remove a ``runs.partial.csv`` that holds no row (a write that failed at its start)."""
    try:
        if partial.is_file() and len(partial.read_bytes().splitlines()) <= 1:
            partial.unlink()
    except OSError:
        pass


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass


def _progress(total: int, name: str, enabled: bool, initial: int = 0) -> Any:
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=name, unit="run", file=sys.stderr, dynamic_ncols=True)
