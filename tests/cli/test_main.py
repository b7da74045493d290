"""The command line, through real processes: the contract files and exit codes, and
one clear line with exit status 2 for each kind of bad input."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import ROOT, assert_one_line_error

CONTRACT_KEYS = {
    "scenario",
    "robot",
    "environment",
    "duration_s",
    "steps",
    "dt_s",
    "rms_error_m",
    "max_error_m",
    "final_error_m",
    "max_abs_torque_nm",
    "max_force_n",
    "rms_force_n",
    "condition_10",
    "wall_time_s",
    "real_time_factor",
}
CONTRACT_ARRAYS = {"t", "q", "v", "X", "Xd", "U", "F", "sigma"}
FILES = {"summary.json", "trajectory.npz", "fig1_path.png", "fig2_control.png"}


def _run(*args: str | Path, timeout: float = 120.0) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, *map(str, args)], capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=env
    )


def _pinforce(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return _run("-m", "pinforce", *args)


def _check_outputs(out: Path, environment: str, steps: int) -> dict:
    assert FILES <= {p.name for p in out.iterdir()}
    summary = json.loads((out / "summary.json").read_text())
    assert CONTRACT_KEYS <= summary.keys()
    assert summary["environment"] == environment and summary["steps"] == steps
    assert set(summary["condition_10"]) >= {"holds", "margin"}
    with np.load(out / "trajectory.npz") as npz:
        assert CONTRACT_ARRAYS <= set(npz.files)
        assert all(npz[name].shape[0] == steps + 1 for name in CONTRACT_ARRAYS)
    return summary


@pytest.mark.parametrize("environment", ["wall", "paper-model"])
def test_example_writes_every_contract_file(tmp_path: Path, environment: str) -> None:
    out = tmp_path / "run"
    proc = _run("examples/circle_track.py", "--no-viewer", "--out", out, "--env", environment)
    assert proc.returncode == 0, proc.stderr
    assert "condition (10) holds" in proc.stdout
    summary = _check_outputs(out, environment, 3000)
    assert summary["condition_10"] == {"holds": True, "margin": 180.0, "eigenvalues": [180.0, 350.0]}
    assert 0 < summary["wall_time_s"] < 60 and summary["real_time_factor"] > 0
    assert (out / "fig3_error_force.png").stat().st_size > 10_000


def test_pinforce_run_writes_the_contract_files(tmp_path: Path) -> None:
    out = tmp_path / "run"
    command = Path(sys.executable).with_name("pinforce")  # the console script of pyproject.toml
    proc = subprocess.run(
        [str(command), "run", "examples/scenarios/paper.toml", "--no-viewer", "--out", str(out)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    _check_outputs(out, "wall", 3000)


BAD_INPUTS = {
    "missing URDF": ({"robot": {"urdf": "no/such/arm.urdf"}}, ["URDF file not found", "arm.urdf"]),
    "unknown frame": ({"robot": {"end_effector": "gripper"}}, ["frame 'gripper' not found", "tip", "link3"]),
    "gain shape": ({"controller": {"Kp": [300.0, 500.0, 1.0]}}, ["gain Kp has shape (3,)", "expected 2"]),
    "Kv not positive definite": ({"controller": {"Kv": [200.0, -5.0]}}, ["Kv must be positive definite"]),
    "condition (10) broken": (
        {"controller": {"Kp": [100.0, 500.0]}},
        ["condition (10) is broken", "[-20, 350]", "--allow-unstable"],
    ),
    "unknown key": ({"controller": {"Kd": [1.0, 1.0]}}, ["unknown key 'controller.Kd'", "Kp, Kv"]),
    "unknown nested key": (
        {"environment": {"wall": {"stiffness": 3.0}}},
        ["unknown key 'environment.wall.stiffness'"],
    ),
    "target out of reach": ({"trajectory": {"radius": 1.5}}, ["out of reach", "planar3"]),
    "ill-typed value": ({"simulation": {"dt": "fast"}}, ["simulation.dt must be a number"]),
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_gets_one_line_and_status_2(scenario_file, tmp_path: Path, case: str) -> None:
    changes, fragments = BAD_INPUTS[case]
    proc = _pinforce("run", scenario_file(changes), "--no-viewer", "--out", tmp_path / "out")
    assert_one_line_error(proc, *fragments)
    assert not (tmp_path / "out").exists()


def test_malformed_urdf_through_the_command_line(scenario_file, tmp_path: Path) -> None:
    urdf = tmp_path / "broken.urdf"
    urdf.write_text("<robot name='broken'><link name='a'>")
    proc = _pinforce(
        "run", scenario_file({"robot": {"urdf": str(urdf)}}), "--no-viewer", "--out", tmp_path / "o"
    )
    assert_one_line_error(proc, "malformed URDF", "broken.urdf", "not well-formed XML")


def test_missing_and_invalid_scenario_files(tmp_path: Path) -> None:
    assert_one_line_error(_pinforce("run", tmp_path / "none.toml", "--no-viewer"), "scenario file not found")
    bad = tmp_path / "bad.toml"
    bad.write_text("[robot\nurdf = 1")
    assert_one_line_error(_pinforce("run", bad, "--no-viewer"), "not valid TOML")


def test_set_overrides_scenario_keys_and_is_recorded(scenario_file, tmp_path: Path) -> None:
    out = tmp_path / "out"
    sets = ["controller.type=impedance", "simulation.duration=0.2", "environment.delta_Ke=[40, 80]"]
    proc = _pinforce("run", scenario_file(), "--no-viewer", "--out", out, *(f"--set={s}" for s in sets))
    assert proc.returncode == 0, proc.stderr
    summary = _check_outputs(out, "wall", 400)
    assert summary["controller"] == "impedance" and summary["delta_Ke"] == [[40.0, 0.0], [0.0, 80.0]]
    assert summary["overrides"] == {
        "controller.type": "impedance",
        "simulation.duration": 0.2,
        "environment.delta_Ke": [40, 80],
    }
    bad = _pinforce("run", scenario_file(), "--no-viewer", "--set", "controller.Kd=3", "--out", out)
    assert_one_line_error(bad, "unknown key 'controller.Kd'")
    assert_one_line_error(_pinforce("run", scenario_file(), "--no-viewer", "--set", "Kp"), "is not KEY=VALUE")


def test_allow_unstable_runs_gains_that_break_condition_10(scenario_file, tmp_path: Path) -> None:
    path = scenario_file({"controller": {"Kp": [100.0, 500.0]}, "simulation": {"duration": 0.2}})
    out = tmp_path / "out"
    proc = _pinforce("run", path, "--no-viewer", "--allow-unstable", "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "condition (10) is broken" in proc.stdout
    assert json.loads((out / "summary.json").read_text())["condition_10"]["holds"] is False


def test_divergence_writes_partial_results_and_exits_1(scenario_file, tmp_path: Path) -> None:
    out = tmp_path / "out"
    proc = _pinforce("run", scenario_file({"simulation": {"dt": 4e-3}}), "--no-viewer", "--out", out)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "diverged at t = " in lines[0] and "Traceback" not in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged" and 0 < summary["steps"] < 375
    assert (out / "fig1_path.png").exists()


def test_ctrl_c_writes_what_it_has(scenario_file, tmp_path: Path) -> None:
    out = tmp_path / "out"
    path = scenario_file({"simulation": {"duration": 120.0}})
    proc = subprocess.Popen(
        [sys.executable, "-m", "pinforce", "run", str(path), "--no-viewer", "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
    )
    assert proc.stdout is not None
    proc.stdout.readline()  # "condition (10) holds ...": the simulation has started
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    _stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "interrupted" in stderr and "Traceback" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted" and 0 < summary["duration_s"] < 120.0
    with np.load(out / "trajectory.npz") as npz:
        assert len(npz["t"]) == summary["steps"] + 1
