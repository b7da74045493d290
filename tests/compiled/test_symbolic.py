"""Kinematics and dynamics on symbols equal Pinocchio's at random states, to 1e-12."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

import pinforce
from helpers import PLANAR3
from pinforce.compiled.symbolic import SymbolicRobot, unsupported


def _arms() -> list[pinforce.Robot]:
    arms = [pinforce.Robot.from_urdf(PLANAR3, "tip", "xz")]
    try:
        import example_robot_data

        for name, frame in (("ur5", "tool0"), ("panda", "panda_hand")):  # RZ/RY, and prismatic fingers
            arms.append(pinforce.Robot(example_robot_data.load(name).model, frame, "xyz", name=name))
    except Exception:  # pragma: no cover - the arms come with example-robot-data
        pass
    return arms


@pytest.mark.parametrize("robot", _arms(), ids=lambda r: r.name)
def test_the_symbolic_robot_is_pinocchios(robot: pinforce.Robot) -> None:
    s = SymbolicRobot(robot)
    n = robot.n
    q, v, tau = ca.SX.sym("q", n), ca.SX.sym("v", n), ca.SX.sym("tau", n)
    kin = s.kinematics(q)
    X, J = s.task(kin)
    a, T = s.forward_dynamics(kin, v, tau)
    H = s.nonlinear_effects(kin, v)
    f = ca.Function("f", [q, v, tau], [X, J, s.gravity_torque(kin), a, T, H, s.bias_acceleration(kin, v)])
    rng = np.random.default_rng(7)
    for _ in range(5):
        qn, vn, tn = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-5, 5, n)
        X_s, J_s, G_s, a_s, T_s, H_s, b_s = (np.array(x) for x in f(qn, vn, tn))
        state = robot.update(qn, vn)
        expected = {
            "X": (X_s.ravel(), state.X),
            "J": (J_s, state.J),
            "G": (G_s.ravel(), state.G),
            "aba": (a_s.ravel(), pin.aba(robot.model, robot.data, qn, vn, tn)),
            "T": (T_s.ravel(), [robot.kinetic_energy(qn, vn)]),
            "H + G": (H_s.ravel(), robot.nonlinear_effects(qn, vn)),
            "J̇q̇": (b_s.ravel(), robot.task_bias_acceleration(qn, vn)),
        }
        for name, (got, want) in expected.items():
            scale = max(1.0, float(np.abs(want).max()))
            np.testing.assert_allclose(got, want, rtol=0.0, atol=1e-12 * scale, err_msg=name)


def test_a_joint_of_more_than_one_axis_is_named() -> None:
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(joint, pin.Inertia.Random(), pin.SE3.Identity())
    model.addFrame(pin.Frame("tip", joint, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    robot = pinforce.Robot(model, "tip", "xyz")
    assert unsupported(robot) == "joint 'ball' is a JointModelSpherical, not a one-axis joint"
    with pytest.raises(ValueError, match="ball"):
        SymbolicRobot(robot)
    assert unsupported(pinforce.Robot.from_urdf(PLANAR3, "tip", "xz")) == ""


def test_an_end_effector_fixed_to_the_world_is_named() -> None:
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "hinge")
    model.appendBodyToJoint(joint, pin.Inertia.Random(), pin.SE3.Identity())
    model.addFrame(pin.Frame("stand", 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    reason = unsupported(pinforce.Robot(model, "stand", "xyz"))
    assert reason == "the end effector 'stand' is fixed to the world"
