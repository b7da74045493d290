"""Pose inverse kinematics by pink's differential IK, with the joint limits as constraints.

pink (``pin-pink``) solves, at each step, the QP

    min_v  |J v − e / dt|² + ε |v − (q_seed ⊖ q) / dt|²   s.t. the position and velocity limits

with e the frame's pose error, and integrates v over ``dt``. Where the damped least
squares of :mod:`~pinforce.robot.pose_ik` clip a step into a joint limit and stall
there, the QP slides along the limit: it reaches poses the clipped steps cannot
(``benchmarks/bench_pose_ik.py``). It is slower, so pinforce calls it only when the
damped least squares fail.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pinocchio as pin

from pinforce.robot.model import Robot

STEP = 1e-2  # [s], the integration step of each QP's velocity
POSTURE_COST = 1e-6  # a regulariser toward the seed: heavier costs leave a residual above tolerance
LOG = logging.getLogger(__name__)  # pink's out-of-limits warnings, at DEBUG


class _FromPink(logging.Filter):
    """Takes the records that pink logs through the root logger off it, onto :data:`LOG` at DEBUG."""

    def __init__(self, folder: str) -> None:
        super().__init__()
        self.folder = folder

    def filter(self, record: logging.LogRecord) -> bool:
        if not record.pathname.startswith(self.folder):
            return True
        LOG.debug("pink: %s", record.getMessage())
        return False


@contextmanager
def _pink_logs_at_debug() -> Iterator[None]:
    """pink warns through ``logging.warning`` (the root logger) at every step that leaves a joint limit
    by a hair, which would print hundreds of ``WARNING:root:`` lines on stderr and break a command's
    one-line output. Meanwhile its records go to :data:`LOG` at DEBUG instead; the root logger gets a
    NullHandler if it has none, so that ``logging.warning`` does not install one on stderr."""
    import pink

    root = logging.getLogger()
    placeholder = None if root.handlers else logging.NullHandler()
    if placeholder is not None:
        root.addHandler(placeholder)
    taken = _FromPink(str(Path(pink.__file__).resolve().parent))
    root.addFilter(taken)
    try:
        yield
    finally:
        root.removeFilter(taken)
        if placeholder is not None:
            root.removeHandler(placeholder)


def solve_pose_ik_pink(
    robot: Robot,
    position: np.ndarray,
    rotation: np.ndarray,
    seed: np.ndarray,
    *,
    tolerance: float = 1e-10,
    max_iterations: int = 500,
) -> np.ndarray | None:
    """q with the end-effector frame at (``position``, ``rotation``) within the joint limits, from
    ``seed``; None if pink's QP is infeasible or the residual is above ``tolerance`` after
    ``max_iterations`` steps. The residual is :meth:`Robot.pose_error` on the task's rows; pink
    solves for the whole pose, which holds those rows too."""
    import pink
    import qpsolvers
    from pink.exceptions import NoSolutionFound
    from pink.tasks import FrameTask, PostureTask

    rows = robot.pose_rows
    solver = "proxqp" if "proxqp" in qpsolvers.available_solvers else qpsolvers.available_solvers[0]
    lower, upper = robot.position_limits
    q_seed = np.clip(np.asarray(seed, dtype=float), lower, upper)
    configuration = pink.Configuration(robot.model, robot.model.createData(), q_seed.copy())
    frame = FrameTask(robot.end_effector, position_cost=1.0, orientation_cost=1.0)
    frame.set_target(pin.SE3(np.asarray(rotation, dtype=float), np.asarray(position, dtype=float)))
    posture = PostureTask(cost=POSTURE_COST)
    posture.set_target(q_seed)
    with _pink_logs_at_debug():
        for _ in range(max_iterations):
            if np.linalg.norm(robot.pose_error(configuration.q, position, rotation)[rows]) < tolerance:
                return np.asarray(configuration.q).copy()
            try:
                velocity = pink.solve_ik(
                    configuration, [frame, posture], STEP, solver=solver, safety_break=False
                )
            except NoSolutionFound:
                return None
            configuration.integrate_inplace(velocity, STEP)
    return None
