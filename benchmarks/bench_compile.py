"""First-compile cost of the compiled backend on N-joint serial chains (issue 22, point 6).

A serial chain of N revolute joints (axes z, y, y, z, y, y, ...; links of 0.3/N m),
generated here as URDF text, tracks a fixed target under law (8) and model (7) on the
RK4 loop of :class:`pinforce.compiled.run.CompiledRun`. For each N, measured into an
empty compile cache:

- ``first_compile_s``: building the compiled run (C generation and compilation);
- ``cached_s``: building it again, loaded from the cache;
- ``eval_us`` and ``eval_ratio``: one closed-loop evaluation of the compiled run, and
  its ratio to one bare ``pin.aba`` on the same chain.
"""

from __future__ import annotations

import os
import statistics
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

import pinforce.compiled.run as run_module
from pinforce import ClosedLoop, FixedPoint, PaperForceModel, Robot, RobustGains, RobustTrackingController
from pinforce.compiled import codegen
from pinforce.compiled.run import CompiledRun

JOINT_COUNTS = (3, 6, 12, 24)
AXES = ("0 0 1", "0 1 0", "0 1 0")


def chain_urdf(n: int) -> str:
    """URDF text of a serial chain of ``n`` revolute joints ending in the frame ``tip`` (0.3 m long)."""
    length = 0.3 / n
    inertia = '<inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/>'
    parts = [f'<robot name="chain{n}"><link name="base"/>']
    parent = "base"
    for i in range(n):
        origin = "0 0 0" if i == 0 else f"0 0 {length:.6g}"
        parts.append(
            f'<link name="l{i}"><inertial><origin xyz="0 0 {length / 2:.6g}"/><mass value="{1.0 / n:.6g}"/>'
            f"{inertia}</inertial></link>"
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/><child link="l{i}"/>'
            f'<origin xyz="{origin}"/><axis xyz="{AXES[i % 3]}"/>'
            '<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>'
        )
        parent = f"l{i}"
    parts.append(
        f'<link name="tip"/><joint name="tip_joint" type="fixed"><parent link="{parent}"/>'
        f'<child link="tip"/><origin xyz="0 0 {length:.6g}"/></joint></robot>'
    )
    return "".join(parts)


def chain_loop(n: int) -> tuple[ClosedLoop, np.ndarray]:
    """Law (8) to a fixed target 2 cm from the chain's start pose, under model (7); the loop and q0."""
    robot = Robot.from_urdf_text(chain_urdf(n), "tip", "xyz", label=f"chain{n}")
    q0 = np.linspace(0.1, 0.4, n)
    target = robot.position(q0) + np.array([0.02, -0.01, 0.015])
    gains = RobustGains.from_values(3, [300, 400, 500], [200, 250, 350], 10, 30, 1)
    environment = PaperForceModel([100, 100, 100], [20, 30, 50], 3)
    return ClosedLoop(robot, RobustTrackingController(gains), environment, FixedPoint(target)), q0


DURATION, DT = 0.2, 1e-3  # [s] the chain's run: 201 RK4 steps
BEFORE = ("-O3", *codegen.FLAGS)  # the flags of every size before issue 22, point 6


@contextmanager
def _flags(flags: tuple[str, ...] | None) -> Iterator[None]:
    """Compile with ``flags`` meanwhile (None: as chosen, :func:`codegen.flags_for`)."""
    saved = codegen.flags_for
    if flags is not None:
        codegen.flags_for = lambda code: flags  # type: ignore[assignment]
    try:
        yield
    finally:
        codegen.flags_for = saved


@contextmanager
def _empty_cache() -> Iterator[Path]:
    saved = os.environ.get("PINFORCE_CACHE_DIR")
    with tempfile.TemporaryDirectory() as folder:
        os.environ["PINFORCE_CACHE_DIR"] = folder
        try:
            yield Path(folder)
        finally:
            if saved is None:
                os.environ.pop("PINFORCE_CACHE_DIR")
            else:
                os.environ["PINFORCE_CACHE_DIR"] = saved


def _timed_build(loop: ClosedLoop) -> tuple[float, float, CompiledRun, str]:
    """Seconds to build the loop's compiled run, of which in :func:`codegen.compiled` (C generation,
    the cache's checks, compiling if it must, loading), the run, and the flags its code takes."""
    inner = run_module.compiled
    spent, functions = [0.0], []

    def timed(function: Any) -> Any:
        functions.append(function)
        start = time.perf_counter()
        try:
            return inner(function)
        finally:
            spent[0] += time.perf_counter() - start

    run_module.compiled = timed  # type: ignore[assignment]
    try:
        start = time.perf_counter()
        run = CompiledRun(loop, duration=DURATION, dt=DT, integrator="rk4")
        seconds = time.perf_counter() - start
    finally:
        run_module.compiled = inner
    with tempfile.TemporaryDirectory() as folder:
        flags = " ".join(codegen.flags_for(codegen.source(functions[0], Path(folder))))
    return seconds, spent[0], run, flags


def compile_costs(
    joint_counts: tuple[int, ...], repeats: int, compare: bool, eval_repeats: int
) -> dict[str, Any]:
    """For each joint count: the first compile into an empty cache at the chosen flags (and at the
    former -O3 if ``compare``), interleaved round by round, medians over ``repeats``; the build from
    the cache; then one evaluation [µs] against one bare ``pin.aba`` (and the -O3 library's), interleaved
    by bench_step's own timers (imported here: bench_step imports this module)."""
    from bench_step import aba_timer, interleaved_medians

    variants: dict[str, tuple[str, ...] | None] = {"chosen": None, **({"O3": BEFORE} if compare else {})}
    loops = {n: chain_loop(n) for n in joint_counts}
    first: dict[tuple[int, str], list[float]] = {(n, v): [] for n in joint_counts for v in variants}
    hit: dict[int, list[tuple[float, float]]] = {n: [] for n in joint_counts}
    runs: dict[tuple[int, str], CompiledRun] = {}  # the last round's (its library stays loaded)
    flags_of: dict[tuple[int, str], str] = {}
    for _ in range(repeats):
        for n, (loop, _q0) in loops.items():
            for name, flags in variants.items():
                with _empty_cache(), _flags(flags):
                    seconds, _, runs[n, name], flags_of[n, name] = _timed_build(loop)
                    first[n, name].append(seconds)
                    if name == "chosen":
                        total, inner, _, _ = _timed_build(loop)
                        hit[n].append((total, inner))
    out: dict[str, Any] = {
        "first_compile_s": {str(n): statistics.median(first[n, "chosen"]) for n in joint_counts},
        "compile_cached_s": {str(n): statistics.median(t for t, _ in hit[n]) for n in joint_counts},
        "compile_cache_hit_s": {str(n): statistics.median(i for _, i in hit[n]) for n in joint_counts},
        "compile_flags": {str(n): flags_of[n, "chosen"] for n in joint_counts},
        "compile_repeats": repeats,
    }
    if compare:
        out["first_compile_O3_s"] = {str(n): statistics.median(first[n, "O3"]) for n in joint_counts}
    evals: dict[str, dict[str, float]] = {"chain_eval_us": {}, "chain_eval_ratio": {}}
    if compare:
        evals["chain_eval_vs_O3"] = {}
    for n, (loop, q0) in loops.items():
        timers = {"aba": aba_timer(loop.robot.model, 2000)}
        many = max(1, 48 // n)  # about 5 ms of native calls per sample
        timers.update({name: _eval_timer(runs[n, name], loop, q0, many) for name in variants})
        medians = interleaved_medians(timers, eval_repeats)
        evals["chain_eval_us"][str(n)] = 1e6 * medians["chosen"]
        evals["chain_eval_ratio"][str(n)] = medians["chosen"] / medians["aba"]
        if compare:
            evals["chain_eval_vs_O3"][str(n)] = medians["chosen"] / medians["O3"]
    return {**out, **evals}


def format_lines(r: dict[str, Any]) -> list[str]:
    """The compile costs as lines of the benchmark's table."""
    lines = [f"compiling N-joint chains (law (8), model (7), RK4, {DURATION:g} s):"]
    for n, s in r["first_compile_s"].items():
        line = (
            f"  N = {n:>2} ({r['compile_flags'][n].split()[0]}): first compile {s:6.2f} s, "
            f"from the cache {r['compile_cached_s'][n]:.3f} s "
            f"(of which the cache {r['compile_cache_hit_s'][n]:.3f} s), "
            f"eval {r['chain_eval_us'][n]:.2f} us = {r['chain_eval_ratio'][n]:.2f}x aba"
        )
        if "first_compile_O3_s" in r:
            line += (
                f"; at -O3 {r['first_compile_O3_s'][n]:.2f} s ({s / r['first_compile_O3_s'][n]:.2f}x), "
                f"eval {r['chain_eval_vs_O3'][n]:.2f}x of -O3's"
            )
        lines.append(line)
    return lines


def _eval_timer(run: CompiledRun, loop: ClosedLoop, q0: np.ndarray, runs: int) -> Callable[[], float]:
    """Time [s] of one closed-loop evaluation in ``run`` (4 per RK4 step), over ``runs`` runs."""
    evaluations = 4 * (run.steps + 1) * runs

    def once() -> float:
        walls = (run.run(loop.controller, loop.environment, q0).wall_time_s for _ in range(runs))
        return sum(walls) / evaluations

    return once
