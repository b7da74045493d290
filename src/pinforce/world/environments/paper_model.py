"""The paper's uncertain force model (7)."""

from __future__ import annotations

import numpy as np

from pinforce import ops
from pinforce.context import EnvironmentContext
from pinforce.schema import Params
from pinforce.world.environments.base import DELTA_KE, ENVIRONMENTS, KE, Environment
from pinforce.world.trajectories.base import Reference


@ENVIRONMENTS.register("paper-model")
class PaperForceModel(Environment):
    """Force model (7): F = (Ke + ΔKe)(Xd − X).

    With model (1) the robot feels −F = (Ke + ΔKe)(X − Xd): a spring that pushes
    it *away* from Xd, the worst case that condition (10) makes Kp overcome.
    It is the setting of the paper's theorem, not a physical wall: it acts in
    every direction and everywhere, contact or not, and it is not passive.
    """

    title = "force model (7)"
    PARAMETER_KEYS = ("Ke", "delta_Ke")
    KEYS = (KE, DELTA_KE)
    passive = False

    @classmethod
    def from_params(cls, params: Params, context: EnvironmentContext) -> PaperForceModel:
        return cls(params.Ke, params.delta_Ke, context.robot.p)

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        return ops.mul(self.stiffness, ref.Xd - X)
