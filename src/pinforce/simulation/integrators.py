"""Fixed-step integrators of the closed loop on (q, q̇): classical RK4 and semi-implicit Euler.

Each step is written once, for numbers (:func:`pinforce.simulate`) and for CasADi symbols (the
compiled step, :mod:`pinforce.compiled.loop`, passes a loop on symbols)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from pinforce.control.base import ControlOutput
from pinforce.ops import is_symbolic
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
    """Classical 4th-order Runge-Kutta on (q, q̇); ``first`` is the evaluation at (t, q, q̇).

    The step's factors h/2, h and h/6 are arrays of q's length and 2x is x + x: on arrays this
    small an array times an array costs less than a float times one, for the same products.
    """
    a1, evaluate = first.a, loop.evaluate
    half, whole, sixth = _factors(h, v)
    mid, end = ahead if ahead is not None else (None, None)
    q2, v2 = q + half * v, v + half * a1
    a2 = evaluate(t + 0.5 * h, q2, v2, held, mid).a
    q3, v3 = q + half * v2, v + half * a2
    a3 = evaluate(t + 0.5 * h, q3, v3, held, mid).a
    q4, v4 = q + whole * v3, v + whole * a3
    a4 = evaluate(t + h, q4, v4, held, end).a
    q_next = q + sixth * (v + (v2 + v2) + (v3 + v3) + v4)
    v_next = v + sixth * (a1 + (a2 + a2) + (a3 + a3) + a4)
    return q_next, v_next


_FACTORS: dict[tuple[float, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}


def _factors(h: float, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | tuple[float, ...]:
    """h/2, h and h/6 as read-only arrays of q̇'s length (n,), made once per step size and length;
    on symbols (the compiled step) the floats."""
    if is_symbolic(v):
        return 0.5 * h, h, h / 6.0
    n = len(v)
    key = (h, n)
    if key not in _FACTORS:
        half, whole, sixth = (np.full(n, x) for x in (0.5 * h, h, h / 6.0))
        for a in (half, whole, sixth):
            a.flags.writeable = False
        _FACTORS[key] = (half, whole, sixth)
    return _FACTORS[key]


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
