"""benchmarks/bench_cluster.py runs a real cluster and reports what the cluster docs quote."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import ROOT

SCRIPT = ROOT / "benchmarks" / "bench_cluster.py"


@pytest.mark.skipif(not Path(sys.executable).with_name("dask").exists(), reason="needs the dask command")
def test_the_cluster_benchmark_reports_throughput_overhead_and_task_size(tmp_path: Path) -> None:
    out = tmp_path / "cluster.json"
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--runs", "4", "--duration", "0.05", "--json", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    result = json.loads(out.read_text())
    assert result["runs"] == 4
    assert result["local_2_processes_runs_per_s"] > 0 and result["cluster_2_workers_runs_per_s"] > 0
    assert result["serial_compute_ms_per_run"] > 0 and 1.0 < result["task_size_kB"] < 100.0
    assert "cluster_overhead_ms_per_task" in proc.stdout
