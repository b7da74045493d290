"""The sweep's table, runs.csv: its columns, exact cells, empty cells for what a law does not declare."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from helpers import TINY_SWEEP
from pinforce.simulation.metrics import METRICS
from pinforce.study.spec import load_spec
from pinforce.study.table import (
    CSV_NAME,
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
