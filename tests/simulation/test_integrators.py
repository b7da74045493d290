"""The fixed-step integrators: energy of the passive arm, convergence order, the semi-implicit Euler step."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import ulps
from pinforce.control.base import ControlOutput
from pinforce.simulation.integrators import INTEGRATORS, STEPPERS, euler_step, rk4_step

Q0 = np.array([0.8284, -1.1076, -0.6312])  # near the paper's start posture


class ZeroTorque(pinforce.Controller):
    """U = 0: the passive arm."""

    def __init__(self, n: int) -> None:
        self.zero = np.zeros(n)

    def compute(self, state, ref) -> ControlOutput:
        return ControlOutput(self.zero, ())


def _paper_loop(robot, gains) -> pinforce.ClosedLoop:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    return pinforce.ClosedLoop(robot, pinforce.RobustTrackingController(gains), env, pinforce.CircleArc())


def test_the_integrators_by_name() -> None:
    assert INTEGRATORS == ("rk4", "euler")
    assert STEPPERS == {"rk4": rk4_step, "euler": euler_step}


def test_passive_arm_conserves_energy(robot) -> None:
    loop = pinforce.ClosedLoop(robot, ZeroTorque(3), pinforce.FreeSpace(2), pinforce.FixedPoint([0.0, 0.0]))
    q0, v0 = np.array([1.0, 0.3, -0.2]), np.array([0.5, -1.0, 2.0])
    res = pinforce.simulate(loop, q0, v0, duration=1.0, dt=1e-4)
    energy = np.array(
        [robot.kinetic_energy(q, v) + robot.potential_energy(q) for q, v in zip(res.q, res.v, strict=True)]
    )
    drift = np.abs(energy - energy[0]).max() / abs(energy[0])
    print(f"passive arm, RK4 dt=1e-4 s, 1 s: relative energy drift {drift:.2e} (E0 = {energy[0]:.4f} J)")
    assert drift < 1e-6
    assert np.ptp(res.q[:, 0]) > 0.5  # it really swung


def _difference(a: pinforce.Result, b: pinforce.Result) -> float:
    stride = round(a.dt / b.dt)
    return float(np.abs(a.q - b.q[::stride]).max())


@pytest.mark.parametrize("integrator, order", [("rk4", 4), ("euler", 1)])
def test_halving_the_step_shrinks_the_change_by_the_order(
    robot, paper_gains, integrator: str, order: int
) -> None:
    loop = _paper_loop(robot, paper_gains)
    dts = [2.5e-4, 1.25e-4, 6.25e-5]
    runs = [pinforce.simulate(loop, Q0, duration=0.3, dt=dt, integrator=integrator) for dt in dts]
    ratio = _difference(runs[0], runs[1]) / _difference(runs[1], runs[2])
    print(f"{integrator}: change ratio when halving dt {ratio:.2f} (theory {2**order})")
    assert 0.75 * 2**order < ratio < 1.3 * 2**order


def test_euler_is_semi_implicit(robot, paper_gains) -> None:
    """q̇⁺ = q̇ + h q̈, then q⁺ = q + h q̇⁺ (the new velocity, not the old)."""
    loop = _paper_loop(robot, paper_gains)
    v, h = np.array([0.3, -0.2, 0.5]), 1e-3
    first = loop.evaluate(0.1, Q0, v)
    q_next, v_next = euler_step(loop, 0.1, Q0, v, h, first, None)
    np.testing.assert_allclose(v_next, v + h * first.a, rtol=0, atol=ulps(v, h * first.a))
    np.testing.assert_allclose(q_next, Q0 + h * v_next, rtol=0, atol=ulps(Q0, h * v_next))


def test_rk4_uses_the_given_first_evaluation_and_is_4th_order_per_step(robot, paper_gains) -> None:
    """One RK4 step from (t, q, q̇): its local error shrinks ~32x when h halves (O(h⁵))."""
    loop = _paper_loop(robot, paper_gains)
    t, v = 0.2, np.array([0.3, -0.2, 0.5])
    first = loop.evaluate(t, Q0, v)

    def fine(h: float) -> np.ndarray:  # the same step in 64 RK4 sub-steps
        q, w, k = Q0.copy(), v.copy(), h / 64
        for i in range(64):
            q, w = rk4_step(loop, t + i * k, q, w, k, loop.evaluate(t + i * k, q, w), None)
        return np.concatenate((q, w))

    errors = []
    for h in (1.25e-4, 6.25e-5):
        q, w = rk4_step(loop, t, Q0, v, h, first, None)
        errors.append(float(np.abs(np.concatenate((q, w)) - fine(h)).max()))
    print(f"RK4 local errors {errors[0]:.2e}, {errors[1]:.2e}: ratio {errors[0] / errors[1]:.1f} (theory 32)")
    assert 20.0 < errors[0] / errors[1] < 45.0
