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
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pinforce import signals
from pinforce.errors import PinforceError
from pinforce.files import write_text
from pinforce.scenario.build import build
from pinforce.scenario.folder import FolderLock
from pinforce.study import executors
from pinforce.study.batches import BACKENDS, plan
from pinforce.study.outcome import SweepOutcome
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
) -> SweepOutcome:
    """Run every run of the spec and write ``runs.csv``, ``sweep.json`` and ``report.html`` into out_dir.

    Executor: serial if asked (or with one worker), a Dask cluster if a scheduler
    address is given, else ``workers`` local processes (default: os.cpu_count()).
    Rows go to ``runs.partial.csv`` as runs finish; the sorted table replaces
    ``runs.csv`` when the sweep is done, or, if it is interrupted, only where it
    loses no row (there was no table, or ``resume`` kept its rows). With ``resume``,
    runs whose key is in the folder's tables are not run again. On Ctrl-C
    KeyboardInterrupt propagates once the tables are written.

    Backend (:func:`pinforce.study.batches.plan`): ``"compiled"`` or ``"python"``; None is the
    compiled backend if every run supports it, else the Python path (with a one-line notice).
    """
    if backend is not None and backend not in BACKENDS:
        raise PinforceError(f"unknown backend '{backend}'; choose one of {', '.join(BACKENDS)}")
    tasks = expand(spec)
    check_builds(spec, tasks)
    if scheduler:
        executors.check_scheduler(scheduler)
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise PinforceError(f"cannot create the sweep folder {out}: {exc.strerror}") from None
    with FolderLock(out):
        return _run(spec, tasks, out, workers, scheduler, serial, resume, progress, report, on_row, backend)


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
        executor, runs = "dask", executors.dask_cluster(todo, scheduler, jobs)
    elif n_workers <= 1:
        executor, runs = "serial", executors.serial(todo, jobs)
    else:
        executor, runs = "processes", executors.local_processes(todo, n_workers, jobs)
    rows: list[dict[str, Any]] = list(done.values())
    interrupted, lost = False, None
    start = time.perf_counter()
    bar = _progress(len(tasks), spec.name, progress, initial=len(done))
    try:
        with (out / PARTIAL_NAME).open("w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=columns)
            writer.writeheader()
            for row in rows:
                writer.writerow({k: format_value(row.get(k)) for k in columns})
            fh.flush()
            for task, metrics in runs:
                row = row_of(task, metrics)
                rows.append(row)
                writer.writerow({k: format_value(row.get(k)) for k in columns})
                fh.flush()
                bar.update(1)
                if on_row is not None:
                    on_row(row)
    except KeyboardInterrupt:
        interrupted = True
    except PinforceError as exc:  # the cluster went away: keep the rows, as for an interruption
        interrupted, lost = True, exc
    finally:
        with signals.deferred():
            runs.close()  # stops the executor (and its workers) now, not at garbage collection
            bar.close()
            wall = time.perf_counter() - start
            rows.sort(key=lambda r: int(r["run"]))
            table = out / CSV_NAME
            if not interrupted or resume or not table.exists():
                write_table(table, columns, rows)
                (out / PARTIAL_NAME).unlink(missing_ok=True)
            else:
                write_table(out / PARTIAL_NAME, columns, rows)
                print(
                    f"pinforce: the {len(rows)} finished runs are in {out / PARTIAL_NAME}; {table} is kept "
                    "(pinforce sweep --resume goes on from both)",
                    file=sys.stderr,
                )
            info = {
                "name": spec.name,
                "spec": spec.path.name,
                "runs": len(tasks),
                "completed": len(rows),
                "resumed": len(done),
                "interrupted": interrupted,
                "executor": executor,
                "workers": n_workers if executor != "dask" else None,
                "scheduler": scheduler,
                "compiled_runs": compiled,
                "python_runs": len(todo) - compiled,
                "wall_time_s": wall,
            }
            write_text(out / INFO_NAME, json.dumps(info, indent=2) + "\n")
    outcome = SweepOutcome(rows, len(tasks), wall, executor, n_workers, out, interrupted, columns)
    if lost is not None:
        raise lost
    if interrupted:
        raise KeyboardInterrupt
    if report:
        write_report(spec, outcome)
    return outcome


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
