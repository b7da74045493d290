"""A circle in any plane of R³ (p = 3), with the paper's time law s(t) = 3τ² − 2τ³ (rest to rest)."""

from __future__ import annotations

import math

import numpy as np

from pinforce.context import TrajectoryContext
from pinforce.errors import PinforceError
from pinforce.schema import Key, Params
from pinforce.world.trajectories.base import (
    DURATION,
    START_ANGLE,
    SWEEP,
    TIME_LAW,
    TRAJECTORIES,
    Plane,
    Reference,
    Samples,
    Trajectory,
    check_circle,
    check_dimension,
    time_law_of,
)


def plane_basis(normal: np.ndarray | list[float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A right-handed orthonormal frame (u, w, n) of R³ with n along ``normal``.

    u is the world axis (x, then y, then z) least aligned with n, projected onto
    the plane; w = n × u. For a horizontal plane (n = z) this gives u = x, w = y.
    """
    n = np.asarray(normal, dtype=float)
    if n.shape != (3,) or not np.all(np.isfinite(n)) or float(np.linalg.norm(n)) < 1e-12:
        raise PinforceError(f"a plane normal must be a non-zero 3-vector, got {np.asarray(normal).tolist()}")
    n = n / np.linalg.norm(n)
    axis = np.eye(3)[int(np.argmin(np.abs(n)))]
    u = axis - (axis @ n) * n
    u /= np.linalg.norm(u)
    return u, np.cross(n, u), n


@TRAJECTORIES.register("circle3d")
class Circle3D(Trajectory):
    """An arc of a circle of centre c and radius r in the plane through c with normal n.

    Xd = c + r (cos φ u + sin φ w),  φ = θ0 + s(t),  s from the paper's time law
    scaled to the sweep; (u, w, n) from :func:`plane_basis`, so θ0 is measured from u
    towards w. Ẋd = r ṡ (−sin φ u + cos φ w), Ẍd = r s̈ (−sin φ u + cos φ w) − r ṡ² (cos φ u + sin φ w).

    Args:
        center: c (3,) [m]. normal: n (3,), any length. radius: r [m] > 0.
        start_angle: θ0 [rad]. sweep: total angle [rad] (2π: a full circle).
        duration: T [s] > 0.
    """

    title = "circle in 3-D"
    KEYS = (
        Key(
            "center",
            "vector",
            unit="m",
            doc="centre of the circle, in task coordinates",
            length=3,
            minimum=-100.0,
            maximum=100.0,
        ),
        Key(
            "normal",
            "vector",
            [0.0, 0.0, 1.0],
            doc="normal of the circle's plane, any length",
            length=3,
            minimum=-1e6,
            maximum=1e6,
        ),
        Key(
            "radius",
            "number",
            unit="m",
            doc="radius of the circle",
            minimum=0.0,
            exclusive=True,
            maximum=100.0,
        ),
        START_ANGLE,
        SWEEP,
        DURATION,
        TIME_LAW,
    )

    def __init__(
        self,
        center: np.ndarray | list[float],
        normal: np.ndarray | list[float],
        radius: float,
        start_angle: float = 0.0,
        sweep: float = 2.0 * math.pi,
        duration: float = 1.0,
        time_law: str = "cubic",
    ) -> None:
        c = np.asarray(center, dtype=float)
        if c.shape != (3,):
            raise PinforceError(f"a 3-D circle's centre must have 3 coordinates, got shape {c.shape}")
        check_circle(radius, duration)
        self.center = c
        self.u, self.w, self.normal = plane_basis(normal)
        self.radius = float(radius)
        self.start_angle = float(start_angle)
        self.sweep = float(sweep)
        self.duration = float(duration)
        self._time_law = time_law_of(time_law)

    @classmethod
    def from_params(cls, params: Params, context: TrajectoryContext) -> Circle3D:
        check_dimension("circle3d", 3, context, "; use type = 'circle'" if context.robot.p == 2 else "")
        return cls(
            params.center,
            params.normal,
            params.radius,
            math.radians(params.start_angle_deg),
            math.radians(params.sweep_deg),
            params.duration,
            params.time_law,
        )

    @property
    def p(self) -> int:
        return 3

    def circle(self) -> tuple[np.ndarray, float]:
        return self.center, self.radius

    def plane(self) -> Plane:
        return Plane(self.center, self.u, self.w, self.normal)

    def sample(self, t: float) -> Reference:
        return self._one(t)

    def sample_many(self, t: np.ndarray) -> Samples:
        s, s_dot, s_ddot = self._time_law(t, self.duration, self.sweep)
        phi = (self.start_angle + s)[:, None]
        radial = np.cos(phi) * self.u + np.sin(phi) * self.w  # (N, 3)
        tangent = -np.sin(phi) * self.u + np.cos(phi) * self.w
        r = self.radius
        return Samples.of(
            self.center + r * radial,
            (r * s_dot)[:, None] * tangent,
            (r * s_ddot)[:, None] * tangent - (r * s_dot**2)[:, None] * radial,
            len(t),
        )

    def in_plane(self, X: np.ndarray) -> np.ndarray:
        """Coordinates of points X (N, 3) [m] in the plane's axes (u, w) about the centre, (N, 2)."""
        d = np.atleast_2d(X) - self.center
        return np.stack([d @ self.u, d @ self.w], axis=1)
