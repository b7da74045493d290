"""Force model (7) whose stiffness steps up once the reference crosses a line: (10) broken mid-run."""

from __future__ import annotations

import numpy as np

from pinforce.context import EnvironmentContext
from pinforce.errors import ScenarioError
from pinforce.matrices import as_matrix
from pinforce.schema import Key, Params
from pinforce.world.environments.base import DELTA_KE, ENVIRONMENTS, KE, Environment
from pinforce.world.trajectories.base import Reference


@ENVIRONMENTS.register("paper-model-step")
class SteppedForceModel(Environment):
    """Force model (7) with a stiffness that steps by S where the reference lies beyond a line:

        F = (Ke + ΔKe + S [nₛᵀ Xd > c]) (Xd − X)

    nₛ a unit vector (``step_normal``), c [m] (``step_offset``). On the paper's half
    circle (start at angle 0, end at 180°) the default nₛ = (−1, 0), c = 0 steps at the
    quarter, t = 0.5 s. It steps on the reference, not on X, so the stiffness is a
    function of time along a given trajectory (the environment is not told the time).
    Condition (10) at build time uses Ke + ΔKe, before the step: a run built to break it halfway.
    """

    title = "force model (7) with a stiffness step"
    passive = False
    KEYS = (
        KE,
        DELTA_KE,
        Key(
            "step_delta_Ke",
            "gain",
            0.0,
            "N/m",
            "S, the stiffness added beyond the line",
            minimum=-1e9,
            maximum=1e9,
        ),
        Key(
            "step_normal",
            "vector",
            [-1.0, 0.0],
            "",
            "nₛ, the line's normal in task coordinates",
            minimum=-1e6,
            maximum=1e6,
        ),
        Key(
            "step_offset",
            "number",
            0.0,
            "m",
            "c: the step applies where nₛᵀ Xd > c",
            minimum=-1e3,
            maximum=1e3,
        ),
    )

    def __init__(
        self, Ke: object, delta_Ke: object, p: int, step: object, normal: object, offset: float
    ) -> None:
        super().__init__(Ke, delta_Ke, p)
        self.step = as_matrix("step_delta_Ke", step, p)
        n = np.asarray(normal, dtype=float)
        if n.shape != (p,) or not np.linalg.norm(n) > 0.0:
            raise ScenarioError(
                f"environment.step_normal must be a non-zero vector of {p} numbers, got {n.tolist()}"
            )
        self.step_normal = n / np.linalg.norm(n)
        self.step_offset = float(offset)
        self.stepped = self.stiffness + self.step
        if float(np.linalg.eigvalsh(0.5 * (self.stepped + self.stepped.T)).min()) < 0.0:
            raise ScenarioError("Ke + delta_Ke + step_delta_Ke must be a stiffness (positive semidefinite)")

    @classmethod
    def from_params(cls, params: Params, context: EnvironmentContext) -> SteppedForceModel:
        p = context.robot.p
        return cls(
            params.Ke, params.delta_Ke, p, params.step_delta_Ke, params.step_normal, params.step_offset
        )

    def stiffness_at(self, X: np.ndarray, ref: Reference) -> np.ndarray:
        return self.stepped if float(self.step_normal.dot(ref.Xd)) > self.step_offset else self.stiffness

    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        return self.stiffness_at(X, ref).dot(ref.Xd - X)

    def to_params(self) -> dict[str, object]:
        return {
            **super().to_params(),
            "step_delta_Ke": self.step.tolist(),
            "step_normal": self.step_normal.tolist(),
            "step_offset": self.step_offset,
        }
