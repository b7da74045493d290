"""The start posture and the reach check of a run: the task's IK along the whole trajectory, the
orientation too for a pose task, and the first unreachable point named."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

import pinforce
from pinforce.robot.orientation import angle
from pinforce.robot.reach import check_reachable, solve_task_ik
from pinforce.world.trajectories import Circle3D
from pinforce.world.trajectories.orientation import Slerp
from pinforce.world.trajectories.oriented import Oriented, rotation

SEED = np.array([0.0, -1.2, 1.8, -2.17, -1.57, 0.0])  # ur5_table.toml's start posture


def _circle(radius: float = 0.15) -> Circle3D:
    return Circle3D([0.45, 0.11, 0.15], [0, 0, 1], radius, sweep=360.0, duration=4.0)


def test_a_position_tasks_path_follows_xd() -> None:
    robot = pinforce.load_arm("ur5")
    trajectory = _circle()
    q0 = solve_task_ik(robot, trajectory.sample(0.0), SEED)
    path = check_reachable(robot, trajectory, q0, 4.0, samples=20)
    assert [t for t, _ in path] == pytest.approx(np.linspace(0.0, 4.0, 21))
    for t, q in path:
        np.testing.assert_allclose(robot.position(q), trajectory.sample(t).Xd, atol=1e-6)


def test_a_pose_tasks_path_follows_xd_and_turns_with_rd() -> None:
    robot = pinforce.load_arm("ur5").with_rotation("xyz")
    turn = Slerp(rotation(0.0, [1, 0, 0], -90.0), rotation(20.0, [0, 1, 0], -60.0), 4.0)
    trajectory = Oriented(_circle(), turn)
    q0 = solve_task_ik(robot, trajectory.sample(0.0), SEED)
    path = check_reachable(robot, trajectory, q0, 4.0, samples=20)
    for t, q in path:
        ref = trajectory.sample(t)
        np.testing.assert_allclose(robot.position(q), ref.Xd, atol=1e-6)
        assert angle(ref.R_d, robot.orientation(q)) < 1e-6
    steps = [np.abs(b - a).max() for (_, a), (_, b) in pairwise(path)]
    print(f"largest joint step between check points: {max(steps):.3f} rad")
    assert max(steps) < 1.0  # one branch all along (a flip of the elbow or wrist is ~π)


def test_the_first_unreachable_point_is_named() -> None:
    robot = pinforce.load_arm("ur5")
    trajectory = Circle3D([0.45, 0.11, 0.15], [0, 0, 1], 0.9, sweep=360.0, duration=4.0)
    with pytest.raises(pinforce.UnreachableTarget, match=r"first unreachable point is Xd = .* at t = "):
        check_reachable(robot, trajectory, SEED, 4.0, samples=20)


def test_a_pose_out_of_reach_along_the_trajectory_names_the_point_its_gap_and_its_turn() -> None:
    robot = pinforce.load_arm("ur5").with_rotation("xyz")
    trajectory = Oriented(
        Circle3D([0.45, 0.11, 0.15], [0, 0, 1], 0.9, sweep=360.0, duration=4.0), Slerp(np.eye(3))
    )
    with pytest.raises(pinforce.UnreachableTarget) as info:
        check_reachable(robot, trajectory, SEED, 4.0, samples=20)
    message = str(info.value)
    print(message)
    assert "\n" not in message and "first unreachable point is Xd = " in message
    assert " m and " in message and " rad short" in message
