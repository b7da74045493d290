"""The figures of a run, as a list of jobs: figures 1 to 4 always, fig5_monitor.png with the monitor or
the passivity observer, fig6_orientation.png for a pose task.

Each job draws one figure from the result and the set-up and writes it atomically; they are independent
of each other, so that a part of them (``part`` of ``parts``, :func:`share`) can be drawn in another
process (:mod:`pinforce.viewing.worker`) with the same result.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager
from pathlib import Path

from pinforce.scenario.build import Setup
from pinforce.scenario.folder import FIGURES, MONITOR_FIGURE, ORIENTATION_FIGURE
from pinforce.simulation.result import Result
from pinforce.viewing.worker import FigureWorker, figure_worker

Job = tuple[str, Callable[[], None]]  # a figure's file name, and what draws and writes it


def prepare() -> None:
    """Import what drawing needs (matplotlib, most of a figure's first cost): in a figure worker, while
    the simulation runs."""
    import pinforce.viewing.plots  # noqa: F401


def figure_jobs(result: Result, setup: Setup, out: Path) -> list[Job]:
    """The run's figures, in the order of their names; none for a run of fewer than two samples."""
    from pinforce.simulation.drift import self_motion_speed
    from pinforce.simulation.metrics import force_target
    from pinforce.viewing import plots

    if len(result.t) < 2:
        return []
    robot, loop = setup.robot, setup.loop
    joint_names = [robot.model.names[i] for i in range(1, robot.model.njoints)]
    title, terms = setup.controller.label, setup.controller.terms
    named = f"{setup.scenario.name}: {title}"
    end = loop.trajectory.duration

    def path() -> None:
        if robot.p == 3:
            plane = loop.trajectory.plane()
            plots.plot_path_in_plane(result, plane, setup.environment, out / FIGURES[0], title)
        else:
            plots.plot_path(result, robot.task_axes, setup.environment, out / FIGURES[0], title)

    def torques() -> None:
        plots.plot_torques(result, joint_names, terms, out / FIGURES[1], title, motion_end=end)

    def error_force() -> None:
        target = force_target(result, setup)
        setpoint = loop.controller.force_target() is not None  # else the force a designer expects
        plots.plot_error_force(result, terms, out / FIGURES[2], named, target, end, setpoint)

    def joints() -> None:
        speeds = self_motion_speed(robot, result) if robot.n > robot.p else None
        plots.plot_joints(result, joint_names, robot.position_limits, speeds, out / FIGURES[3], title, end)

    jobs: list[Job] = list(zip(FIGURES, (path, torques, error_force, joints), strict=True))
    if "margin_low" in result.terms or "E_observed" in result.terms:

        def monitor() -> None:
            from pinforce.monitoring.figure import plot_monitor

            plot_monitor(result, out / MONITOR_FIGURE, named, end)

        jobs.append((MONITOR_FIGURE, monitor))
    if result.orientation_error is not None:  # a pose task

        def orientation() -> None:
            plots.plot_orientation(result, robot.rotation_axes, out / ORIENTATION_FIGURE, named, end)

        jobs.append((ORIENTATION_FIGURE, orientation))
    return jobs


def figure_worker_for(setup: Setup) -> AbstractContextManager[FigureWorker | None]:
    """A figure worker (:func:`pinforce.viewing.worker.figure_worker`) for a built run: started before its
    simulation, it imports matplotlib meanwhile, then draws the figures that
    :func:`pinforce.scenario.run.write_outputs` hands it, in two processes."""

    def draw(task: tuple[Result, Path], part: int, parts: int) -> None:
        draw_figures(task[0], setup, task[1], part, parts)

    return figure_worker(prepare, draw)


def share(count: int, part: int, parts: int) -> list[int]:
    """The jobs of ``part`` of ``parts`` among ``count`` (their indices): dealt out back and forth, 0 1 1 0
    0 1 ... for two parts, so that each part has as many as the others, give or take one, and figures of
    about the same cost (the later ones, with more panels, cost a little more) are spread evenly."""
    return [
        i for i in range(count) if (i % parts if (i // parts) % 2 == 0 else parts - 1 - i % parts) == part
    ]


def draw_figures(result: Result, setup: Setup, out: Path, part: int = 0, parts: int = 1) -> list[str]:
    """Draw and write ``part`` of ``parts`` of the run's figures (all by default, else
    :func:`share`); their file names."""
    every = figure_jobs(result, setup, out)
    jobs = [every[i] for i in share(len(every), part, parts)]
    for _, job in jobs:
        job()
    return [name for name, _ in jobs]


def remove_strays(out: Path) -> None:
    """Remove the temporary files of figures (:func:`pinforce.files.atomic`) from ``out``: what a process
    ended while writing one leaves."""
    for name in (*FIGURES, MONITOR_FIGURE, ORIENTATION_FIGURE):
        figure = Path(name)
        for stray in out.glob(f".{figure.stem}.*{figure.suffix}"):
            stray.unlink(missing_ok=True)
