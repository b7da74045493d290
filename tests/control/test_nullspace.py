"""The null-space posture term: it leaves the task-space closed loop unchanged
(same Ẍ with and without it) while it does act on the joints."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pinforce
from helpers import PLANAR3
from pinforce.robot.orientation import tool_down
from pinforce.world.trajectories import Circle3D
from pinforce.world.trajectories.orientation import Slerp
from pinforce.world.trajectories.oriented import Oriented


def _loops(robot: pinforce.Robot, q_posture: np.ndarray):
    p, r = robot.p, robot.r
    rotation = {"Kp_rot": 80.0, "Kv_rot": 8.0} if r else {}
    gains = pinforce.RobustGains.from_values(p, 2000.0, 200.0, 10.0, 30.0, 1.0, r, **rotation)
    law = pinforce.RobustTrackingController(gains)
    if p == 3:
        trajectory: pinforce.Trajectory = Circle3D([0.45, 0.1, 0.2], [0, 0, 1], 0.15, duration=2.0)
        if r:
            trajectory = Oriented(trajectory, Slerp(tool_down(), tool_down(20.0), 2.0))
        env: pinforce.Environment = pinforce.PlaneWall([0, 0, 0.2], [0, 0, 1], 1000.0, 500.0, 5.0)
    else:
        trajectory, env = pinforce.CircleArc(), pinforce.PaperForceModel([100, 100], [20, 50], 2)
    with_term = pinforce.NullSpacePosture(law, robot, q_posture, Kp=[30.0] * robot.n, Kv=5.0)
    return (
        pinforce.ClosedLoop(robot, law, env, trajectory),
        pinforce.ClosedLoop(robot, with_term, env, trajectory),
        with_term,
    )


ROBOTS = {
    "ur5": lambda: pinforce.load_arm("ur5"),
    "panda": lambda: pinforce.load_arm("panda"),
    "panda, 6-D pose task": lambda: pinforce.load_arm("panda").with_rotation("xyz"),
    "planar3": lambda: pinforce.Robot.from_urdf(PLANAR3, "tip", "xz"),
}


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_task_space_acceleration_is_unchanged(name: str) -> None:
    robot = ROBOTS[name]()
    rng = np.random.default_rng(11)
    pin.seed(11)  # pin.randomConfiguration has a generator of its own
    lo, hi = -np.pi * np.ones(robot.model.nq), np.pi * np.ones(robot.model.nq)
    posture = pin.randomConfiguration(robot.model, lo, hi)
    plain, projected, term = _loops(robot, posture)
    worst_task, smallest_joint = 0.0, np.inf
    for _ in range(20):
        q, v = pin.randomConfiguration(robot.model, lo, hi), rng.normal(size=robot.n)
        t = float(rng.uniform(0.0, 1.0))
        a0, a1 = plain.evaluate(t, q, v), projected.evaluate(t, q, v)
        J = a0.state.J if a0.state.pose is None else a0.state.pose.J_task  # the whole task's rows
        # Ẍ = J̇q̇ + J q̈, and J̇q̇ is the same at the same state: compare J q̈.
        scale = max(1.0, float(np.abs(J @ a0.a).max()))
        worst_task = max(worst_task, float(np.abs(J @ a1.a - J @ a0.a).max()) / scale)
        smallest_joint = min(smallest_joint, float(np.abs(a1.a - a0.a).max()))
        assert np.linalg.norm(term.null_torque(a0.state)) > 1e-6
    print(
        f"{name}: largest relative change of Ẍ {worst_task:.2e}; smallest joint change {smallest_joint:.2e}"
    )
    assert worst_task < 1e-9
    assert smallest_joint > 1e-6  # the term does act, on the self-motion only


def test_non_redundant_arm_gets_no_null_torque() -> None:
    """n = p: the null space is {0}, so the projected torque vanishes."""
    robot = pinforce.load_arm("double_pendulum")
    gains = pinforce.RobustGains.from_values(2, 400.0, 20.0, 10.0, 5.0, 1.0)
    term = pinforce.NullSpacePosture(pinforce.RobustTrackingController(gains), robot, [0.3, 0.2], 10.0, 1.0)
    state = robot.update(np.array([0.8, -1.2]), np.array([0.5, -0.2]))
    assert np.abs(term.null_torque(state)).max() < 1e-12


def test_null_space_gains_of_the_wrong_size_are_refused() -> None:
    robot = pinforce.load_arm("ur5")
    law = pinforce.RobustTrackingController(pinforce.RobustGains.from_values(3, 1.0, 1.0, 1.0, 0.0, 1.0))
    with pytest.raises(pinforce.InvalidGain, match=r"nullspace\.Kp has shape \(2,\); expected 6"):
        pinforce.NullSpacePosture(law, robot, np.zeros(6), [1.0, 2.0], 1.0)
    with pytest.raises(pinforce.InvalidGain, match="posture has 3 entries"):
        pinforce.NullSpacePosture(law, robot, np.zeros(3), 1.0, 1.0)


def test_the_posture_term_is_recorded_as_u_null(robot: pinforce.Robot) -> None:
    law = pinforce.RobustTrackingController(
        pinforce.RobustGains.from_values(2, 300.0, 200.0, 10.0, 30.0, 1.0)
    )
    term = pinforce.NullSpacePosture(law, robot, np.array([0.3, -0.8, 0.2]), 30.0, 5.0)
    assert [t.name for t in term.terms] == ["U_pd", "U_robust", "sigma", "U_null"]
    assert term.label == "law (8) with the null-space posture term"
    state = robot.update(np.array([0.8, -1.1, -0.6]), np.array([0.2, 0.1, -0.3]))
    ref = pinforce.Reference(state.X + 0.01, np.zeros(2), np.zeros(2))
    out, inner = term.compute(state, ref), law.compute(state, ref)
    np.testing.assert_array_equal(out.terms[-1], term.null_torque(state))
    np.testing.assert_allclose(out.U, inner.U + term.null_torque(state), atol=1e-12)
    assert np.linalg.norm(out.terms[-1]) > 1e-6
