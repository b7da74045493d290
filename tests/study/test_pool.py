"""Local worker processes: a plug-in that raises, exits or kills its worker costs its own run an
error row naming why, and the sweep goes on; a plug-in that fails in the part's first build stops
the sweep before it starts, naming the plug-in (exit 2)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from helpers import dump_toml, paper_table
from pinforce.cli.main import main
from pinforce.study import pool
from pinforce.study.spec import load_spec
from pinforce.study.table import CSV_NAME, read_table
from pinforce.study.tasks import RunTask, expand

FRAGILE = '''
import os
import signal

import pinforce
from pinforce.schema import Key


class Fragile(pinforce.Controller):
    """U = G − D q̇, and a failure of its own for some D: 2 raises, 3 exits 0, 4 kills its process,
    5 raises in the constructor."""

    title = "fragile damping"
    KEYS = (Key("D", "number", 1.0, "N·m·s/rad", "joint damping", minimum=0.0),)

    def __init__(self, D):
        if D == 5.0:
            raise ValueError("D = 5 is not for me")
        self.D = D

    @classmethod
    def from_params(cls, params, context):
        return cls(params.D)

    def compute(self, state, ref):
        if self.D == 2.0:
            raise ZeroDivisionError("my own bug")
        if self.D == 3.0:
            raise SystemExit(0)
        if self.D == 4.0:
            os.kill(os.getpid(), signal.SIGKILL)
        return pinforce.ControlOutput(state.G - self.D * state.v, ())
'''


def _spec(tmp_path: Path, module: str, values: list[float]) -> Path:
    """A sweep over D of the plug-in ``module``:Fragile, written beside its scenario."""
    (tmp_path / f"{module}.py").write_text(FRAGILE)
    (tmp_path / "scenario.toml").write_text(dump_toml(paper_table()) + "\n")
    spec = tmp_path / "spec.toml"
    spec.write_text(
        f"""
name = "fragile"
scenario = "scenario.toml"
[base]
"simulation.duration" = 0.05
"controller.type" = "{module}:Fragile"
[[part]]
name = "D"
[part.grid]
"controller.D" = {values}
"""
    )
    return spec


def _tasks(tmp_path: Path, module: str, values: list[float]) -> list[RunTask]:
    return expand(load_spec(_spec(tmp_path, module, values)))


def test_a_worker_killed_by_its_run_costs_that_run_an_error_row_and_the_sweep_goes_on(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path, "fragile_pool_a", [1.0, 4.0, 1.5, 2.5, 4.0, 0.5])
    rows = {task.index: row for task, row in pool.local_processes(tasks, 2)}
    assert sorted(rows) == list(range(6))  # every run once, none lost with the broken pools
    for index in (1, 4):
        assert rows[index] == {
            "status": "error",
            "message": "its worker process died (killed by SIGKILL); the sweep went on",
        }
    assert all(rows[i]["status"] == "completed" for i in (0, 2, 3, 5)), rows


def test_a_plug_in_that_raises_or_exits_in_compute_or_its_constructor_is_an_error_row(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec, out = _spec(tmp_path, "fragile_pool_b", [1.0, 2.0, 3.0, 5.0]), tmp_path / "out"
    status = main(["sweep", str(spec), "--out", str(out), "--serial", "--no-progress"])
    assert status == 0, capsys.readouterr().err
    rows = read_table(out / CSV_NAME)
    assert [r["status"] for r in rows] == ["completed", "error", "error", "error"]
    named = "controller type 'fragile_pool_b:Fragile' failed: "
    assert [r["message"] for r in rows[1:]] == [
        named + "ZeroDivisionError: my own bug",
        named + "SystemExit: 0",
        named + "ValueError: D = 5 is not for me",
    ]
    assert "Traceback" not in capsys.readouterr().err


def test_a_plug_in_that_exits_0_in_a_worker_is_an_error_row_not_the_end_of_the_sweep(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path, "fragile_pool_c", [1.0, 3.0, 0.5])
    rows = {task.index: row for task, row in pool.local_processes(tasks, 2)}
    assert [rows[i]["status"] for i in range(3)] == ["completed", "error", "completed"]
    assert rows[1]["message"] == "controller type 'fragile_pool_c:Fragile' failed: SystemExit: 0"


def test_a_plug_in_that_fails_in_the_first_build_of_a_part_stops_the_sweep_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec, out = _spec(tmp_path, "fragile_pool_d", [5.0, 1.0]), tmp_path / "out"
    status = main(["sweep", str(spec), "--out", str(out), "--serial", "--no-progress"])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert "run 0 (controller.D = 5.0): controller type 'fragile_pool_d:Fragile' failed: ValueError" in err
    assert not out.exists()


ORPHAN = """
import os, sys, time, types
from pinforce.study import pool
if os.fork() == 0:  # the worker: no prctl, only the watch on its parent PID
    pool.sys = types.SimpleNamespace(platform="elsewhere")
    pool.PARENT_POLL_S = 0.05
    pool.die_with_parent(os.getppid())
    print(os.getpid(), flush=True)
    time.sleep(300)
    os._exit(0)
time.sleep(300)
"""


def _gone(pid: int) -> bool:
    """Whether ``pid`` has exited (a zombie waiting for its reaper has)."""
    status = Path(f"/proc/{pid}/status")
    try:
        return "zombie" in status.read_text()
    except FileNotFoundError:
        return True


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="reads /proc")
def test_a_worker_whose_parent_is_killed_exits_without_prctl(tmp_path: Path) -> None:
    """The portable half of pool.die_with_parent: a thread that sees the parent PID change."""
    import signal
    import subprocess
    import sys
    import time

    parent = subprocess.Popen([sys.executable, "-c", ORPHAN], stdout=subprocess.PIPE, text=True)
    assert parent.stdout is not None
    worker = int(parent.stdout.readline())
    try:
        assert not _gone(worker)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=30)
        deadline = time.monotonic() + 30
        while not _gone(worker) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _gone(worker)
    finally:
        if not _gone(worker):  # leave no orphan behind if the watch failed
            os.kill(worker, signal.SIGKILL)
