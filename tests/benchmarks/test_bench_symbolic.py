"""benchmarks/bench_symbolic.py: with adam-robotics importable it runs its quick mode (both sides
built, compiled, timed, checked against Pinocchio); without it, it says how to install it and
exits 0. No timing is asserted."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from types import ModuleType

import pytest

from helpers import ROOT

SCRIPT = ROOT / "benchmarks" / "bench_symbolic.py"


@pytest.fixture
def bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_symbolic", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _assert_skip_message(text: str) -> None:
    assert "bench_symbolic: skipped: adam-robotics is not importable" in text
    assert "pip install --target DIR --no-deps adam-robotics" in text and "PYTHONPATH=DIR" in text


def test_without_adam_it_says_how_to_install_it_and_exits_0(bench, monkeypatch, capsys, tmp_path) -> None:
    monkeypatch.setattr(bench, "adam_importable", lambda: False)
    out = tmp_path / "symbolic.json"
    assert bench.main(["--quick", "--json", str(out)]) == 0
    captured = capsys.readouterr()
    _assert_skip_message(captured.out)
    assert captured.err == "" and not out.exists()


def test_the_quick_run_measures_both_sides_or_says_why_not(bench, tmp_path) -> None:
    out = tmp_path / "symbolic.json"
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    if not bench.adam_importable():
        _assert_skip_message(proc.stdout)
        assert not out.exists()
        return
    result = json.loads(out.read_text())
    assert result["machine"]["cpu"] and result["machine"]["load_average"] is not None
    planar3 = result["arms"]["planar3"]
    assert planar3["n"] == 3 and planar3["aba_us"] > 0
    for side in ("ours", "adam", "adam_ldl"):
        row = planar3[side]
        assert row["interpreted_us"] > 0 and row["build_s"] > 0 and row["instructions"] > 0
        # both agree with pin.aba / pin.crba / pin.computeGeneralizedGravity to a few ulps of the
        # magnitudes (q̈ = M⁻¹(τ − h) amplifies rounding by M's condition number, hence its margin)
        assert row["ulps_M"] < 64 and row["ulps_G"] < 64 and row["ulps_qdd"] < 1024
    assert "adam/ours" in proc.stdout and "adam_ldl/ours" in proc.stdout and "load average" in proc.stdout
