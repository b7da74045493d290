"""The study scripts of examples/ run and print their Markdown tables (smoke tests)."""

from __future__ import annotations

import subprocess
import sys

from helpers import ROOT


def _run(*args: str) -> str:
    proc = subprocess.run([sys.executable, *args], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_convergence_study_quick() -> None:
    out = _run("examples/convergence_study.py", "--quick")
    assert "| rk4 | 0.0005 | ok |" in out and "| euler | 0.001 | ok |" in out
    assert "| 0.002 | simulation diverged" in out  # the 500 Hz hold of docs/convergence.md


def test_wall_depth_study() -> None:
    out = _run("examples/wall_depth_study.py")
    assert "| 5 | 19.2 | 100 % |" in out  # the default depth's row of docs/choices.md
