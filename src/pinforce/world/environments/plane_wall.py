"""A unilateral spring-damper wall bounded by a plane (a line when p = 2): a table, say."""

from __future__ import annotations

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
from pinforce.world.trajectories.circle3d import plane_basis
from pinforce.world.trajectories.offsets import Shifted

MARGIN = 0.1  # [m] the drawn surface reaches this far beyond the path


@ENVIRONMENTS.register("plane")
class PlaneWall(Environment):
    """Solid on one side of the plane through P with unit normal n; n points out of the solid.

    With penetration δ = nᵀ(P − X) (positive below a table whose n points up) and
    its rate δ̇ = −nᵀẊ:

        F = −n max(0, kₙ δ + b δ̇)   if δ > 0,    F = 0 otherwise,

    F being the force the tool exerts on the wall (into the solid, along −n); the
    robot feels −F, along +n. kₙ = nᵀ(Ke + ΔKe)n is the normal stiffness [N/m] and
    b the normal damping [N·s/m]. With a friction coefficient μ > 0 the tangential
    force of :func:`friction_force` is added; by default the wall only pushes along n.
    The reference is pressed ``depth`` into the solid, along −n (:class:`Shifted`).

    Args:
        point: P (p,) [m], any point of the surface. normal: n (p,), any length.
        Ke, delta_Ke: stiffness and its uncertainty, (p, p), per axis, or a scalar [N/m].
        damping: b [N·s/m] ≥ 0.
        friction: μ ≥ 0. slip_velocity: v_s > 0 [m/s], the regularisation of friction.
        depth: how far into the solid the reference is pressed [m] ≥ 0.
    """

    title = "plane wall"
    PARAMETER_KEYS = SURFACE_NUMBERS
    KEYS = (
        KE,
        DELTA_KE,
        Key(
            "point",
            "vector",
            unit="m",
            doc="a point of the surface, in task coordinates",
            minimum=-100.0,
            maximum=100.0,
        ),
        Key(
            "normal",
            "vector",
            [0.0, 0.0, 1.0],
            doc="normal out of the solid, any length",
            minimum=-1e6,
            maximum=1e6,
        ),
        *surface_keys(depth=0.005),
    )

    def __init__(
        self,
        point: object,
        normal: object,
        Ke: object,
        delta_Ke: object,
        damping: float = 0.0,
        friction: float = 0.0,
        slip_velocity: float = 0.01,
        depth: float = 0.0,
    ) -> None:
        P, n = np.asarray(point, dtype=float), np.asarray(normal, dtype=float)
        if P.ndim != 1 or P.shape != n.shape:
            raise PinforceError(
                f"wall point and normal must be vectors of the same size, got {P.shape} and {n.shape}"
            )
        if not float(np.linalg.norm(n)) > 1e-12:
            raise PinforceError(f"wall normal must be non-zero, got {n.tolist()}")
        if not depth >= 0.0:
            raise PinforceError(f"wall depth must be >= 0, got {depth}")
        self.damping, self.friction, self.slip_velocity = check_surface(damping, friction, slip_velocity)
        super().__init__(Ke, delta_Ke, P.size)
        self.point = P
        self.given_normal = n
        self.unit_normal = n / np.linalg.norm(n)
        self.depth = float(depth)
        self.normal_stiffness = float(self.unit_normal @ self.stiffness @ self.unit_normal)

    @classmethod
    def from_params(cls, params: Params, context: EnvironmentContext) -> PlaneWall:
        p = context.robot.p
        if len(params.point) != p or len(params.normal) != p:
            raise PinforceError(
                f"environment.point and normal need {p} coordinates (the task space's), "
                f"got {len(params.point)} and {len(params.normal)}"
            )
        return cls(
            params.point,
            params.normal,
            params.Ke,
            params.delta_Ke,
            **surface_values(params),
        )

    def to_params(self) -> dict[str, Any]:
        return {
            **super().to_params(),
            "point": self.point.tolist(),
            "normal": self.given_normal.tolist(),
            **surface_values(self),
        }

    def press(self, trajectory: Trajectory) -> Trajectory:
        return Shifted(trajectory, -self.depth * self.unit_normal) if self.depth else trajectory

    def penetration(self, X: np.ndarray) -> np.ndarray:
        """δ = nᵀ(P − X) [m] of points X (N, p); positive inside the solid."""
        return (self.point - np.atleast_2d(X)) @ self.unit_normal

    def normal(self, X: np.ndarray) -> np.ndarray:
        return self.unit_normal

    def surface(self, near: np.ndarray) -> Surface:
        """The part of the surface under the path: a segment (p = 2) or a square (p = 3)."""
        near = np.atleast_2d(near)
        on = near + np.outer(self.penetration(near), self.unit_normal)  # projected onto the surface
        middle = on.mean(axis=0)
        half = 0.6 * float(np.ptp(near, axis=0).max()) + MARGIN
        if self.p == 2:
            along = np.array([-self.unit_normal[1], self.unit_normal[0]])
            return Surface(np.array([middle - half * along, middle + half * along]), np.array([[0, 1]]))
        u, w, _ = plane_basis(self.unit_normal)
        corners = [middle + half * (a * u + b * w) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        return Surface(np.array(corners), np.array([[0, 1, 2], [0, 2, 3]]))

    def expected_force(self, Xd: np.ndarray) -> np.ndarray:
        """nᵀ Ke n × depth, the same at every reference."""
        return np.full(
            len(np.atleast_2d(Xd)), float(self.unit_normal @ self.Ke @ self.unit_normal) * self.depth
        )

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        """F = −n max(0, kₙ δ − b nᵀẊ) + F_t below the plane, δ = nᵀ(P − X) (:func:`wall_force`)."""
        n = self.unit_normal
        depth = ops.dot(self.point - X, n)
        magnitude = self.normal_stiffness * depth - self.damping * ops.dot(n, Xdot)
        return wall_force(depth, magnitude, n, Xdot, self.friction, self.slip_velocity)
