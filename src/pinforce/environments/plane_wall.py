"""A unilateral spring-damper wall bounded by a plane (a line when p = 2): a table, say."""

from __future__ import annotations

import numpy as np

from pinforce.environments.base import Environment, check_surface, friction_force
from pinforce.errors import PinforceError
from pinforce.trajectory import Reference


class PlaneWall(Environment):
    """Solid on one side of the plane through P with unit normal n; n points out of the solid.

    With penetration δ = nᵀ(P − X) (positive below a table whose n points up) and
    its rate δ̇ = −nᵀẊ:

        F = −n max(0, kₙ δ + b δ̇)   if δ > 0,    F = 0 otherwise,

    F being the force the tool exerts on the wall (into the solid, along −n); the
    robot feels −F, along +n. kₙ = nᵀ(Ke + ΔKe)n is the normal stiffness [N/m] and
    b the normal damping [N·s/m]. With a friction coefficient μ > 0 the tangential
    force of :func:`friction_force` is added; by default the wall only pushes along n.

    Args:
        point: P (p,) [m], any point of the surface. normal: n (p,), any length.
        Ke, delta_Ke: stiffness and its uncertainty, (p, p), per axis, or a scalar [N/m].
        damping: b [N·s/m] ≥ 0.
        friction: μ ≥ 0. slip_velocity: v_s > 0 [m/s], the regularisation of friction.
    """

    def __init__(
        self,
        point: object,
        normal: object,
        Ke: object,
        delta_Ke: object,
        damping: float = 0.0,
        friction: float = 0.0,
        slip_velocity: float = 0.01,
    ) -> None:
        P, n = np.asarray(point, dtype=float), np.asarray(normal, dtype=float)
        if P.ndim != 1 or P.shape != n.shape:
            raise PinforceError(
                f"wall point and normal must be vectors of the same size, got {P.shape} and {n.shape}"
            )
        if not float(np.linalg.norm(n)) > 1e-12:
            raise PinforceError(f"wall normal must be non-zero, got {n.tolist()}")
        self.damping, self.friction, self.slip_velocity = check_surface(damping, friction, slip_velocity)
        super().__init__(Ke, delta_Ke, P.size)
        self.point = P
        self.normal = n / np.linalg.norm(n)
        self.normal_stiffness = float(self.normal @ self.stiffness @ self.normal)
        self._zero = np.zeros(P.size)

    def penetration(self, X: np.ndarray) -> np.ndarray | float:
        """δ = nᵀ(P − X) [m] for X (p,) or (N, p); positive inside the solid."""
        return (self.point - X) @ self.normal

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        depth = float((self.point - X) @ self.normal)
        if depth <= 0.0:
            return self._zero
        magnitude = self.normal_stiffness * depth - self.damping * float(self.normal @ Xdot)
        if magnitude <= 0.0:
            return self._zero
        F = (-magnitude) * self.normal
        if self.friction:
            F += friction_force(self.normal, Xdot, magnitude, self.friction, self.slip_velocity)
        return F
