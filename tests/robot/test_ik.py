"""Inverse kinematics for the start posture."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce


def test_ik_reaches_the_papers_start_point(robot) -> None:
    q = pinforce.solve_position_ik(robot, np.array([0.76, 0.0]), np.array([0.5, -1.0, -0.5]))
    np.testing.assert_allclose(robot.position(q), [0.76, 0.0], atol=1e-10)
    assert q[1] < 0  # the elbow-up posture of the seed


def test_unreachable_target_is_a_clear_error(robot) -> None:
    with pytest.raises(pinforce.UnreachableTarget, match=r"out of reach of 'planar3'.*stops 0\.2"):
        pinforce.solve_position_ik(robot, np.array([1.2, 0.0]), np.zeros(3))
