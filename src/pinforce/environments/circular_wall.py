"""A unilateral spring-damper wall shaped as a circle in the task plane."""

from __future__ import annotations

import math

import numpy as np

from pinforce.environments.base import Environment, check_surface, friction_force
from pinforce.errors import PinforceError
from pinforce.trajectory import Reference


class CircularWall(Environment):
    """Solid outside a circle of centre c and radius R; the arm works inside and pushes out.

    With r = |X − c|, the outward normal n = (X − c)/r, penetration δ = r − R
    and its rate δ̇ = nᵀẊ:

        F = n max(0, kₙ δ + b δ̇)   if δ > 0,    F = 0 otherwise,

    where kₙ = nᵀ(Ke + ΔKe)n is the normal stiffness [N/m] and b the normal
    damping [N·s/m]. The wall pushes, never pulls. With a friction coefficient
    μ > 0 the tangential force of :func:`friction_force` is added (none by default).

    Args:
        center: c (2,) [m]. radius: R [m] > 0. damping: b [N·s/m] ≥ 0.
        friction: μ ≥ 0. slip_velocity: v_s > 0 [m/s], the regularisation of friction.
    """

    def __init__(
        self,
        center: object,
        radius: float,
        Ke: object,
        delta_Ke: object,
        damping: float = 0.0,
        friction: float = 0.0,
        slip_velocity: float = 0.01,
    ) -> None:
        super().__init__(Ke, delta_Ke, 2)
        self.center = np.asarray(center, dtype=float)
        if self.center.shape != (2,):
            raise PinforceError(f"wall centre must have 2 coordinates, got shape {self.center.shape}")
        if not radius > 0.0:
            raise PinforceError(f"wall radius must be positive, got {radius}")
        self.radius = float(radius)
        self.damping, self.friction, self.slip_velocity = check_surface(damping, friction, slip_velocity)
        self._zero = np.zeros(2)
        self._c = (float(self.center[0]), float(self.center[1]))
        self._S = tuple(tuple(float(x) for x in row) for row in self.stiffness)

    def penetration(self, X: np.ndarray) -> float:
        """δ = |X − c| − R [m]; positive inside the wall."""
        return math.hypot(X[0] - self.center[0], X[1] - self.center[1]) - self.radius

    def normal_stiffness(self, X: np.ndarray) -> float:
        """kₙ = nᵀ(Ke + ΔKe)n at X [N/m]."""
        d = X - self.center
        n = d / math.hypot(d[0], d[1])
        return float(n @ self.stiffness @ n)

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        """F = n max(0, kₙ δ + b δ̇) (+ friction) inside the wall, 0 outside; in plain floats (hot path)."""
        dx, dy = float(X[0]) - self._c[0], float(X[1]) - self._c[1]
        r = math.hypot(dx, dy)
        depth = r - self.radius
        if depth <= 0.0:
            return self._zero
        nx, ny = dx / r, dy / r
        (s00, s01), (s10, s11) = self._S
        k_normal = nx * (s00 * nx + s01 * ny) + ny * (s10 * nx + s11 * ny)  # nᵀ(Ke + ΔKe)n
        magnitude = k_normal * depth + self.damping * (nx * float(Xdot[0]) + ny * float(Xdot[1]))
        if magnitude <= 0.0:
            return self._zero
        F = np.array([nx * magnitude, ny * magnitude])
        if self.friction:
            F += friction_force(np.array([nx, ny]), Xdot, magnitude, self.friction, self.slip_velocity)
        return F
