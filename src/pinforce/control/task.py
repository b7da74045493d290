"""The task error every law acts on: the position rows, and a pose task's rotation rows.

For a position task (the paper's Rᵖ, p ≤ 3) e = Xd − X and ė = Ẋd − Ẋ with J the
position rows. A pose task stacks the orientation error on SO(3) below them
(:mod:`pinforce.robot.orientation`):

    e = [Xd − X; log(R_d Rᵀ)_r],   ė = [Ẋd − Ẋ; (ω_d − ω)_r],   J = [J_x; J_ω,r]   (p + r rows)

where _r picks the task's rotation rows, all in the world-aligned frame at the tool.
ė's rotation rows are ω_d − ω, the error's rate at small errors: the exact rate is
J_l⁻¹(e_R)(ω_d − E ω), E = R_d Rᵀ, which differs from it at second order in the
error. With J = [J_x; J_ω] the law's Jᵀ[Kp e + Kv ė] then puts a torque Kp_R e_R
on the tool about the axis that turns it towards R_d.
"""

from __future__ import annotations

import numpy as np

from pinforce import ops
from pinforce.robot.model import KinematicState, Robot
from pinforce.world.trajectories.base import Reference


def task_error(state: KinematicState, ref: Reference) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(e, ė, J): the task error (p + r,) [m, rad], its rate (p + r,) [m/s, rad/s] and the task
    Jacobian (p + r, n); the position rows alone for a position task."""
    pose = state.pose
    if pose is None:
        return ref.Xd - state.X, ref.Xd_dot - state.Xdot, state.J
    if ref.R_d is None or ref.omega_d is None:
        raise ValueError("a pose task needs a reference with an orientation (R_d, ω_d)")
    rows = pose.rows
    e_R = ops.log3(ops.mul(ref.R_d, pose.R.T))[rows]
    e = ops.concatenate((ref.Xd - state.X, e_R))
    e_dot = ops.concatenate((ref.Xd_dot - state.Xdot, ref.omega_d[rows] - pose.omega))
    return e, e_dot, pose.J_task


def task_velocity(robot: Robot, ref: Reference) -> np.ndarray:
    """The reference's task velocity [Ẋd; (ω_d)_r] (p + r,) [m/s, rad/s] on ``robot``'s task."""
    if not robot.r:
        return ref.Xd_dot
    assert ref.omega_d is not None
    return np.concatenate((ref.Xd_dot, ref.omega_d[robot.rotation_rows]))


def task_acceleration(ref: Reference, state: KinematicState) -> np.ndarray:
    """The reference's task acceleration [Ẍd; (ω̇_d)_r] (p + r,) [m/s², rad/s²]."""
    if state.pose is None:
        return ref.Xd_ddot
    assert ref.omega_d_dot is not None
    return ops.concatenate((ref.Xd_ddot, ref.omega_d_dot[state.pose.rows]))
