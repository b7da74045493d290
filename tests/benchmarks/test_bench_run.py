"""benchmarks/bench_run.py: the command it times is `pinforce run` into a folder of its own, without the
viewer; it reports medians of its samples; a failing run is an error, not a time. No timing is asserted."""

from __future__ import annotations

import statistics
import sys
from pathlib import Path
from types import ModuleType

import pytest

from helpers import PAPER, benchmarks_importable


@pytest.fixture(scope="module")
def bench() -> ModuleType:
    with benchmarks_importable():
        import bench_run
    return bench_run


def test_the_command_is_a_run_without_the_viewer(bench: ModuleType, tmp_path: Path) -> None:
    argv = bench.command(PAPER, tmp_path / "out", ["simulation.duration=0.05"])
    assert argv[:4] == [sys.executable, "-m", "pinforce", "run"]
    assert argv[4:] == [
        *(str(PAPER), "--no-viewer", "--out", str(tmp_path / "out"), "--overwrite"),
        *("--set", "simulation.duration=0.05"),
    ]


def test_it_reports_the_medians_of_its_runs(bench: ModuleType, monkeypatch: pytest.MonkeyPatch) -> None:
    samples = iter([(9.0, 9.0), (3.0, 1.0), (1.0, 0.5), (2.0, 2.0)])  # the first is the warm-up
    monkeypatch.setattr(bench, "time_once", lambda argv: next(samples))
    r = bench.run_wall(PAPER, repeats=3)
    assert r["run_wall_samples_s"] == [3.0, 1.0, 2.0] and r["run_repeats"] == 3
    assert r["run_wall_s"] == statistics.median([3.0, 1.0, 2.0]) == 2.0 and r["run_cpu_s"] == 1.0
    assert "2.00 s wall" in bench.format_line(r)


def test_a_run_that_fails_is_an_error(bench: ModuleType, tmp_path: Path) -> None:
    with pytest.raises(RuntimeError, match="exited with 2"):
        bench.time_once(bench.command(tmp_path / "missing.toml", tmp_path / "out"))


def test_a_short_run_is_timed(bench: ModuleType) -> None:
    r = bench.run_wall(PAPER, repeats=1, overrides=["simulation.duration=0.02"])
    assert r["run_wall_s"] > 0.0 and r["run_cpu_s"] > 0.0
