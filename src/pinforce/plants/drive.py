"""The sampled driver: the law on a plant's measurements, one control period at a time.

Per control period k, of length h (``control_period``, or ``dt`` for a law given as continuous):

    state_k = the law's kinematics at the measured (q_k, q̇_k)       (X (2), Ẋ = J q̇ (3), J, G)
    U_k     = law(state_k, Xd(t_k)),  held over [t_k, t_k + h)      (zero-order hold)
    F_k     = the plant's measured contact force, else the environment's F(X_k, Ẋ_k)
    (q, q̇)_{k+1} = plant.step(U_k, h)

recorded into the same :class:`~pinforce.simulation.recorder.Recorder` as
:func:`~pinforce.simulation.simulate.simulate`, one sample per period, so that figures, the
viewer, the summary, ``pinforce compare`` and sweeps read a run of any plant alike. A run stops
early, keeping what it recorded, as ``simulate``'s does: a state that diverges
(:func:`~pinforce.simulation.simulate.divergence`) or that the plant reports broken
(:class:`~pinforce.plants.base.PlantDiverged`), a command that is no command
(:func:`~pinforce.simulation.loop.is_command`; that sample is dropped), a robot's safety supervisor
(:class:`~pinforce.errors.SupervisorStop`: the run is ``stopped``, exit status 4), or Ctrl-C.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any

import numpy as np

from pinforce.control.base import ControlOutput
from pinforce.control.lyapunov import Lyapunov
from pinforce.errors import PinforceError, SupervisorStop
from pinforce.plants.base import Measurement, Plant, PlantDiverged
from pinforce.robot.model import KinematicState
from pinforce.simulation.loop import ClosedLoop, Evaluation, describe_command, is_command, sample_run
from pinforce.simulation.recorder import Recorder
from pinforce.simulation.result import COMPLETED, DIVERGED, INTERRUPTED, STOPPED, Result
from pinforce.simulation.simulate import diverged_message, divergence, start_state, steps_of
from pinforce.world.trajectories.base import Reference

if TYPE_CHECKING:
    from pinforce.scenario.build import Setup


def drive_setup(setup: Setup, progress: Callable[[int, int], None] | None = None) -> tuple[Result, str, str]:
    """:func:`drive` a built scenario's loop on its plant, one control period (or step) at a time; the
    result, the law's backend and why it is Python if it fell back. ``[plant] law``: "compiled" the
    law as native code (refused, one line, without a compiled form), "auto" compiled where it can."""
    sim = setup.scenario.simulation
    assert setup.plant is not None
    bounds: dict[str, Any] = dict(
        max_joint_speed=sim.max_joint_speed, lyapunov=setup.lyapunov, progress=progress
    )
    asked, backend, reason = setup.scenario.plant.params.get("law", "python"), "python", ""
    if asked in ("compiled", "auto"):
        from pinforce.plants.compiled_law import CompiledLaw

        loop = setup.loop
        try:
            bounds["law"] = CompiledLaw(loop.controller, loop.robot, loop.trajectory.sample(0.0))
            backend = "compiled law"
        except PinforceError as exc:
            if asked == "compiled":
                raise
            reason = str(exc)
    period = sim.control_period or sim.dt
    result = drive(setup.loop, setup.plant, setup.q0, duration=sim.duration, period=period, **bounds)
    return result, backend, reason


def drive(
    loop: ClosedLoop,
    plant: Plant,
    q0: np.ndarray,
    v0: np.ndarray | None = None,
    *,
    duration: float,
    period: float,
    max_joint_speed: float = 100.0,
    lyapunov: Lyapunov | None = None,
    progress: Callable[[int, int], None] | None = None,
    law: Callable[[KinematicState, Reference], ControlOutput] | None = None,
) -> Result:
    """Run ``loop``'s law on ``plant`` from (q0, q̇0) for ``duration`` [s], sampled every ``period``
    [s] (a whole number of periods); the plant is closed at the end, also after an error.

    ``loop.robot`` is the law's model of the arm (its kinematics at the measured state), and
    ``loop.environment`` gives F where the plant measures none; ``lyapunov``: V (17) recorded;
    ``law``: what computes U from the state and the reference, ``loop.controller.compute`` unless
    given (:class:`~pinforce.plants.compiled_law.CompiledLaw`, the law's native code).
    """
    steps = steps_of(duration, period)
    robot = loop.robot
    q, v = start_state(robot, q0, v0)
    times = np.arange(steps + 1) * period
    start = time.perf_counter()
    grid = sample_run(loop.trajectory, times, period, False)[0]
    rec = Recorder(steps + 1, robot, loop.controller.terms, lyapunov, (times, grid))
    try:
        try:
            first = plant.start(q, v)
        except SupervisorStop as exc:  # on a robot's way to the start: the run has no sample yet
            status, message = STOPPED, f"{exc} (on the way to the start, before t = 0)"
        except KeyboardInterrupt:  # Ctrl-C or a signal there: the plant stops, the folder is written
            status, message = INTERRUPTED, "interrupted on the way to the start, before t = 0"
        else:
            compute = law if law is not None else loop.controller.compute
            status, message = _run(
                loop, compute, plant, rec, first, grid.references(), period, max_joint_speed, progress
            )
    finally:
        plant.close()
    return rec.result(period, plant.integrator, status, message, time.perf_counter() - start)


def _run(
    loop: ClosedLoop,
    law: Callable[[KinematicState, Reference], ControlOutput],
    plant: Plant,
    rec: Recorder,
    measured: Measurement,
    references: Iterator[Reference],
    period: float,
    bound: float,
    progress: Callable[[int, int], None] | None,
) -> tuple[str, str]:
    """The periods of :func:`drive` from the first measurement, into ``rec``; returns (status, message)."""
    robot, force = loop.robot, loop.environment.compute_force
    steps = len(rec.q) - 1
    every = max(steps // 100, 1) if progress is not None else 0
    t_k = 0.0
    try:
        for k, ref in enumerate(references):
            t_k = rec.t[k]
            q, v = measured.q, measured.v
            state = robot.update(q, v)
            control = law(state, ref)
            if not is_command(control.U):  # sample k is no sample: the run is the ones before it
                if plant.supervised:
                    plant.step(control.U, period)  # the robot's supervisor stops the run (SupervisorStop)
                what = describe_command(control.U)
                return DIVERGED, f"simulation diverged at t = {t_k:.4f} s: the law's command is {what}"
            F = measured.F if measured.F is not None else force(state.X, state.Xdot, ref)
            a = robot.forward_dynamics(q, v, control.U - F.dot(state.J))  # the law's model; T of V (17)
            rec.write(q, v, Evaluation(a, state, ref, control, F))
            if every and k % every == 0 and progress is not None:
                progress(k, steps)
            if k == steps:
                break
            try:
                measured = plant.step(control.U, period)
            except PlantDiverged as exc:
                return DIVERGED, diverged_message(t_k, period, str(exc))
            if reason := divergence(measured.q, measured.v, bound):
                return DIVERGED, diverged_message(t_k, period, reason)
    except SupervisorStop as exc:  # the arm is stopped and holding (a robot's plant)
        return STOPPED, f"{exc} (at t = {t_k:.4f} s)"
    except KeyboardInterrupt:
        return INTERRUPTED, f"interrupted at t = {rec.t[max(rec.count - 1, 0)]:.4f} s"
    return COMPLETED, ""
