"""The gap between runs: zero against itself, the offset planted in a copy whatever its time base, NaN
where the shapes differ; ``pinforce compare`` prints it and writes its table and figures."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from pinforce.cli.main import main
from pinforce.simulation.result import Result
from pinforce.viewing.gap import format_gaps, gap, gap_rows, plane_axes


def run(dt: float, offset: tuple[float, float, float] = (0.0, 0.0, 0.0), n: int = 3, p: int = 3) -> Result:
    """A circle of 0.1 m in the x-y plane over 1 s, sampled every dt; X, F and U shifted by ``offset``
    (path [m], force [N], torque [N·m], on the first axis of each)."""
    t = np.arange(0.0, 1.0 + dt / 2, dt)
    s = 2 * np.pi * t
    Xd = np.column_stack([0.5 + 0.1 * np.cos(s), 0.1 * np.sin(s), 0.2 + 0.0 * s])[:, :p]
    X = Xd + 0.002
    F = np.column_stack([t, 0 * t, -5.0 + t])
    U = np.column_stack([np.sin(k + s) for k in range(n)])
    X[:, 0] += offset[0]
    F[:, 0] += offset[1]
    U[:, 0] += offset[2]
    zeros = np.zeros((len(t), n))
    return Result(t, zeros, zeros, X, 0 * X, Xd, 0 * Xd, U, F, dt, "rk4", metadata={"controller": "robust"})


def test_a_run_against_itself_has_no_gap() -> None:
    r = run(1e-3)
    figures = gap(r, r)
    assert figures["compared_s"] == pytest.approx(1.0)
    assert all(figures[k] == 0.0 for k in figures if k != "compared_s")


def test_a_planted_offset_is_the_gap_on_another_time_base() -> None:
    """A copy at 0.5 ms, shifted by 3 mm, 0.4 N and 0.7 N·m: each gap is that shift, rms and max,
    to the interpolation's error (O(dt²) of a circle of 0.1 m: below 1e-6 m)."""
    reference, other = run(1e-3), run(5e-4, offset=(3e-3, 0.4, 0.7))
    figures = gap(reference, other)
    assert figures["rms_path_gap_m"] == pytest.approx(3e-3, abs=1e-6)
    assert figures["max_path_gap_m"] == pytest.approx(3e-3, abs=1e-6)
    assert figures["rms_force_gap_n"] == pytest.approx(0.4, rel=1e-9)  # F is linear in t: exact
    assert figures["max_torque_gap_nm"] == pytest.approx(0.7, abs=1e-4)


def test_only_the_common_span_is_compared() -> None:
    short = run(1e-3)
    short.t, short.X, short.F, short.U = short.t[:501], short.X[:501], short.F[:501], short.U[:501]
    assert gap(run(1e-3), short)["compared_s"] == pytest.approx(0.5)


def test_runs_of_other_shapes_have_no_gap_of_that_quantity() -> None:
    figures = gap(run(1e-3), run(1e-3, n=7))
    assert math.isnan(figures["rms_torque_gap_nm"]) and figures["rms_path_gap_m"] == pytest.approx(0.0)
    rows = gap_rows(["sim", "robot"], [run(1e-3), run(1e-3, n=7)])
    line = format_gaps(rows).splitlines()[1]
    assert line.split()[0] == "robot" and line.split()[-2:] == ["-", "-"]


def test_the_plane_of_the_path_is_the_one_it_spans() -> None:
    assert plane_axes(run(1e-3).Xd) == (0, 1)
    assert plane_axes(run(1e-3).Xd[:, [0, 2, 1]]) == (0, 2)


def test_compare_prints_the_gap_and_writes_its_table_and_figures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folders = []
    for name, r in (("sim", run(1e-3)), ("robot", run(1e-3, offset=(1e-3, 0.5, 0.2)))):
        r.save(tmp_path / name)
        folders.append(str(tmp_path / name))
    out = tmp_path / "cmp"
    assert main(["compare", *folders, "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "the gap to sim, on its time base:" in printed
    with (out / "compare_gap.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["run"] for r in rows] == ["robot"]
    assert float(rows[0]["rms_path_gap_m"]) == pytest.approx(1e-3, abs=1e-9)
    assert float(rows[0]["rms_force_gap_n"]) == pytest.approx(0.5, rel=1e-9)
    assert all((out / name).stat().st_size > 0 for name in ("compare_path.png", "compare_torques.png"))
