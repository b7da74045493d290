"""The stepping loop: model (1) closed by a controller, integrated against an environment.

The closed-loop ODE is x = (q, q̇), ẋ = (q̇, q̈) with

    q̈ = ABA(q, q̇, U − Jᵀ F),   U from the controller,   F from the environment,

integrated with a fixed step by RK4 (default) or semi-implicit Euler, or by
``scipy.integrate.solve_ivp`` at tight tolerances for verification. The
controller is evaluated at every evaluation of the dynamics (a continuous-time
law, as in the paper) or, with a control period, sampled and held (zero-order hold).
"""

from __future__ import annotations

import math
import time
from typing import NamedTuple

import numpy as np

from pinforce.controllers.base import Controller, ControlOutput
from pinforce.environments.base import Environment
from pinforce.errors import PinforceError
from pinforce.lyapunov import Lyapunov
from pinforce.result import ARRAYS, COMPLETED, DIVERGED, INTERRUPTED, Result
from pinforce.robot import KinematicState, Robot
from pinforce.trajectory import Reference, Trajectory

INTEGRATORS = ("rk4", "euler")


class Evaluation(NamedTuple):
    """One evaluation of the closed loop at (t, q, q̇)."""

    a: np.ndarray  # q̈ (n,) [rad/s²]
    state: KinematicState
    ref: Reference
    control: ControlOutput
    F: np.ndarray  # (p,) [N]


class ClosedLoop:
    """Robot (1) + controller + environment + reference, evaluated as an ODE right-hand side."""

    def __init__(
        self, robot: Robot, controller: Controller, environment: Environment, trajectory: Trajectory
    ) -> None:
        for what, p in (("environment", environment.p), ("trajectory", trajectory.p)):
            if p != robot.p:
                raise PinforceError(
                    f"the {what} is {p}-dimensional but the robot's task axes "
                    f"'{robot.task_axes}' give p = {robot.p}"
                )
        self.robot = robot
        self.controller = controller
        self.environment = environment
        self.trajectory = trajectory
        self._sampled_at = math.nan  # the last sample of the reference, reused at the same t
        self._sampled_from: Trajectory | None = None
        self._sample: Reference | None = None

    def reference(self, t: float) -> Reference:
        """The trajectory's sample at t; RK4's two mid-step evaluations share one."""
        if self._sample is None or t != self._sampled_at or self._sampled_from is not self.trajectory:
            self._sample = self.trajectory.sample(t)
            self._sampled_at, self._sampled_from = t, self.trajectory
        return self._sample

    def evaluate(
        self, t: float, q: np.ndarray, v: np.ndarray, held: ControlOutput | None = None
    ) -> Evaluation:
        """q̈ of model (1), q̈ = ABA(q, q̇, U − Jᵀ F), with U from the controller or the held command."""
        state = self.robot.update(q, v)
        ref = self.reference(t)
        control = self.controller.compute(state, ref) if held is None else held
        F = self.environment.compute_force(state.X, state.Xdot, ref)
        a = self.robot.forward_dynamics(q, v, control.U - F.dot(state.J))  # U − Jᵀ F
        return Evaluation(a, state, ref, control, F)


def rk4_step(
    loop: ClosedLoop,
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    h: float,
    first: Evaluation,
    held: ControlOutput | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Classical 4th-order Runge-Kutta on (q, q̇); ``first`` is the evaluation at (t, q, q̇)."""
    a1, half, sixth = first.a, 0.5 * h, h / 6.0
    q2, v2 = q + half * v, v + half * a1
    a2 = loop.evaluate(t + half, q2, v2, held).a
    q3, v3 = q + half * v2, v + half * a2
    a3 = loop.evaluate(t + half, q3, v3, held).a
    q4, v4 = q + h * v3, v + h * a3
    a4 = loop.evaluate(t + h, q4, v4, held).a
    q_next = q + sixth * (v + 2.0 * v2 + 2.0 * v3 + v4)
    v_next = v + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
    return q_next, v_next


def euler_step(
    loop: ClosedLoop,
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    h: float,
    first: Evaluation,
    held: ControlOutput | None,
) -> tuple[np.ndarray, np.ndarray]:
    """Semi-implicit (symplectic) Euler: q̇⁺ = q̇ + h q̈, q⁺ = q + h q̇⁺."""
    v_next = v + h * first.a
    return q + h * v_next, v_next


STEPPERS = {"rk4": rk4_step, "euler": euler_step}


class _Recorder:
    """Preallocated arrays that one sample per step is written into."""

    def __init__(self, samples: int, n: int, p: int, lyapunov: Lyapunov | None, robot: Robot) -> None:
        self.count = 0
        self.lyapunov = lyapunov
        self.robot = robot
        self.t = np.zeros(samples)
        self.q, self.v = np.zeros((samples, n)), np.zeros((samples, n))
        self.U, self.U_pd, self.U_robust = (np.zeros((samples, n)) for _ in range(3))
        self.X, self.Xdot, self.Xd, self.Xd_dot, self.F = (np.zeros((samples, p)) for _ in range(5))
        self.sigma = np.zeros(samples)
        self.V = np.full(samples, np.nan)

    def record(self, t: float, q: np.ndarray, v: np.ndarray, ev: Evaluation) -> None:
        """Write sample k (row writes into the preallocated arrays, nothing allocated but V's Y)."""
        k = self.count
        state, ref, control = ev.state, ev.ref, ev.control
        self.t[k] = t
        self.q[k], self.v[k] = q, v
        self.X[k], self.Xdot[k] = state.X, state.Xdot
        self.Xd[k], self.Xd_dot[k] = ref.Xd, ref.Xd_dot
        self.U[k], self.U_pd[k], self.U_robust[k] = control.U, control.U_pd, control.U_robust
        self.F[k] = ev.F
        self.sigma[k] = control.sigma
        if self.lyapunov is not None:  # V (17), once per step
            self.V[k] = self.lyapunov.value(self.robot.kinetic_energy(q, v), state.X - ref.Xd)
        self.count = k + 1

    def result(self, dt: float, integrator: str, status: str, message: str, wall: float) -> Result:
        arrays = {name: getattr(self, name)[: self.count] for name in ARRAYS}
        return Result(
            **arrays, dt=dt, integrator=integrator, status=status, message=message, wall_time_s=wall
        )


def _steps_of(duration: float, dt: float, what: str = "duration") -> int:
    if not (dt > 0.0 and math.isfinite(dt)):
        raise PinforceError(f"time step dt must be a positive number, got {dt}")
    if not (duration > 0.0 and math.isfinite(duration)):
        raise PinforceError(f"{what} must be a positive number of seconds, got {duration}")
    steps = round(duration / dt)
    if steps < 1 or abs(steps * dt - duration) > 1e-9 * max(duration, 1.0):
        raise PinforceError(f"{what} {duration} s is not a whole number of steps of dt = {dt} s")
    return steps


def _diverged(q: np.ndarray, v: np.ndarray, max_joint_speed: float) -> bool:
    """Cheap test, in Python floats (numpy reductions cost ~2 us on tiny arrays); NaN fails every bound."""
    return not (
        math.isfinite(sum(q.tolist())) and all(-max_joint_speed <= x <= max_joint_speed for x in v.tolist())
    )


def _divergence(q: np.ndarray, v: np.ndarray, max_joint_speed: float) -> str:
    """Why the state counts as diverged, or "" if it does not."""
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))):
        return "the state became non-finite"
    speed = float(np.abs(v).max())
    if speed > max_joint_speed:
        return f"a joint speed reached {speed:.3g} rad/s, beyond the bound {max_joint_speed:g} rad/s"
    return ""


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

    The run stops early, keeping what it recorded, when the state diverges
    (status ``"diverged"``) or on Ctrl-C (status ``"interrupted"``).
    """
    if integrator not in STEPPERS:
        raise PinforceError(f"unknown integrator '{integrator}'; choose one of {', '.join(INTEGRATORS)}")
    step = STEPPERS[integrator]
    steps = _steps_of(duration, dt)
    hold_every = 0 if control_period is None else _steps_of(control_period, dt, "control period")
    robot = loop.robot
    q = np.array(q0, dtype=float)
    v = np.zeros(robot.n) if v0 is None else np.array(v0, dtype=float)
    if q.shape != (robot.model.nq,) or v.shape != (robot.n,):
        raise PinforceError(
            f"start state has shapes {q.shape}, {v.shape}; the robot needs ({robot.model.nq},), ({robot.n},)"
        )
    rec = _Recorder(steps + 1, robot.n, robot.p, lyapunov, robot)
    status, message = COMPLETED, ""
    held: ControlOutput | None = None
    start = time.perf_counter()
    try:
        for k in range(steps + 1):
            t = k * dt
            if hold_every and k % hold_every == 0:
                held = None
            ev = loop.evaluate(t, q, v, held)
            if hold_every and held is None:
                held = ev.control
            rec.record(t, q, v, ev)
            if k == steps:
                break
            q, v = step(loop, t, q, v, dt, ev, held)
            if _diverged(q, v, max_joint_speed) and (reason := _divergence(q, v, max_joint_speed)):
                status, message = DIVERGED, f"simulation diverged at t = {t + dt:.4f} s: {reason}"
                break
    except KeyboardInterrupt:
        status, message = INTERRUPTED, f"interrupted at t = {rec.t[max(rec.count - 1, 0)]:.4f} s"
    return rec.result(dt, integrator, status, message, time.perf_counter() - start)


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

    steps = _steps_of(duration, dt)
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
    rec = _Recorder(len(sol.t), n, robot.p, lyapunov, robot)
    for t, x in zip(sol.t, sol.y.T, strict=True):
        rec.record(float(t), x[:n], x[n:], loop.evaluate(float(t), x[:n], x[n:]))
    return rec.result(dt, f"solve_ivp:{method}", status, message, wall)
