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

from pinforce.errors import PinforceError
from pinforce.files import write_text
from pinforce.scenario.build import build
from pinforce.scenario.load import parse_scenario
from pinforce.study import executors
from pinforce.study.outcome import SweepOutcome
from pinforce.study.report import write_report
from pinforce.study.spec import RunTask, SweepSpec, describe_params, expand, spec_error
from pinforce.study.table import CSV_NAME, columns_of, format_value, row_of, write_table

INFO_NAME = "sweep.json"


def check_builds(spec: SweepSpec, tasks: list[RunTask]) -> None:
    """Build the first run of each part, so a bad robot or gain stops the sweep before it starts."""
    seen: set[str] = set()
    for task in tasks:
        if task.part in seen:
            continue
        seen.add(task.part)
        try:
            build(parse_scenario(task.table, task.scenario_path))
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
    progress: bool = True,
    report: bool = True,
    on_row: Callable[[dict[str, Any]], None] | None = None,
) -> SweepOutcome:
    """Run every run of the spec and write ``runs.csv``, ``sweep.json`` and ``report.html`` into out_dir.

    Executor: serial if asked (or with one worker), a Dask cluster if a scheduler
    address is given, else ``workers`` local processes (default: os.cpu_count()).
    On Ctrl-C the finished rows stay in runs.csv (sorted) and KeyboardInterrupt propagates.
    """
    tasks = expand(spec)
    check_builds(spec, tasks)
    if scheduler:
        executors.check_scheduler(scheduler)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    columns = columns_of(tasks)
    n_workers = 1 if serial else (workers or os.cpu_count() or 1)
    runs: executors.Runs
    if scheduler:
        executor, runs = "dask", executors.dask_cluster(tasks, scheduler)
    elif n_workers <= 1:
        executor, runs = "serial", executors.serial(tasks)
    else:
        executor, runs = "processes", executors.local_processes(tasks, n_workers)
    csv_path = out / CSV_NAME
    rows: list[dict[str, Any]] = []
    interrupted = False
    start = time.perf_counter()
    bar = _progress(len(tasks), spec.name, progress)
    try:
        with csv_path.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=columns)
            writer.writeheader()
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
    finally:
        runs.close()  # stops the executor (and its workers) now, not at garbage collection
        bar.close()
        wall = time.perf_counter() - start
        rows.sort(key=lambda r: r["run"])
        write_table(csv_path, columns, rows)
        info = {
            "name": spec.name,
            "spec": spec.path.name,
            "runs": len(tasks),
            "completed": len(rows),
            "interrupted": interrupted,
            "executor": executor,
            "workers": n_workers if executor != "dask" else None,
            "scheduler": scheduler,
            "wall_time_s": wall,
        }
        write_text(out / INFO_NAME, json.dumps(info, indent=2) + "\n")
    outcome = SweepOutcome(rows, len(tasks), wall, executor, n_workers, out, interrupted, columns)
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


def _progress(total: int, name: str, enabled: bool) -> Any:
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, desc=name, unit="run", file=sys.stderr, dynamic_ncols=True)
