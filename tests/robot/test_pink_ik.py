"""pink's QP as the fallback of pose IK: where the damped least squares stall at a joint limit, it
reaches the pose within the limits; where nothing can, the damped least squares' error stands."""

from __future__ import annotations

import numpy as np
import pytest

import pinforce
from pinforce.robot.pink_ik import solve_pose_ik_pink
from pinforce.robot.pose_ik import solve_pose_ik

READY = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.785])  # panda_table.toml's start posture
# A reachable pose (forward kinematics of q) behind the Panda, hand 20-odd degrees off vertical.
BEHIND = np.array([-2.566, -0.74, -0.668, -2.761, -0.407, 2.503, -0.499])


@pytest.fixture(scope="module")
def panda() -> pinforce.Robot:
    return pinforce.load_arm("panda")


def test_pink_reaches_a_pose_where_damped_least_squares_stall_at_a_limit(panda) -> None:
    X, R = panda.position(BEHIND), panda.orientation(BEHIND)
    with pytest.raises(pinforce.UnreachableTarget, match="panda_joint2' is held at its lower limit"):
        solve_pose_ik(panda, X, R, READY, fallback=False)
    q = solve_pose_ik_pink(panda, X, R, READY)
    assert q is not None
    lower, upper = panda.position_limits
    assert np.all(lower - 1e-9 <= q) and np.all(q <= upper + 1e-9)
    assert np.linalg.norm(panda.pose_error(q, X, R)) < 1e-10
    by_default = solve_pose_ik(panda, X, R, READY)  # the fallback is on by default
    assert np.linalg.norm(panda.pose_error(by_default, X, R)) < 1e-10


def test_an_unreachable_pose_keeps_the_damped_least_squares_error(panda) -> None:
    far = np.array([1.5, 0.0, 0.3])
    assert solve_pose_ik_pink(panda, far, panda.orientation(READY), READY, max_iterations=100) is None
    with pytest.raises(pinforce.UnreachableTarget, match="out of reach of 'panda'"):
        solve_pose_ik(panda, far, panda.orientation(READY), READY)
