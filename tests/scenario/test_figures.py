"""A run's figures as independent jobs: the parts of any split draw each figure once between them, the
same files as one part; and a half-written figure's temporary file is what remove_strays removes."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER
from pinforce.scenario.figures import draw_figures, figure_jobs, remove_strays, share
from pinforce.scenario.folder import FIGURES, MONITOR_FIGURE
from pinforce.viewing.worker import cpus

MONITORED = {"simulation.duration": 0.05, "simulation.control_period": 0.0005, "monitor.enabled": True}


@pytest.fixture(scope="module")
def run() -> tuple[pinforce.Setup, pinforce.Result]:
    """The paper scenario for 0.05 s, with the monitor on (five figures)."""
    scenario = pinforce.load_scenario(PAPER, overrides=MONITORED)
    setup = pinforce.build(scenario)
    return setup, pinforce.run_simulation(setup)


def test_the_jobs_are_the_runs_figures(run, tmp_path: Path) -> None:
    setup, result = run
    assert [name for name, _ in figure_jobs(result, setup, tmp_path)] == [*FIGURES, MONITOR_FIGURE]
    assert not list(tmp_path.iterdir())  # listing the jobs draws nothing


@pytest.mark.parametrize("parts", [2, 3])
def test_the_parts_of_a_split_draw_each_figure_once(run, tmp_path: Path, parts: int) -> None:
    setup, result = run
    whole = tmp_path / "whole"
    whole.mkdir()
    assert draw_figures(result, setup, whole) == [*FIGURES, MONITOR_FIGURE]
    split = tmp_path / "split"
    split.mkdir()
    drawn = [draw_figures(result, setup, split, part, parts) for part in range(parts)]
    assert sorted(name for names in drawn for name in names) == sorted([*FIGURES, MONITOR_FIGURE])
    assert all(names for names in drawn)
    for name in (*FIGURES, MONITOR_FIGURE):
        assert (whole / name).read_bytes() == (split / name).read_bytes(), name


def test_a_run_of_one_sample_has_no_figures(run, tmp_path: Path) -> None:
    setup, result = run
    one = pinforce.Result(**{**result.__dict__, "t": result.t[:1]})
    assert figure_jobs(one, setup, tmp_path) == []


def test_remove_strays_removes_figures_temporaries_only(tmp_path: Path) -> None:
    kept = ["fig1_path.png", ".fig1_path.png", "summary.json", ".trajectory.x1y2.npz", "notes.txt"]
    strays = [".fig1_path.k3j_9a.png", ".fig5_monitor.abc.png", ".fig6_orientation.q.png"]
    for name in kept + strays:
        (tmp_path / name).write_bytes(b"x")
    remove_strays(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(kept)


@pytest.mark.parametrize(("count", "parts"), [(4, 2), (5, 2), (6, 2), (6, 3), (1, 2), (0, 2)])
def test_the_shares_deal_every_job_once_back_and_forth(count: int, parts: int) -> None:
    shares = [share(count, part, parts) for part in range(parts)]
    assert sorted(i for s in shares for i in s) == list(range(count))
    assert max(map(len, shares)) - min(map(len, shares)) <= 1
    assert share(count, 0, 1) == list(range(count))


def test_two_shares_of_four_pair_the_first_with_the_last() -> None:
    """Figures 1 and 4 (the cheapest and the dearest) in one process, 2 and 3 in the other."""
    assert [share(4, 0, 2), share(4, 1, 2)] == [[0, 3], [1, 2]]
    assert [share(6, 0, 2), share(6, 1, 2)] == [[0, 3, 4], [1, 2, 5]]


@pytest.mark.skipif(not hasattr(os, "fork") or cpus() < 2, reason="a figure worker needs fork and two CPUs")
def test_pinforce_run_leaves_matplotlib_to_the_figure_worker(tmp_path: Path) -> None:
    """`pinforce run --no-viewer` draws every figure, and its own process imports none of matplotlib,
    Pillow, SciPy or the mesh libraries: the worker imports what drawing needs (issue 22, point 7)."""
    code = (
        "import sys\n"
        "from pinforce.cli import main\n"
        f"status = main(['run', {str(PAPER)!r}, '--no-viewer', '--out', {str(tmp_path / 'run')!r},"
        " '--set', 'simulation.duration=0.05'])\n"
        "heavy = ('matplotlib', 'PIL', 'scipy', 'trimesh', 'yourdfpy', 'meshcat')\n"
        "print(status, sorted(m for m in heavy if m in sys.modules))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.splitlines()[-1] == "0 []"
    assert set(FIGURES) <= {p.name for p in (tmp_path / "run").iterdir()}
