"""A fixed target: regulation, the setting of the paper's proof."""

from __future__ import annotations

import numpy as np

from pinforce.context import TrajectoryContext
from pinforce.errors import PinforceError
from pinforce.schema import Key, Params
from pinforce.world.trajectories.base import TRAJECTORIES, Reference, Samples, Trajectory


@TRAJECTORIES.register("point")
class FixedPoint(Trajectory):
    """A constant target Xd (regulation), Ẋd = Ẍd = 0: the setting of the proof (17)-(24)."""

    title = "fixed point"
    KEYS = (
        Key(
            "position",
            "vector",
            doc="the target Xd, in task coordinates",
            unit="m",
            minimum=-100.0,
            maximum=100.0,
        ),
    )

    def __init__(self, Xd: np.ndarray | list[float]) -> None:
        self.Xd = np.asarray(Xd, dtype=float).copy()
        if self.Xd.ndim != 1 or self.Xd.size == 0:
            raise PinforceError(f"a fixed target must be a point, got shape {self.Xd.shape}")
        self._zero = np.zeros_like(self.Xd)

    @classmethod
    def from_params(cls, params: Params, context: TrajectoryContext) -> FixedPoint:
        if len(params.position) != context.robot.p:
            raise PinforceError(
                f"trajectory.position has {len(params.position)} coordinates; the task space "
                f"'{context.robot.task_axes}' has p = {context.robot.p}"
            )
        return cls(params.position)

    @property
    def p(self) -> int:
        return len(self.Xd)

    def sample(self, t: float) -> Reference:
        return Reference(self.Xd, self._zero, self._zero)

    def sample_many(self, t: np.ndarray) -> Samples:
        return Samples.of(self.Xd, self._zero, self._zero, len(t))
