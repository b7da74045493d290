"""Inverse kinematics of a whole pose: reached within the joint limits, or refused naming the cause."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from pinforce.errors import UnreachableTarget
from pinforce.robot.catalog import load_arm
from pinforce.robot.orientation import angle, tool_down
from pinforce.robot.pose_ik import solve_pose_ik

UR5_SEED = np.array([0.0, -1.2, 1.8, -2.17, -1.57, 0.0])  # examples/scenarios/ur5_table.toml


@pytest.fixture(scope="module")
def ur5():
    return load_arm("ur5", "tool0", "xyz")


@pytest.mark.parametrize("tilt", [0.0, 20.0])
def test_the_ur5_reaches_the_table_circles_start_with_the_tool_down_or_tilted(ur5, tilt: float) -> None:
    target = np.array([0.60, 0.11, 0.15])
    R_d = tool_down(tilt, (0.0, 1.0, 0.0))
    q = solve_pose_ik(ur5, target, R_d, UR5_SEED)
    lower, upper = ur5.position_limits
    assert np.all(q >= lower) and np.all(q <= upper)
    data = ur5.model.createData()
    pin.framesForwardKinematics(ur5.model, data, q)
    placement = data.oMf[ur5.frame_id]
    np.testing.assert_allclose(placement.translation, target, atol=1e-9)
    assert angle(R_d, placement.rotation) < 1e-9
    assert np.linalg.norm(ur5.pose_error(q, target, R_d)) < 1e-10


def test_a_pose_beyond_the_reach_is_refused_in_one_line(ur5) -> None:
    with pytest.raises(UnreachableTarget, match="out of reach of 'ur5'") as caught:
        solve_pose_ik(ur5, np.array([2.0, 0.0, 0.2]), tool_down(), UR5_SEED)
    assert "\n" not in str(caught.value)
