"""Impedance control with inertia shaping: the closed loop is the target impedance."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from pinforce.controllers.impedance import task_bias_acceleration
from pinforce.trajectory import Reference
from pinforce.uncertainty import scaled_model

SEED = np.array([0.5, -1.0, -0.5])


def test_bias_acceleration_matches_finite_differences(robot) -> None:
    q, v = np.array([0.4, -0.9, 0.3]), np.array([0.7, -0.4, 1.1])
    h = 1e-6
    J_plus = robot.jacobian(pinforce_integrate(robot, q, v, h))
    J_minus = robot.jacobian(pinforce_integrate(robot, q, v, -h))
    Jdot_v = (J_plus - J_minus) / (2 * h) @ v
    np.testing.assert_allclose(task_bias_acceleration(robot, q, v), Jdot_v, atol=1e-6)


def pinforce_integrate(robot, q, v, h):
    import pinocchio as pin

    return pin.integrate(robot.model, q, h * v)


def test_task_acceleration_is_the_target_impedance(robot) -> None:
    """One evaluation: Ẍ = J q̈ + J̇q̇ equals Ẍd + Md⁻¹(Kd e + Dd ė − F) with the exact model."""
    gains = pinforce.ImpedanceGains.from_values(2, [300, 500], [40, 60], [2.0, 3.0])
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    ctrl = pinforce.ImpedanceController(gains, scaled_model(robot, 1.0), env)
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, v = np.array([0.6, -1.0, -0.4]) + rng.normal(scale=0.2, size=3), rng.normal(size=3)
        s = robot.update(q, v)
        ref = Reference(s.X + rng.normal(scale=0.02, size=2), rng.normal(size=2), rng.normal(size=2))
        F = env.compute_force(s.X, s.Xdot, ref)
        a = robot.forward_dynamics(q, v, ctrl.compute(s, ref).U - s.J.T @ F)
        Xddot = s.J @ a + task_bias_acceleration(robot, q, v)
        e, e_dot = ref.Xd - s.X, ref.Xd_dot - s.Xdot
        target = ref.Xd_ddot + np.linalg.solve(gains.Md, gains.Kd @ e + gains.Dd @ e_dot - F)
        np.testing.assert_allclose(Xddot, target, atol=1e-8)


def test_reaches_the_commanded_stiffness_at_steady_state_on_a_wall(robot) -> None:
    """Against a wall the arm settles where F = Kd (Xd − X), whatever the wall's stiffness."""
    Kd = np.diag([300.0, 200.0])
    gains = pinforce.ImpedanceGains.from_values(2, Kd, [60, 60], 1.0)
    wall = pinforce.CircularWall([0, 0], 0.76, [100, 100], [20, 50], damping=5.0)
    target = np.array([0.0, 0.80])  # 4 cm beyond the wall, straight up
    ctrl = pinforce.ImpedanceController(gains, scaled_model(robot, 1.0), wall)
    loop = pinforce.ClosedLoop(robot, ctrl, wall, pinforce.FixedPoint(target))
    q0 = pinforce.solve_position_ik(robot, np.array([0.0, 0.74]), SEED)
    res = pinforce.simulate(loop, q0, duration=1.5, dt=5e-4)
    assert res.status == "completed"
    F, e = res.F[-1], target - res.X[-1]
    print(f"impedance at rest: F = {F}, Kd e = {Kd @ e}, penetration {1e3 * (res.X[-1][1] - 0.76):.2f} mm")
    assert np.linalg.norm(F) > 2.0  # in contact
    np.testing.assert_allclose(F, Kd @ e, rtol=1e-3, atol=1e-3)


def test_gains_are_validated() -> None:
    with pytest.raises(pinforce.InvalidGain, match="Md must be positive definite"):
        pinforce.ImpedanceGains.from_values(2, 300, 50, [1.0, 0.0])
    with pytest.raises(pinforce.InvalidGain, match="Dd"):
        pinforce.ImpedanceGains.from_values(2, 300, [[1, 2], [0, 1]], 1.0)
