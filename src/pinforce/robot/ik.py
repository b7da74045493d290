"""Inverse kinematics of the task position by damped least squares."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce.errors import IKNotConverged, UnreachableTarget
from pinforce.robot.model import Robot

BRANCH_HINT = "give a start posture on another branch (the elbow the other way, say) or shrink the trajectory"
STALL = 50  # iterations over which a residual that shrank by less than 0.1 % counts as stalled
MAX_STEP = 0.5  # [rad], the longest step of one iteration


def dls_direction(J: np.ndarray, err: np.ndarray, damping: float) -> np.ndarray:
    """The damped least-squares step Jᵀ (J Jᵀ + λ² I)⁻¹ err (n,) toward a task error ``err``."""
    return J.T @ np.linalg.solve(J @ J.T + damping**2 * np.eye(len(err)), err)


def dls_step(robot: Robot, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """q ⊕ dq with the step capped at :data:`MAX_STEP`, clipped into the joint position limits."""
    lower, upper = robot.position_limits
    norm = float(np.linalg.norm(dq))
    return np.clip(
        pin.integrate(robot.model, q, dq if norm < MAX_STEP else dq * (MAX_STEP / norm)), lower, upper
    )


def solve_position_ik(
    robot: Robot,
    target: np.ndarray,
    seed: np.ndarray,
    *,
    tolerance: float = 1e-10,
    damping: float = 1e-4,
    max_iterations: int = 500,
) -> np.ndarray:
    """q with h(q) = target (2), found from ``seed`` by damped least squares.

    Iterates q ← clip(q ⊕ Jᵀ (J Jᵀ + λ² I)⁻¹ (target − h(q))) with a step capped at
    0.5 rad, clipped into the URDF's joint position limits
    (:attr:`Robot.position_limits`); a redundant arm converges to the solution
    nearest the seed.

    Raises:
        UnreachableTarget: the residual |target − h(q)| [m] stalled above tolerance
            (the iteration sits at the closest point it can reach).
        IKNotConverged: the residual was still shrinking when ``max_iterations`` ran out.
    """
    target = np.asarray(target, dtype=float)
    lower, upper = robot.position_limits
    q = np.clip(np.array(seed, dtype=float), lower, upper)
    history: list[float] = []
    for _ in range(max_iterations):
        err = target - robot.position(q)
        residual = float(np.linalg.norm(err))
        if residual < tolerance:
            return q
        history.append(residual)
        q = dls_step(robot, q, dls_direction(robot.jacobian(q), err, damping))
    residual = float(np.linalg.norm(target - robot.position(q)))
    if residual < tolerance:
        return q
    where = (
        f"target {np.round(target, 6).tolist()} m",
        f"from posture {np.round(np.asarray(seed), 4).tolist()} rad",
    )
    error: UnreachableTarget | IKNotConverged
    if len(history) > STALL and residual > 0.999 * history[-STALL]:
        blocked = blocking_limit(robot, q, target, damping)
        cause = (
            f"; joint '{blocked[0]}' is held at its {blocked[1]} limit {blocked[2]:.4g} rad: " + BRANCH_HINT
            if blocked
            else " (within its joint limits); move the target closer to the base or give another posture"
        )
        error = UnreachableTarget(
            f"{where[0]} is out of reach of '{robot.name}': inverse kinematics {where[1]} "
            f"stops {residual:.4g} m away{cause}"
        )
        error.blocked = blocked  # type: ignore[attr-defined]
    else:
        error = IKNotConverged(
            f"inverse kinematics of '{robot.name}' did not converge to {where[0]} {where[1]} in "
            f"{max_iterations} iterations (still {residual:.4g} m away and improving); give a start posture "
            "closer to the target or raise robot.ik_max_iterations"
        )
    error.residual = residual  # type: ignore[union-attr]
    raise error


def blocking_limit(
    robot: Robot, q: np.ndarray, target: np.ndarray, damping: float = 1e-4
) -> tuple[str, str, float] | None:
    """The joint held at a position limit that the step toward ``target`` pushes beyond, if one is:
    (joint name, "lower" or "upper", the limit [rad or m]); None if no limit stops the step."""
    return held_limit(robot, q, dls_direction(robot.jacobian(q), target - robot.position(q), damping))


def held_limit(robot: Robot, q: np.ndarray, dq: np.ndarray) -> tuple[str, str, float] | None:
    """The first joint at a position limit that the step ``dq`` (n,) pushes beyond: (joint name,
    "lower" or "upper", the limit [rad or m]); None if no limit stops the step."""
    lower, upper = robot.position_limits
    model = robot.model
    for j in range(1, model.njoints):
        i, v = model.joints[j].idx_q, model.joints[j].idx_v
        if model.joints[j].nq != 1:
            continue
        if q[i] <= lower[i] + 1e-9 and dq[v] < 0.0:
            return model.names[j], "lower", float(lower[i])
        if q[i] >= upper[i] - 1e-9 and dq[v] > 0.0:
            return model.names[j], "upper", float(upper[i])
    return None
