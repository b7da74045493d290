"""Impedance control with inertia shaping: the closed loop is the target impedance."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

import pinforce
from pinforce.control.uncertainty import scaled_model
from pinforce.schema import check_table
from pinforce.world.trajectories.base import Reference

SEED = np.array([0.5, -1.0, -0.5])


def test_bias_acceleration_matches_finite_differences(robot) -> None:
    q, v = np.array([0.4, -0.9, 0.3]), np.array([0.7, -0.4, 1.1])
    h = 1e-6
    J_plus = robot.jacobian(pinforce_integrate(robot, q, v, h))
    J_minus = robot.jacobian(pinforce_integrate(robot, q, v, -h))
    Jdot_v = (J_plus - J_minus) / (2 * h) @ v
    np.testing.assert_allclose(robot.task_bias_acceleration(q, v), Jdot_v, atol=1e-6)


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
        Xddot = s.J @ a + robot.task_bias_acceleration(q, v)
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


def test_no_precondition_against_a_passive_environment(robot) -> None:
    gains = pinforce.ImpedanceGains.from_values(2, 10.0, 40.0, 1.0)  # Kd far below any wall's stiffness
    ctrl = pinforce.ImpedanceController(gains, scaled_model(robot, 1.0))
    for env in (
        pinforce.CircularWall([0, 0], 0.76, [100, 100], [20, 50]),
        pinforce.PlaneWall([0.0, 0.3], [0.0, 1.0], 1e4, 1e3),
        pinforce.FreeSpace(2),
    ):
        assert env.passive
        assert ctrl.preconditions(env) == []
    assert ctrl.lyapunov(pinforce.FreeSpace(2)) is None


@pytest.mark.parametrize(
    ("Kd", "margin", "eigenvalues"),
    [
        ([300, 500], 180.0, [180.0, 350.0]),
        ([110, 130], -20.0, [-20.0, -10.0]),
        ([120, 160], 0.0, [0.0, 10.0]),
    ],
)
def test_against_force_model_7_the_precondition_is_kd_minus_ke_minus_dke(
    robot, Kd, margin, eigenvalues
) -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    assert not env.passive
    gains = pinforce.ImpedanceGains.from_values(2, Kd, 40.0, 1.0)
    (condition,) = pinforce.ImpedanceController(gains, scaled_model(robot, 1.0), env).preconditions(env)
    assert condition.key == "impedance_stiffness"
    assert condition.margin == pytest.approx(margin, abs=1e-12)
    np.testing.assert_allclose(condition.eigenvalues, eigenvalues, atol=1e-12)
    assert condition.holds is (margin > 0.0)  # positive definite: a zero eigenvalue breaks it
    assert f"margin {margin:g} N/m" in condition.detail


@pytest.mark.parametrize(
    # Kd − Ke > 0 in both cases; only ΔKe decides: (−20, −10) N/m broken, (10, 10) N/m holding.
    ("Kd", "holds"),
    [([110.0, 130.0], False), ([130.0, 160.0], True), ([300.0, 500.0], True)],
)
def test_under_force_model_7_the_precondition_decides_stability(robot, Kd, holds: bool) -> None:
    """Regulation with the exact model and force feedback: the closed loop is
    Md ë + Dd ė + (Kd − Ke − ΔKe) e = 0, so the error grows when the condition is broken."""
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    gains = pinforce.ImpedanceGains.from_values(2, Kd, 20.0, 1.0)
    ctrl = pinforce.ImpedanceController(gains, scaled_model(robot, 1.0), env)
    assert ctrl.preconditions(env)[0].holds is holds
    q0 = np.array([0.8, -1.1, -0.6])
    target = pinforce.FixedPoint(robot.position(q0) + np.array([0.05, -0.04]))
    res = pinforce.simulate(pinforce.ClosedLoop(robot, ctrl, env, target), q0, duration=3.0, dt=1e-3)
    e = target.Xd - res.X
    # The linear closed loop from e(0) = Xd − X0, ė(0) = 0, by its matrix exponential.
    K = gains.Kd - env.Ke - env.delta_Ke
    A = np.block(
        [[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(gains.Md, K), -np.linalg.solve(gains.Md, gains.Dd)]]
    )
    x0 = np.concatenate([e[0], np.zeros(2)])
    predicted = np.array([(expm(A * t) @ x0)[:2] for t in res.t])
    print(
        f"Kd = {Kd}: {res.status}, |e| {res.error[0]:.4f} m -> {res.error[-1]:.4g} m, "
        f"largest gap to the linear closed loop {np.abs(e - predicted).max():.2e} m"
    )
    np.testing.assert_allclose(e, predicted, rtol=0.0, atol=1e-8)
    if holds:
        assert res.status == "completed"
        assert res.error[-1] < 0.25 * res.error[0]
    else:
        assert res.status == "diverged" or res.error[-1] > 5.0 * res.error[0]
        half = len(res.t) // 2
        assert np.all(np.diff(res.error[half:]) > 0)


def test_from_params_measures_the_force_only_with_force_feedback(robot) -> None:
    env = pinforce.PaperForceModel([100, 100], [20, 50], 2)
    context = pinforce.ControllerContext(
        robot, Path("."), pinforce.FixedPoint([0.5, 0.2]), env, scaled_model(robot, 1.2), np.zeros(3)
    )
    for feedback in (True, False):
        table = {"Kp": [300, 500], "Kv": 40, "inertia": 2.0, "force_feedback": feedback}
        ctrl = pinforce.ImpedanceController.from_params(
            check_table(pinforce.ImpedanceController.KEYS, table, "controller"), context
        )
        assert (ctrl.environment is env) is feedback
        assert ctrl.model is context.model
        np.testing.assert_array_equal(ctrl.gains.Md, 2.0 * np.eye(2))


def test_gains_are_validated() -> None:
    with pytest.raises(pinforce.InvalidGain, match="Md must be positive definite"):
        pinforce.ImpedanceGains.from_values(2, 300, 50, [1.0, 0.0])
    with pytest.raises(pinforce.InvalidGain, match="Dd"):
        pinforce.ImpedanceGains.from_values(2, 300, [[1, 2], [0, 1]], 1.0)


def test_in_a_pose_task_the_6d_acceleration_is_the_target_impedance() -> None:
    """[Ẍ; ω̇] = J q̈ + J̇q̇ equals [Ẍd; ω̇_d] + Md⁻¹(Kd e + Dd ė − [F; 0]) with the exact model,
    e and ė those of :func:`~pinforce.control.task.task_error` (6-D operational-space inertia)."""
    from pinforce.control.task import task_error

    robot = pinforce.load_arm("ur5").with_rotation("xyz")
    gains = pinforce.ImpedanceGains.from_values(
        3, 800.0, 80.0, 2.0, 3, Kp_rot=30.0, Kv_rot=3.0, inertia_rot=0.05
    )
    env = pinforce.PaperForceModel(500.0, 100.0, 3)
    ctrl = pinforce.ImpedanceController(gains, scaled_model(robot, 1.0), env)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, v = np.array([0.1, -1.2, 1.8, -2.1, -1.5, 0.2]) + rng.normal(scale=0.2, size=6), rng.normal(size=6)
        s = robot.update(q, v)
        assert s.pose is not None
        R_d = pinforce_rotation(rng) @ s.pose.R
        ref = Reference(
            s.X + rng.normal(scale=0.02, size=3), *rng.normal(size=(2, 3)), R_d, *rng.normal(size=(2, 3))
        )
        F = env.compute_force(s.X, s.Xdot, ref)
        a = robot.forward_dynamics(q, v, ctrl.compute(s, ref).U - s.J.T @ F)
        acceleration = s.pose.J_task @ a + robot.task_bias_acceleration(q, v)
        e, e_dot, _ = task_error(s, ref)
        wrench = np.concatenate((F, np.zeros(3)))
        assert ref.omega_d_dot is not None
        reference = np.concatenate((ref.Xd_ddot, ref.omega_d_dot))
        target = reference + np.linalg.solve(gains.Md, gains.Kd @ e + gains.Dd @ e_dot - wrench)
        np.testing.assert_allclose(acceleration, target, atol=1e-7)


def test_the_rotation_rows_of_the_bias_acceleration_are_the_derivative_of_j_omega() -> None:
    robot = pinforce.load_arm("ur5").with_rotation("xyz")
    q, v = np.array([0.3, -1.0, 1.5, -2.0, -1.2, 0.4]), np.array([0.7, -0.4, 1.1, 0.5, -0.9, 0.3])
    h = 1e-6
    J_plus, J_minus = (robot.task_jacobian(pinforce_integrate(robot, q, v, s * h)) for s in (1.0, -1.0))
    np.testing.assert_allclose(
        robot.task_bias_acceleration(q, v), (J_plus - J_minus) / (2 * h) @ v, atol=1e-6
    )


def pinforce_rotation(rng: np.random.Generator) -> np.ndarray:
    import pinocchio as pin

    return np.asarray(pin.exp3(rng.normal(scale=0.3, size=3)))
