"""Sweeps: specs checked strictly, reproducible tables, serial = parallel = Dask, Ctrl-C keeps rows."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import PAPER, ROOT
from helpers import TINY_SWEEP as TINY

import pinforce
from pinforce.report import boundary_agreement
from pinforce.sweep import CSV_NAME, read_table, run_sweep
from pinforce.sweep_spec import expand, load_spec


def _spec(tmp_path: Path, text: str = TINY, name: str = "spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _strip(rows):
    return [{k: v for k, v in r.items()} for r in rows]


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


def test_dask_local_cluster_gives_the_same_rows(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    spec = load_spec(_spec(tmp_path, TINY.split('[[part]]\nname = "noise"')[0]))
    run_sweep(spec, tmp_path / "serial", serial=True, progress=False, report=False)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as c:
        outcome = run_sweep(
            spec, tmp_path / "dask", scheduler=c.scheduler_address, progress=False, report=False
        )
    assert outcome.executor == "dask" and len(outcome.rows) == 4
    assert (tmp_path / "dask" / CSV_NAME).read_text() == (tmp_path / "serial" / CSV_NAME).read_text()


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


def test_malformed_specs_get_one_line_and_exit_status_2(tmp_path: Path) -> None:
    cases = {
        "unknown top key": (TINY.replace("seed = 11", "seed = 11\nworkers = 3"), "unknown key 'workers'"),
        "unknown override": (
            TINY.replace('"simulation.duration"', '"simulation.durations"'),
            "unknown key 'simulation.durations'",
        ),
        "empty range": (TINY.replace("[0.0, 200.0]", "[]"), "empty range"),
        "empty linspace": (
            TINY.replace("[0.0, 200.0]", "{start = 0.0, stop = 1.0, num = 0}"),
            "empty range",
        ),
        "unknown controller": (TINY.replace('"pd"', '"lqr"'), "unknown controller type 'lqr'"),
    }
    for name, (text, message) in cases.items():
        path = _spec(tmp_path, text, f"{name.replace(' ', '_')}.toml")
        proc = subprocess.run(
            [sys.executable, "-m", "pinforce", "sweep", str(path), "--out", str(tmp_path / "x")],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert proc.returncode == 2, (name, proc.stderr)
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], (name, proc.stderr)
    with pytest.raises(pinforce.PinforceError, match="empty range"):
        load_spec(_spec(tmp_path, TINY.replace("{uniform = [0.8, 1.2]}", "{uniform = [1.2, 0.8]}"), "u.toml"))


def test_ctrl_c_keeps_the_finished_rows(tmp_path: Path) -> None:
    text = TINY.replace('"simulation.duration" = 0.1', '"simulation.duration" = 0.6').replace(
        "[0.0, 200.0]", "[0.0, 50.0, 100.0, 150.0, 200.0, 250.0]"
    )
    path, out = _spec(tmp_path, text), tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "pinforce", "sweep", str(path), "--out", str(out), "--workers", "2"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=dict(os.environ, MPLBACKEND="Agg"),
    )
    csv_path = out / CSV_NAME
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline:
        if csv_path.exists() and len(csv_path.read_text().splitlines()) >= 3:  # header + 2 rows
            break
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    rows = read_table(csv_path)
    assert 2 <= len(rows) < 16
    assert [r["run"] for r in rows] == sorted(r["run"] for r in rows)
    assert all(r["status"] == "completed" for r in rows)
    assert not (out / "report.html").exists()
