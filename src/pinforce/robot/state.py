"""What one kinematics pass of a :class:`~pinforce.robot.model.Robot` yields: the kinematic state at
(q, q̇), X (2), Ẋ (3), J and G, and a pose task's rotation rows."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class Pose(NamedTuple):
    """The rotation rows of a pose task at one state (world-aligned frame at the tool)."""

    R: np.ndarray  # (3, 3) the tool's orientation, world ← tool
    omega: np.ndarray  # (r,) [rad/s] the task's rows of the tool's angular velocity ω
    J_task: np.ndarray  # (p + r, n) the position rows J, then the rotation rows J_ω
    rows: slice | np.ndarray | list[int]  # which of ω's three world axes the task has (a list on symbols)


class KinematicState(NamedTuple):
    """What one kinematics pass yields at (q, q̇); arrays belong to the caller after return.

    X, Ẋ and J are the task's position rows; ``pose`` has its rotation rows, or is None
    for a position task."""

    q: np.ndarray  # (n,) [rad]
    v: np.ndarray  # (n,) [rad/s]
    X: np.ndarray  # (p,) [m]
    Xdot: np.ndarray  # (p,) [m/s]
    J: np.ndarray  # (p, n) [m/rad]
    G: np.ndarray  # (n,) [N·m]
    pose: Pose | None = None
