"""How much of the arm drifts where the task does not hold it: the joints in the null space of J,
and the tool's orientation.

Law (8) acts through Jᵀ only, so for n > p the self-motion q̇_N = (I − J⁺J) q̇
(J⁺ the Moore-Penrose pseudo-inverse) is neither driven nor damped; a position task
leaves the tool free to turn. These figures go into every run's summary.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce.robot.model import Robot
from pinforce.robot.orientation import angle
from pinforce.simulation.result import Result


def self_motion_speed(robot: Robot, result: Result) -> np.ndarray:
    """|(I − J⁺J) q̇| per sample, (N,) [rad/s]: how fast the joints move without moving the task.

    The pseudo-inverses of the N Jacobians (N, p, n) are taken as one stack (numpy's batched SVD), not
    one call per sample."""
    J = np.stack([robot.jacobian(q) for q in result.q]) if len(result.t) else np.zeros((0, robot.p, robot.n))
    null = np.eye(robot.n) - np.linalg.pinv(J) @ J  # (N, n, n): the projector onto the null space of J
    return np.linalg.norm(np.einsum("kij,kj->ki", null, result.v), axis=1)


def joint_drift(robot: Robot, result: Result) -> dict[str, float]:
    """Self-motion figures of a run.

    Returns:
        max_joint_speed_rad_s: max over time and joints of |q̇ᵢ|.
        joint_excursion_rad: max over time and joints of |qᵢ(t) − qᵢ(0)|.
        final_posture_change_rad: |q(T) − q(0)| (Euclidean); for a closed path
            (a full circle) the task returns to its start, so this is pure drift.
        self_motion_rad: ∫ |(I − J⁺J) q̇| dt, the joint-space path length of the self-motion.
        max_self_motion_speed_rad_s: max over time of |(I − J⁺J) q̇|.
    """
    if len(result.t) < 2:
        return {}
    model = robot.model
    speeds = self_motion_speed(robot, result)
    excursion = np.array([pin.difference(model, result.q[0], q) for q in result.q])
    return {
        "max_joint_speed_rad_s": float(np.abs(result.v).max()),
        "joint_excursion_rad": float(np.abs(excursion).max()),
        "final_posture_change_rad": float(np.linalg.norm(excursion[-1])),
        "self_motion_rad": float(np.sum(0.5 * (speeds[1:] + speeds[:-1]) * np.diff(result.t))),
        "max_self_motion_speed_rad_s": float(speeds.max()),
    }


def tool_rotation(robot: Robot, result: Result) -> dict[str, float]:
    """How far the end-effector frame turns from its start orientation R(0), which a position task
    does not hold.

    Returns:
        tool_rotation_max_rad: max over time of the angle of R(t) R(0)ᵀ.
        tool_rotation_final_rad: that angle at the end.
    """
    if len(result.t) < 2:
        return {}
    rotations = robot.orientations(result.q)
    angles = [angle(R, rotations[0]) for R in rotations]
    return {"tool_rotation_max_rad": float(max(angles)), "tool_rotation_final_rad": float(angles[-1])}
