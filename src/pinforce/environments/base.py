"""The environment interface: the contact force F of model (1) from the end-effector state."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from pinforce.gains import as_matrix
from pinforce.trajectory import Reference


class Environment(ABC):
    """Computes F, the force the manipulator exerts on the environment (model (1)).

    The robot feels −F, so model (1) carries −Jᵀ F. Every environment has a
    stiffness Ke + ΔKe (p, p) [N/m]: Ke the nominal value that a designer knows,
    ΔKe the uncertainty that only the simulation knows.
    """

    def __init__(self, Ke: object, delta_Ke: object, p: int) -> None:
        self.Ke = as_matrix("Ke", Ke, p)
        self.delta_Ke = as_matrix("delta_Ke", delta_Ke, p)
        self.stiffness = self.Ke + self.delta_Ke

    @property
    def p(self) -> int:
        return int(self.Ke.shape[0])

    @abstractmethod
    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        """F (p,) [N] at task position X (p,) [m] and velocity Ẋ (p,) [m/s]."""


class FreeSpace(Environment):
    """No contact at all: F = 0."""

    def __init__(self, p: int) -> None:
        super().__init__(0.0, 0.0, p)
        self._zero = np.zeros(p)

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        return self._zero
