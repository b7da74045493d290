"""Sweeps: reproducible tables, serial = parallel, failed runs as error rows, the boundary of (10), Ctrl-C."""

from __future__ import annotations

import csv
import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER, ROOT
from helpers import TINY_SWEEP as TINY
from pinforce.cli.main import main
from pinforce.study.report import boundary_agreement
from pinforce.study.spec import load_spec
from pinforce.study.sweep import run_sweep
from pinforce.study.table import CSV_NAME, PARTIAL_NAME, format_value, read_table
from pinforce.study.tasks import expand


def _spec(tmp_path: Path, text: str = TINY, name: str = "spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_same_seed_same_table_and_parallel_equals_serial(tmp_path: Path) -> None:
    spec = load_spec(_spec(tmp_path))
    assert len(expand(spec)) == 6
    run_sweep(spec, tmp_path / "a", serial=True, progress=False)
    run_sweep(spec, tmp_path / "b", serial=True, progress=False, report=False)
    run_sweep(spec, tmp_path / "c", workers=2, progress=False, report=False)
    tables = [(tmp_path / d / CSV_NAME).read_text() for d in "abc"]
    assert tables[0] == tables[1] == tables[2]
    rows = read_table(tmp_path / "a" / CSV_NAME)
    assert [r["run"] for r in rows] == [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]
    assert len({r["uncertainty.mass_scale"] for r in rows[4:]}) == 2  # two Monte-Carlo draws
    assert all(r["status"] == "completed" for r in rows)
    assert (tmp_path / "a" / "report.html").read_text().count("data:image/png;base64,") == 2
    other = load_spec(_spec(tmp_path, TINY.replace("seed = 11", "seed = 12"), "other.toml"))
    run_sweep(other, tmp_path / "d", serial=True, progress=False, report=False)
    assert (tmp_path / "d" / CSV_NAME).read_text() != tables[0]


def test_divergence_boundary_under_model_7_agrees_with_condition_10(tmp_path: Path) -> None:
    """Kp − Ke − ΔKe crosses 0 at ΔKe = 200 N/m (Kp = 300) and at Kp = 250 N/m (ΔKe = 150)."""
    text = f"""
name = "boundary"
scenario = "{PAPER.as_posix()}"
[base]
"environment.type" = "paper-model"
"simulation.allow_unstable" = true
"controller.Kv" = 20.0
[[part]]
name = "dKe"
[part.base]
"controller.Kp" = 300.0
[part.grid]
"environment.delta_Ke" = [100.0, 150.0, 200.0, 250.0]
[[part]]
name = "Kp"
[part.base]
"environment.delta_Ke" = 150.0
[part.grid]
"controller.Kp" = [200.0, 250.0, 300.0]
"""
    outcome = run_sweep(load_spec(_spec(tmp_path, text)), tmp_path / "out", progress=False, report=False)
    for r in outcome.rows:
        print(
            f"{r['part']}: Kp {r.get('controller.Kp', 300.0)}, dKe {r.get('environment.delta_Ke', 150.0)}: "
            f"margin {r['condition_10_margin']:g}, diverged {r['diverged']} at {r['divergence_time_s']}"
        )
    agree, total = boundary_agreement(outcome.rows)
    assert (agree, total) == (7, 7)


def _children(pid: int) -> list[int]:
    return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return Path(f"/proc/{pid}").exists() and "zombie" not in Path(f"/proc/{pid}/status").read_text()


def _interrupt_after_rows(
    spec: Path, out: Path, rows: int, signum: int, *extra: str
) -> tuple[int, str, float, list]:
    """Start the sweep on 2 processes, send ``signum`` once ``rows`` rows are in; return its exit status,
    stderr, how long it took to stop [s] and its worker PIDs."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "pinforce", "sweep", str(spec), "--out", str(out), "--workers", "2", *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    partial = out / PARTIAL_NAME
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and proc.poll() is None:
        if partial.exists() and len(partial.read_text().splitlines()) >= rows + 1:
            break
        time.sleep(0.05)
    workers = _children(proc.pid)
    sent = time.monotonic()
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    return proc.returncode, err, time.monotonic() - sent, workers


LONG = TINY.replace('"simulation.duration" = 0.1', '"simulation.duration" = 0.6').replace(
    "[0.0, 200.0]", "[0.0, 50.0, 100.0, 150.0, 200.0, 250.0]"
)


@pytest.mark.parametrize(
    ("signum", "status"), [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)]
)
def test_a_signal_stops_the_workers_and_keeps_the_finished_rows(
    tmp_path: Path, signum: int, status: int
) -> None:
    path, out = _spec(tmp_path, LONG), tmp_path / "out"
    code, err, stopping, workers = _interrupt_after_rows(path, out, 2, signum)
    assert code == status, err
    # Stopped early, not by running to the end: fewer rows than runs (below). The wall time is only a
    # guard against a hang, generous for a loaded machine: a timed bound here failed under load.
    assert len(workers) == 2 and stopping < 60.0
    assert not any(_alive(pid) for pid in workers)  # no worker left behind
    rows = read_table(out / CSV_NAME)  # there was no table: the finished rows make it
    assert 2 <= len(rows) < 16 and not (out / PARTIAL_NAME).exists()
    assert [r["run"] for r in rows] == sorted(r["run"] for r in rows)
    assert all(r["status"] == "completed" for r in rows)
    assert not (out / "report.html").exists()


def _cells(row: dict) -> dict:
    """A row as the table writes it (NaN equals NaN as "nan")."""
    return {k: format_value(v) for k, v in row.items()}


def _wait_until_gone(pids: list[int], timeout: float = 30.0) -> list[int]:
    """The PIDs still alive once all are gone or ``timeout`` [s] has passed."""
    deadline = time.monotonic() + timeout
    while (alive := [p for p in pids if _alive(p)]) and time.monotonic() < deadline:
        time.sleep(0.05)
    return alive


def test_the_workers_of_a_sweep_killed_by_sigkill_exit(tmp_path: Path) -> None:
    """No handler runs on SIGKILL: the workers notice that their parent is gone (pool.die_with_parent)."""
    path, out = _spec(tmp_path, LONG), tmp_path / "out"
    code, _, _, workers = _interrupt_after_rows(path, out, 2, signal.SIGKILL)
    assert code == -signal.SIGKILL and len(workers) == 2
    assert _wait_until_gone(workers) == []


def test_a_rerun_whose_worker_is_killed_keeps_every_row_and_the_complete_table(tmp_path: Path) -> None:
    """The killed worker's run is an error row, the others are run on a fresh pool, and the table that
    replaces the finished one is complete (never the rows so far)."""
    path, out = _spec(tmp_path, LONG), tmp_path / "out"
    complete = run_sweep(load_spec(path), out, serial=True, progress=False, report=False)
    table = (out / CSV_NAME).read_text()
    proc = subprocess.Popen(
        [sys.executable, "-m", "pinforce", "sweep", str(path), "--out", str(out), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    deadline = time.monotonic() + 90
    while proc.poll() is None and time.monotonic() < deadline:
        partial = out / PARTIAL_NAME
        if partial.exists() and len(partial.read_text().splitlines()) >= 3:
            break
        time.sleep(0.05)
    victim = _children(proc.pid)[0]
    os.kill(victim, signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    rows = read_table(out / CSV_NAME)
    assert [r["run"] for r in rows] == list(range(complete.total))
    errors = [r for r in rows if r["status"] == "error"]
    assert len(errors) <= 1 and all(
        "its worker process died (killed by SIGKILL)" in r["message"] for r in errors
    )
    if not errors:  # the worker died between two runs: every run was run again
        assert (out / CSV_NAME).read_text() == table
    (tmp_path / "before.csv").write_text(table)
    before = {r["key"]: _cells(r) for r in read_table(tmp_path / "before.csv")}
    assert all(before[r["key"]] == _cells(r) for r in rows if r["status"] == "completed")


def test_a_rerun_that_fails_keeps_the_complete_table_byte_for_byte(tmp_path: Path) -> None:
    """Any exception, not only Ctrl-C or a lost cluster, leaves a finished table whole."""
    path, out = _spec(tmp_path), tmp_path / "out"
    run_sweep(load_spec(path), out, serial=True, progress=False, report=False)
    table = (out / CSV_NAME).read_bytes()

    def fail(row: dict) -> None:
        if row["run"] == 2:
            raise RuntimeError("a bug after 3 rows")

    with pytest.raises(RuntimeError, match="a bug after 3 rows"):
        run_sweep(load_spec(path), out, serial=True, progress=False, report=False, on_row=fail)
    assert (out / CSV_NAME).read_bytes() == table
    assert [r["run"] for r in read_table(out / PARTIAL_NAME)] == [0, 1, 2]


def test_an_interrupted_rerun_keeps_the_complete_table_and_resume_finishes_it(tmp_path: Path) -> None:
    path, out = _spec(tmp_path, LONG), tmp_path / "out"
    complete = run_sweep(load_spec(path), out, serial=True, progress=False, report=False)
    table = (out / CSV_NAME).read_text()
    code, err, _, _ = _interrupt_after_rows(path, out, 2, signal.SIGINT)
    assert code == 130 and "runs.partial.csv" in err
    assert (out / CSV_NAME).read_text() == table  # never replaced by a shorter one
    partial = read_table(out / PARTIAL_NAME)
    assert 2 <= len(partial) < complete.total
    resumed = run_sweep(load_spec(path), out, serial=True, progress=False, report=False, resume=True)
    assert len(resumed.rows) == complete.total and not (out / PARTIAL_NAME).exists()
    final = read_table(out / CSV_NAME)  # the same runs and numbers as the uninterrupted sweep
    assert [r["key"] for r in final] == [r["key"] for r in complete.rows]
    assert [r["rms_error_m"] for r in final] == [r["rms_error_m"] for r in complete.rows]


MIXED = f"""
name = "mixed"
scenario = "{PAPER.as_posix()}"
seed = 3
[base]
"simulation.duration" = 0.1
[[part]]
name = "laws"
[part.grid]
"controller.type" = ["robust", "impedance"]
"environment.type" = ["wall", "paper-model"]
[[part]]
name = "shapes"
[part.grid]
"controller.Kp" = [[300.0, 500.0], [300.0, 500.0, 600.0]]
"""


def test_a_run_that_fails_while_built_is_an_error_row_and_laws_fill_their_own_columns(tmp_path: Path) -> None:
    """Kp with 3 entries passes the load checks (its shape needs the robot) and fails in build: an error
    row, not an exception. condition (10) columns are filled for law (8), empty for impedance control."""
    outcome = run_sweep(load_spec(_spec(tmp_path, MIXED)), tmp_path / "out", serial=True, progress=False)
    assert {"condition_10_holds", "condition_10_margin", "preconditions_hold"} <= set(outcome.columns)
    rows = read_table(tmp_path / "out" / CSV_NAME)
    assert [r["status"] for r in rows] == ["completed"] * 5 + ["error"]
    error = rows[5]
    assert error["controller.Kp"] == [300.0, 500.0, 600.0]
    assert error["message"].startswith("gain Kp has shape (3,); expected 2 diagonal entries")
    assert error["rms_error_m"] is None and error["condition_10_holds"] is None
    laws = {(r["controller.type"], r["environment.type"]): r for r in rows[:4]}
    for environment in ("wall", "paper-model"):
        robust, impedance = laws["robust", environment], laws["impedance", environment]
        assert robust["condition_10_holds"] is True and robust["condition_10_margin"] == 180.0
        assert robust["preconditions_hold"] is True
        assert impedance["condition_10_holds"] is None and impedance["condition_10_margin"] is None
    assert laws["impedance", "wall"]["preconditions_hold"] is None  # a passive wall: nothing to hold
    assert laws["impedance", "paper-model"]["preconditions_hold"] is True  # Kd − Ke − ΔKe > 0
    with (tmp_path / "out" / CSV_NAME).open(newline="") as fh:
        cells = list(csv.DictReader(fh))[2]  # run 2: impedance against the wall, as written
    assert (cells["controller.type"], cells["environment.type"]) == ("impedance", "wall")
    assert cells["condition_10_holds"] == cells["condition_10_margin"] == cells["preconditions_hold"] == ""
    assert (tmp_path / "out" / "report.html").is_file()


def test_a_part_whose_first_run_fails_to_build_stops_the_sweep_before_it_starts(tmp_path: Path) -> None:
    text = MIXED.replace("[[300.0, 500.0], [300.0, 500.0, 600.0]]", "[[300.0, 500.0, 600.0], [300.0, 500.0]]")
    with pytest.raises(
        pinforce.PinforceError,
        match=r"part 'shapes', run 4 \(controller\.Kp = \[300\.0, 500\.0, 600\.0\]\): gain Kp has shape",
    ):
        run_sweep(load_spec(_spec(tmp_path, text)), tmp_path / "out", serial=True, progress=False)
    assert not (tmp_path / "out").exists()


class _FullDisk:
    """A file on a full disk: opening works, writing fails with ENOSPC."""

    def __init__(self, fh) -> None:
        self.fh = fh

    def write(self, text: str) -> int:
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    flush = write

    def close(self) -> None:
        self.fh.close()

    def __enter__(self) -> _FullDisk:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@pytest.mark.parametrize("earlier", [True, False])
def test_a_full_disk_is_one_line_naming_the_folder_and_keeps_the_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], earlier: bool
) -> None:
    path, out = _spec(tmp_path), tmp_path / "out"
    if earlier:  # a finished table, that the rerun on a full disk must leave whole
        run_sweep(load_spec(path), out, serial=True, progress=False, report=False)
    table = (out / CSV_NAME).read_bytes() if earlier else None
    real_open = Path.open

    def full(self: Path, mode: str = "r", *args, **kwargs):  # the tables' files, and their temporaries
        fh = real_open(self, mode, *args, **kwargs)
        return _FullDisk(fh) if "w" in mode and self.suffix == ".csv" else fh

    monkeypatch.setattr(Path, "open", full)
    capsys.readouterr()
    argv = ["sweep", str(path), "--out", str(out), "--serial", "--no-progress", "--backend", "python"]
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert f"cannot write the sweep's tables in {out}: No space left on device" in err
    assert not (out / PARTIAL_NAME).exists()  # not even an empty one
    assert sorted(p.name for p in out.iterdir() if p.suffix == ".csv") == ([CSV_NAME] if earlier else [])
    if earlier:
        assert (out / CSV_NAME).read_bytes() == table
