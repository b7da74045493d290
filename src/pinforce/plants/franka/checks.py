"""The checks of a robot run's start, before any torque: the robot connected is the scenario's, and the
tool starts inside the supervisor's workspace box. Each failure is one line (exit status 2)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pinforce.errors import PinforceError
from pinforce.plants.franka.connection import RobotError

if TYPE_CHECKING:
    from pinforce.plants.franka.supervisor import Limits
    from pinforce.robot.model import Robot


def the_scenarios_robot(robot: Robot, q: np.ndarray, host: str) -> None:
    """A :class:`RobotError` unless the robot at ``host``, whose first state has the posture q [rad],
    can be the scenario's ``robot``: as many joints, and q inside its URDF limits."""
    if q.shape != (robot.n,):
        raise RobotError(
            f"the robot at {host} has {q.size} joints, the scenario's robot {robot.n}; set robot.urdf to "
            "this robot's URDF"
        )
    lower, upper = robot.position_limits
    outside = np.flatnonzero((q < lower) | (q > upper))
    if outside.size:
        i = int(outside[0])
        raise RobotError(
            f"the robot at {host} has joint {i + 1} at {q[i]:.4f} rad, outside the scenario's URDF limits "
            f"[{lower[i]:.4f}, {upper[i]:.4f}]: it is not the scenario's robot, or its URDF is not this "
            "robot's"
        )


def inside_workspace(tool: np.ndarray, limits: Limits, who: str, error: type[PinforceError]) -> None:
    """An ``error`` unless the tool's position (3,) [m] is inside the workspace box of ``limits``;
    ``who`` begins the message (what puts the tool there)."""
    if np.any(tool < limits.workspace_min) or np.any(tool > limits.workspace_max):
        raise error(
            f"{who} the tool at {np.round(tool, 3).tolist()} m, outside the workspace box "
            f"{limits.workspace_min.tolist()} to {limits.workspace_max.tolist()} m: widen "
            "plant.workspace_min / plant.workspace_max, or move the arm"
        )
