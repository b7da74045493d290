"""Task-space PD control with gravity compensation: law (8) without its robust term."""

from __future__ import annotations

from pinforce import ops
from pinforce.context import ControllerContext
from pinforce.control.base import CONTROLLERS, Controller, ControlOutput, Precondition, Term
from pinforce.control.gains import KP, KP_ROT, KV, KV_ROT, condition_10, task_gain
from pinforce.control.lyapunov import Lyapunov
from pinforce.control.task import task_error
from pinforce.matrices import as_matrix, check_gain
from pinforce.robot.model import KinematicState
from pinforce.schema import Params
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference


@CONTROLLERS.register("pd")
class PDController(Controller):
    """U = Jᵀ [Kp e + Kv ė] + G, e = Xd − X: law (8) with K = 0 (stiffness control).

    The paper's proof holds with K = 0 ((24) loses its K term), so condition (10)
    is this law's precondition too, and V (17) its Lyapunov function.

    On a pose task e, ė and J have the rotation rows too (:func:`~pinforce.control.task.task_error`).

    Args:
        Kp: (p, p) symmetric positive semidefinite [N/m]. Kv: (p, p) symmetric positive definite [N·s/m].
    """

    title = "PD control (law (8) with K = 0)"
    KEYS = (KP, KV, KP_ROT, KV_ROT)
    TERMS = (Term("U_pd", "N·m", "Jᵀ[Kp e + Kv ė]"),)

    def __init__(self, Kp: object, Kv: object, p: int) -> None:
        self.Kp, self.Kv = as_matrix("Kp", Kp, p), as_matrix("Kv", Kv, p)
        check_gain("Kp", self.Kp, p, definite=False)
        check_gain("Kv", self.Kv, p, definite=True, note=" (condition (10))")

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> PDController:
        p, r = context.robot.p, context.robot.r
        Kp, Kv = (
            task_gain("Kp", params.Kp, params.Kp_rot, p, r),
            task_gain("Kv", params.Kv, params.Kv_rot, p, r),
        )
        return cls(Kp, Kv, p + r)

    def preconditions(self, environment: Environment) -> list[Precondition]:
        return [condition_10(self.Kp, self.Kv, environment.Ke, environment.delta_Ke)]

    def lyapunov(self, environment: Environment) -> Lyapunov:
        return Lyapunov(self.Kp, self.Kv, 0.0, environment)

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        e, e_dot, J = task_error(state, ref)
        U_pd = ops.mul_t(J, ops.mul(self.Kp, e) + ops.mul(self.Kv, e_dot))
        return ControlOutput(U_pd + state.G, (U_pd,))
