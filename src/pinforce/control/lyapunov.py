"""The Lyapunov function (17) of the paper and its derivative (24)."""

from __future__ import annotations

import numpy as np

from pinforce.control.gains import padded
from pinforce.world.environments.base import Environment


class Lyapunov:
    """V (17) and V̇ (24) for law (8) under force model (7).

        V = ½ q̇ᵀ M q̇ + ½ Yᵀ K1 Y,    Y = X − Xd,   K1 = Kp − Ke − ΔKe      (17)
        V̇ = −Ẏᵀ Kv Ẏ − K |σ| ẎᵀẎ                                        (24)

    (24) holds exactly for a fixed target (Ẋd = 0) under model (7); in tracking,
    or against a wall, V is still recorded but is no Lyapunov function.

    On a pose task Y has the rotation rows too, Y_R = −log(R_d Rᵀ)_r, and K1 there is the
    rotation block of Kp (no environment stiffness acts on it). ½ Y_RᵀKp_R Y_R is then the
    potential of the law's torque Jωᵀ Kp_R e_R exactly when Kp_R is a multiple of the
    identity (d/dt ½|e_R|² = −e_Rᵀω at a fixed R_d): V̇ ≤ 0 at a fixed pose holds for
    such gains (docs/pose.md).

    Args:
        Kp, Kv: (p, p) gains of law (8) [N/m], [N·s/m]. K: its robust gain (0 for PD).
        environment: gives Ke and ΔKe.
    """

    def __init__(self, Kp: np.ndarray, Kv: np.ndarray, K: float, environment: Environment) -> None:
        size = Kp.shape[0]
        self.K1 = Kp - padded(environment.Ke, size) - padded(environment.delta_Ke, size)
        self.Kv = Kv
        self.K = K

    def value(self, kinetic_energy: float, Y: np.ndarray) -> float:
        """V (17) [J] from T = ½ q̇ᵀ M q̇ [J] and Y (p,) [m]."""
        return kinetic_energy + 0.5 * float(Y.dot(self.K1).dot(Y))

    def values(self, kinetic_energy: np.ndarray, Y: np.ndarray) -> np.ndarray:
        """V (17) [J] at N samples, from T (N,) [J] and Y (N, p) [m]; (Y K1)·Y row by row costs half of
        one three-operand einsum."""
        return kinetic_energy + 0.5 * np.einsum("ij,ij->i", Y.dot(self.K1), Y)

    def rate(self, Y_dot: np.ndarray, sigma: float) -> float:
        """V̇ (24) [W] from Ẏ = Ẋ − Ẋd (p,) [m/s] and σ (9)."""
        return -float(Y_dot @ self.Kv @ Y_dot) - self.K * abs(sigma) * float(Y_dot @ Y_dot)
