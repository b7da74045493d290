"""A payload fixed to a link: a tool, a hand, what the URDF leaves out (``[robot.payload]``).

The FR3's URDF ends at the flange (``link8``); the Franka Hand on it (0.73 kg) is what
libfranka calls the end effector's load (``m_ee``, ``F_x_Cee``, ``I_ee`` in its robot
state). Without it the last joint's inertia about its axis is 1.2e-4 kg·m² (with it,
1.9e-3), a model no real arm has. The payload's spatial inertia is added to the inertia of the joint
that carries frame f (Pinocchio's ``model.inertias[parent]``), expressed there by the
frame's placement ``jMf``:

    Y_joint ← Y_joint + jMf · Y(m, c, I_c)

with m [kg], c (3,) [m] the centre of mass in frame f, and I_c (3, 3) [kg·m²] the
inertia about c in frame f's axes. The model is copied: a :class:`Robot`'s model is
never changed.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from pinforce.errors import FrameNotFound
from pinforce.matrices import as_matrix, check_gain
from pinforce.schema import Key, Params

if TYPE_CHECKING:
    from pinforce.robot.model import Robot

KEYS = (
    Key("frame", "string", "", doc="the frame the payload is fixed in; the end effector if empty"),
    Key("mass", "number", 0.0, "kg", "the payload's mass; 0: none", minimum=0.0, maximum=1e3),
    Key("com", "vector", [0.0, 0.0, 0.0], "m", "its centre of mass in the frame", length=3, maximum=10.0),
    Key(
        "inertia",
        "gain",
        0.0,
        "kg·m²",
        "its inertia about the centre of mass in the frame's axes: a number, 3 moments or a 3×3 matrix",
        minimum=0.0,
        maximum=1e3,
    ),
)


def inertia_matrix(inertia: float | list[float] | list[list[float]]) -> np.ndarray:
    """The 3×3 rotational inertia [kg·m²] of a number (times I), 3 moments (a diagonal) or a matrix;
    :class:`~pinforce.errors.InvalidGain` unless symmetric positive semidefinite."""
    I_c = as_matrix("robot.payload.inertia", inertia, 3)
    check_gain("robot.payload.inertia", I_c, 3, definite=False)
    return I_c


def with_payload(robot: Robot, params: Params) -> Robot:
    """The robot with the ``[robot.payload]`` of ``params`` (keys :data:`KEYS`) added; the robot
    itself when its mass is 0. Raises :class:`FrameNotFound` for an unknown frame."""
    from pinforce.robot.model import Robot

    if params.mass <= 0.0:
        return robot
    frame_name = params.frame or robot.end_effector
    if not robot.model.existFrame(frame_name):
        raise FrameNotFound(frame_name, [f.name for f in robot.model.frames])
    model = pin.Model(robot.model)  # a copy
    frame = model.frames[model.getFrameId(frame_name)]
    Y = pin.Inertia(float(params.mass), np.array(params.com, dtype=float), inertia_matrix(params.inertia))
    model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + frame.placement.act(Y)
    return Robot(model, robot.end_effector, robot.task_axes, robot.name, robot.source, robot.rotation_axes)
