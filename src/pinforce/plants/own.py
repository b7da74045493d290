"""pinforce's own plant: Pinocchio's forward dynamics of model (1), the environment's force model,
and pinforce's fixed-step integrators, the command held over each control period.

One control period of ``m = period / dt`` steps, each step of the scenario's integrator on

    q̈ = ABA(q, q̇, U − Jᵀ F(X, Ẋ)),   U held,   F from the environment,

which is what :func:`pinforce.simulation.simulate.simulate` integrates with a control period.
A scenario whose ``[plant]`` is this one (the default) runs through ``simulate`` itself, bit for
bit the runs before the plant seam; this class is the same plant behind the seam, for the sampled
driver (:mod:`pinforce.plants.drive`), whose tests compare the two.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from pinforce.control.base import Controller, ControlOutput
from pinforce.errors import PinforceError
from pinforce.plants.base import PLANTS, Measurement, Plant
from pinforce.robot.model import KinematicState, Robot
from pinforce.schema import Params
from pinforce.simulation.integrators import STEPPERS
from pinforce.simulation.loop import ClosedLoop
from pinforce.simulation.simulate import steps_of
from pinforce.world.environments.base import Environment
from pinforce.world.trajectories.base import Reference, Trajectory

if TYPE_CHECKING:
    from pinforce.context import PlantContext


class HeldCommand(Controller):
    """The plant's side of the loop: it only ever applies a held command, it computes none."""

    title = "held command"

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        raise PinforceError("a plant applies the command it is given; it computes none")


@PLANTS.register("pinforce")
class PinforcePlant(Plant):
    """Model (1) by Pinocchio's ABA against the environment's force model, stepped by the scenario's
    integrator (``"rk4"`` or ``"euler"``) at ``dt`` [s]; F is the environment's (no measurement)."""

    title = "pinforce (Pinocchio dynamics, the environment's force model)"

    def __init__(
        self, robot: Robot, environment: Environment, trajectory: Trajectory, dt: float, integrator: str
    ) -> None:
        if integrator not in STEPPERS:
            raise PinforceError(f"unknown integrator '{integrator}'; choose one of {', '.join(STEPPERS)}")
        self.loop = ClosedLoop(robot, HeldCommand(), environment, trajectory)
        self.dt = dt
        self.stepper = STEPPERS[integrator]
        self.k = 0  # steps of dt taken: t = k dt, as simulate computes it
        self.q, self.v = np.zeros(robot.model.nq), np.zeros(robot.n)

    @classmethod
    def from_params(cls, params: Params, context: PlantContext) -> PinforcePlant:
        sim = context.simulation
        return cls(context.robot, context.environment, context.trajectory, sim.dt, sim.integrator)

    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        self.k = 0
        self.q, self.v = np.array(q0, dtype=float), np.array(v0, dtype=float)
        return Measurement(0.0, self.q.copy(), self.v.copy())

    def step(self, U: np.ndarray, period: float) -> Measurement:
        held = ControlOutput(np.asarray(U, dtype=float))
        q, v, dt, loop = self.q, self.v, self.dt, self.loop
        for _ in range(steps_of(period, dt, "control period")):
            t = self.k * dt
            first = loop.evaluate(t, q, v, held)
            q, v = self.stepper(loop, t, q, v, dt, first, held, None)
            self.k += 1
        self.q, self.v = q, v
        return Measurement(self.k * dt, q.copy(), v.copy())
