"""The start's checks: a robot of another joint count, or in a posture the scenario's URDF does not
allow, is not the scenario's; a tool outside the workspace box is refused. Each is one line."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import PLANAR3
from pinforce.errors import PinforceError
from pinforce.plants.franka.checks import inside_workspace, the_scenarios_robot
from pinforce.plants.franka.connection import RobotError
from pinforce.plants.franka.supervisor import KEYS, Limits
from pinforce.robot.model import Robot
from pinforce.schema import check_table


@pytest.fixture(scope="module")
def planar3() -> Robot:
    return Robot.from_urdf(str(PLANAR3), "tip", "xz")


def test_a_robot_of_another_joint_count_is_not_the_scenario_s(planar3: Robot) -> None:
    with pytest.raises(RobotError, match="has 7 joints, the scenario's robot 3"):
        the_scenarios_robot(planar3, np.zeros(7), "127.0.0.2")


def test_a_posture_outside_the_scenario_s_limits_is_not_the_scenario_s_robot(planar3: Robot) -> None:
    lower, upper = planar3.position_limits
    inside = np.where(np.isfinite(lower), 0.5 * (lower + upper), 0.0)
    the_scenarios_robot(planar3, inside, "127.0.0.2")  # passes
    joint = int(np.flatnonzero(np.isfinite(upper))[0])
    beyond = inside.copy()
    beyond[joint] = upper[joint] + 0.01
    with pytest.raises(RobotError, match=f"joint {joint + 1} at .* outside the scenario's URDF limits"):
        the_scenarios_robot(planar3, beyond, "127.0.0.2")


def test_a_tool_outside_the_workspace_box_is_refused() -> None:
    lim = Limits.from_params(check_table(KEYS, {}, "plant"), -np.ones(7), np.ones(7))
    inside_workspace(np.array([0.5, 0.0, 0.3]), lim, "q0 puts", PinforceError)  # passes
    with pytest.raises(PinforceError, match=r"q0 puts the tool at \[0\.5, 0\.0, -0\.01\] m, outside"):
        inside_workspace(np.array([0.5, 0.0, -0.01]), lim, "q0 puts", PinforceError)
