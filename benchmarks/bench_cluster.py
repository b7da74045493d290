"""Sweep throughput on a Dask cluster against local processes, and a task's overhead and size.

    python benchmarks/bench_cluster.py [--runs N] [--duration S] [--json FILE]

Starts a scheduler and two workers (one thread each) as separate processes on
loopback, then runs the same N short copies of the paper scenario, built from
self-contained tasks, on 2 local processes and on the cluster, alternately, three
times each, and reports the medians. The per-task overhead is the cluster's wall
time per run and worker beyond the serial compute time of a run.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pinforce.study import cluster as dask_executor
from pinforce.study import executors, pool
from pinforce.study.spec import load_spec
from pinforce.study.tasks import RunTask, expand

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "scenarios" / "paper.toml"
DASK = Path(sys.executable).with_name("dask")


def tasks_of(runs: int, duration: float, folder: Path) -> list[RunTask]:
    spec = folder / "bench.toml"
    spec.write_text(
        f'name = "bench"\nscenario = "{PAPER.as_posix()}"\n[base]\n"simulation.duration" = {duration}\n'
        f'[[part]]\nname = "grid"\n[part.grid]\n'
        f'"environment.delta_Ke" = {{start = 0, stop = 100, num = {runs}}}\n'
    )
    return expand(load_spec(spec))


def start_cluster(folder: Path, workers: int) -> tuple[str, list[subprocess.Popen[bytes]]]:
    file = folder / "scheduler.json"
    common = {
        "cwd": folder,
        "stdout": subprocess.DEVNULL,
        "stderr": subprocess.DEVNULL,
        "start_new_session": True,
    }
    procs = [
        subprocess.Popen(
            [
                str(DASK),
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--no-dashboard",
                "--scheduler-file",
                str(file),
            ],
            **common,  # type: ignore[arg-type]
        )
    ]
    while not file.exists():
        time.sleep(0.1)
    for i in range(workers):
        procs.append(
            subprocess.Popen(
                [
                    str(DASK),
                    "worker",
                    "--scheduler-file",
                    str(file),
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                    "--local-directory",
                    str(folder / f"w{i}"),
                ],
                **common,  # type: ignore[arg-type]
            )
        )
    address = json.loads(file.read_text())["address"]
    from distributed import Client

    with Client(address, timeout=30) as client:
        client.wait_for_workers(workers, timeout=90)
    return address, procs


def timed(runs: executors.Runs) -> float:
    start = time.perf_counter()
    count = sum(1 for _ in runs)
    assert count > 0
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--runs", type=int, default=40)
    parser.add_argument("--duration", type=float, default=0.5, help="simulated seconds per run")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        tasks = tasks_of(args.runs, args.duration, folder)
        serial = [float(executors.execute(t)["_wall_time_s"]) for t in tasks[:8]]
        address, procs = start_cluster(folder, 2)
        try:
            local, cluster = [], []
            for _ in range(3):
                local.append(timed(pool.local_processes(tasks, 2)))
                cluster.append(timed(dask_executor.dask_cluster(tasks, address)))
        finally:
            for proc in procs:
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                proc.wait()
    run_s = statistics.median(serial)
    local_s, cluster_s = statistics.median(local), statistics.median(cluster)
    result = {
        "runs": args.runs,
        "simulated_s_per_run": args.duration,
        "serial_compute_ms_per_run": 1e3 * run_s,
        "local_2_processes_runs_per_s": args.runs / local_s,
        "cluster_2_workers_runs_per_s": args.runs / cluster_s,
        "cluster_overhead_ms_per_task": 1e3 * (2 * cluster_s / args.runs - run_s),
        "local_overhead_ms_per_task": 1e3 * (2 * local_s / args.runs - run_s),
        "task_size_kB": len(pickle.dumps(tasks[0])) / 1e3,
    }
    for key, value in result.items():
        print(f"{key:34s} {value:.4g}")
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
