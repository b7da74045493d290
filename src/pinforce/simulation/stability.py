"""The step-size preflight: the largest stable step of the linearised closed loop, along the run.

The closed loop ẋ = f(t, x), x = (q, q̇), is linearised at states of the run: on the
reference (inverse kinematics of Xd(t) with q̇ = J⁺ Ẋd, :func:`reference_states`), and
along the start's transient, the loop itself simulated from rest at the start over its
first :data:`TRANSIENT` s at a small step (:func:`transient_states`), where the arm
settles into the contact and the reference's postures say nothing of its acceleration.
It is linearised by central finite differences of the loop itself, so that every law,
decorator and environment is covered without knowing its type:

    δẋ = A_p δx + B δU,    δU = K δx,    A_p = ∂f/∂x |_U,   B = [0; M⁻¹],   K = ∂U/∂x.

A_p holds the arm's dynamics and the environment's stiffness and damping where it
is in contact (the force Jᵀ F at the held command); K holds the law's stiffness
and damping (Jᵀ Kp J, Jᵀ Kv J, the robust term, a posture term). The one-step map
of the integrator on this linear system is

- RK4, law evaluated continuously: Φ = Σₖ₌₀⁴ (h A)ᵏ / k!, A = A_p + B K;
- semi-implicit Euler: q̇⁺ = q̇ + h (A_q δq + A_v q̇), q⁺ = q + h q̇⁺;
- a zero-order hold every m steps: Φ_p^m + Σⱼ₌₀^{m−1} Φ_pʲ Ψ K, with Φ_p, Ψ the
  integrator's map of δẋ = A_p δx + B U for a held U; with a measurement delay of d
  periods, the map of (δx, …, δx₋d) with K acting on δx₋d (:func:`period_map`).

A step is stable when the map grows no faster than the continuous closed loop:
ln ρ(Φ) / T ≤ 1.05 max(0, max Re λ(A)) + 0.1 1/s, with T the time the map spans: a step
beyond its limit makes a fast mode grow at hundreds per second, while a hold or a
moving reference shifts the slow modes' growth by a few hundredths.
The largest stable step is found by bisection on that test, at every sample of
the reference; the smallest over the samples is the preflight's answer.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from pinforce.control.base import ControlOutput
from pinforce.control.task import task_velocity
from pinforce.robot.reach import solve_task_ik
from pinforce.simulation.loop import ClosedLoop
from pinforce.simulation.result import COMPLETED, INTERRUPTED
from pinforce.simulation.simulate import simulate

FD_STEP = 1e-6  # [rad] or [rad/s], the central-difference step
GROWTH_TOLERANCE = 0.1  # [1/s], and 5 %: numerical growth beyond the physical one that still counts as stable
RELATIVE_PRECISION = 0.01  # of the bisection on the step
TRANSIENT = 0.05  # [s], the start's transient simulated by transient_states
TRANSIENT_STEP = 0.25  # its step, as a fraction of the largest stable step at the start


class Linearisation(NamedTuple):
    """The closed loop linearised at one state, in tangent coordinates x = (δq, q̇)."""

    t: float  # [s]
    A_p: np.ndarray  # (2n, 2n): the arm and the environment, at a held command
    B: np.ndarray  # (2n, n): [0; M⁻¹]
    K: np.ndarray  # (n, 2n): the law, ∂U/∂x

    @property
    def A(self) -> np.ndarray:
        """The continuous closed loop, A_p + B K (2n, 2n)."""
        return self.A_p + self.B @ self.K

    def growth(self) -> float:
        """The continuous closed loop's fastest growth rate, max(0, max Re λ(A)) [1/s]."""
        return max(0.0, float(np.linalg.eigvals(self.A).real.max()))

    def fastest(self) -> complex:
        """The eigenvalue of A of largest magnitude [1/s]."""
        lam = np.linalg.eigvals(self.A)
        return complex(lam[np.argmax(np.abs(lam))])


def linearise(loop: ClosedLoop, t: float, q: np.ndarray, v: np.ndarray) -> Linearisation:
    """A_p, B and K at (t, q, q̇), by central differences of :meth:`ClosedLoop.evaluate` and of the
    controller, with δq applied on the configuration manifold (``pin.integrate``)."""
    robot = loop.robot
    n, model = robot.n, robot.model
    ref = loop.reference(t)
    held = loop.controller.compute(robot.update(q, v), ref)
    held = ControlOutput(held.U.copy(), held.terms)
    da = np.empty((n, 2 * n))
    dU = np.empty((n, 2 * n))
    for i in range(2 * n):
        sides = []
        for sign in (1.0, -1.0):
            dx = np.zeros(2 * n)
            dx[i] = sign * FD_STEP
            qi, vi = pin.integrate(model, q, dx[:n]), v + dx[n:]
            a = loop.evaluate(t, qi, vi, held).a
            U = loop.controller.compute(robot.update(qi, vi), ref).U
            sides.append((a, U.copy()))
        (a_plus, U_plus), (a_minus, U_minus) = sides
        da[:, i] = (a_plus - a_minus) / (2.0 * FD_STEP)
        dU[:, i] = (U_plus - U_minus) / (2.0 * FD_STEP)
    A_p = np.zeros((2 * n, 2 * n))
    A_p[:n, n:] = np.eye(n)
    A_p[n:] = da
    B = np.zeros((2 * n, n))
    B[n:] = np.linalg.inv(robot.mass_matrix(q))
    return Linearisation(t, A_p, B, dU)


def step_maps(A: np.ndarray, B: np.ndarray, h: float, integrator: str) -> tuple[np.ndarray, np.ndarray]:
    """(Φ, Ψ): one step of ``integrator`` on δẋ = A δx + B U with U held, δx⁺ = Φ δx + Ψ U."""
    m = A.shape[0]
    n = m // 2
    if integrator == "rk4":
        hA = h * A
        Phi, Psi, term = np.eye(m), np.eye(m), np.eye(m)
        for k in range(1, 5):
            term = term @ hA / k
            Phi = Phi + term
            if k < 4:
                Psi = Psi + term / (k + 1)
        return Phi, h * Psi @ B
    A_q, A_v, M_inv = A[n:, :n], A[n:, n:], B[n:]
    Phi = np.block([[np.eye(n) + h * h * A_q, h * (np.eye(n) + h * A_v)], [h * A_q, np.eye(n) + h * A_v]])
    return Phi, np.vstack((h * h * M_inv, h * M_inv))


def period_map(lin: Linearisation, h: float, integrator: str, hold_every: int, delay: int = 0) -> np.ndarray:
    """The map over one control period: the continuous law's step if ``hold_every`` is 0, else
    ``hold_every`` steps of the arm at a command sampled at the period's start.

    With a measurement ``delay`` of d periods (:class:`~pinforce.control.uncertainty.Delayed`)
    the command is computed from the state d periods old, δx⁺ = P δx + G K δx₋d, and the map
    is that of z = (δx, δx₋₁, …, δx₋d), ((d + 1) 2n)²: P and G K in its first block row, the
    shift below.
    """
    if hold_every == 0:
        return step_maps(lin.A, lin.B, h, integrator)[0]
    Phi, Psi = step_maps(lin.A_p, lin.B, h, integrator)
    total, gain = np.eye(Phi.shape[0]), np.zeros_like(Psi)
    for _ in range(hold_every):
        gain = Phi @ gain + Psi
        total = Phi @ total
    if delay == 0:
        return total + gain @ lin.K
    m = total.shape[0]
    z = np.zeros(((delay + 1) * m, (delay + 1) * m))
    z[:m, :m] = total
    z[:m, delay * m :] = gain @ lin.K
    z[m:, :-m] = np.eye(delay * m)
    return z


def is_stable(lin: Linearisation, h: float, integrator: str, hold_every: int = 0, delay: int = 0) -> bool:
    """Whether the map over a period grows no faster than the continuous loop (module docstring)."""
    span = h * max(hold_every, 1)
    with np.errstate(all="ignore"):
        rho = float(np.abs(np.linalg.eigvals(period_map(lin, h, integrator, hold_every, delay))).max())
    if not math.isfinite(rho):
        return False
    return math.log(max(rho, 1e-300)) / span <= 1.05 * lin.growth() + GROWTH_TOLERANCE


def largest_step(lin: Linearisation, integrator: str, upper: float) -> float:
    """The largest h ≤ ``upper`` [s] with :func:`is_stable` for the continuous law, to 1 %."""
    lam = max(abs(lin.fastest()), 1e-12)
    h = min(2.0 / lam, upper)
    if is_stable(lin, h, integrator):
        low = h
        while low < upper and is_stable(lin, min(2.0 * low, upper), integrator):
            low = min(2.0 * low, upper)
        if low >= upper:
            return upper
        high = min(2.0 * low, upper)
    else:
        high = h
        low = h / 2.0
        while not is_stable(lin, low, integrator):
            high, low = low, low / 2.0
            if low < 1e-12:
                return 0.0
    while high - low > RELATIVE_PRECISION * low:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if is_stable(lin, mid, integrator) else (low, mid)
    return low


def largest_hold(lin: Linearisation, h: float, integrator: str, upper: int, delay: int = 0) -> int:
    """The largest number of steps m ≤ ``upper`` a command may be held at step h and stay stable
    (0 if even m = 1 is not), its measurement ``delay`` periods late."""
    if not is_stable(lin, h, integrator, 1, delay):
        return 0
    low = 1
    while low < upper and is_stable(lin, h, integrator, min(2 * low, upper), delay):
        low = min(2 * low, upper)
    if low >= upper:
        return upper
    high = min(2 * low, upper)
    while high - low > 1:
        mid = (low + high) // 2
        low, high = (mid, high) if is_stable(lin, h, integrator, mid, delay) else (low, mid)
    return low


def reference_states(
    loop: ClosedLoop,
    q0: np.ndarray,
    duration: float,
    samples: int,
    substeps: int = 4,
    path: Sequence[tuple[float, np.ndarray]] = (),
) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(t, q, q̇) at ``samples`` + 1 instants of the trajectory's motion within [0, duration], and at
    ``duration`` if the run holds the end point longer.

    q follows Xd(t) by inverse kinematics: from the nearest posture of ``path``, (t, q)
    pairs already found along the reference (:func:`pinforce.robot.ik.check_reachable`),
    or else walked from q0 through ``substeps`` intermediate points between samples, so
    that a redundant arm keeps its branch; q̇ = J⁺ Ẋd, the least-norm joint speed along
    the reference (a pose task's J and Ẋd have the rotation rows, ω_d, too).
    """
    robot = loop.robot
    moving = min(duration, loop.trajectory.duration)
    times = [moving * k / samples for k in range(samples + 1)] if moving > 0.0 else [0.0]
    if duration > moving:
        times.append(duration)
    q = np.asarray(q0, dtype=float)
    states, previous = [], 0.0
    for t in times:
        if path:
            seed = min(path, key=lambda found: abs(found[0] - t))[1]
            q = solve_task_ik(robot, loop.reference(t), seed)
        for k in range(1, substeps + 2) if t > previous and not path else ():
            q = solve_task_ik(robot, loop.reference(previous + (t - previous) * k / (substeps + 1)), q)
        ref = loop.reference(t)
        states.append((t, q.copy(), np.linalg.pinv(robot.task_jacobian(q)) @ task_velocity(robot, ref)))
        previous = t
    return states


def transient_states(
    loop: ClosedLoop, q0: np.ndarray, window: float, samples: int, max_step: float
) -> list[tuple[float, np.ndarray, np.ndarray]]:
    """(t, q, q̇) at ``samples`` + 1 instants of the loop simulated by RK4 from rest at q0 over its first
    ``window`` [s], at a step of at most ``max_step`` [s] and :data:`TRANSIENT_STEP` × the largest
    stable step at the start, where the loop's own divergence cannot be mistaken for the step's.

    The arm leaves the reference's postures here: a start inside a wall is pushed out, and the
    acceleration, which the linearisation holds (∂M⁻¹/∂q (U − h)), is largest. A run that
    diverges even so gives its states up to 10 steps before; Ctrl-C raises KeyboardInterrupt.
    The loop is simulated as it is: the preflight's loop has no noise, delay or saturation.
    """
    n = loop.robot.n
    start = largest_step(linearise(loop, 0.0, q0, np.zeros(n)), "rk4", upper=window)
    steps = max(samples, math.ceil(window / min(max_step, TRANSIENT_STEP * start)))
    result = simulate(loop, q0, duration=window, dt=window / steps, integrator="rk4")
    if result.status == INTERRUPTED:
        raise KeyboardInterrupt
    end = len(result.t) - (1 if result.status == COMPLETED else 11)
    if end < 0:
        return []
    picked = np.unique(np.linspace(0, end, samples + 1).round().astype(int))
    return [(float(result.t[k]), result.q[k].copy(), result.v[k].copy()) for k in picked]
