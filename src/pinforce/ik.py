"""Inverse kinematics of the task position by damped least squares."""

from __future__ import annotations

import numpy as np

from pinforce.errors import UnreachableTarget
from pinforce.robot import Robot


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

    Iterates q ← q + Jᵀ (J Jᵀ + λ² I)⁻¹ (target − h(q)) with a step capped at
    0.5 rad; a redundant arm converges to the solution nearest the seed.
    Raises :class:`UnreachableTarget` if |target − h(q)| stays above tolerance [m].
    """
    target = np.asarray(target, dtype=float)
    q = np.array(seed, dtype=float)
    eye = np.eye(robot.p)
    for _ in range(max_iterations):
        err = target - robot.position(q)
        if float(np.linalg.norm(err)) < tolerance:
            return q
        J = robot.jacobian(q)
        dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * eye, err)
        norm = float(np.linalg.norm(dq))
        q = q + (dq if norm < 0.5 else dq * (0.5 / norm))
    residual = float(np.linalg.norm(target - robot.position(q)))
    raise UnreachableTarget(
        f"target {np.round(target, 6).tolist()} m is out of reach of '{robot.name}': inverse kinematics "
        f"from posture {np.round(np.asarray(seed), 4).tolist()} rad stops {residual:.4g} m away; "
        "move the target closer to the base or give another start posture"
    )
