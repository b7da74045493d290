"""The sweep's table, ``runs.csv``: its columns, its cells, written atomically and read back."""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from pinforce.files import atomic
from pinforce.simulation.metrics import METRICS
from pinforce.study.tasks import RunTask

CSV_NAME = "runs.csv"
PARTIAL_NAME = "runs.partial.csv"  # rows of an unfinished sweep, beside the table they may replace
TEXT_COLUMNS = frozenset({"part", "key", "status", "message"})  # read back as text (or None), never numbers
INTEGER = re.compile(r"-?[0-9]+")  # a cell format_value wrote from an int (a float's repr has "." or "e")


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
    with atomic(path) as tmp, tmp.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: format_value(row.get(k)) for k in columns})


def read_table(path: str | Path, torn: bool = False) -> list[dict[str, Any]]:
    """Rows of a runs.csv as written: integers as ints (``run``, ``seed``), other numbers as floats,
    true/false as bools, JSON lists decoded, the text columns (:data:`TEXT_COLUMNS`) as text.

    ``torn``: the file may end in a row cut short (``runs.partial.csv`` of a sweep that was killed):
    a last line without its line end, and any row that does not parse, is left out.
    """
    with Path(path).open(newline="") as fh:
        text = fh.read()
    if torn and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.DictReader(io.StringIO(text, newline=""))
    rows = []
    for cells in reader:
        try:
            rows.append(_parse_row(cells, reader.fieldnames or []))
        except ValueError:
            if not torn:
                raise
    return rows


def _parse_row(cells: dict[str | None, Any], columns: Sequence[str]) -> dict[str, Any]:
    if None in cells or any(cells.get(k) is None for k in columns):
        raise ValueError(f"a row of {len(cells)} cells where the header has {len(columns)}")
    return {
        k: (v or None) if k in TEXT_COLUMNS else parse_value(v) for k, v in cells.items() if k is not None
    }


def done_rows(out_dir: Path, tasks: list[RunTask]) -> dict[str, dict[str, Any]]:
    """The rows of ``out_dir``'s table and partial table whose key is one of ``tasks``, by key (a torn last
    row of the partial table is left out: its run is run again)."""
    keys = {t.key for t in tasks}
    rows: dict[str, dict[str, Any]] = {}
    for name in (CSV_NAME, PARTIAL_NAME):
        path = out_dir / name
        if path.is_file():
            rows.update(
                {r["key"]: r for r in read_table(path, torn=name == PARTIAL_NAME) if r.get("key") in keys}
            )
    return rows


def parse_value(text: str) -> Any:
    """A cell as :func:`format_value` wrote it: "" None, true/false, JSON, an int, a float, else text."""
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if text.startswith(("[", "{")):
        return json.loads(text)
    if INTEGER.fullmatch(text):
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text
