"""The environment interface: the contact force F of model (1) from the end-effector state."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from pinforce.errors import PinforceError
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


def check_surface(damping: float, friction: float, slip_velocity: float) -> tuple[float, float, float]:
    """A wall's damping b ≥ 0, friction μ ≥ 0 and slip velocity v_s > 0 as floats,
    or a :class:`PinforceError` saying which is wrong."""
    if not damping >= 0.0:
        raise PinforceError(f"wall damping must be >= 0, got {damping}")
    if not (math.isfinite(friction) and friction >= 0.0):
        raise PinforceError(f"wall friction coefficient must be >= 0, got {friction}")
    if not (math.isfinite(slip_velocity) and slip_velocity > 0.0):
        raise PinforceError(f"wall slip velocity must be > 0 [m/s], got {slip_velocity}")
    return float(damping), float(friction), float(slip_velocity)


def friction_force(
    n: np.ndarray, Xdot: np.ndarray, normal_force: float, friction: float, slip_velocity: float
) -> np.ndarray:
    """Regularised Coulomb friction that the tool exerts on a wall, along its sliding velocity:

        F_t = μ f_n v_t / √(|v_t|² + v_s²),   v_t = (I − n nᵀ) Ẋ

    with f_n ≥ 0 the normal force [N] and n the wall's unit normal. |F_t| → μ f_n once
    |v_t| ≫ v_s; the robot feels −F_t, against its motion, so friction only dissipates.
    """
    v_t = Xdot - float(n @ Xdot) * n
    return (friction * normal_force / math.sqrt(float(v_t @ v_t) + slip_velocity**2)) * v_t
