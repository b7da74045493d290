"""The benchmark runs in its quick mode and writes its table and JSON; no timing is asserted."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from contextlib import redirect_stdout
from pathlib import Path

import pytest
from helpers import ROOT

from pinforce.cli import main

PLANAR3_KEYS = (
    "aba_us",
    "euler_step_us",
    "rk4_step_us",
    "euler_ratio",
    "rk4_ratio_per_eval",
    "paper_scenario_wall_s",
    "real_time_factor",
    "sweep_runs_per_s_1proc",
    "sweep_runs_per_s_2proc",
    "sweep_speedup_2proc",
)


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory) -> tuple[str, dict]:
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    buffer = io.StringIO()
    with redirect_stdout(buffer):
        status = main(["bench", "--quick", "--json", str(out)])
    assert status == 0
    return buffer.getvalue(), json.loads(out.read_text())


def test_quick_benchmark_prints_the_table(quick_run) -> None:
    table, _ = quick_run
    print(table)
    assert "euler/aba" in table and "rk4/4/aba" in table
    assert "planar3" in table and "real time" in table and "runs/s" in table


def test_quick_benchmark_writes_the_json_keys(quick_run) -> None:
    _, results = quick_run
    for key in PLANAR3_KEYS:
        assert results[key] > 0.0, key
    assert results["euler_ratio"] == pytest.approx(results["euler_step_us"] / results["aba_us"])
    assert results["rk4_ratio_per_eval"] == pytest.approx(results["rk4_step_us"] / 4 / results["aba_us"])
    assert results["sweep_speedup_2proc"] == pytest.approx(
        results["sweep_runs_per_s_2proc"] / results["sweep_runs_per_s_1proc"]
    )
    assert results["quick"] is True
    assert {"cpu", "cpu_count", "python", "pinocchio"} <= set(results["machine"])
    assert results["robots"]["planar3"]["n"] == 3
    for name, row in results["robots"].items():
        assert row["euler_step_us"] > 0.0 and row["rk4_step_us"] > 0.0, name


def test_the_script_is_the_same_benchmark() -> None:
    script = Path(ROOT) / "benchmarks" / "bench_step.py"
    done = subprocess.run([sys.executable, str(script), "--help"], capture_output=True, text=True, check=True)
    assert "--json" in done.stdout and "--quick" in done.stdout
