"""Sweeps: the runs of a spec (:mod:`pinforce.sweep_spec`), executed serially, on local
processes or on a Dask cluster, one CSV row per run.

Rows are written as runs finish (Ctrl-C keeps them) and sorted by run index at
the end, so the same spec gives the same table whatever the executor.
"""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Generator, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pinforce.errors import PinforceError, SweepError
from pinforce.sweep_spec import RunTask, SweepSpec, describe_params, expand, load_spec, spec_error

if sys.version_info >= (3, 11):
    pass
else:  # pragma: no cover
    pass

CSV_NAME, INFO_NAME = "runs.csv", "sweep.json"


@dataclass
class SweepOutcome:
    rows: list[dict[str, Any]]
    total: int
    wall_time_s: float
    executor: str
    workers: int
    out_dir: Path
    interrupted: bool = False
    columns: list[str] = field(default_factory=list)


def check_builds(spec: SweepSpec, tasks: list[RunTask]) -> None:
    """Build the first run of each part, so a bad robot or gain stops the sweep before it starts."""
    from pinforce.assembly import build
    from pinforce.scenario import parse_scenario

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


# -- one run -------------------------------------------------------------------------------


def execute(task: RunTask) -> dict[str, Any]:
    """Build, simulate and measure one run; the row of the table (without the parameters).

    A run whose set-up is refused (for example gains that a grid value makes
    invalid) gets status ``error`` and its message, not an exception.
    Raises KeyboardInterrupt if the simulation was interrupted.
    """
    from pinforce.assembly import build
    from pinforce.metrics import run_metrics
    from pinforce.result import INTERRUPTED
    from pinforce.runner import run_simulation
    from pinforce.scenario import parse_scenario

    start = time.perf_counter()
    try:
        setup = build(parse_scenario(task.table, task.scenario_path))
    except PinforceError as exc:
        return {"status": "error", "message": str(exc), "_wall_time_s": time.perf_counter() - start}
    result = run_simulation(setup)
    if result.status == INTERRUPTED:
        raise KeyboardInterrupt
    row = run_metrics(result, setup, task.divergence_error_m)
    row["message"] = result.message
    row["_wall_time_s"] = time.perf_counter() - start
    return row


def columns_of(tasks: list[RunTask]) -> list[str]:
    """run, part, seed, every swept key (sorted), the metrics, message."""
    from pinforce.metrics import METRICS

    keys = sorted({k for t in tasks for k in t.params})
    return ["run", "part", "seed", *keys, *METRICS, "message"]


def format_value(value: Any) -> str:
    """A CSV cell: floats by repr (exact, deterministic), bools as true/false, lists as JSON."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else repr(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    return str(value)


def _row(task: RunTask, metrics: dict[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"run": task.index, "part": task.part, "seed": task.table["uncertainty"]["seed"]}
    row.update(task.params)
    row.update({k: v for k, v in metrics.items() if not k.startswith("_")})
    return row


# -- executors -----------------------------------------------------------------------------


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _serial(tasks: list[RunTask]) -> Generator[tuple[RunTask, dict[str, Any]], None, None]:
    for task in tasks:
        yield task, execute(task)


def _local(tasks: list[RunTask], workers: int) -> Generator[tuple[RunTask, dict[str, Any]], None, None]:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    pool = ProcessPoolExecutor(max_workers=workers, initializer=_ignore_sigint)
    try:
        futures = {pool.submit(execute, task): task for task in tasks}
        for future in as_completed(futures):
            yield futures[future], future.result()
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
        for process in list((getattr(pool, "_processes", None) or {}).values()):
            process.terminate()  # the workers we started, on Ctrl-C or an error


def _dask(tasks: list[RunTask], address: str) -> Generator[tuple[RunTask, dict[str, Any]], None, None]:
    try:
        from distributed import Client, as_completed
    except ImportError as exc:  # pragma: no cover
        raise PinforceError(
            "the Dask executor needs dask[distributed]: pip install 'dask[distributed]'"
        ) from exc
    try:
        client = Client(address, timeout=10)
    except OSError as exc:
        raise PinforceError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    futures = []
    try:
        futures = client.map(execute, tasks, pure=False)
        by_key = {f.key: t for f, t in zip(futures, tasks, strict=True)}
        for future in as_completed(futures):
            yield by_key[future.key], future.result()
    finally:
        client.cancel(futures)
        client.close()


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
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    columns = columns_of(tasks)
    runs: Generator[tuple[RunTask, dict[str, Any]], None, None]
    n_workers = 1 if serial else (workers or os.cpu_count() or 1)
    if scheduler:
        executor, runs = "dask", _dask(tasks, scheduler)
    elif n_workers <= 1:
        executor, runs = "serial", _serial(tasks)
    else:
        executor, runs = "processes", _local(tasks, n_workers)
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
                row = _row(task, metrics)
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
        (out / INFO_NAME).write_text(json.dumps(info, indent=2) + "\n")
    outcome = SweepOutcome(rows, len(tasks), wall, executor, n_workers, out, interrupted, columns)
    if interrupted:
        raise KeyboardInterrupt
    if report:
        from pinforce.report import write_report

        write_report(spec, outcome)
    return outcome


def write_table(path: Path, columns: list[str], rows: Iterable[dict[str, Any]]) -> None:
    """Write the rows as CSV, atomically (a temporary file renamed over ``path``)."""
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: format_value(row.get(k)) for k in columns})
    tmp.replace(path)


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a runs.csv, numbers as floats, true/false as bools, JSON lists decoded."""
    with Path(path).open(newline="") as fh:
        return [{k: parse_value(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def parse_value(text: str) -> Any:
    if text in ("true", "false"):
        return text == "true"
    if text.startswith("["):
        return json.loads(text)
    try:
        return float(text)
    except ValueError:
        return text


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


# -- the command line ----------------------------------------------------------------------


def add_sweep_arguments(parser: Any) -> None:
    """The flags of ``pinforce sweep``."""
    parser.add_argument("spec", type=Path, help="sweep spec TOML file")
    parser.add_argument("--out", type=Path, help="output folder (default: runs/sweeps/<spec name>)")
    parser.add_argument("--workers", type=int, help="local worker processes (default: the number of CPUs)")
    parser.add_argument("--scheduler", help="address of a Dask scheduler, e.g. tcp://10.0.0.5:8786")
    parser.add_argument("--serial", action="store_true", help="run in this process, one run after another")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def sweep_command(args: Any) -> int:
    """``pinforce sweep``: expand, run, write the table and the report."""
    if args.workers is not None and args.workers < 1:
        raise SweepError(f"--workers must be >= 1, got {args.workers}")
    spec = load_spec(args.spec)
    out = args.out or Path("runs") / "sweeps" / spec.name
    outcome = run_sweep(
        spec,
        out,
        workers=args.workers,
        scheduler=args.scheduler,
        serial=args.serial,
        progress=not args.no_progress,
    )
    diverged = sum(1 for r in outcome.rows if r.get("diverged") is True)
    print(
        f"{spec.name}: {len(outcome.rows)} runs ({diverged} diverged) in {outcome.wall_time_s:.1f} s "
        f"on {outcome.executor}" + (f" x{outcome.workers}" if outcome.executor == "processes" else "")
    )
    print(f"table in {out / CSV_NAME}, report in {out / 'report.html'}")
    return 0
