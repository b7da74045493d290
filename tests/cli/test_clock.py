"""The command's clock: a fresh process's age from /proc brackets what its parent measured around it;
the first command of a process counts from the process's start, a later one from its own."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from pinforce.cli import clock

TICK = 0.01  # [s] /proc's resolution of a process's start (clock ticks), and of the time since boot


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="the process's age comes from /proc")
def test_a_fresh_processs_age_is_bracketed_by_its_parents_clock() -> None:
    code = "import time; time.sleep(0.3); from pinforce.cli.clock import process_age; print(process_age())"
    before = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    outside = time.perf_counter() - before
    age = float(done.stdout)
    assert 0.3 - 2 * TICK <= age <= outside + 2 * TICK


def test_the_first_command_counts_from_the_process_start_a_later_one_from_its_own(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(clock, "_first", True)
    monkeypatch.setattr(clock, "process_age", lambda: 5.0)
    first = clock.command_start()
    assert time.perf_counter() - first == pytest.approx(5.0, abs=0.5)
    assert clock.elapsed() == pytest.approx(5.0, abs=0.5)
    later = clock.command_start()
    assert 0.0 <= time.perf_counter() - later < 0.5
    time.sleep(0.05)
    assert 0.05 <= clock.elapsed() < 0.5


def test_without_proc_the_clock_starts_at_the_import(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(clock, "_first", True)
    monkeypatch.setattr(clock, "process_age", lambda: None)
    assert clock.command_start() == clock.IMPORTED


def test_a_command_reports_its_total_beside_the_simulations_wall(tmp_path, capsys, monkeypatch) -> None:
    """`pinforce run` in this process, as a later command of it (counted from its own start)."""
    monkeypatch.setattr(clock, "_first", False)
    from helpers import PAPER
    from pinforce.cli import main

    before = time.perf_counter()
    status = main(
        [
            "run",
            str(PAPER),
            "--no-viewer",
            "--out",
            str(tmp_path / "run"),
            "--set",
            "simulation.duration=0.05",
        ]
    )
    outside = time.perf_counter() - before
    assert status == 0
    line = next(line for line in capsys.readouterr().out.splitlines() if "s in all)" in line)
    wall = float(line.split(" s wall")[0].rsplit(" ", 1)[1])
    total = float(line.split(" s in all)")[0].rsplit(" ", 1)[1])
    assert wall <= total <= outside + 0.01
