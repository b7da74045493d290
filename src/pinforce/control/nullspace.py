"""A posture term for redundant arms (n > p), projected so the task-space loop does not feel it.

Law (8) acts through Jᵀ only, so for n > p it leaves the null space of J without
any stiffness or damping: the arm's self-motion drifts. This wrapper adds

    τ₀     = Kp_null (q_posture − q) − Kv_null q̇                  (n,) [N·m]
    J̄      = M⁻¹ Jᵀ (J M⁻¹ Jᵀ)⁻¹                                  (n, p)
    τ_null = (I − Jᵀ J̄ᵀ) τ₀

to the command of any task controller. J M⁻¹ (I − Jᵀ J̄ᵀ) = 0, so τ_null changes no
task-space acceleration Ẍ = J̇q̇ + J q̈: it only acts on the self-motion
(dynamically consistent projection, Khatib 1987). This is pinforce's extension,
not part of the paper; it is off in the paper scenario.
"""

from __future__ import annotations

import numpy as np

from pinforce import ops
from pinforce.control.base import Controller, ControllerDecorator, ControlOutput, Term
from pinforce.errors import InvalidGain
from pinforce.matrices import as_matrix, min_eigenvalue
from pinforce.robot.model import KinematicState, Robot
from pinforce.schema import Key
from pinforce.world.trajectories.base import Reference

KEYS = (  # the [controller.nullspace] table
    Key("enabled", "bool", False, doc="add the null-space posture term"),
    Key("posture", "vector", [], "rad", "q_posture; the start configuration if empty"),
    Key(
        "Kp",
        "gain",
        0.0,
        "N·m/rad",
        "joint stiffness Kp_null: scalar, per joint or n x n",
        minimum=0.0,
        maximum=1e7,
    ),
    Key(
        "Kv",
        "gain",
        0.0,
        "N·m·s/rad",
        "joint damping Kv_null: scalar, per joint or n x n",
        minimum=0.0,
        maximum=1e6,
    ),
)
TERM = Term("U_null", "N·m", "τ_null, the null-space posture term")


class NullSpacePosture(ControllerDecorator):
    """``task``'s command plus τ_null, recorded as the term ``U_null``.

    Args:
        task: the task-space controller (law (8)).
        robot: the robot, for M(q) and the joint-space difference q_posture ⊖ q.
        posture: q_posture (nq,) [rad].
        Kp: joint stiffness Kp_null, scalar, per joint (n,) or (n, n) [N·m/rad], ≥ 0.
        Kv: joint damping Kv_null, scalar, per joint (n,) or (n, n) [N·m·s/rad], ≥ 0.
    """

    def __init__(self, task: Controller, robot: Robot, posture: np.ndarray, Kp: object, Kv: object) -> None:
        super().__init__(task)
        n = robot.n
        self.task = task
        self.robot = robot
        self.posture = np.asarray(posture, dtype=float).copy()
        if self.posture.shape != (robot.model.nq,):
            raise InvalidGain(
                f"null-space posture has {self.posture.size} entries; the robot has {robot.model.nq} "
                "joint coordinates"
            )
        self.Kp = as_matrix("nullspace.Kp", Kp, n)
        self.Kv = as_matrix("nullspace.Kv", Kv, n)
        for name, A in (("nullspace.Kp", self.Kp), ("nullspace.Kv", self.Kv)):
            if min_eigenvalue(A) < 0.0:
                raise InvalidGain(f"gain {name} must be positive semidefinite, got {A.tolist()}")

    def null_torque(self, state: KinematicState) -> np.ndarray:
        """τ_null = (I − Jᵀ J̄ᵀ) τ₀ at the state, (n,) [N·m]; J is the whole task's, rotation rows too."""
        tau0 = self.Kp @ self.robot.difference(state.q, self.posture) - self.Kv @ state.v
        J = state.J if state.pose is None else state.pose.J_task
        Minv_JT = self.robot.solve_mass(state.q, J.T)  # M⁻¹ Jᵀ (n, p)
        Jbar = Minv_JT @ ops.inv(J @ Minv_JT)  # (n, p)
        return tau0 - J.T @ (Jbar.T @ tau0)

    @property
    def terms(self) -> tuple[Term, ...]:
        return (*self.task.terms, TERM)

    @property
    def label(self) -> str:
        return f"{self.task.label} with the null-space posture term"

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        out = self.task.compute(state, ref)
        tau = self.null_torque(state)
        return ControlOutput(out.U + tau, (*out.terms, tau))
