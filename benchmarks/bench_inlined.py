"""The floor of a Python loop: one Euler run of law (8) with every seam written out (issue 11).

:func:`inlined_run` does the work of :func:`pinforce.simulate` with semi-implicit Euler,
a continuous law (8) on a position task, and V (17) recorded, and nothing else: the
kinematics, the law, the recording, the step and the divergence test are written out
in one function, and only the environment is called through its seam (its cost there is
measured as nil), with the reference rows it takes. It allocates the same recorder
and ends with the same :meth:`Recorder.result`, so the two differ by the per-step cost
of the seams alone, and it returns the same samples bit for bit (checked before it is
timed, and in tests/benchmarks/test_bench_step.py).

The benchmark's ``inlined_ratio`` is its step over one bare ABA call: the Euler step a
Python loop over the same calls cannot go much below, whatever it is built from.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from pinforce import ClosedLoop, Lyapunov, Result, RobustTrackingController, simulate
from pinforce.simulation.loop import sample_run
from pinforce.simulation.recorder import Recorder


def inlined_run(
    loop: ClosedLoop, q0: np.ndarray, lyapunov: Lyapunov, dt: float, duration: float, bound: float = 100.0
) -> Result:
    """:func:`simulate` (Euler, law (8), a position task) with its seams written out."""
    robot, law = loop.robot, loop.controller
    if not isinstance(law, RobustTrackingController) or robot.r:
        raise ValueError("the inlined loop is law (8) on a position task")
    model, data, frame, n = robot.model, robot.data, robot.frame_id, robot.n
    start = time.perf_counter()
    steps = round(duration / dt)
    times = np.arange(steps + 1) * dt
    (grid,) = sample_run(loop.trajectory, times, dt, False)
    rec = Recorder(steps + 1, robot, law.terms, lyapunov, (times, grid))
    Q, V, X, Xdot, U, F, T = rec.q, rec.v, rec.X, rec.Xdot, rec.U, rec.F, rec.T
    assert T is not None
    T0, T1, T2 = rec.terms
    g = law.gains
    Kp, Kv, C, Lambda, K = g.Kp, g.Kv, g.C, g.Lambda, g.K
    rows, strided, some = robot._rows, robot._strided, robot._some_rows  # Robot.update's own choice
    jacobian, place, gravity, aba, energy = (
        pin.computeFrameJacobian,
        pin.updateFramePlacement,
        pin.computeGeneralizedGravity,
        pin.aba,
        pin.computeKineticEnergy,
    )
    world = pin.LOCAL_WORLD_ALIGNED
    force = loop.environment.compute_force
    h = np.full(n, dt)
    Q[0] = q0
    q, v = Q[0], V[0]
    isfinite, bound2 = math.isfinite, bound * bound
    for k, ref in zip(range(steps + 1), grid.references(), strict=True):  # the environment takes a Reference
        Xd, Xd_dot = ref.Xd, ref.Xd_dot
        J = jacobian(model, data, q, frame, world)[rows]
        if strided:
            J = J.copy()
        x = place(model, data, frame).translation
        if some:
            x = x[rows]
        G = gravity(model, data, q)
        x_dot = J.dot(v)
        e, e_dot = Xd - x, Xd_dot - x_dot
        sigma = C.dot(e_dot + Lambda @ e)
        JT = J.T
        U_pd = JT @ (Kp @ e + Kv @ e_dot)
        U_robust = (K * abs(sigma)) * (JT @ e_dot)
        u = U_pd + U_robust + G
        f = force(x, x_dot, ref)
        a = aba(model, data, q, v, u - JT @ f)
        X[k], Xdot[k], U[k], F[k], T0[k], T1[k], T2[k] = x, x_dot, u, f, U_pd, U_robust, sigma
        T[k] = energy(model, data)
        if k == steps:
            break
        v = np.add(v, h * a, V[k + 1])
        q = np.add(q, h * v, Q[k + 1])
        if not (v.dot(v) <= bound2 and isfinite(q.dot(v))):
            raise RuntimeError(f"the inlined run diverged at step {k}")
    rec.count = steps + 1
    return rec.result(dt, "euler", "completed", "", time.perf_counter() - start)


def inlined_timer(
    loop: ClosedLoop, q0: np.ndarray, lyapunov: Lyapunov, dt: float, duration: float
) -> Callable[[], float]:
    """Time of one step of :func:`inlined_run` [s], once its samples are checked to be
    :func:`simulate`'s, bit for bit."""
    check_same(
        inlined_run(loop, q0, lyapunov, dt, duration),
        simulate(loop, q0, duration=duration, dt=dt, integrator="euler", lyapunov=lyapunov),
    )

    def once() -> float:
        inlined = inlined_run(loop, q0, lyapunov, dt, duration)
        return inlined.wall_time_s / inlined.steps

    return once


def check_same(inlined: Result, reference: Result) -> None:
    """Raise AssertionError unless the two runs' samples are equal bit for bit."""
    for name in ("q", "v", "X", "Xdot", "U", "F", "V"):
        a, b = getattr(inlined, name), getattr(reference, name)
        if not np.array_equal(a, b):
            raise AssertionError(f"the inlined loop's {name} differs from simulate's")
    for name, array in reference.terms.items():
        if not np.array_equal(inlined.terms[name], array):
            raise AssertionError(f"the inlined loop's {name} differs from simulate's")
