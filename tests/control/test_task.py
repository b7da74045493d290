"""The task error of pose tasks: its Jacobian against finite differences on the manifold, the rows
a task picks, and regulation to a fixed pose under model (7) with V (17) extended by the
rotational term never rising."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from pinforce.control.task import task_acceleration, task_error, task_velocity
from pinforce.robot.orientation import tool_down
from pinforce.world.trajectories.orientation import Slerp
from pinforce.world.trajectories.oriented import Oriented

H = 1e-7


@pytest.fixture(scope="module")
def ur5() -> pinforce.Robot:
    return pinforce.load_arm("ur5")


def _reference(R_d: np.ndarray, Xd: np.ndarray) -> pinforce.Reference:
    zero = np.zeros(3)
    return pinforce.Reference(Xd, zero, zero, R_d, zero, zero)


@pytest.mark.parametrize("axes", ["xyz", "xy", "z"])
def test_the_task_jacobian_is_the_derivative_of_position_and_rotation_on_the_manifold(ur5, axes) -> None:
    """X(q ⊕ hδ) − X(q) ≈ h J_x δ, and log(R(q ⊕ hδ) R(q)ᵀ) ≈ h J_ω δ on the task's rotation rows."""
    robot = ur5.with_rotation(axes)
    rows = ["xyz".index(a) for a in axes]
    rng = np.random.default_rng(3)
    pin.seed(3)  # pin.randomConfiguration has a generator of its own
    worst = 0.0
    for _ in range(10):
        q = pin.randomConfiguration(robot.model, -np.pi * np.ones(6), np.pi * np.ones(6))
        delta = rng.normal(size=robot.n)
        state = robot.update(q, delta)
        assert state.pose is not None and state.pose.J_task.shape == (3 + len(axes), robot.n)
        q_plus, q_minus = (pin.integrate(robot.model, q, s * H * delta) for s in (1.0, -1.0))
        dX = (robot.position(q_plus) - robot.position(q_minus)) / (2 * H)
        dR = pin.log3(robot.orientation(q_plus) @ robot.orientation(q_minus).T) / (2 * H)
        numeric = np.concatenate((dX, dR[rows]))
        np.testing.assert_allclose(state.pose.J_task @ delta, numeric, rtol=0.0, atol=1e-6)
        np.testing.assert_allclose(np.concatenate((state.Xdot, state.pose.omega)), numeric, atol=1e-6)
        worst = max(worst, float(np.abs(state.pose.J_task @ delta - numeric).max()))
    print(f"rotation rows '{axes}': largest gap to the central difference {worst:.1e}")


def test_a_position_task_is_the_papers_error(ur5) -> None:
    q, v = np.full(6, 0.3), np.linspace(-1.0, 1.0, 6)
    state = ur5.update(q, v)
    ref = pinforce.Reference(np.array([0.4, 0.1, 0.3]), np.array([0.1, 0.0, -0.2]), np.zeros(3))
    e, e_dot, J = task_error(state, ref)
    np.testing.assert_array_equal(e, ref.Xd - state.X)
    np.testing.assert_array_equal(e_dot, ref.Xd_dot - state.Xdot)
    assert J is state.J and task_velocity(ur5, ref) is ref.Xd_dot
    assert task_acceleration(ref, state) is ref.Xd_ddot


def test_a_pose_tasks_error_is_log_of_rd_rt_on_its_rows(ur5) -> None:
    robot = ur5.with_rotation("xz")
    q, v = np.array([0.1, -1.2, 1.8, -2.0, -1.5, 0.2]), np.linspace(-1.0, 1.0, 6)
    state = robot.update(q, v)
    R_d = tool_down(15.0, (0.0, 1.0, 0.0))
    omega_d = np.array([0.3, -0.2, 0.5])
    ref = pinforce.Reference(state.X + 0.01, np.zeros(3), np.zeros(3), R_d, omega_d, np.ones(3))
    e, e_dot, J = task_error(state, ref)
    full = pin.log3(R_d @ robot.orientation(q).T)
    np.testing.assert_allclose(e, np.concatenate((np.full(3, 0.01), full[[0, 2]])), atol=1e-12)
    omega = robot.task_jacobian(q)[3:] @ v
    np.testing.assert_allclose(e_dot[3:], omega_d[[0, 2]] - omega, atol=1e-12)
    np.testing.assert_array_equal(J, robot.task_jacobian(q))
    np.testing.assert_array_equal(task_acceleration(ref, state), [0.0, 0.0, 0.0, 1.0, 1.0])


def test_a_pose_task_refuses_a_reference_without_orientation(ur5) -> None:
    robot = ur5.with_rotation("xyz")
    state = robot.update(np.full(6, 0.3), np.zeros(6))
    with pytest.raises(ValueError, match="orientation"):
        task_error(state, pinforce.Reference(np.zeros(3), np.zeros(3), np.zeros(3)))
    law = pinforce.PDController(np.eye(6), np.eye(6), 6)
    with pytest.raises(pinforce.PinforceError, match="has no orientation"):
        pinforce.ClosedLoop(robot, law, pinforce.FreeSpace(3), pinforce.FixedPoint([0.4, 0.1, 0.3]))


def _regulate(robot: pinforce.Robot, K: float, duration: float) -> pinforce.Result:
    """Law (8) holding a fixed pose under model (7), from a start 3 cm and 0.35 rad away."""
    q0 = np.array([0.0, -1.2, 1.8, -2.17, -1.57, 0.0])
    R_d = pin.exp3(np.array([0.2, -0.25, 0.1])) @ robot.orientation(q0)
    target = Oriented(pinforce.FixedPoint(robot.position(q0) + np.array([0.02, -0.02, 0.01])), Slerp(R_d))
    gains = pinforce.RobustGains.from_values(3, 2000.0, 150.0, 10.0, K, 1.0, 3, Kp_rot=40.0, Kv_rot=3.0)
    env = pinforce.PaperForceModel(800.0, 300.0, 3)
    law = pinforce.RobustTrackingController(gains)
    loop = pinforce.ClosedLoop(robot, law, env, target)
    return pinforce.simulate(loop, q0, duration=duration, dt=2.5e-4, lyapunov=law.lyapunov(env))


@pytest.mark.parametrize("K", [0.0, 30.0])
def test_regulation_to_a_pose_converges_and_v_with_the_rotational_term_never_rises(ur5, K) -> None:
    result = _regulate(ur5.with_rotation("xyz"), K, duration=1.5)
    assert result.status == "completed" and result.V is not None and result.orientation_angle is not None
    rises = np.diff(result.V)
    angle = result.orientation_angle
    print(
        f"K = {K:g}: V {result.V[0]:.4f} J -> {result.V[-1]:.2e} J, largest rise {rises.max():.1e} J; "
        f"position error {1e3 * result.error[0]:.1f} -> {1e3 * result.error[-1]:.3f} mm, "
        f"angle {angle[0]:.3f} -> {angle[-1]:.1e} rad"
    )
    assert rises.max() < 1e-9 * result.V[0]  # RK4 at 0.25 ms: the rises are integration error
    assert result.V[-1] < 1e-3 * result.V[0]
    assert result.error[-1] < 0.01 * result.error[0] and angle[-1] < 0.01 * angle[0]


LAWS = {  # each law's own keys on the UR5 pose table scenario; Kp_rot and Kv_rot come from the file
    "robust": {},
    "pd": {},
    "impedance": {"controller.inertia": 2.0, "controller.inertia_rot": 0.05},
    "sliding-mode": {"controller.eta": 2.0, "controller.eta_rot": 0.2, "controller.boundary_layer": 0.05},
    "force-position": {"controller.force_setpoint": 6.0},
}


@pytest.mark.parametrize("law", sorted(LAWS))
def test_every_law_holds_the_tool_in_6d_while_drawing_on_the_table(law: str) -> None:
    from helpers import ROOT

    overrides = {
        "controller.type": law,
        "trajectory.duration": 1.5,
        "trajectory.sweep_deg": 90.0,
        "simulation.duration": 1.5,
        **LAWS[law],
    }
    scenario = pinforce.load_scenario(
        ROOT / "examples" / "scenarios" / "ur5_table_pose.toml", overrides=overrides
    )
    setup = pinforce.build(scenario)
    result = pinforce.run_simulation(setup)
    angle = result.orientation_angle
    assert result.status == "completed" and angle is not None
    force = result.force_magnitude[result.t > 0.5]
    print(
        f"{law}: position max {1e3 * result.error.max():.2f} mm, orientation max {angle.max():.4f} rad, "
        f"force {force.mean():.2f} ± {force.std():.2f} N"
    )
    assert angle.max() < 0.05  # about 3°: the tool stays perpendicular
    assert result.error.max() < 0.02 and 2.0 < force.mean() < 12.0
