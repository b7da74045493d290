"""Measurements of the compiled backend for bench_step.py (issue 11).

- the compiled closed loop per evaluation (the whole run is one native call: its time
  over samples × evaluations per step), against the same robot's bare ``pin.aba``;
- its first use: C generation and compilation into an empty cache, then a load from it;
- Monte-Carlo runs per second of the paper scenario (1.5 s, RK4, ΔKe drawn per run)
  on 1 and 2 processes, on the compiled backend (a worker builds and compiles once,
  then takes each run's numbers) and on the Python path (a build per run, as
  ``pinforce sweep --backend python`` does);
- the largest |ΔX| between the backends on the paper scenario.
"""

from __future__ import annotations

import multiprocessing
import os
import statistics
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from pinforce import ClosedLoop, Setup, build, run_simulation
from pinforce.compiled.run import CompiledRun
from pinforce.study import batches
from pinforce.study.executors import run_job
from pinforce.study.spec import load_spec
from pinforce.study.tasks import RunTask, expand

Timer = Callable[[], float]


def compiled_eval_timer(
    loop: ClosedLoop, q0: np.ndarray, duration: float, dt: float, integrator: str
) -> Timer:
    """Time [s] of one closed-loop evaluation in the compiled run of ``loop`` (RK4: 4 per step)."""
    run = CompiledRun(loop, duration=duration, dt=dt, integrator=integrator)
    evaluations = (run.steps + 1) * (4 if integrator == "rk4" else 1)

    def once() -> float:
        result = run.run(loop.controller, loop.environment, q0)
        return result.wall_time_s / evaluations

    return once


def first_use_s(setup: Setup) -> tuple[float, float]:
    """Seconds to build the setup's compiled run into an empty cache (C generation and compilation),
    and then from the cache."""
    saved = os.environ.get("PINFORCE_CACHE_DIR")
    with tempfile.TemporaryDirectory() as cache:
        os.environ["PINFORCE_CACHE_DIR"] = cache
        try:
            start = time.perf_counter()
            CompiledRun.from_setup(setup)
            first = time.perf_counter() - start
            start = time.perf_counter()
            CompiledRun.from_setup(setup)
            return first, time.perf_counter() - start
        finally:
            if saved is None:
                os.environ.pop("PINFORCE_CACHE_DIR")
            else:
                os.environ["PINFORCE_CACHE_DIR"] = saved


def max_dx(setup: Setup) -> float:
    """max |X_compiled − X_python| [m] over the setup's run."""
    compiled = CompiledRun.from_setup(setup).run(
        setup.controller, setup.environment, setup.q0, setup.lyapunov
    )
    return float(np.abs(compiled.X - run_simulation(setup).X).max())


def monte_carlo_tasks(scenario: Path, runs: int, folder: Path, duration: float | None) -> list[RunTask]:
    """``runs`` runs of the scenario with ΔKe drawn uniformly in [0, 100] N/m, as a sweep spec gives them;
    ``duration`` [s] if given, else the scenario's."""
    spec = folder / "monte_carlo.toml"
    base = f'[base]\n"simulation.duration" = {duration}\n' if duration else ""
    spec.write_text(
        f'name = "mc"\nscenario = "{scenario.as_posix()}"\nseed = 5\n{base}[[part]]\nname = "mc"\n'
        f'samples = {runs}\n[part.random]\n"environment.delta_Ke" = {{uniform = [0.0, 100.0]}}\n'
    )
    return expand(load_spec(spec))


def build_costs(tasks: list[RunTask]) -> tuple[float, float]:
    """Median seconds per run to build it on the Python path (scenario, URDF, IK, objects) and to set it
    up on the compiled backend (the run's table, law and environment on its group's build)."""
    group = batches.Group(tasks[0])
    python, setup = [], []
    for task in tasks:
        start = time.perf_counter()
        build(task.scenario())
        python.append(time.perf_counter() - start)
        start = time.perf_counter()
        group.setup_for(task.scenario())
        setup.append(time.perf_counter() - start)
    return statistics.median(python), statistics.median(setup)


def _warm(task: RunTask, compiled: bool) -> None:
    """A worker's start: import, build its group and load (or compile) its loop."""
    run_job(batches.Job((task,), compiled))


def runs_per_second(tasks: list[RunTask], workers: int, backend: str) -> float:
    """Monte-Carlo runs per second in ``workers`` spawned processes, once each has started (:func:`_warm`)."""
    jobs, _ = batches.plan(tasks, backend, workers)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(
        workers, mp_context=context, initializer=_warm, initargs=(tasks[0], backend == "compiled")
    ) as pool:
        list(pool.map(_warm, [tasks[0]] * workers, [backend == "compiled"] * workers))
        start = time.perf_counter()
        done = sum(len(rows) for rows in pool.map(run_job, jobs))
        return done / (time.perf_counter() - start)
