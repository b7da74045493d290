"""A unilateral spring-damper wall shaped as a circle in the task plane (p = 2)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pinforce import ops
from pinforce.context import EnvironmentContext
from pinforce.errors import PinforceError
from pinforce.schema import Key, Params
from pinforce.world.environments.base import DELTA_KE, ENVIRONMENTS, KE, Environment, Surface
from pinforce.world.environments.contact import (
    SURFACE_NUMBERS,
    check_surface,
    surface_keys,
    surface_values,
    wall_force,
)
from pinforce.world.trajectories.base import Reference, Trajectory
from pinforce.world.trajectories.offsets import RadialOffset

RING_POINTS = 97  # vertices of the drawn circle


@ENVIRONMENTS.register("wall")
class CircularWall(Environment):
    """Solid outside a circle of centre c and radius R; the arm works inside and pushes out.

    With r = |X − c|, the outward normal n = (X − c)/r, penetration δ = r − R
    and its rate δ̇ = nᵀẊ:

        F = n max(0, kₙ δ + b δ̇)   if δ > 0,    F = 0 otherwise,

    where kₙ = nᵀ(Ke + ΔKe)n is the normal stiffness [N/m] and b the normal
    damping [N·s/m]. The wall pushes, never pulls. With a friction coefficient
    μ > 0 the tangential force of :func:`friction_force` is added (none by default).
    The reference is pressed ``depth`` beyond the surface, radially (:class:`RadialOffset`).

    Args:
        center: c (2,) [m]. radius: R [m] > 0. damping: b [N·s/m] ≥ 0.
        friction: μ ≥ 0. slip_velocity: v_s > 0 [m/s], the regularisation of friction.
        depth: how far beyond the surface the reference is pressed [m] ≥ 0.
    """

    title = "circular wall"
    PARAMETER_KEYS = SURFACE_NUMBERS
    KEYS = (
        KE,
        DELTA_KE,
        Key(
            "center",
            "vector",
            None,
            "m",
            "centre of the circle; default: the trajectory's",
            length=2,
            minimum=-100.0,
            maximum=100.0,
        ),
        Key(
            "radius",
            "number",
            None,
            "m",
            "radius of the surface; default: the trajectory's",
            minimum=0.0,
            exclusive=True,
            maximum=100.0,
        ),
        *surface_keys(depth=0.05),
    )

    def __init__(
        self,
        center: object,
        radius: float,
        Ke: object,
        delta_Ke: object,
        damping: float = 0.0,
        friction: float = 0.0,
        slip_velocity: float = 0.01,
        depth: float = 0.0,
    ) -> None:
        super().__init__(Ke, delta_Ke, 2)
        self.center = np.asarray(center, dtype=float)
        if self.center.shape != (2,):
            raise PinforceError(f"wall centre must have 2 coordinates, got shape {self.center.shape}")
        if not radius > 0.0:
            raise PinforceError(f"wall radius must be positive, got {radius}")
        if not depth >= 0.0:
            raise PinforceError(f"wall depth must be >= 0, got {depth}")
        self.radius = float(radius)
        self.depth = float(depth)
        self.damping, self.friction, self.slip_velocity = check_surface(damping, friction, slip_velocity)

    @classmethod
    def from_params(cls, params: Params, context: EnvironmentContext) -> CircularWall:
        if context.robot.p != 2:
            raise PinforceError(
                "environment 'wall' is the circular wall of a 2-D task space; "
                "use type = 'plane' for a planar wall"
            )
        center, radius = params.center, params.radius
        if center is None or radius is None:
            circle = context.trajectory.circle()
            if circle is None:
                raise PinforceError(
                    "give environment.center and environment.radius: the trajectory "
                    f"'{context.trajectory.title}' lies on no circle to take them from"
                )
            center = circle[0] if center is None else center
            radius = circle[1] if radius is None else radius
        return cls(
            center,
            radius,
            params.Ke,
            params.delta_Ke,
            **surface_values(params),
        )

    def to_params(self) -> dict[str, Any]:
        return {
            **super().to_params(),
            "center": self.center.tolist(),
            "radius": self.radius,
            **surface_values(self),
        }

    def press(self, trajectory: Trajectory) -> Trajectory:
        return RadialOffset(trajectory, self.center, self.depth) if self.depth else trajectory

    def penetration(self, X: np.ndarray) -> np.ndarray:
        """δ = |X − c| − R [m] of points X (N, 2); positive inside the wall."""
        return np.linalg.norm(np.atleast_2d(X) - self.center, axis=1) - self.radius

    def normal(self, X: np.ndarray) -> np.ndarray:
        """−(X − c)/|X − c|: out of the solid is towards the centre."""
        d = X - self.center
        return -(d / max(float(np.linalg.norm(d)), 1e-12))

    def normal_stiffness(self, X: np.ndarray) -> float:
        """kₙ = nᵀ(Ke + ΔKe)n at X [N/m]."""
        d = X - self.center
        n = d / math.hypot(d[0], d[1])
        return float(n @ self.stiffness @ n)

    def surface(self, near: np.ndarray) -> Surface:
        """The whole circle |X − c| = R as a closed polyline."""
        phi = np.linspace(0.0, 2.0 * np.pi, RING_POINTS)
        ring = self.center + self.radius * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        return Surface(ring, np.array([[i, i + 1] for i in range(RING_POINTS - 1)]))

    def expected_force(self, Xd: np.ndarray) -> np.ndarray:
        """nᵀ Ke n × depth, n the outward normal at each reference."""
        d = np.atleast_2d(Xd) - self.center
        n = d / np.linalg.norm(d, axis=1, keepdims=True)
        return np.einsum("ki,ij,kj->k", n, self.Ke, n) * self.depth

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        """F = n max(0, kₙ δ + b nᵀẊ) + F_t beyond the radius, n = (X − c)/|X − c|, δ = |X − c| − R,
        kₙ = nᵀ(Ke + ΔKe)n (:func:`wall_force`, whose normal out of the solid is −n)."""
        d = X - self.center
        r = ops.norm(d)
        n = d / r
        depth = r - self.radius
        magnitude = ops.dot(n, ops.mul(self.stiffness, n)) * depth + self.damping * ops.dot(n, Xdot)
        return wall_force(depth, magnitude, -n, Xdot, self.friction, self.slip_velocity)
