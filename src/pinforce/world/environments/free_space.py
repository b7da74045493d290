"""No contact at all."""

from __future__ import annotations

import numpy as np

from pinforce import ops
from pinforce.context import EnvironmentContext
from pinforce.schema import Params
from pinforce.world.environments.base import ENVIRONMENTS, Environment
from pinforce.world.trajectories.base import Reference


@ENVIRONMENTS.register("none")
class FreeSpace(Environment):
    """No contact at all: F = 0."""

    title = "free space"

    def __init__(self, p: int) -> None:
        super().__init__(0.0, 0.0, p)

    @classmethod
    def from_params(cls, params: Params, context: EnvironmentContext) -> FreeSpace:
        return cls(context.robot.p)

    def to_params(self) -> dict[str, object]:
        return {}

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        return ops.zeros_like(X)
