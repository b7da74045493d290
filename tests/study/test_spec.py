"""Sweep specs: checked strictly, every problem found at load, in one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from helpers import TINY_SWEEP as TINY
from pinforce.study.spec import load_spec
from pinforce.study.tasks import expand


def _spec(tmp_path: Path, text: str = TINY, name: str = "spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _tasks(tmp_path: Path, text: str = TINY):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return expand(load_spec(path))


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
