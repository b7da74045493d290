"""A position trajectory with the tool's desired orientation along it: a pose task's reference.

The scenario's ``[trajectory.orientation]`` table gives the orientation (:data:`KEYS`);
it is added after the environment has pressed the position into itself, which
leaves the orientation alone. The tool's "down" is the end-effector frame's
``tool_axis`` (z by default: UR5's tool0, the Panda's TCP; x for the Kinova's
end effector) along the world's −z (:func:`~pinforce.robot.orientation.tool_down`),
turned by ``yaw_deg`` about the world's z, tilted by ``tilt_deg`` about the
horizontal ``tilt_axis``:

    R(tilt, a, yaw) = exp(tilt [a]×) R_z(yaw) R_x(π) Q,   Q ``tool_axis`` → z.

With ``turn = true`` the orientation turns from that one to the ``end_*`` one along
the trajectory's own time law and duration (:class:`~.orientation.Slerp`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from pinforce.errors import PinforceError
from pinforce.robot.orientation import tool_down
from pinforce.schema import Key, Params
from pinforce.world.trajectories.base import Plane, Reference, Samples, Trajectory
from pinforce.world.trajectories.orientation import Slerp

# Q taking the tool's approach axis to its frame's z: R = R_down Q points that axis down.
APPROACH = {
    "z": np.eye(3),
    "-z": np.diag([1.0, -1.0, -1.0]),
    "x": np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),  # R_y(−90°)
    "-x": np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),  # R_y(90°)
    "y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),  # R_x(90°)
    "-y": np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),  # R_x(−90°)
}


def _angle(name: str, doc: str) -> Key:
    return Key(name, "number", 0.0, "deg", doc, minimum=-3600.0, maximum=3600.0)


KEYS = (
    Key(
        "tool_axis",
        "string",
        "z",
        doc="the end-effector frame's axis the tool points along (the Kinova's: x)",
        choices=tuple(APPROACH),
    ),
    _angle("tilt_deg", "tilt of the tool's axis away from world −z"),
    Key("tilt_axis", "vector", [1.0, 0.0, 0.0], "", "horizontal world axis of the tilt", length=3),
    _angle("yaw_deg", "turn of the tool about world z"),
    Key("turn", "bool", False, doc="turn to the end_* orientation along the motion (slerp)"),
    _angle("end_tilt_deg", "tilt at the end of the motion, with turn"),
    Key("end_tilt_axis", "vector", [1.0, 0.0, 0.0], "", "tilt axis at the end, with turn", length=3),
    _angle("end_yaw_deg", "yaw at the end, with turn"),
)


def rotation(tilt_deg: float, tilt_axis: Any, yaw_deg: float, tool_axis: str = "z") -> np.ndarray:
    """R(tilt, a, yaw) = exp(tilt [a]×) R_z(yaw) R_x(π) Q (3, 3), Q taking ``tool_axis`` to z (so that
    axis of the frame points down); a :class:`PinforceError` for a tilt axis that is not horizontal."""
    try:
        down = tool_down(tilt_deg, tuple(tilt_axis))
    except ValueError as exc:
        raise PinforceError(f"trajectory.orientation: {exc}") from None
    tilt = down @ np.diag([1.0, -1.0, -1.0])  # exp(tilt [a]×)
    yaw = pin.exp3(np.array([0.0, 0.0, np.radians(yaw_deg)]))
    return np.asarray(tilt @ yaw @ np.diag([1.0, -1.0, -1.0]) @ APPROACH[tool_axis])


def orientation_of(params: Params, trajectory: Trajectory) -> Slerp:
    """The desired orientation of a ``[trajectory.orientation]`` table along ``trajectory``."""
    axis = params.tool_axis
    R0 = rotation(params.tilt_deg, params.tilt_axis, params.yaw_deg, axis)
    R1 = rotation(params.end_tilt_deg, params.end_tilt_axis, params.end_yaw_deg, axis) if params.turn else R0
    return Slerp(R0, R1, max(trajectory.duration, 1e-9), trajectory.time_law)


class Oriented(Trajectory):
    """``position``'s Xd(t) with R_d(t), ω_d(t), ω̇_d(t) from ``orientation``."""

    title = "trajectory with orientation"

    def __init__(self, position: Trajectory, orientation: Slerp) -> None:
        self.position = position
        self.orientation = orientation
        self.duration = position.duration

    @property
    def p(self) -> int:
        return self.position.p

    @property
    def label(self) -> str:
        return self.position.title

    def sample(self, t: float) -> Reference:
        o = self.orientation.sample(t)
        return self.position.sample(t)._replace(R_d=o.R_d, omega_d=o.omega_d, omega_d_dot=o.omega_d_dot)

    def sample_many(self, t: np.ndarray) -> Samples:
        R_d, omega_d, omega_d_dot = self.orientation.sample_many(t)
        for a in (R_d, omega_d, omega_d_dot):
            a.flags.writeable = False
        return self.position.sample_many(t)._replace(R_d=R_d, omega_d=omega_d, omega_d_dot=omega_d_dot)

    def circle(self) -> tuple[np.ndarray, float] | None:
        return self.position.circle()

    def plane(self) -> Plane | None:
        return self.position.plane()
