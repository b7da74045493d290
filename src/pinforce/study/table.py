"""The sweep's table, ``runs.csv``: its columns, its cells, written atomically and read back."""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from pinforce.files import atomic
from pinforce.simulation.metrics import METRICS
from pinforce.study.tasks import RunTask

CSV_NAME = "runs.csv"
PARTIAL_NAME = "runs.partial.csv"  # rows of an unfinished sweep, beside the table they may replace


def columns_of(tasks: list[RunTask]) -> list[str]:
    """run, part, key, seed, every swept key (sorted), the metrics, message."""
    keys = sorted({k for t in tasks for k in t.params})
    return ["run", "part", "key", "seed", *keys, *METRICS, "message"]


def row_of(task: RunTask, metrics: dict[str, Any]) -> dict[str, Any]:
    """A run's row: its index, part, key, noise seed and swept values, then its metrics."""
    seed = task.table["uncertainty"]["seed"]
    row: dict[str, Any] = {"run": task.index, "part": task.part, "key": task.key, "seed": seed}
    row.update(task.params)
    row.update({k: v for k, v in metrics.items() if not k.startswith("_")})
    return row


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


def write_table(path: Path, columns: list[str], rows: Iterable[dict[str, Any]]) -> None:
    """Write the rows as CSV, atomically (a temporary file renamed over ``path``)."""
    with atomic(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: format_value(row.get(k)) for k in columns})


def read_table(path: str | Path) -> list[dict[str, Any]]:
    """Rows of a runs.csv, numbers as floats, true/false as bools, JSON lists decoded."""
    with Path(path).open(newline="", encoding="utf-8") as fh:
        return [{k: parse_value(v) for k, v in row.items()} for row in csv.DictReader(fh)]


def done_rows(out_dir: Path, tasks: list[RunTask]) -> dict[str, dict[str, Any]]:
    """The rows of ``out_dir``'s table and partial table whose key is one of ``tasks``, by key."""
    keys = {t.key for t in tasks}
    rows: dict[str, dict[str, Any]] = {}
    for name in (CSV_NAME, PARTIAL_NAME):
        path = out_dir / name
        if path.is_file():
            rows.update({r["key"]: r for r in read_table(path) if r.get("key") in keys})
    return rows


def parse_value(text: str) -> Any:
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if text.startswith("["):
        return json.loads(text)
    try:
        return float(text)
    except ValueError:
        return text
