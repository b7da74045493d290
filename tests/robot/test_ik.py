"""Inverse kinematics for the start posture."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pinforce
from helpers import PLANAR3
from pinforce.robot.ik import blocking_limit


def test_ik_reaches_the_papers_start_point(robot) -> None:
    q = pinforce.solve_position_ik(robot, np.array([0.76, 0.0]), np.array([0.5, -1.0, -0.5]))
    np.testing.assert_allclose(robot.position(q), [0.76, 0.0], atol=1e-10)
    assert q[1] < 0  # the elbow-up posture of the seed


def test_unreachable_target_is_a_clear_error(robot) -> None:
    with pytest.raises(pinforce.UnreachableTarget, match=r"out of reach of 'planar3'.*stops 0\.2"):
        pinforce.solve_position_ik(robot, np.array([1.2, 0.0]), np.zeros(3))


def test_a_target_blocked_by_a_joint_limit_names_the_joint_and_the_way_out(tmp_path: Path) -> None:
    """The shoulder capped at 0.3 rad cannot lift the arm to a point straight above it."""
    urdf = tmp_path / "capped.urdf"
    urdf.write_text(
        PLANAR3.read_text().replace('lower="-1.5708" upper="4.7124"', 'lower="-1.5708" upper="0.3"')
    )
    robot = pinforce.Robot.from_urdf(urdf, "tip", "xz")
    with pytest.raises(pinforce.UnreachableTarget) as info:
        pinforce.solve_position_ik(robot, np.array([0.0, 0.9]), np.array([0.2, -0.5, -0.5]))
    message = str(info.value)
    assert "joint 'shoulder' is held at its upper limit 0.3 rad" in message
    assert "another branch" in message and "\n" not in message
    assert (
        blocking_limit(robot, np.array([0.2, 0.0, 0.0]), np.array([0.0, 0.9])) is None
    )  # not at a limit yet


def test_a_target_out_of_reach_with_no_limit_in_the_way_says_so() -> None:
    robot = pinforce.Robot.from_urdf(PLANAR3, "tip", "xz")
    with pytest.raises(pinforce.UnreachableTarget, match="within its joint limits"):
        pinforce.solve_position_ik(robot, np.array([1.5, 0.0]), np.array([0.5, -1.0, -0.5]))
