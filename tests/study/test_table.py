"""The sweep's table, runs.csv: its columns, exact cells, empty cells for what a law does not declare."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from helpers import TINY_SWEEP
from pinforce.cli.main import main
from pinforce.simulation.metrics import METRICS
from pinforce.study.spec import load_spec
from pinforce.study.sweep import run_sweep
from pinforce.study.table import (
    CSV_NAME,
    PARTIAL_NAME,
    columns_of,
    format_value,
    parse_value,
    read_table,
    row_of,
    write_table,
)
from pinforce.study.tasks import RunTask, expand


def _tasks(tmp_path: Path) -> list[RunTask]:
    path = tmp_path / "spec.toml"
    path.write_text(TINY_SWEEP)
    return expand(load_spec(path))


def test_the_columns(tmp_path: Path) -> None:
    columns = columns_of(_tasks(tmp_path))
    swept = ["controller.type", "environment.delta_Ke", "uncertainty.mass_scale"]  # sorted
    assert columns == ["run", "part", "key", "seed", *swept, *METRICS, "message"]
    assert CSV_NAME == "runs.csv"
    assert {"condition_10_holds", "condition_10_margin", "preconditions_hold"} <= set(columns)


def test_a_row_has_the_run_its_seed_its_values_and_its_metrics_without_private_keys(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path)
    task = tasks[1]
    row = row_of(task, {"status": "completed", "rms_error_m": 0.01, "_wall_time_s": 1.2})
    assert len({t.key for t in tasks}) == len(tasks) and task.key == _tasks(tmp_path)[1].key
    assert row == {
        "run": 1,
        "part": "grid",
        "key": task.key,
        "seed": task.table["uncertainty"]["seed"],
        "controller.type": task.params["controller.type"],
        "environment.delta_Ke": task.params["environment.delta_Ke"],
        "status": "completed",
        "rms_error_m": 0.01,
    }


@pytest.mark.parametrize(
    ("value", "cell"),
    [
        (None, ""),  # e.g. condition_10_holds of a law without condition (10)
        (True, "true"),
        (False, "false"),
        (0.1 + 0.2, "0.30000000000000004"),  # exact: repr
        (math.nan, "nan"),
        (3, "3"),
        ([200.0, 400.0], "[200.0, 400.0]"),
        ({"a": 1}, '{"a": 1}'),
        ("robust", "robust"),
    ],
)
def test_cells(value, cell: str) -> None:
    assert format_value(value) == cell


@pytest.mark.parametrize(
    ("cell", "value"),
    [
        ("true", True),
        ("false", False),
        ("[1.0, 2.0]", [1.0, 2.0]),
        ("2.5", 2.5),
        ("robust", "robust"),
        ("", None),  # an empty cell: e.g. condition_10_holds of a law without condition (10)
    ],
)
def test_cells_read_back(cell: str, value) -> None:
    assert parse_value(cell) == value


def test_the_table_is_written_atomically_and_read_back(tmp_path: Path) -> None:
    path = tmp_path / CSV_NAME
    columns = ["run", "part", "x", "condition_10_holds", "margin", "message"]
    rows = [
        {
            "run": 0,
            "part": "a",
            "x": [1.0, 2.0],
            "condition_10_holds": True,
            "margin": 0.1 + 0.2,
            "message": "",
        },
        {"run": 1, "part": "a", "x": 0.5, "condition_10_holds": None, "margin": math.nan, "message": "x, y"},
    ]
    write_table(path, columns, rows)
    assert [p.name for p in tmp_path.iterdir()] == [CSV_NAME]  # the temporary file was renamed over it
    back = read_table(path)
    assert back[0] == {
        "run": 0.0,
        "part": "a",
        "x": [1.0, 2.0],
        "condition_10_holds": True,
        "margin": 0.1 + 0.2,
        "message": None,  # an empty cell reads back as None
    }
    assert (
        back[1]["condition_10_holds"] is None
        and math.isnan(back[1]["margin"])
        and back[1]["message"] == "x, y"
    )
    write_table(path, columns, rows[:1])  # written again: replaced, not appended
    assert len(read_table(path)) == 1


def test_a_resume_that_runs_nothing_rewrites_the_table_byte_for_byte(tmp_path: Path) -> None:
    """run and seed stay integers ("0", not "0.0"), and every other cell reads back as it was written."""
    path = tmp_path / "spec.toml"
    path.write_text(TINY_SWEEP)
    out = tmp_path / "out"
    run_sweep(load_spec(path), out, serial=True, progress=False, report=False)
    table = (out / CSV_NAME).read_bytes()
    resumed = run_sweep(load_spec(path), out, serial=True, progress=False, report=False, resume=True)
    assert len(resumed.rows) == 6 and (out / CSV_NAME).read_bytes() == table
    rows = read_table(out / CSV_NAME)
    assert [r["run"] for r in rows] == list(range(6)) and all(type(r["seed"]) is int for r in rows)


@pytest.mark.parametrize("cut", [-7, -1, 40])
def test_a_torn_last_row_of_the_partial_table_is_run_again(tmp_path: Path, cut: int) -> None:
    """A sweep killed while it wrote a row leaves it cut short: --resume drops it, runs it again and gives
    the table of an uninterrupted sweep (cut: where the last row is cut, as a slice's end)."""
    path = tmp_path / "spec.toml"
    path.write_text(TINY_SWEEP)
    run_sweep(load_spec(path), tmp_path / "whole", serial=True, progress=False, report=False)
    table = (tmp_path / "whole" / CSV_NAME).read_bytes()
    lines = table.splitlines(keepends=True)[:5]  # the header and 4 rows
    last = lines[-1]
    assert len(last) > 60
    lines[-1] = last[:cut]
    out = tmp_path / "out"
    out.mkdir()
    (out / PARTIAL_NAME).write_bytes(b"".join(lines))
    status = main(["sweep", str(path), "--out", str(out), "--serial", "--resume", "--no-progress"])
    assert status == 0
    assert (out / CSV_NAME).read_bytes() == table and not (out / PARTIAL_NAME).exists()
