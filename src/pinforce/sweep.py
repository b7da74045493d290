"""Sweeps: a grid or a seeded Monte Carlo of scenario variations, run serially, on local
processes or on a Dask cluster, one CSV row per run.

A spec (TOML) names a base scenario and one or more ``[[part]]`` tables; each
run is the base scenario with overrides by dotted key (``"environment.delta_Ke"``,
``"controller.type"``). A part's ``grid`` is a product of value lists; its
``random`` table draws ``samples`` values per grid point from distributions.
See ``examples/sweeps/study.toml`` for every key.

Reproducible: Monte-Carlo draws come from ``SeedSequence([seed, part])`` and each
run's noise seed from ``SeedSequence([seed, run])``, so the same spec gives the
same table, whatever the executor. Rows are written as runs finish (Ctrl-C
keeps them) and sorted by run index at the end. Runs may break condition (10)
(``simulation.allow_unstable`` is true unless the spec says otherwise): measuring
what happens then is what sweeps are for.
"""

from __future__ import annotations

import copy
import csv
import json
import math
import os
import signal
import sys
import time
from collections.abc import Callable, Generator, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pinforce.errors import PinforceError, SweepError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

SPEC_KEYS = ("name", "description", "scenario", "seed", "divergence_error_m", "base", "part")
PART_KEYS = ("name", "title", "base", "grid", "random", "samples", "report")
REPORT_KEYS = ("kind", "x", "y", "series", "metrics", "logx")
DISTRIBUTIONS = ("uniform", "normal", "choice")
CSV_NAME, INFO_NAME = "runs.csv", "sweep.json"


@dataclass(frozen=True)
class Part:
    """One block of runs: overrides in ``base``, a grid, random draws, and how to plot it."""

    name: str
    title: str
    base: dict[str, Any]
    grid: dict[str, list[Any]]
    random: dict[str, tuple[str, list[Any]]]
    samples: int
    report: dict[str, Any]


@dataclass(frozen=True)
class SweepSpec:
    name: str
    path: Path
    scenario: Path
    seed: int
    divergence_error_m: float
    base: dict[str, Any]
    parts: list[Part]
    description: str = ""


@dataclass(frozen=True)
class RunTask:
    """What a worker needs for one run: a full scenario table and where it came from."""

    index: int
    part: str
    params: dict[str, Any]
    table: dict[str, Any]
    scenario_path: str
    divergence_error_m: float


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


# -- the spec ------------------------------------------------------------------------------


def _fail(path: Path, message: str) -> SweepError:
    return SweepError(f"sweep {path}: {message}")


def _check_keys(path: Path, table: dict[str, Any], allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            raise _fail(path, f"unknown key '{key}' {where}; the keys allowed are: {', '.join(allowed)}")


def _values(path: Path, where: str, key: str, value: Any) -> list[Any]:
    """A grid axis: a non-empty list, or {start, stop, num} for num evenly spaced values."""
    if isinstance(value, list):
        if not value:
            raise _fail(path, f"{where} '{key}' has an empty range; give at least one value")
        return value
    if isinstance(value, dict):
        _check_keys(path, value, ("start", "stop", "num"), f"in the range of {where} '{key}'")
        try:
            start, stop, num = float(value["start"]), float(value["stop"]), value["num"]
        except (KeyError, TypeError, ValueError):
            raise _fail(path, f"{where} '{key}' range needs numbers start, stop and a whole num") from None
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise _fail(path, f"{where} '{key}' has an empty range (num = {num!r}); num must be >= 1")
        return [float(x) for x in np.linspace(start, stop, num)]
    raise _fail(path, f"{where} '{key}' must be a list of values or {{start, stop, num}}, got {value!r}")


def _distribution(path: Path, where: str, key: str, value: Any) -> tuple[str, list[Any]]:
    if not isinstance(value, dict) or len(value) != 1 or next(iter(value)) not in DISTRIBUTIONS:
        raise _fail(
            path,
            f"{where} '{key}' must be one of {{uniform = [low, high]}}, {{normal = [mean, std]}}, "
            f"{{choice = [values]}}, got {value!r}",
        )
    kind, args = next(iter(value.items()))
    if not isinstance(args, list) or not args or (kind != "choice" and len(args) != 2):
        raise _fail(path, f"{where} '{key}' {kind} needs {'values' if kind == 'choice' else 'two numbers'}")
    if kind == "uniform" and not args[0] <= args[1]:
        raise _fail(path, f"{where} '{key}' has an empty range: uniform low {args[0]} > high {args[1]}")
    return kind, args


def _overrides(path: Path, value: Any, where: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise _fail(path, f"{where} must be a table of dotted keys, got {value!r}")
    return dict(value)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec; every problem is a :class:`SweepError` of one line."""
    path = Path(path)
    if not path.is_file():
        raise SweepError(f"sweep spec not found: {path}")
    try:
        table = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise _fail(path, f"not valid TOML: {exc}") from None
    _check_keys(path, table, SPEC_KEYS, "at the top level")
    if "scenario" not in table or not isinstance(table["scenario"], str):
        raise _fail(path, "missing key 'scenario' (the path of the base scenario file)")
    scenario = Path(table["scenario"]).expanduser()
    scenario = scenario if scenario.is_absolute() else path.parent / scenario
    if not scenario.is_file():
        raise _fail(path, f"base scenario not found: {scenario}")
    seed = table.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise _fail(path, f"seed must be a whole number >= 0, got {seed!r}")
    div = table.get("divergence_error_m", 0.2)
    if isinstance(div, bool) or not isinstance(div, (int, float)) or not div > 0:
        raise _fail(path, f"divergence_error_m must be a positive number, got {div!r}")
    raw_parts = table.get("part", [{}])
    if not isinstance(raw_parts, list) or not raw_parts:
        raise _fail(path, "give at least one [[part]] table")
    parts, names = [], set()
    for i, raw in enumerate(raw_parts):
        name = raw.get("name", f"part{i + 1}")
        where = f"in [[part]] '{name}'"
        _check_keys(path, raw, PART_KEYS, where)
        if name in names:
            raise _fail(path, f"two parts are named '{name}'; give each [[part]] its own name")
        names.add(name)
        grid = {
            k: _values(path, f"{where}: grid key", k, v)
            for k, v in _overrides(path, raw.get("grid", {}), "grid").items()
        }
        rand = {
            k: _distribution(path, f"{where}: random key", k, v)
            for k, v in _overrides(path, raw.get("random", {}), "random").items()
        }
        samples = raw.get("samples", 1)
        if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            raise _fail(path, f"{where}: samples must be a whole number >= 1, got {samples!r}")
        report = raw.get("report", {})
        _check_keys(path, _overrides(path, report, "report"), REPORT_KEYS, f"in the report of part '{name}'")
        parts.append(
            Part(
                name,
                raw.get("title", name),
                _overrides(path, raw.get("base", {}), "base"),
                grid,
                rand,
                samples,
                report,
            )
        )
    return SweepSpec(
        name=table.get("name", path.stem),
        path=path,
        scenario=scenario,
        seed=seed,
        divergence_error_m=float(div),
        base=_overrides(path, table.get("base", {}), "base"),
        parts=parts,
        description=table.get("description", ""),
    )


def set_dotted(table: dict[str, Any], key: str, value: Any) -> None:
    """table["a"]["b"]["c"] = value for key "a.b.c", creating missing tables."""
    *heads, last = key.split(".")
    node = table
    for i, head in enumerate(heads):
        child = node.setdefault(head, {})
        if not isinstance(child, dict):
            raise SweepError(f"cannot set '{key}': '{'.'.join(heads[: i + 1])}' is a value, not a table")
        node = child
    node[last] = value


def _draw(rng: np.random.Generator, kind: str, args: list[Any]) -> Any:
    if kind == "uniform":
        return float(rng.uniform(args[0], args[1]))
    if kind == "normal":
        return float(rng.normal(args[0], args[1]))
    return args[int(rng.integers(len(args)))]


def run_seed(seed: int, index: int) -> int:
    """The seed of run ``index``'s measurement noise, from the spec's seed."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def expand(spec: SweepSpec) -> list[RunTask]:
    """Every run of the spec, validated (a bad override raises :class:`SweepError` naming it)."""
    from pinforce.scenario import parse_scenario

    base_table = tomllib.loads(spec.scenario.read_text())
    tasks: list[RunTask] = []
    for p_index, part in enumerate(spec.parts):
        rng = np.random.default_rng(np.random.SeedSequence([spec.seed, 1000 + p_index]))
        axes = list(part.grid)
        for point in _product([part.grid[k] for k in axes]):
            for _ in range(part.samples):
                params = dict(zip(axes, point, strict=True))
                params.update({k: _draw(rng, kind, args) for k, (kind, args) in part.random.items()})
                index = len(tasks)
                table = copy.deepcopy(base_table)
                set_dotted(table, "uncertainty.seed", run_seed(spec.seed, index))
                set_dotted(table, "simulation.allow_unstable", True)  # a sweep measures beyond (10)
                for key, value in (*spec.base.items(), *part.base.items(), *params.items()):
                    try:
                        set_dotted(table, key, value)
                    except SweepError as exc:
                        raise _fail(spec.path, f"part '{part.name}': {exc}") from None
                try:
                    parse_scenario(table, spec.scenario)
                except PinforceError as exc:
                    raise _fail(
                        spec.path, f"part '{part.name}', run {index} ({_label(params)}): {exc}"
                    ) from None
                tasks.append(
                    RunTask(index, part.name, params, table, str(spec.scenario), spec.divergence_error_m)
                )
    return tasks


def _product(lists: list[list[Any]]) -> Iterator[tuple[Any, ...]]:
    import itertools

    return itertools.product(*lists)


def _label(params: dict[str, Any]) -> str:
    return ", ".join(f"{k} = {v!r}" for k, v in params.items()) or "base"


def check_builds(spec: SweepSpec, tasks: list[RunTask]) -> None:
    """Build the first run of each part, so a bad robot or gain stops the sweep before it starts."""
    from pinforce.scenario import build, parse_scenario

    seen: set[str] = set()
    for task in tasks:
        if task.part in seen:
            continue
        seen.add(task.part)
        try:
            build(parse_scenario(task.table, task.scenario_path))
        except PinforceError as exc:
            raise _fail(
                spec.path, f"part '{task.part}', run {task.index} ({_label(task.params)}): {exc}"
            ) from None


# -- one run -------------------------------------------------------------------------------


def execute(task: RunTask) -> dict[str, Any]:
    """Build, simulate and measure one run; the row of the table (without the parameters).

    A run whose set-up is refused (for example gains that a grid value makes
    invalid) gets status ``error`` and its message, not an exception.
    Raises KeyboardInterrupt if the simulation was interrupted.
    """
    from pinforce.metrics import run_metrics
    from pinforce.result import INTERRUPTED
    from pinforce.runner import run_simulation
    from pinforce.scenario import build, parse_scenario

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
