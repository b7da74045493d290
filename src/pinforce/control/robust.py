"""The paper's robust tracking law (8)-(9)."""

from __future__ import annotations

from pinforce import ops
from pinforce.context import ControllerContext
from pinforce.control.base import CONTROLLERS, Controller, ControlOutput, Precondition, Term
from pinforce.control.gains import KP, KP_ROT, KV, KV_ROT, LAMBDA, LAMBDA_ROT, RobustGains, condition_10
from pinforce.control.lyapunov import Lyapunov
from pinforce.control.task import task_error
from pinforce.errors import InvalidGain
from pinforce.robot.model import KinematicState
from pinforce.schema import Key, Params
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference


@CONTROLLERS.register("robust")
class RobustTrackingController(Controller):
    """Law (8) with sliding variable (9).

    With e = Xd − X and ė = Ẋd − Ẋ:

        σ = C (ė + Λ e)                                         (9)
        U = Jᵀ [Kp e + Kv ė] + Jᵀ ė K σ sign(σ) + G             (8)

    σ is a scalar, so σ sign(σ) = |σ| and the robust term is the nonlinear
    task-space damping K |σ| Jᵀ ė: continuous in the state, no chattering.
    The law uses neither Ke nor ΔKe: the environment's stiffness is unknown to it.
    Its precondition is condition (10); V (17) is recorded along the run. On a pose
    task e, ė and J have the rotation rows too (:func:`~pinforce.control.task.task_error`);
    σ weighs the position rows unless C has an entry for every task row.
    """

    title = "law (8)"
    KEYS = (
        KP,
        KV,
        LAMBDA,
        Key("K", "number", 0.0, "N·s²/m²", "gain of the robust term K|σ|Jᵀė", minimum=0.0, maximum=1e9),
        Key("C", "gain", 1.0, "", "weights of σ (9), one per task axis", minimum=-1e6, maximum=1e6),
        KP_ROT,
        KV_ROT,
        LAMBDA_ROT,
    )
    TERMS = (
        Term("U_pd", "N·m", "Jᵀ[Kp e + Kv ė], the PD part of (8)"),
        Term("U_robust", "N·m", "K|σ|Jᵀė, the robust term of (8)"),
        Term("sigma", "m/s", "σ (9)", "1"),
    )

    def __init__(self, gains: RobustGains) -> None:
        self.gains = gains

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> RobustTrackingController:
        return cls(
            RobustGains.from_values(
                context.robot.p,
                params.Kp,
                params.Kv,
                params.Lambda,
                params.K,
                params.C,
                context.robot.r,
                Kp_rot=params.Kp_rot,
                Kv_rot=params.Kv_rot,
                Lambda_rot=params.Lambda_rot,
            )
        )

    def check_dimension(self, p: int) -> None:
        """Raise :class:`InvalidGain` if the gains are not for a task space of dimension p."""
        if self.gains.p != p:
            raise InvalidGain(f"gains are {self.gains.p}x{self.gains.p} but the task space has p = {p} axes")

    def preconditions(self, environment: Environment) -> list[Precondition]:
        """Condition (10), the precondition of the paper's theorem."""
        g = self.gains
        return [condition_10(g.Kp, g.Kv, environment.Ke, environment.delta_Ke)]

    def lyapunov(self, environment: Environment) -> Lyapunov:
        return Lyapunov(self.gains.Kp, self.gains.Kv, self.gains.K, environment)

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        """Law (8)-(9) at one state: σ = C (ė + Λ e), U = Jᵀ[Kp e + Kv ė] + K|σ| Jᵀ ė + G."""
        g = self.gains
        e, e_dot, J = task_error(state, ref)  # (p,) [m], (p,) [m/s], (p, n)
        sigma = ops.dot(g.C, e_dot + ops.mul(g.Lambda, e))  # (9)
        U_pd = ops.mul_t(J, ops.mul(g.Kp, e) + ops.mul(g.Kv, e_dot))  # Jᵀ [Kp e + Kv ė]
        U_robust = (g.K * abs(sigma)) * ops.mul_t(J, e_dot)  # Jᵀ ė K σ sign(σ)
        return ControlOutput(U_pd + U_robust + state.G, (U_pd, U_robust, sigma))
