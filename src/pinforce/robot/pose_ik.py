"""Inverse kinematics of the tool's pose (position and orientation) by damped least squares.

The error is taken in the world-aligned frame at the tool, as the pose tasks use it:

    e = [p_d − p; log(R_d Rᵀ)] (6,),   J = the LOCAL_WORLD_ALIGNED frame Jacobian (6, n),

both on the task's rows (a pose task may hold some rotation axes only), and
and q ← clip(q ⊕ Jᵀ (J Jᵀ + λ² I)⁻¹ e) with the step capped at 0.5 rad, clipped into
the URDF's joint limits: the step of :func:`pinforce.robot.ik.solve_position_ik`
(:func:`~pinforce.robot.ik.dls_step`) on the whole pose.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce.errors import IKNotConverged, UnreachableTarget
from pinforce.robot.ik import BRANCH_HINT, STALL, dls_direction, dls_step, held_limit
from pinforce.robot.model import Robot
from pinforce.robot.pink_ik import solve_pose_ik_pink


def solve_pose_ik(
    robot: Robot,
    position: np.ndarray,
    rotation: np.ndarray,
    seed: np.ndarray,
    *,
    tolerance: float = 1e-10,
    damping: float = 1e-4,
    max_iterations: int = 500,
    fallback: bool = True,
) -> np.ndarray:
    """q with the end-effector frame at ``position`` (3,) [m] and ``rotation`` (3, 3), from ``seed``:
    the whole pose, or a pose task's rows of it (:attr:`Robot.pose_rows`). Where the damped
    least squares fail, pink's QP with the limits as constraints tries next (``fallback``,
    :mod:`~pinforce.robot.pink_ik`), and the error is the damped least squares' if it fails too.

    Raises:
        UnreachableTarget: the residual |e| stalled above tolerance, with the joint limit
            that holds it when one does.
        IKNotConverged: the residual was still shrinking when ``max_iterations`` ran out.
    """
    lower, upper = robot.position_limits
    rows = robot.pose_rows
    q = np.clip(np.array(seed, dtype=float), lower, upper)
    history: list[float] = []
    dq = np.zeros(robot.n)
    for _ in range(max_iterations):
        e = robot.pose_error(q, position, rotation)[rows]
        residual = float(np.linalg.norm(e))
        if residual < tolerance:
            return q
        history.append(residual)
        J = pin.computeFrameJacobian(robot.model, robot.data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED)[
            rows
        ]
        dq = dls_direction(J, e, damping)
        q = dls_step(robot, q, dq)
    if fallback:
        found = solve_pose_ik_pink(
            robot, position, rotation, seed, tolerance=tolerance, max_iterations=max_iterations
        )
        if found is not None:
            return found
    e = robot.pose_error(q, position, rotation)[rows]
    target = f"pose at {np.round(position, 4).tolist()} m"
    gap, turn = float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:]))
    error: UnreachableTarget | IKNotConverged
    held = None
    if len(history) > STALL and min(history[-STALL:]) > 0.999 * min(history[:-STALL]):  # it may oscillate
        held = held_limit(robot, q, dq)
        cause = (
            f"; joint '{held[0]}' is held at its {held[1]} limit {held[2]:.4g} rad: " + BRANCH_HINT
            if held
            else " (within its joint limits): move the target closer or turn the tool less"
        )
        error = UnreachableTarget(
            f"the {target} is out of reach of '{robot.name}': pose inverse kinematics stops "
            f"{gap:.3g} m and {turn:.3g} rad away{cause}"
        )
    else:
        error = IKNotConverged(
            f"pose inverse kinematics of '{robot.name}' did not converge to the {target} in {max_iterations} "
            "iterations; give a start posture closer to it or raise robot.ik_max_iterations"
        )
    error.residual, error.turn, error.blocked = gap, turn, held  # type: ignore[union-attr]
    raise error
