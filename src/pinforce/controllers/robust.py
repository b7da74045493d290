"""The paper's robust tracking law (8)-(9)."""

from __future__ import annotations

from pinforce.controllers.base import Controller, ControlOutput
from pinforce.errors import InvalidGain
from pinforce.gains import RobustGains
from pinforce.robot import KinematicState
from pinforce.trajectory import Reference


class RobustTrackingController(Controller):
    """Law (8) with sliding variable (9).

    With e = Xd − X and ė = Ẋd − Ẋ:

        σ = C (ė + Λ e)                                         (9)
        U = Jᵀ [Kp e + Kv ė] + Jᵀ ė K σ sign(σ) + G             (8)

    σ is a scalar, so σ sign(σ) = |σ| and the robust term is the nonlinear
    task-space damping K |σ| Jᵀ ė: continuous in the state, no chattering.
    The law uses neither Ke nor ΔKe: the environment's stiffness is unknown to it.
    """

    def __init__(self, gains: RobustGains) -> None:
        self.gains = gains

    @property
    def gains(self) -> RobustGains:
        return self._gains

    @gains.setter
    def gains(self, gains: RobustGains) -> None:
        self._gains = gains
        self._C_Lambda = gains.C.dot(gains.Lambda)  # (p,): σ = C ė + (C Λ) e, one product fewer

    def check_dimension(self, p: int) -> None:
        """Raise :class:`InvalidGain` if the gains are not for a task space of dimension p."""
        if self.gains.p != p:
            raise InvalidGain(f"gains are {self.gains.p}x{self.gains.p} but the task space has p = {p} axes")

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        """Law (8)-(9) at one state.

        ``f.dot(J)`` is Jᵀ f: on arrays this small the method costs half of ``J.T @ f``
        or ``np.dot`` (no dispatch, no transposed view); see docs/performance.md.
        """
        g, J = self._gains, state.J
        e = ref.Xd - state.X  # (p,) [m]
        e_dot = ref.Xd_dot - state.Xdot  # (p,) [m/s]
        sigma = float(g.C.dot(e_dot) + self._C_Lambda.dot(e))  # (9)
        U_pd = (g.Kp.dot(e) + g.Kv.dot(e_dot)).dot(J)  # Jᵀ [Kp e + Kv ė]
        U_robust = (g.K * abs(sigma)) * e_dot.dot(J)  # Jᵀ ė K σ sign(σ)
        return ControlOutput(U_pd + U_robust + state.G, U_pd, U_robust, state.G, sigma)
