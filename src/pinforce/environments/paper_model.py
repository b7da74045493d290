"""The paper's uncertain force model (7)."""

from __future__ import annotations

import numpy as np

from pinforce.environments.base import Environment
from pinforce.trajectory import Reference


class PaperForceModel(Environment):
    """Force model (7): F = (Ke + ΔKe)(Xd − X).

    With model (1) the robot feels −F = (Ke + ΔKe)(X − Xd): a spring that pushes
    it *away* from Xd, the worst case that condition (10) makes Kp overcome.
    It is the setting of the paper's theorem, not a physical wall: it acts in
    every direction and everywhere, contact or not.
    """

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        return self.stiffness.dot(ref.Xd - X)
