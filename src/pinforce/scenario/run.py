"""A run from a built scenario: simulate, then write the contract files into its run folder.

Where the torques go is the scenario's plant ([plant]): pinforce's own runs through
:func:`~pinforce.simulation.simulate.simulate` as it always has; any other plant is driven by
the sampled driver (:func:`~pinforce.plants.drive.drive`), whose Result is the same kind.

Signals (:mod:`pinforce.signals`): from the moment the stepping loop ends until the
files are in the run folder, a signal is only noted, and acted on once they are.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pinforce import signals
from pinforce.compiled.choose import Choice, choose
from pinforce.compiled.run import CompiledRun
from pinforce.errors import PinforceError
from pinforce.files import UnwritableFolder
from pinforce.monitoring.monitor import summary_params
from pinforce.monitoring.passivity import observed_at_every_step
from pinforce.monitoring.summary import monitor_summary, warning_lines
from pinforce.scenario.build import Setup
from pinforce.scenario.folder import FIGURES as FIGURES  # the run's figures, as tests and users import them
from pinforce.scenario.folder import RunFolder
from pinforce.scenario.preflight import diagnose
from pinforce.simulation.drift import joint_drift, tool_rotation
from pinforce.simulation.limits import limit_excess
from pinforce.simulation.loop import NonFiniteCommand
from pinforce.simulation.result import COMPLETED, DIVERGED, STOPPED, Result
from pinforce.simulation.simulate import simulate, simulate_adaptive

if TYPE_CHECKING:
    from pinforce.viewing.worker import FigureWorker
OWN_PLANT = "pinforce"  # [plant] type of pinforce's own plant: simulate itself, as before the seam


def describe(setup: Setup, Xd: np.ndarray) -> dict[str, Any]:
    """What the summary says of the set-up: scenario, robot, controller and its terms,
    environment and its parameters, the law's preconditions, the step-size preflight, the start.

    It also keeps what the viewer needs to rebuild the scene from the run folder
    alone: the absolute ``urdf`` path, ``end_effector``, ``task_axes`` (task
    coordinate i is world axis ``task_axes[i]``), ``surface`` (the environment's
    surface around the path ``Xd`` (N, p), task coordinates, or None) and the
    ``robot_*`` keys of :meth:`RobotSource.describe` (package dirs, locked joints,
    added frames).
    """
    s, robot, env, controller = setup.scenario, setup.robot, setup.environment, setup.controller
    surface = env.surface(Xd)
    conditions = {c.key: c.summary() for c in setup.preconditions}
    out: dict[str, Any] = {
        "scenario": s.name,
        "scenario_file": s.path.name,
        "overrides": s.overrides,
        "ignored": s.ignored,  # keys the chosen types do not read -> the types that would
        "controller": s.controller.name,
        "controller_title": controller.label,
        "terms": [term._asdict() for term in controller.terms],
        "robot": robot.name,
        "urdf": robot.source.file if robot.source is not None else str(s.resolve(s.robot.urdf).resolve()),
        "end_effector": robot.end_effector,
        "task_axes": robot.task_axes,
        "robot_payload": dict(s.robot.payload) if s.robot.payload.mass > 0.0 else None,
        "environment": s.environment.name,
        "environment_title": env.title,
        "environment_params": env.to_params(),
        "surface": surface.to_json() if surface is not None else None,
        "Ke": env.Ke.tolist(),
        "delta_Ke": env.delta_Ke.tolist(),
        "preconditions": conditions,
        **conditions,  # condition_10 at the top level too, as the run-folder contract has it
        "q0_rad": setup.q0.tolist(),
        "effort_limit_nm": robot.effort_limit.tolist(),
        "dof": robot.n,
        "trajectory": s.trajectory.name,
        "plant": s.plant.name,
        **(setup.plant.describe() if setup.plant is not None else {}),
        "nullspace_posture_term": bool(s.nullspace.enabled),
        "step_preflight": setup.step.summary() if setup.step is not None else None,
        **(robot.source.describe() if robot.source is not None else {}),
    }
    if setup.lyapunov is not None:
        out["K1"] = setup.lyapunov.K1.tolist()
    return out


def run_simulation(
    setup: Setup,
    reference: bool = False,
    progress: Callable[[int, int], None] | None = None,
    backend: str | None = None,
) -> Result:
    """Simulate the scenario (fixed step, or the adaptive reference if asked); never raises on divergence.

    ``backend`` (:func:`pinforce.compiled.choose.choose`): None runs it compiled wherever the run has a
    compiled form, else on the Python path; the summary's ``backend`` says which, and
    ``backend_reason`` why it fell back. ``progress(done, steps)`` is called along a fixed-step run
    on the Python path, and once at its end on the compiled one. A signal that arrives once the
    loop has ended, or while the compiled run runs, is left pending (:func:`pinforce.signals.held`)
    for :func:`write_outputs` to act on once the files are written; one left pending by an earlier
    run is raised before this one starts."""
    signals.raise_pending()
    sim = setup.scenario.simulation
    common: dict[str, Any] = dict(
        duration=sim.duration, dt=sim.dt, max_joint_speed=sim.max_joint_speed, lyapunov=setup.lyapunov
    )
    choice, compile_time_s = Choice("python"), None
    if reference:
        if setup.scenario.plant.name != OWN_PLANT:
            raise PinforceError(
                f"the reference solution integrates pinforce's own plant, not the plant "
                f"'{setup.scenario.plant.name}': run without --reference"
            )
        if setup.scenario.monitor.enabled or setup.scenario.passivity.enabled:
            raise PinforceError(
                "the monitor and the passivity observer act at control instants; the reference "
                "solution integrates the continuous law: run without --reference"
            )
        if backend == "compiled":
            raise PinforceError("--reference integrates on the Python path; drop --backend compiled")
    elif setup.scenario.plant.name != OWN_PLANT:  # the compiled loop integrates pinforce's own plant
        if backend == "compiled":
            raise PinforceError(
                f"the compiled backend integrates pinforce's own plant, not the plant "
                f"'{setup.scenario.plant.name}': run without --backend compiled"
            )
    else:
        choice = choose(setup.loop, backend)
    if choice.backend == "compiled":
        start = time.perf_counter()
        compiled = CompiledRun.from_setup(setup)  # built, or loaded from the cache
        compile_time_s = time.perf_counter() - start
        signals.simulation_started()
        with signals.held():  # one native call: a signal meanwhile is acted on once the files are written
            result = compiled.run(setup.controller, setup.environment, setup.q0, setup.lyapunov)
        if progress is not None:
            progress(result.steps, result.steps)
    elif reference:
        signals.simulation_started()
        result = simulate_adaptive(setup.loop, setup.q0, **common)
    elif setup.scenario.plant.name != OWN_PLANT and setup.plant is not None:  # the plant seam
        from pinforce.plants.drive import drive_setup

        signals.simulation_started()
        result, *law = drive_setup(setup, progress)  # the law's backend on the plant, and why
        choice = Choice(*law)
    else:
        signals.simulation_started()
        result = simulate(
            setup.loop,
            setup.q0,
            integrator=sim.integrator,
            control_period=sim.control_period or None,
            progress=progress,
            **common,
        )
    with signals.held():  # the loop has ended: what it recorded is summed up and saved first
        annotate(result, setup, reference)
        result.metadata["backend"] = "python (adaptive reference)" if reference else choice.backend
        if choice.reason:
            result.metadata["backend_reason"] = choice.reason
        result.compile_time_s = compile_time_s
    return result


def annotate(result: Result, setup: Setup, reference: bool = False) -> None:
    """The summary's keys of a simulated run (:func:`describe` and the post-mortems), into its metadata."""
    if not reference:
        explain_divergence(result, setup)
    Xd = result.Xd if len(result.t) else setup.loop.trajectory.sample(0.0).Xd[None]
    result.metadata = describe(setup, Xd)
    result.metadata.update(joint_drift(setup.robot, result))
    result.metadata.update(tool_rotation(setup.robot, result))
    result.metadata.update(limit_excess(setup.robot, result))
    every_step = (
        observed_at_every_step(result, setup.robot, setup.environment)
        if setup.scenario.passivity.enabled
        else None
    )
    result.metadata.update(monitor_summary(result, summary_params(setup.scenario), every_step))


def explain_divergence(result: Result, setup: Setup) -> None:
    """A diverged fixed-step run's message says what the linearised loop predicts of its step
    (:func:`pinforce.scenario.preflight.diagnose`)."""
    if result.status == DIVERGED and setup.linear_loop is not None:
        try:
            result.message += diagnose(
                setup.linear_loop, result, setup.scenario.simulation.control_period or None
            )
        except NonFiniteCommand:  # the law's command is not finite near the run's states: no prediction
            pass


@contextmanager
def progress_bar(setup: Setup, delay: float = 2.0) -> Iterator[Callable[[int, int], None] | None]:
    """A progress bar for a run, shown on a terminal once it has lasted ``delay`` [s]; None elsewhere."""
    if not sys.stderr.isatty():
        yield None
        return
    from tqdm import tqdm

    with tqdm(
        total=1, desc=setup.scenario.name, unit="step", delay=delay, leave=False, file=sys.stderr
    ) as bar:

        def update(done: int, steps: int) -> None:
            bar.total = steps
            bar.update(done - bar.n)

        yield update


def write_outputs(
    result: Result, setup: Setup, out_dir: str | Path | RunFolder, worker: FigureWorker | None = None
) -> Path:
    """Write summary.json, trajectory.npz and the figures into out_dir; returns the folder that holds them.
    Figures 1 to 4 always, fig5_monitor.png with the monitor or the passivity observer,
    fig6_orientation.png for a pose task (:mod:`pinforce.scenario.figures`); drawn by ``worker``
    (:func:`pinforce.scenario.figures.figure_worker_for`) beside the writing if one is given.

    Into a :class:`RunFolder`, the files are staged and committed (:meth:`RunFolder.commit`): all of
    them, or none if one cannot be written, the folder then as it was (a full disk, say: raises
    :class:`UnwritableFolder`, exit status 2, or 1 for a run that diverged). Signals wait meanwhile.
    """
    if not isinstance(out_dir, RunFolder):
        return _write_files(result, setup, Path(out_dir), worker)
    folder = out_dir
    with signals.deferred():  # every file is finished, and committed, before a signal is acted on
        try:
            _write_files(result, setup, folder.files, worker)
            return folder.commit(complete=result.status == COMPLETED)
        except OSError as exc:  # a full disk, a quota, a folder made read-only: never a bug of pinforce
            folder.discard()
            status = {DIVERGED: 1, STOPPED: 4}.get(result.status, 2)
            news = f"{result.message}; but " if status != 2 else ""
            raise UnwritableFolder(
                f"{news}the run could not be written into {folder.path}: {exc.strerror}; nothing of it was "
                "kept (free some space or choose another --out)",
                status,
            ) from None


def _write_files(result: Result, setup: Setup, out: Path, worker: FigureWorker | None = None) -> Path:
    """The arrays and the summary, then the figures: by ``worker`` meanwhile if there is one and it
    draws them all, else here (:mod:`pinforce.viewing.worker`)."""
    from pinforce.scenario.figures import draw_figures, remove_strays

    sent = worker is not None and worker.send((result, out))
    try:
        result.save(out)
        if setup.plant is not None:
            setup.plant.write(out)  # a plant's own files (a robot's move to the start)
    finally:  # the worker done, or ended, before anything else touches the folder (a full disk, say)
        drawn = worker is not None and sent and worker.wait()
    if not drawn:
        if sent:
            remove_strays(out)  # what a worker that was cut short may have left half written
        draw_figures(result, setup, out)
    return out


def format_summary(result: Result, total_s: float | None = None) -> str:
    """A few lines for the terminal; a pose task's orientation error beside the position error;
    ``total_s``, the command's wall time so far [s], beside the simulation's; the compile time of a
    compiled loop built for the run on a line of its own."""
    s = result.summary()
    total = f"; {total_s:.2f} s in all" if total_s is not None else ""
    limit = s.get("joint_limit_exceeded")
    lines = [f"\n  {line}" for line in warning_lines(s)]
    warning = (
        f"\n  warning: joint '{limit['joint']}' left its position limits at t = {limit['t_s']:.3f} s "
        f"(by up to {limit['excess_rad']:.3g} rad); the simulation does not enforce them"
        if limit
        else ""
    )
    return (
        f"{s['scenario']}: {s.get('controller_title', s.get('controller'))} on {s['robot']} against "
        f"{s.get('environment_title', s['environment'])}: {s['status']} "
        f"({s['steps']} steps of {s['dt_s']:g} s, {s['wall_time_s']:.2f} s wall, "
        f"{s['real_time_factor']:.1f}x real time{total})\n"
        f"  error rms {1e3 * s['rms_error_m']:.2f} mm, max {1e3 * s['max_error_m']:.2f} mm, "
        f"final {1e3 * s['final_error_m']:.2f} mm;{_orientation(s)} "
        f"max |U| {s['max_abs_torque_nm']:.2f} N·m; "
        f"max |F| {s['max_force_n']:.2f} N, rms {s['rms_force_n']:.2f} N"
        + _backend(s)
        + warning
        + "".join(lines)
    )


def _backend(summary: dict[str, Any]) -> str:
    """The backend line: compiled, with the time its code took to build or load (the first run's
    compile), or the Python path and why it fell back."""
    backend = summary.get("backend")
    if backend is None:
        return ""
    if "compile_time_s" in summary:
        return (
            f"\n  backend: compiled (its native code built or loaded in {summary['compile_time_s']:.2f} s, "
            "outside the simulation's wall)"
        )
    reason = summary.get("backend_reason")
    return f"\n  backend: {backend}" + (f", as {reason}" if reason else "")


def _orientation(summary: dict[str, Any]) -> str:
    """A pose task's orientation error (rms, max) for the terminal, in degrees; "" for any other run."""
    if "rms_orientation_error_rad" not in summary:
        return ""
    rms, worst = (np.degrees(summary[f"{k}_orientation_error_rad"]) for k in ("rms", "max"))
    return f" orientation rms {rms:.2f}°, max {worst:.2f}°;"
