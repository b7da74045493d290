"""Which backend a run takes (compiled/choose.py), and what pinforce run records of it."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import pinforce
from helpers import PAPER, ROOT, assert_one_line_error
from pinforce.compiled.choose import choose

MONITOR = ROOT / "examples" / "monitor" / "monitor_step.toml"


def test_a_run_with_a_compiled_form_runs_compiled_by_default_and_as_asked() -> None:
    setup = pinforce.build(pinforce.load_scenario(PAPER, overrides={"simulation.duration": 0.2}))
    assert choose(setup.loop, None) == ("compiled", "")
    assert choose(setup.loop, "python") == ("python", "")
    compiled = pinforce.run_simulation(setup)
    assert compiled.metadata["backend"] == "compiled" and compiled.metadata["compile_s"] >= 0.0
    assert "backend_reason" not in compiled.metadata
    python = pinforce.run_simulation(setup, backend="python")
    assert python.metadata["backend"] == "python" and "compile_s" not in python.metadata
    assert abs(compiled.X - python.X).max() <= 1e-9


def test_a_run_without_one_falls_back_alone_and_says_why_or_is_refused_if_compiled_is_asked() -> None:
    setup = pinforce.build(pinforce.load_scenario(MONITOR))
    backend, reason = choose(setup.loop, None)
    assert backend == "python" and "(Observed) did not run on CasADi symbols" in reason
    refused = r"cannot compile this run: .*; run it with --backend python"
    with pytest.raises(pinforce.PinforceError, match=refused):
        choose(setup.loop, "compiled")


def test_pinforce_run_records_the_backend_and_refuses_compiled_where_it_cannot(tmp_path: Path) -> None:
    def run(*args: str) -> subprocess.CompletedProcess[str]:
        command = [sys.executable, "-m", "pinforce", "run", *args, "--no-viewer"]
        return subprocess.run(command, capture_output=True, text=True, timeout=300)

    done = run(str(PAPER), "--set", "simulation.duration=0.2", "--out", str(tmp_path / "paper"))
    assert done.returncode == 0, done.stderr
    assert "backend: compiled" in done.stdout
    assert json.loads((tmp_path / "paper" / "summary.json").read_text())["backend"] == "compiled"
    refused = run(str(MONITOR), "--backend", "compiled", "--out", str(tmp_path / "monitor"))
    assert_one_line_error(refused, "cannot compile this run", "(Observed)", "--backend python")
    assert not (tmp_path / "monitor").exists()
