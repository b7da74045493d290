"""The paper's trajectory: an arc of a circle in a task plane (p = 2)."""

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
    Reference,
    Samples,
    Trajectory,
    check_circle,
    check_dimension,
    time_law_of,
)


@TRAJECTORIES.register("circle")
class CircleArc(Trajectory):
    """An arc of a circle in a task plane, traversed with the paper's time law.

    Xd = c + r (cos(θ0 + s), sin(θ0 + s)) in the task axes (p = 2); Section 4 is
    c = 0, r = 0.76 m, θ0 = 0, sweep = π, duration = 1 s.

    Args:
        center: circle centre c, shape (2,) [m].
        radius: r [m] > 0.
        start_angle: θ0 [rad], measured from the first task axis towards the second.
        sweep: total angle swept [rad] (π for the paper's half circle).
        duration: time T of the motion [s] > 0.
    """

    title = "circle"
    KEYS = (
        Key(
            "center",
            "vector",
            [0.0, 0.0],
            "m",
            "centre of the circle, in task coordinates",
            length=2,
            minimum=-100.0,
            maximum=100.0,
        ),
        Key(
            "radius", "number", 0.76, "m", "radius of the circle", minimum=0.0, exclusive=True, maximum=100.0
        ),
        START_ANGLE,
        SWEEP,
        DURATION,
        TIME_LAW,
    )

    def __init__(
        self,
        center: np.ndarray | list[float] = (0.0, 0.0),  # type: ignore[assignment]
        radius: float = 0.76,
        start_angle: float = 0.0,
        sweep: float = math.pi,
        duration: float = 1.0,
        time_law: str = "cubic",
    ) -> None:
        center = np.asarray(center, dtype=float)
        if center.shape != (2,):
            raise PinforceError(f"circle centre must have 2 coordinates, got shape {center.shape}")
        check_circle(radius, duration)
        self.center = center
        self.radius = float(radius)
        self.start_angle = float(start_angle)
        self.sweep = float(sweep)
        self.duration = float(duration)
        self._time_law = time_law_of(time_law)

    @classmethod
    def from_params(cls, params: Params, context: TrajectoryContext) -> CircleArc:
        check_dimension("circle", 2, context, "; use type = 'circle3d'" if context.robot.p == 3 else "")
        return cls(
            params.center,
            params.radius,
            math.radians(params.start_angle_deg),
            math.radians(params.sweep_deg),
            params.duration,
            params.time_law,
        )

    @property
    def p(self) -> int:
        return 2

    def circle(self) -> tuple[np.ndarray, float]:
        return self.center, self.radius

    def sample(self, t: float) -> Reference:
        return self._one(t)

    def sample_many(self, t: np.ndarray) -> Samples:
        """Xd = c + r u(φ), Ẋd = r ṡ u'(φ), Ẍd = r s̈ u'(φ) − r ṡ² u(φ), φ = θ0 + s(t)."""
        s, s_dot, s_ddot = self._time_law(t, self.duration, self.sweep)
        phi = self.start_angle + s
        u = np.stack([np.cos(phi), np.sin(phi)], axis=1)  # (N, 2)
        u_prime = np.stack([-u[:, 1], u[:, 0]], axis=1)
        r = self.radius
        return Samples.of(
            self.center + r * u,
            (r * s_dot)[:, None] * u_prime,
            (r * s_ddot)[:, None] * u_prime - (r * s_dot**2)[:, None] * u,
            len(t),
        )
