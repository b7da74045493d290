"""Joint position limits: read from the URDF, respected by the IK, reported after a run."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from helpers import PAPER
from pinforce.robot.catalog import load_arm
from pinforce.scenario.run import format_summary, run_simulation
from pinforce.simulation.limits import limit_excess


def test_planar3_limits_are_the_urdfs(robot) -> None:
    lower, upper = robot.position_limits
    np.testing.assert_allclose(lower, [-1.5708, -3.1416, -3.1416])
    np.testing.assert_allclose(upper, [4.7124, 3.1416, 3.1416])


def test_a_urdf_without_limits_gives_none() -> None:
    lower, upper = load_arm("double_pendulum").position_limits  # its URDF has no <limit> bounds
    assert np.all(np.isneginf(lower)) and np.all(np.isposinf(upper))


def _wrist_limited(robot: pinforce.Robot, bound: float) -> pinforce.Robot:
    robot.model.lowerPositionLimit[2], robot.model.upperPositionLimit[2] = -bound, bound
    return robot


def test_ik_keeps_a_redundant_arm_within_its_limits(robot) -> None:
    target, seed = np.array([0.81, 0.0]), np.array([0.5, -1.0, -0.5])
    free = pinforce.solve_position_ik(robot, target, seed)
    assert abs(free[2]) > 0.5  # without a limit the wrist bends beyond the one set next
    q = pinforce.solve_position_ik(_wrist_limited(robot, 0.2), target, seed)
    np.testing.assert_allclose(robot.position(q), target, atol=1e-10)
    assert abs(q[2]) <= 0.2


def test_a_target_out_of_reach_within_the_limits_is_named(robot) -> None:
    for i in range(3):
        robot.model.lowerPositionLimit[i], robot.model.upperPositionLimit[i] = -0.1, 0.1
    with pytest.raises(pinforce.UnreachableTarget, match="within its joint limits"):
        pinforce.solve_position_ik(robot, np.array([0.76, 0.0]), np.zeros(3))


@pytest.fixture(scope="module")
def paper_run() -> tuple[pinforce.Setup, pinforce.Result]:
    setup = pinforce.build(pinforce.load_scenario(PAPER))
    return setup, run_simulation(setup)


def test_the_paper_run_stays_within_planar3s_limits(paper_run) -> None:
    _, result = paper_run
    assert result.metadata["joint_limit_excess_rad"] == 0.0
    assert result.metadata["joint_limit_exceeded"] is None
    assert "warning" not in format_summary(result)


def test_excess_is_measured_and_the_first_joint_named(paper_run) -> None:
    setup, result = paper_run
    bound = 1.0
    wrist = result.q[:, 2]
    robot = _wrist_limited(pinforce.Robot.from_urdf(setup.robot.source.urdf, "tip", "xz"), bound)
    figures = limit_excess(robot, result)
    beyond = np.abs(wrist) > bound
    lower, upper = setup.robot.position_limits
    assert beyond.any() and np.all((lower <= result.q) & (result.q <= upper))  # only the new bound is passed
    assert figures["joint_limit_excess_rad"] == pytest.approx(np.abs(wrist).max() - bound)
    first = figures["joint_limit_exceeded"]
    assert first["joint"] == robot.model.names[3]
    assert first["t_s"] == pytest.approx(result.t[np.argmax(beyond)])
    print(f"wrist beyond +-{bound} rad from t = {first['t_s']:.4f} s, by up to {first['excess_rad']:.3f} rad")
    result.metadata.update(figures)
    line = format_summary(result).splitlines()[-1]
    assert f"joint '{first['joint']}' left its position limits at t = {first['t_s']:.3f} s" in line
