"""The compiled backend of sweeps: runs grouped by what they share, a plan that says which runs
compile, and rows, table and report equal to the Python path's."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from helpers import TINY_SWEEP as TINY
from pinforce.study import batches
from pinforce.study.spec import load_spec
from pinforce.study.sweep import run_sweep
from pinforce.study.table import CSV_NAME, read_table
from pinforce.study.tasks import expand

GRID = TINY.split('[[part]]\nname = "noise"')[0]  # law (8) and PD against two ΔKe: all compile
IMPEDANCE = GRID + '[[part]]\nname = "impedance"\n[part.base]\n"controller.type" = "impedance"\n'
MONTE_CARLO = (
    GRID
    + """
[[part]]
name = "mc"
samples = 3
[part.random]
"environment.delta_Ke" = {uniform = [0.0, 300.0]}
"controller.K" = {uniform = [10.0, 50.0]}
"""
)


def _tasks(tmp_path: Path, text: str):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return load_spec(path), expand(load_spec(path))


def test_runs_that_differ_in_gains_stiffness_or_seed_share_a_group(tmp_path: Path) -> None:
    _, tasks = _tasks(tmp_path, MONTE_CARLO)
    keys = [batches.group_key(t) for t in tasks]
    assert keys[0] == keys[1] == keys[4] == keys[5] == keys[6]  # law (8): ΔKe and K are inputs
    assert keys[2] == keys[3] != keys[0]  # PD is another law, another group
    tasks[0].table["environment"]["depth"] = 0.02  # the depth moves the reference: another group
    assert batches.group_key(tasks[0]) != keys[1]


def test_the_plan_compiles_what_supports_it_and_says_what_does_not(tmp_path: Path) -> None:
    """By default as with --backend compiled: each group that has a compiled form runs compiled, the
    others (here impedance control) alone on the Python path."""
    _, tasks = _tasks(tmp_path, IMPEDANCE)
    for backend in (None, "compiled"):
        jobs, notices = batches.plan(tasks, backend, 2)
        assert sorted(t.index for job in jobs if job.compiled for t in job.tasks) == [0, 1, 2, 3]
        assert sorted(t.index for job in jobs if not job.compiled for t in job.tasks) == [4]
        assert len(notices) == 1 and notices[0].endswith(": those runs take the Python path")
        assert "(ImpedanceController) did not run on CasADi symbols" in notices[0]
    _, tasks = _tasks(tmp_path, TINY)  # its noise and model error compile too
    assert all(job.compiled for job in batches.plan(tasks, None, 2)[0])
    jobs, notices = batches.plan(tasks, "python", 2)
    assert not notices and not any(job.compiled for job in jobs)
    _, grid = _tasks(tmp_path, GRID)
    jobs, notices = batches.plan(grid, None, 1)
    assert not notices and all(job.compiled for job in jobs)
    assert sorted(t.index for job in jobs for t in job.tasks) == [0, 1, 2, 3]


def _table_cells(text: str) -> list[str]:
    return re.findall(r"<table>.*?</table>", text, flags=re.S)


def test_the_table_and_report_are_the_same_whichever_backend_ran_them(tmp_path: Path) -> None:
    spec, _ = _tasks(tmp_path, MONTE_CARLO)
    for backend in ("python", "compiled"):
        run_sweep(spec, tmp_path / backend, workers=2, progress=False, backend=backend)
    python, compiled = (read_table(tmp_path / b / CSV_NAME) for b in ("python", "compiled"))
    assert len(python) == len(compiled) == 7
    for p_row, c_row in zip(python, compiled, strict=True):
        assert p_row.keys() == c_row.keys()
        for key, value in p_row.items():
            if isinstance(value, float) and isinstance(c_row[key], float):
                assert c_row[key] == pytest.approx(value, rel=1e-9, abs=1e-12, nan_ok=True), key
            else:
                assert c_row[key] == value, key
    reports = [(tmp_path / b / "report.html").read_text() for b in ("python", "compiled")]
    assert _table_cells(reports[0]) == _table_cells(reports[1]) and _table_cells(reports[0])
    info = [(tmp_path / b / "sweep.json").read_text() for b in ("python", "compiled")]
    assert '"compiled_runs": 0' in info[0] and '"compiled_runs": 7' in info[1]


def test_a_run_refused_while_built_is_the_same_error_row_on_both_backends(tmp_path: Path) -> None:
    from pinforce.study.executors import execute, run_job

    _, tasks = _tasks(tmp_path, GRID)
    tasks[1].table["controller"]["Kp"] = [300.0, 500.0, 600.0]  # a shape only the robot can refuse
    compiled = run_job(batches.Job(tuple(tasks[:2]), True))
    assert compiled[0]["status"] == "completed"
    refused = {k: v for k, v in compiled[1].items() if k != "_wall_time_s"}
    assert refused == {k: v for k, v in execute(tasks[1]).items() if k != "_wall_time_s"}
    assert refused["status"] == "error"
