"""Fixed-step integrators of the closed loop on (q, q̇): classical RK4 and semi-implicit Euler."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pinforce.control.base import ControlOutput
from pinforce.simulation.loop import ClosedLoop, Evaluation
from pinforce.world.trajectories.base import Reference

Ahead = tuple[Reference, Reference] | None  # the references at t + h/2 and t + h, if sampled ahead
# (loop, t, q, q̇, h, the evaluation at (t, q, q̇), the held command or None, ahead) -> (q⁺, q̇⁺)
Stepper = Callable[
    [ClosedLoop, float, np.ndarray, np.ndarray, float, Evaluation, ControlOutput | None, Ahead],
    tuple[np.ndarray, np.ndarray],
]


def rk4_step(
    loop: ClosedLoop,
    t: float,
    q: np.ndarray,
    v: np.ndarray,
    h: float,
    first: Evaluation,
    held: ControlOutput | None,
    ahead: Ahead = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Classical 4th-order Runge-Kutta on (q, q̇); ``first`` is the evaluation at (t, q, q̇)."""
    a1, half, sixth = first.a, 0.5 * h, h / 6.0
    mid, end = ahead if ahead is not None else (None, None)
    q2, v2 = q + half * v, v + half * a1
    a2 = loop.evaluate(t + half, q2, v2, held, mid).a
    q3, v3 = q + half * v2, v + half * a2
    a3 = loop.evaluate(t + half, q3, v3, held, mid).a
    q4, v4 = q + h * v3, v + h * a3
    a4 = loop.evaluate(t + h, q4, v4, held, end).a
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
    ahead: Ahead = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Semi-implicit (symplectic) Euler: q̇⁺ = q̇ + h q̈, q⁺ = q + h q̇⁺."""
    v_next = v + h * first.a
    return q + h * v_next, v_next


STEPPERS: dict[str, Stepper] = {"rk4": rk4_step, "euler": euler_step}
INTEGRATORS = tuple(STEPPERS)
