"""Where a run left the URDF's joint position limits.

The simulation does not enforce them (model (1) has no joint stops), so each
run's summary says whether, when and by how much the joints went beyond them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pinforce.robot.model import Robot
from pinforce.simulation.result import Result


def limit_excess(robot: Robot, result: Result) -> dict[str, Any]:
    """Joint-limit figures of a run.

    Returns:
        joint_limit_excess_rad: max over time and joints of how far qᵢ went
            beyond [lowerᵢ, upperᵢ] [rad or m]; 0 if it never did.
        joint_limit_exceeded: None, or for the first joint to leave its limits:
            ``joint`` (its name), ``t_s`` (when) and ``excess_rad`` (its largest excess).
    """
    if len(result.t) == 0:
        return {}
    lower, upper = robot.position_limits
    excess = np.maximum(np.maximum(result.q - upper, lower - result.q), 0.0)  # (N, nq)
    beyond = np.argwhere(excess > 0.0)
    first = None
    if len(beyond):
        k, i = beyond[0]  # row-major: the earliest sample, then the lowest coordinate
        model = robot.model
        joint = next(j for j in range(1, model.njoints) if model.joints[j].idx_q == i)
        first = {
            "joint": model.names[joint],
            "t_s": float(result.t[k]),
            "excess_rad": float(excess[:, i].max()),
        }
    return {"joint_limit_excess_rad": float(excess.max()), "joint_limit_exceeded": first}
