"""Benchmark of the stepping loop against Pinocchio's own cost (issue 6).

Measured in one process and one run, after a warm-up, as medians over repeats:

(a) one bare ``pinocchio.aba`` call, the floor a Python loop cannot beat;
(b) one full closed-loop step of :func:`pinforce.simulate` (controller, environment,
    dynamics, integration and recording) for semi-implicit Euler and RK4, on
    planar3 (the paper scenario) and on UR5 and Panda (a fixed target in 3-D
    under force model (7)) when ``example_robot_data`` has them;
(b') the same Euler step with every seam written out (bench_inlined.py), bit for bit the same
    samples: the floor of a Python loop over the same calls;
(c) the paper scenario's wall time and real-time factor;
(d) sweep throughput: short copies of the paper scenario, each built and run
    from its file, in a pool of 1 and of 2 worker processes;
(e) the compiled backend (bench_compiled.py): the closed loop per evaluation, its
    first-use compile cost, Monte-Carlo runs per second of the paper scenario on 1
    and 2 processes on both backends, the build cost per run, and the largest |ΔX|
    between the backends;
(f) the first compile of N-joint serial chains (bench_compile.py): ``first_compile_s`` per
    joint count (3, 6, 12, 24), the build from the cache, and one evaluation at the
    chosen flags against aba and against the former -O3, interleaved;
(g) the plants (bench_plants.py, under ``plants``): on planar3, UR5 and Panda, a bare
    ``mujoco.mj_step`` of the arm's MuJoCo model against pinforce's RK4 and Euler steps, and each
    registered plant's step through the plant seam against both, interleaved.

A progress bar names each stage on a terminal (quiet otherwise).

Only ratios within one run mean much on a shared machine; the absolute times
move with the load. Usage: ``python benchmarks/bench_step.py [--json FILE] [--quick]``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import statistics
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import bench_compile
import bench_compiled as compiled
import bench_inlined as inlined
import bench_plants
import numpy as np
import pinocchio as pin

from pinforce import (
    ClosedLoop,
    FixedPoint,
    Lyapunov,
    PaperForceModel,
    Robot,
    RobustGains,
    RobustTrackingController,
    build,
    load_scenario,
    simulate,
)

PAPER_SCENARIO = Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "paper.toml"
# example_robot_data name -> end-effector frame; task axes "xyz" (p = 3)
ARMS = {"ur5": "tool0", "panda": "panda_hand"}
SINGLE_THREADED = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@dataclass(frozen=True)
class Settings:
    """How much to measure: ``quick`` is for the test suite (a few repeats, tiny runs)."""

    repeats: int = 15
    aba_calls: int = 4000  # bare ABA calls per repeat
    step_duration: float = 0.1  # simulated seconds per repeat of (b) for Euler, half for RK4 [s]
    paper_repeats: int = 3
    sweep_runs: int = 12
    sweep_duration: float = 0.3  # simulated seconds per sweep run [s]
    mc_runs: int = 400  # Monte-Carlo runs on the compiled backend, per measurement
    mc_python_runs: int = 12  # the same on the Python path
    mc_duration: float | None = None  # [s]; None: the scenario's own (the paper's 1.5 s)
    chain_joints: tuple[int, ...] = bench_compile.JOINT_COUNTS  # (f)'s serial chains
    compile_repeats: int = 2  # first compiles per chain and flags, interleaved
    compile_vs_O3: bool = True  # (f) also at the former -O3 (37-66 s at 24 joints)
    plant_steps: int = 2000  # (g) steps of dt per repeat of a bare mj_step and of a plant

    @classmethod
    def quick(cls) -> Settings:
        return cls(
            repeats=3,
            aba_calls=1000,
            step_duration=0.02,
            paper_repeats=1,
            sweep_runs=4,
            sweep_duration=0.02,
            mc_runs=8,
            mc_python_runs=2,
            mc_duration=0.05,
            chain_joints=(3,),
            compile_repeats=1,
            compile_vs_O3=False,
            plant_steps=20,
        )


Timer = Callable[[], float]  # one sample of a measurement: the time of one call or one step [s]


def interleaved_medians(timers: dict[str, Timer], repeats: int) -> dict[str, float]:
    """Median of each timer over ``repeats`` rounds, after a warm-up round.

    Every round samples every timer once, one after the other, so that all the
    measurements see the same load of a shared machine and their ratios hold
    even when the absolute times drift.
    """
    samples: dict[str, list[float]] = {name: [] for name in timers}
    for round_ in range(repeats + 1):
        for name, timer in timers.items():
            value = timer()
            if round_:
                samples[name].append(value)
    return {name: statistics.median(values) for name, values in samples.items()}


def aba_timer(model: pin.Model, calls: int) -> Timer:
    """Time of one bare ``pin.aba`` call [s] at a fixed random state, averaged over ``calls``."""
    data = model.createData()
    rng = np.random.default_rng(0)
    pin.seed(0)
    q = pin.randomConfiguration(model) if model.nq != model.nv else rng.uniform(-1.0, 1.0, model.nq)
    v, tau = rng.uniform(-1.0, 1.0, model.nv), rng.uniform(-1.0, 1.0, model.nv)
    aba = pin.aba

    def once() -> float:
        start = time.perf_counter()
        for _ in range(calls):
            aba(model, data, q, v, tau)
        return (time.perf_counter() - start) / calls

    return once


def pinocchio_floor_timer(robot: Robot, calls: int) -> Timer:
    """Time [s] of the Pinocchio calls one evaluation of the loop needs, and nothing else:
    the chain Jacobian with X (2)-(3), the frame placement, G and ABA."""
    model, data, frame = robot.model, robot.model.createData(), robot.frame_id
    rng = np.random.default_rng(1)
    q = pin.neutral(model) + rng.uniform(-0.5, 0.5, model.nv) if model.nq == model.nv else pin.neutral(model)
    v, tau = rng.uniform(-1.0, 1.0, model.nv), rng.uniform(-1.0, 1.0, model.nv)
    jacobian, place, gravity, aba = (
        pin.computeFrameJacobian,
        pin.updateFramePlacement,
        pin.computeGeneralizedGravity,
        pin.aba,
    )
    lwa = pin.LOCAL_WORLD_ALIGNED

    def once() -> float:
        start = time.perf_counter()
        for _ in range(calls):
            jacobian(model, data, q, frame, lwa)
            place(model, data, frame)
            gravity(model, data, q)
            aba(model, data, q, v, tau)
        return (time.perf_counter() - start) / calls

    return once


def step_timer(
    loop: ClosedLoop, q0: np.ndarray, lyapunov: Lyapunov, integrator: str, dt: float, duration: float
) -> Timer:
    """Time of one step of :func:`simulate` [s], from the loop's own wall time over ``duration``."""

    def once() -> float:
        result = simulate(loop, q0, duration=duration, dt=dt, integrator=integrator, lyapunov=lyapunov)
        if result.status != "completed":
            raise RuntimeError(f"benchmark run {integrator} on {loop.robot.name}: {result.message}")
        return result.wall_time_s / result.steps

    return once


def arm_loop(name: str) -> tuple[ClosedLoop, np.ndarray, Lyapunov] | None:
    """A 3-D closed loop on an example_robot_data arm: law (8) to a fixed target 7 cm away, model (7)."""
    try:
        import example_robot_data
    except ImportError:
        return None
    try:
        wrapper = example_robot_data.load(name)
    except Exception:
        return None
    robot = Robot(wrapper.model, end_effector=ARMS[name], task_axes="xyz", name=name)
    q0 = np.array(wrapper.q0, dtype=float)
    target = robot.position(q0) + np.array([0.05, -0.03, 0.04])
    gains = RobustGains.from_values(3, [300, 400, 500], [200, 250, 350], 10, 30, 1)
    environment = PaperForceModel([100, 100, 100], [20, 30, 50], 3)
    loop = ClosedLoop(robot, RobustTrackingController(gains), environment, FixedPoint(target))
    return loop, q0, Lyapunov(gains.Kp, gains.Kv, gains.K, environment)


def _sweep_run(task: tuple[str, float]) -> float:
    """One sweep run in a worker: build the scenario from its file and simulate; returns its CPU time [s]."""
    from pinforce import run_simulation

    start = time.process_time()
    path, duration = task
    scenario = load_scenario(path, overrides={"simulation.duration": duration})
    run_simulation(build(scenario), backend="python")
    return time.process_time() - start


@contextmanager
def _environment(values: dict[str, str]) -> Iterator[None]:
    saved = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, old in saved.items():
            if old is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = old


def sweep_runs_per_second(workers: int, scenario: Path, settings: Settings) -> tuple[float, float]:
    """Runs per second of a sweep in a pool of ``workers`` spawned processes (warmed up first),
    and the median CPU time of one run in a worker [s].

    The workers run single-threaded BLAS (OMP/OPENBLAS/MKL_NUM_THREADS=1) so two
    of them do not fight over the two cores. If the CPU time per run stays put
    from 1 to 2 workers while the throughput does not double, the cores were busy
    with other work (see ``load_average`` in the machine's description).
    """
    task = (str(scenario), settings.sweep_duration)
    with _environment(SINGLE_THREADED):
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))
    with pool:
        list(pool.map(_sweep_run, [task] * (2 * workers)))  # start the workers, import, warm up
        start = time.perf_counter()
        cpu = list(pool.map(_sweep_run, [task] * settings.sweep_runs))
        return settings.sweep_runs / (time.perf_counter() - start), statistics.median(cpu)


def machine() -> dict[str, Any]:
    """What the numbers were measured on (no host name, no paths)."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "system": platform.platform(terse=True),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pinocchio": pin.__version__,
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


STAGES = (
    10  # progress: the robots (up to 3), the paper scenario, the sweep, compiling, Monte Carlo x2, chains,
)
# the plants


def _progress(enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=STAGES, desc="bench", unit="stage", disable=not enabled, leave=False, file=sys.stderr)


def run_benchmark(settings: Settings, scenario: Path = PAPER_SCENARIO) -> dict[str, Any]:
    """All measurements of the module docstring, as a JSON-ready dict."""
    host = machine()  # the load average before the benchmark adds its own
    bar = _progress(sys.stderr.isatty())
    setup = build(load_scenario(scenario))
    dt = setup.scenario.simulation.dt
    robots: dict[str, dict[str, Any]] = {}
    cases: list[tuple[str, ClosedLoop, np.ndarray, Lyapunov]] = [
        ("planar3", setup.loop, setup.q0, setup.lyapunov)
    ]
    for name in ARMS:
        arm = arm_loop(name)
        if arm is not None:
            cases.append((name, *arm))
    for name, loop, q0, lyapunov in cases:
        bar.set_description(f"bench: steps on {name}")
        timers = {
            "aba": aba_timer(loop.robot.model, settings.aba_calls),
            "floor": pinocchio_floor_timer(loop.robot, settings.aba_calls // 4),
            "euler": step_timer(loop, q0, lyapunov, "euler", dt, settings.step_duration),
            "rk4": step_timer(loop, q0, lyapunov, "rk4", dt, settings.step_duration / 2),
            "inlined": inlined.inlined_timer(loop, q0, lyapunov, dt, settings.step_duration),
            "compiled": compiled.compiled_eval_timer(loop, q0, setup.scenario.simulation.duration, dt, "rk4"),
        }
        medians = interleaved_medians(timers, settings.repeats)
        aba, floor, euler, rk4, native, lean = (
            medians[k] for k in ("aba", "floor", "euler", "rk4", "compiled", "inlined")
        )
        robots[name] = {
            "n": loop.robot.n,
            "p": loop.robot.p,
            "aba_us": 1e6 * aba,
            "pinocchio_per_eval_us": 1e6 * floor,
            "pinocchio_per_eval_ratio": floor / aba,
            "euler_step_us": 1e6 * euler,
            "rk4_step_us": 1e6 * rk4,
            "euler_ratio": euler / aba,
            "inlined_step_us": 1e6 * lean,
            "inlined_ratio": lean / aba,
            "rk4_ratio_per_eval": rk4 / 4.0 / aba,
            "compiled_eval_us": 1e6 * native,
            "compiled_eval_ratio": native / aba,
        }
        bar.update()

    from pinforce import run_simulation

    bar.set_description("bench: the paper scenario")
    wall = interleaved_medians(
        {"paper": lambda: run_simulation(setup, backend="python").wall_time_s}, settings.paper_repeats
    )["paper"]
    bar.update()
    bar.set_description("bench: sweep, Python path")
    one, cpu_one = sweep_runs_per_second(1, scenario, settings)
    two, cpu_two = sweep_runs_per_second(2, scenario, settings)
    bar.update()
    bar.set_description("bench: compiling")
    first_use, cached_use = compiled.first_use_s(setup)
    bar.update()
    bar.set_description("bench: Monte Carlo, compiled")
    mc = monte_carlo(settings, scenario)
    bar.update(2)
    bar.set_description("bench: compiling N-joint chains")
    chains = bench_compile.compile_costs(
        settings.chain_joints, settings.compile_repeats, settings.compile_vs_O3, settings.repeats
    )
    bar.update()
    bar.set_description("bench: the plants")
    plants = bench_plants.plant_costs(settings.repeats, settings.plant_steps, settings.step_duration)
    bar.update()
    bar.close()
    out: dict[str, Any] = dict(robots["planar3"])
    out.update(
        python_euler_ratio=robots["planar3"]["euler_ratio"],  # the reference path (issue 22)
        **{f"python_euler_ratio_{name}": row["euler_ratio"] for name, row in robots.items()},
        paper_scenario_wall_s=wall,
        paper_scenario_duration_s=setup.scenario.simulation.duration,
        real_time_factor=setup.scenario.simulation.duration / wall,
        sweep_runs_per_s_1proc=one,
        sweep_runs_per_s_2proc=two,
        sweep_speedup_2proc=two / one,
        sweep_cpu_s_per_run_1proc=cpu_one,
        sweep_cpu_s_per_run_2proc=cpu_two,
        sweep_run_duration_s=settings.sweep_duration,
        sweep_runs=settings.sweep_runs,
        compile_first_use_s=first_use,
        compile_cached_use_s=cached_use,
        compiled_vs_python_max_dx_m=compiled.max_dx(setup),
        **mc,
        **chains,
        dt_s=dt,
        repeats=settings.repeats,
        quick=settings == Settings.quick(),
        robots=robots,
        plants=plants,
        machine=host,
        load_average_after=list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    )
    return out


def monte_carlo(settings: Settings, scenario: Path) -> dict[str, Any]:
    """Monte-Carlo runs per second (:mod:`bench_compiled`) on both backends, and the build cost per run."""
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        tasks = compiled.monte_carlo_tasks(scenario, settings.mc_runs, folder, settings.mc_duration)
        few = tasks[: settings.mc_python_runs]
        with _environment(SINGLE_THREADED):
            rates = {
                "mc_runs_per_s_1proc": compiled.runs_per_second(tasks, 1, "compiled"),
                "mc_runs_per_s_2proc": compiled.runs_per_second(tasks, 2, "compiled"),
                "mc_python_runs_per_s_1proc": compiled.runs_per_second(few, 1, "python"),
                "mc_python_runs_per_s_2proc": compiled.runs_per_second(few, 2, "python"),
            }
        build_s, setup_s = compiled.build_costs(tasks[: max(3, settings.repeats)])
    return {
        **rates,
        "mc_runs": settings.mc_runs,
        "mc_python_runs": settings.mc_python_runs,
        "mc_speedup_2proc": rates["mc_runs_per_s_2proc"] / rates["mc_python_runs_per_s_2proc"],
        "python_build_s_per_run": build_s,
        "compiled_setup_s_per_run": setup_s,
    }


def format_table(r: dict[str, Any]) -> str:
    """The benchmark as a plain-text table (ratios against each robot's own bare ABA call)."""
    lines = [
        f"pinforce bench: {r['machine']['cpu']}, {r['machine']['cpu_count']} cores, "
        f"Python {r['machine']['python']}, Pinocchio {r['machine']['pinocchio']}, dt = {r['dt_s']:g} s",
        "",
        f"{'robot':<8} {'n':>2} {'aba [us]':>9} {'pin/eval':>9} {'euler step [us]':>16} {'euler/aba':>10} "
        f"{'inlined/aba':>12} "
        f"{'rk4 step [us]':>14} {'rk4/4/aba':>10} {'compiled eval [us]':>19} {'comp/aba':>9}",
    ]
    for name, row in r["robots"].items():
        lines.append(
            f"{name:<8} {row['n']:>2} {row['aba_us']:>9.2f} {row['pinocchio_per_eval_ratio']:>8.2f}x "
            f"{row['euler_step_us']:>16.2f} {row['euler_ratio']:>10.2f} {row['inlined_ratio']:>12.2f} "
            f"{row['rk4_step_us']:>14.2f} "
            f"{row['rk4_ratio_per_eval']:>10.2f} {row['compiled_eval_us']:>19.3f} "
            f"{row['compiled_eval_ratio']:>9.3f}"
        )
    lines.append(
        "pin/eval: the Pinocchio calls one evaluation needs (frame Jacobian, placement, G, ABA) over one ABA;"
        " inlined: the Euler step with its seams written out (bench_inlined.py);"
        " compiled eval: one RK4 evaluation of the compiled closed loop"
    )
    lines += [
        "",
        f"paper scenario ({r['paper_scenario_duration_s']:g} s, RK4): "
        f"{r['paper_scenario_wall_s']:.3f} s wall, {r['real_time_factor']:.1f}x real time",
        f"sweep ({r['sweep_runs']} runs of {r['sweep_run_duration_s']:g} s, each built from its file): "
        f"{r['sweep_runs_per_s_1proc']:.2f} runs/s on 1 process, {r['sweep_runs_per_s_2proc']:.2f} on 2 "
        f"({r['sweep_speedup_2proc']:.2f}x); CPU per run {r['sweep_cpu_s_per_run_1proc']:.3f} s and "
        f"{r['sweep_cpu_s_per_run_2proc']:.3f} s",
        f"Monte Carlo (paper scenario, dKe drawn per run): compiled {r['mc_runs_per_s_1proc']:.0f} runs/s "
        f"on 1 process, {r['mc_runs_per_s_2proc']:.0f} on 2; Python path "
        f"{r['mc_python_runs_per_s_1proc']:.2f} and {r['mc_python_runs_per_s_2proc']:.2f} "
        f"({r['mc_speedup_2proc']:.0f}x on 2)",
        f"build per run: {1e3 * r['python_build_s_per_run']:.1f} ms on the Python path (scenario, URDF, IK), "
        f"{1e3 * r['compiled_setup_s_per_run']:.2f} ms compiled (the run's law and environment only)",
        f"compiling the paper loop: {r['compile_first_use_s']:.2f} s at first use, "
        f"{r['compile_cached_use_s']:.3f} s from the cache; compiled vs Python max |dX| "
        f"{r['compiled_vs_python_max_dx_m']:.1e} m",
    ]
    lines += bench_compile.format_lines(r)
    lines += bench_plants.format_lines(r["plants"])
    if r["machine"].get("load_average"):
        lines.append(f"load average before the run: {r['machine']['load_average'][0]:.2f}")
    return "\n".join(lines)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The benchmark's flags, shared by ``pinforce bench`` and ``benchmarks/bench_step.py``."""
    parser.add_argument("--json", type=Path, metavar="FILE", help="also write the results as JSON")
    parser.add_argument("--quick", action="store_true", help="a few repeats of tiny runs (for tests)")
    parser.add_argument("--repeats", type=int, help="repeats per measurement (default 15, 3 with --quick)")
    parser.add_argument("--scenario", type=Path, default=PAPER_SCENARIO, help="the planar3 scenario file")


def run_from_arguments(args: argparse.Namespace) -> dict[str, Any]:
    """Measure, print the table, write the JSON if asked; returns the results."""
    settings = Settings.quick() if args.quick else Settings()
    if args.repeats is not None:
        settings = Settings(**{**settings.__dict__, "repeats": max(1, args.repeats)})
    results = run_benchmark(settings, args.scenario)
    print(format_table(results))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(results, indent=2) + "\n")
        print(f"results in {args.json}")
    return results


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bench_step", description=__doc__.split("\n", 1)[0])
    add_arguments(parser)
    run_from_arguments(parser.parse_args(argv))
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
