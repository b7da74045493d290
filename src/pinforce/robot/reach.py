"""The start posture of a run and the reachability check of its whole trajectory, by inverse
kinematics of the task: the position (:mod:`~pinforce.robot.ik`), and a pose task's
orientation too (:mod:`~pinforce.robot.pose_ik`)."""

from __future__ import annotations

import numpy as np

from pinforce.errors import IKNotConverged, UnreachableTarget
from pinforce.robot.ik import BRANCH_HINT, solve_position_ik
from pinforce.robot.model import Robot
from pinforce.robot.pose_ik import solve_pose_ik
from pinforce.world.trajectories.base import Reference, Trajectory


def solve_task_ik(robot: Robot, ref: Reference, seed: np.ndarray, **options: float) -> np.ndarray:
    """q at the reference ``ref``: its position, and for a pose task its orientation R_d too."""
    if not robot.r:
        return solve_position_ik(robot, ref.Xd, seed, **options)  # type: ignore[arg-type]
    assert ref.R_d is not None
    return solve_pose_ik(robot, ref.Xd, ref.R_d, seed, **options)  # type: ignore[arg-type]


def check_reachable(
    robot: Robot,
    trajectory: Trajectory,
    q0: np.ndarray,
    duration: float,
    *,
    samples: int = 100,
    tolerance: float = 1e-6,
) -> list[tuple[float, np.ndarray]]:
    """Follow the trajectory by IK from q0 at ``samples`` + 1 instants of [0, duration]; the
    postures found, (t [s], q), in order.

    Each solve starts from the previous solution, so a redundant arm keeps its
    branch, and stays within the joint position limits. Raises :class:`UnreachableTarget`
    naming the first point that cannot be reached, its time and its index. A pose task's
    postures reach the reference's orientation too.
    """
    q = np.asarray(q0, dtype=float)
    path = []
    for k in range(samples + 1):
        t = duration * k / samples
        ref = trajectory.sample(t)
        Xd = ref.Xd
        try:
            q = solve_task_ik(robot, ref, q, tolerance=tolerance)
        except (UnreachableTarget, IKNotConverged) as exc:  # either way, this point is not reached
            gap = float(getattr(exc, "residual", float("nan")))
            turn = getattr(exc, "turn", None)
            short = f"{gap:.3g} m" if turn is None else f"{gap:.3g} m and {turn:.3g} rad"
            blocked = getattr(exc, "blocked", None)
            cause = (
                f", held by joint '{blocked[0]}' at its {blocked[1]} limit {blocked[2]:.4g} rad; "
                + BRANCH_HINT
                if blocked
                else "; shrink or move the trajectory"
            )
            raise UnreachableTarget(
                f"the trajectory leaves the reach of '{robot.name}': its first unreachable point is "
                f"Xd = {np.round(Xd, 4).tolist()} m at t = {t:.3f} s (check point {k} of {samples}); "
                f"inverse kinematics stops {short} short{cause}"
            ) from None
        path.append((t, q))
    return path
