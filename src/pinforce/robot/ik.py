"""Inverse kinematics of the task position by damped least squares, and the
reachability check of a whole trajectory before a run."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pinforce.errors import IKNotConverged, UnreachableTarget
from pinforce.robot.model import Robot
from pinforce.world.trajectories.base import Trajectory

STALL = 50  # iterations over which a residual that shrank by less than 0.1 % counts as stalled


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
    eye = np.eye(robot.p)
    history: list[float] = []
    for _ in range(max_iterations):
        err = target - robot.position(q)
        residual = float(np.linalg.norm(err))
        if residual < tolerance:
            return q
        history.append(residual)
        J = robot.jacobian(q)
        dq = J.T @ np.linalg.solve(J @ J.T + damping**2 * eye, err)
        norm = float(np.linalg.norm(dq))
        q = np.clip(pin.integrate(robot.model, q, dq if norm < 0.5 else dq * (0.5 / norm)), lower, upper)
    residual = float(np.linalg.norm(target - robot.position(q)))
    if residual < tolerance:
        return q
    where = (
        f"target {np.round(target, 6).tolist()} m",
        f"from posture {np.round(np.asarray(seed), 4).tolist()} rad",
    )
    error: UnreachableTarget | IKNotConverged
    if len(history) > STALL and residual > 0.999 * history[-STALL]:
        error = UnreachableTarget(
            f"{where[0]} is out of reach of '{robot.name}': inverse kinematics {where[1]} "
            f"stops {residual:.4g} m away (within its joint limits); move the target closer to the base "
            "or give another start posture"
        )
    else:
        error = IKNotConverged(
            f"inverse kinematics of '{robot.name}' did not converge to {where[0]} {where[1]} in "
            f"{max_iterations} iterations (still {residual:.4g} m away and improving); give a start posture "
            "closer to the target or raise robot.ik_max_iterations"
        )
    error.residual = residual  # type: ignore[union-attr]
    raise error


def check_reachable(
    robot: Robot,
    trajectory: Trajectory,
    q0: np.ndarray,
    duration: float,
    *,
    samples: int = 100,
    tolerance: float = 1e-6,
) -> None:
    """Follow the trajectory by IK from q0 at ``samples`` + 1 instants of [0, duration].

    Each solve starts from the previous solution, so a redundant arm keeps its
    branch, and stays within the joint position limits. Raises :class:`UnreachableTarget`
    naming the first point that cannot be reached, its time and its index.
    """
    q = np.asarray(q0, dtype=float)
    for k in range(samples + 1):
        t = duration * k / samples
        Xd = trajectory.sample(t).Xd
        try:
            q = solve_position_ik(robot, Xd, q, tolerance=tolerance)
        except (UnreachableTarget, IKNotConverged) as exc:  # either way, this point is not reached
            gap = float(getattr(exc, "residual", float("nan")))
            raise UnreachableTarget(
                f"the trajectory leaves the reach of '{robot.name}': its first unreachable point is "
                f"Xd = {np.round(Xd, 4).tolist()} m at t = {t:.3f} s (check point {k} of {samples}); "
                f"inverse kinematics stops {gap:.3g} m short; "
                "shrink or move the trajectory"
            ) from None
