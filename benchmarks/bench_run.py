"""Benchmark of the time to the first result (issue 22, point 7): ``pinforce run SCENARIO --no-viewer``
end to end, in fresh processes, as a user starts it.

Each repeat starts ``python -m pinforce run SCENARIO --no-viewer --out DIR --overwrite`` in a new
interpreter (imports, URDF, build, simulation, summary, arrays and every figure) and times it from the
outside; the first run, which warms the file cache, is not counted. Reported: the median wall time
``run_wall_s`` and the median CPU time of the child (user + system) ``run_cpu_s``: on a machine shared
with other work the wall time grows with the load and the CPU time much less, so a wall far above the
CPU says the cores were busy. The run's own terminal line gives the split (the simulation's wall beside
the total). Usage: ``python benchmarks/bench_run.py [--repeats N] [--set KEY=VALUE ...]``; it is also a
part of ``benchmarks/bench_step.py --json`` (its ``run_wall_s``, ``run_cpu_s``).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

PAPER_SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "paper.toml"


def command(scenario: Path, out: Path, overrides: Sequence[str] = ()) -> list[str]:
    """The command timed: this interpreter running ``pinforce run`` without the viewer into ``out``."""
    sets = [arg for text in overrides for arg in ("--set", text)]
    return [
        sys.executable,
        "-m",
        "pinforce",
        "run",
        str(scenario),
        "--no-viewer",
        "--out",
        str(out),
        "--overwrite",
        *sets,
    ]


def time_once(argv: list[str]) -> tuple[float, float]:
    """Wall and CPU time (user + system of the child) [s] of one run of ``argv``; raises if it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(argv[1:])} exited with {done.returncode}: {done.stderr.strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def run_wall(
    scenario: Path = PAPER_SCENARIO, repeats: int = 5, overrides: Sequence[str] = ()
) -> dict[str, Any]:
    """``run_wall_s`` and ``run_cpu_s``: medians over ``repeats`` runs after one uncounted warm-up [s],
    with every sample (``run_wall_samples_s``) and the load average before and after."""
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    with tempfile.TemporaryDirectory() as tmp:
        argv = command(scenario, Path(tmp) / "run", overrides)
        time_once(argv)  # warm-up: the file cache, the compiled bytecode
        samples = [time_once(argv) for _ in range(max(1, repeats))]
    walls, cpus = [w for w, _ in samples], [c for _, c in samples]
    return {
        "run_wall_s": statistics.median(walls),
        "run_cpu_s": statistics.median(cpus),
        "run_wall_samples_s": walls,
        "run_repeats": len(samples),
        "run_load_average": list(load) if load is not None else None,
        "run_load_average_after": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def format_line(r: dict[str, Any]) -> str:
    """One line for the benchmark's table."""
    return (
        f"pinforce run --no-viewer, end to end in a fresh process: {r['run_wall_s']:.2f} s wall "
        f"(median of {r['run_repeats']}), {r['run_cpu_s']:.2f} s CPU"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench_run", description=__doc__.split("\n", 1)[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs counted, after one warm-up (default 5)")
    parser.add_argument("--scenario", type=Path, default=PAPER_SCENARIO, help="the scenario file")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="passed to the run")
    args = parser.parse_args(argv)
    results = run_wall(args.scenario, args.repeats, args.set)
    print(format_line(results))
    print("samples [s]: " + " ".join(f"{w:.2f}" for w in results["run_wall_samples_s"]))
    if results["run_load_average"] is not None:
        print(f"load average before: {results['run_load_average'][0]:.2f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
