"""Running the closed loop: fixed-step integration, and an adaptive reference solution.

The loop (:class:`~pinforce.simulation.loop.ClosedLoop`) is integrated with a fixed
step by RK4 (default) or semi-implicit Euler, or by ``scipy.integrate.solve_ivp`` at
tight tolerances for verification. The controller is evaluated at every evaluation
of the dynamics (a continuous-time law, as in the paper) or, with a control period,
sampled and held (zero-order hold).
"""

from __future__ import annotations

import math
import threading
import time
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from itertools import repeat

import numpy as np

from pinforce.control.base import ControlOutput
from pinforce.control.lyapunov import Lyapunov
from pinforce.errors import PinforceError
from pinforce.robot.model import Robot
from pinforce.simulation.integrators import INTEGRATORS, STEPPERS, Ahead, Stepper, euler_step
from pinforce.simulation.loop import (
    CheckedLoop,
    ClosedLoop,
    Evaluation,
    NonFiniteCommand,
    describe_command,
    is_command,
    sample_run,
)
from pinforce.simulation.recorder import Recorder
from pinforce.simulation.result import COMPLETED, DIVERGED, INTERRUPTED, Result
from pinforce.world.trajectories.base import Samples


def steps_of(duration: float, dt: float, what: str = "duration") -> int:
    """The number of steps of dt [s] in duration [s]; a :class:`PinforceError` unless both are
    positive and duration is a whole number of steps."""
    if not (dt > 0.0 and math.isfinite(dt)):
        raise PinforceError(f"time step dt must be a positive number, got {dt}")
    if not (duration > 0.0 and math.isfinite(duration)):
        raise PinforceError(f"{what} must be a positive number of seconds, got {duration}")
    steps = round(duration / dt)
    if steps < 1 or abs(steps * dt - duration) > 1e-9 * max(duration, 1.0):
        raise PinforceError(f"{what} {duration} s is not a whole number of steps of dt = {dt} s")
    return steps


def diverged_message(t: float, dt: float, reason: str) -> str:
    """What a run that diverged in the step from t [s] says."""
    return (
        f"simulation diverged at t = {t + dt:.4f} s, in the step from {t:.4f} s "
        f"(the last sample kept): {reason}"
    )


def divergence(q: np.ndarray, v: np.ndarray, max_joint_speed: float) -> str:
    """Why the state counts as diverged, or "" if it does not."""
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        return "the state became non-finite"
    speed = float(np.abs(v).max())
    if speed > max_joint_speed:
        return f"a joint speed reached {speed:.3g} rad/s, beyond the bound {max_joint_speed:g} rad/s"
    return ""


def start_state(robot: Robot, q0: np.ndarray, v0: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
    """(q0, q̇0) as the run's own float arrays, q̇0 = 0 if not given; a :class:`PinforceError` if they
    are not of the robot's shapes."""
    q = np.array(q0, dtype=float)
    v = np.zeros(robot.n) if v0 is None else np.array(v0, dtype=float)
    if q.shape != (robot.model.nq,) or v.shape != (robot.n,):
        raise PinforceError(
            f"start state has shapes {q.shape}, {v.shape}; the robot needs ({robot.model.nq},), ({robot.n},)"
        )
    return q, v


def simulate(
    loop: ClosedLoop,
    q0: np.ndarray,
    v0: np.ndarray | None = None,
    *,
    duration: float,
    dt: float = 1e-3,
    integrator: str = "rk4",
    control_period: float | None = None,
    max_joint_speed: float = 100.0,
    lyapunov: Lyapunov | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Result:
    """Integrate the closed loop from (q0, v0) with a fixed step; record every step.

    Args:
        duration: simulated time [s], a whole number of steps.
        dt: integration step [s].
        integrator: ``"rk4"`` or ``"euler"`` (semi-implicit).
        control_period: None for a continuous-time law (evaluated at every
            dynamics evaluation), or a multiple of dt [s] for a sampled law held
            between samples (zero-order hold).
        max_joint_speed: a joint speed beyond this [rad/s] counts as divergence.
        lyapunov: if given, V (17) is recorded.
        progress: if given, called as ``progress(done, steps)`` a hundred times along the run.

    The run stops early, keeping what it recorded, when the state diverges or the law's
    command is not finite or beyond :data:`~pinforce.simulation.loop.COMMAND_BOUND`
    (status ``"diverged"``), or on Ctrl-C (status ``"interrupted"``).
    """
    if integrator not in STEPPERS:
        raise PinforceError(f"unknown integrator '{integrator}'; choose one of {', '.join(INTEGRATORS)}")
    step = STEPPERS[integrator]
    steps = steps_of(duration, dt)
    hold_every = 0 if control_period is None else steps_of(control_period, dt, "control period")
    robot = loop.robot
    q, v = start_state(robot, q0, v0)
    times = np.arange(steps + 1) * dt  # k dt, as the loop computes t
    start = time.perf_counter()
    grid, *stages = sample_run(loop.trajectory, times, dt, integrator == "rk4")
    rec = Recorder(steps + 1, robot, loop.controller.terms, lyapunov, (times, grid))
    with _no_overflow_warning():
        status, message = _run(loop, rec, q, v, dt, grid, stages, step, hold_every, max_joint_speed, progress)
    return rec.result(dt, integrator, status, message, time.perf_counter() - start)


@contextmanager
def _no_overflow_warning() -> Iterator[None]:
    """Numpy's overflow warnings silenced meanwhile, where a diverging run squares a huge q̇ or U.
    A warnings filter, not np.errstate, which slows every ufunc of an RK4 step by 1-2 %; in the
    main thread only, as catch_warnings is not thread-safe (a Dask worker's runs may warn)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "overflow encountered", RuntimeWarning)
        yield


def _run(
    loop: ClosedLoop,
    rec: Recorder,
    q: np.ndarray,
    v: np.ndarray,
    dt: float,
    grid: Samples,
    stages: list[Samples],
    step: Stepper,
    hold_every: int,
    bound: float,
    progress: Callable[[int, int], None] | None,
) -> tuple[str, str]:
    """The steps of :func:`simulate` from (q, v), recorded into ``rec``; returns (status, message).

    Each step is the loop's evaluation at t (:meth:`ClosedLoop.evaluate`: the law sampled, or
    its command held), its record (:meth:`Recorder.write`), the integrator's step
    (:data:`~pinforce.simulation.integrators.STEPPERS`) and the divergence test: the same code
    the compiled backend runs on symbols (:mod:`pinforce.compiled.loop`).
    """
    evaluate, write = loop.evaluate, rec.write
    # RK4's references at t + h/2 and t + h, read as the run's own are; none for Euler
    aheads: Iterator[Ahead] = (
        zip(stages[0].references(), stages[1].references(), strict=True)
        if stages
        else repeat(None, len(rec.q))
    )
    steps = len(rec.q) - 1
    every = max(steps // 100, 1) if progress is not None else 0
    held: ControlOutput | None = None
    isfinite, bound2 = math.isfinite, bound * bound
    try:
        for k, ref, ahead in zip(range(steps + 1), grid.references(), aheads, strict=True):
            t = k * dt
            if hold_every and k % hold_every == 0:
                held = None  # a sample of the law, held until the next
            first = evaluate(t, q, v, held, ref)
            if hold_every:
                held = first.control
            write(q, v, first)
            if every and k % every == 0 and progress is not None:
                progress(k, steps)
            if k == steps:
                break
            try:
                q, v = step(loop, t, q, v, dt, first, held, ahead)
            except Exception:  # a stage's law fed a state that an earlier stage's command broke?
                if not (cause := _command_cause(loop, rec, step, k, dt, first, held, ahead)):
                    raise
                return DIVERGED, cause
            # |q̇|² ≤ bound² bounds every speed and fails on a NaN; |q|² is non-finite if q is. Past them
            # divergence() decides: speeds within √n of the bound fail the first and are no divergence.
            if not (v.dot(v) <= bound2 and isfinite(q.dot(q))) and (reason := divergence(q, v, bound)):
                cause = _command_cause(loop, rec, step, k, dt, first, held, ahead)
                return DIVERGED, cause or diverged_message(k * dt, dt, reason)
    except KeyboardInterrupt:
        return INTERRUPTED, f"interrupted at t = {rec.t[max(rec.count - 1, 0)]:.4f} s"
    return COMPLETED, ""


def _command_cause(
    loop: ClosedLoop,
    rec: Recorder,
    step: Stepper,
    k: int,
    dt: float,
    first: Evaluation,
    held: ControlOutput | None,
    ahead: Ahead,
) -> str:
    """The message of a step from sample k that a command broke (not finite, or beyond
    :data:`~pinforce.simulation.loop.COMMAND_BOUND`), or "" if none did.

    The first evaluation's command is read as it is: if it is no command, sample k is
    dropped (the samples before it are the run). The integrator's stages are evaluated
    again from the recorded (q, q̇) with every command checked; a law whose own error
    is not about such a command raises it again there, and it is the caller's to raise.
    """
    U = first.control.U
    if not is_command(U):
        rec.count = k
        return f"simulation diverged at t = {k * dt:.4f} s: the law's command is {describe_command(U)}"
    if step is euler_step:
        return ""
    try:
        step(CheckedLoop(loop), k * dt, rec.q[k], rec.v[k], dt, first, held, ahead)
    except NonFiniteCommand as exc:
        return diverged_message(k * dt, dt, str(exc))
    except Exception:
        return ""
    return ""


def simulate_adaptive(
    loop: ClosedLoop,
    q0: np.ndarray,
    v0: np.ndarray | None = None,
    *,
    duration: float,
    dt: float = 1e-3,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    method: str = "DOP853",
    max_joint_speed: float = 100.0,
    lyapunov: Lyapunov | None = None,
) -> Result:
    """Reference solution of the continuous closed loop by ``scipy.integrate.solve_ivp``.

    Samples are recorded on the same grid as :func:`simulate` (every dt), so the
    two can be compared sample by sample.
    """
    from scipy.integrate import solve_ivp

    steps = steps_of(duration, dt)
    robot = loop.robot
    n = robot.n
    q = np.array(q0, dtype=float)
    v = np.zeros(n) if v0 is None else np.array(v0, dtype=float)

    def rhs(t: float, x: np.ndarray) -> np.ndarray:
        return np.concatenate((x[n:], loop.evaluate(t, x[:n], x[n:]).a))

    def too_fast(t: float, x: np.ndarray) -> float:
        return max_joint_speed - float(np.abs(x[n:]).max())

    too_fast.terminal = True  # type: ignore[attr-defined]
    grid = np.arange(steps + 1) * dt
    start = time.perf_counter()
    sol = solve_ivp(
        rhs,
        (0.0, grid[-1]),
        np.concatenate((q, v)),
        method=method,
        t_eval=grid,
        rtol=rtol,
        atol=atol,
        events=too_fast,
    )
    wall = time.perf_counter() - start
    status, message = COMPLETED, ""
    if sol.status == 1 or not sol.success:
        status = DIVERGED
        message = f"simulation diverged at t = {sol.t[-1]:.4f} s: {sol.message}"
    rec = Recorder(len(sol.t), robot, loop.controller.terms, lyapunov)
    for t, x in zip(sol.t, sol.y.T, strict=True):
        rec.record(float(t), x[:n], x[n:], loop.evaluate(float(t), x[:n], x[n:]))
    return rec.result(dt, f"solve_ivp:{method}", status, message, wall)
