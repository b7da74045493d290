"""A straight segment in Rᵖ, rest to rest with the paper's time law."""

from __future__ import annotations

import numpy as np

from pinforce.context import TrajectoryContext
from pinforce.errors import PinforceError, ScenarioError
from pinforce.schema import Key, Params
from pinforce.world.trajectories.base import (
    DURATION,
    TIME_LAW,
    TRAJECTORIES,
    Reference,
    Samples,
    Trajectory,
    time_law_of,
)


@TRAJECTORIES.register("segment")
class Segment(Trajectory):
    """A straight segment from a to b in Rᵖ, rest to rest: Xd = a + (b − a) s(t), s from 0 to 1.

    Args:
        start: a (p,) [m]. end: b (p,) [m]. duration: T [s] > 0.
    """

    title = "segment"
    KEYS = (
        Key(
            "start", "vector", unit="m", doc="first point, in task coordinates", minimum=-100.0, maximum=100.0
        ),
        Key("end", "vector", unit="m", doc="last point, in task coordinates", minimum=-100.0, maximum=100.0),
        DURATION,
        TIME_LAW,
    )

    def __init__(
        self,
        start: np.ndarray | list[float],
        end: np.ndarray | list[float],
        duration: float,
        time_law: str = "cubic",
    ) -> None:
        a, b = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
        if a.ndim != 1 or a.shape != b.shape or a.size == 0:
            raise PinforceError(
                f"a segment's start and end must be points of the same dimension, got {a.shape} and {b.shape}"
            )
        if not duration > 0.0:
            raise PinforceError(f"trajectory duration must be positive, got {duration}")
        self.start, self.end, self.duration = a, b, float(duration)
        self._time_law = time_law_of(time_law)

    @classmethod
    def from_params(cls, params: Params, context: TrajectoryContext) -> Segment:
        robot = context.robot
        for key in ("start", "end"):
            if len(params[key]) != robot.p:
                raise ScenarioError(
                    f"trajectory.{key} has {len(params[key])} coordinates; the task space "
                    f"'{robot.task_axes}' has p = {robot.p}"
                )
        return cls(params.start, params.end, params.duration, params.time_law)

    @property
    def p(self) -> int:
        return int(self.start.size)

    def sample(self, t: float) -> Reference:
        return self._one(t)

    def sample_many(self, t: np.ndarray) -> Samples:
        s, s_dot, s_ddot = self._time_law(t, self.duration, 1.0)
        d = self.end - self.start
        return Samples.of(self.start + s[:, None] * d, s_dot[:, None] * d, s_ddot[:, None] * d, len(t))
