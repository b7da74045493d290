"""What a type's ``from_params`` may use: the parts of the run built before it.

A run is built in the order of the data flow: the robot, then the trajectory,
then the environment (which may take its geometry from the trajectory, and
press the reference into itself), then the controller (which may use the
environment as its force sensor, and its own model of the robot), then the plant (where the
torques go, :mod:`pinforce.plants`). Each kind's
``from_params`` gets the context of its stage.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from pinforce.robot.model import Robot
    from pinforce.schema import Params
    from pinforce.world.environments.base import Environment
    from pinforce.world.trajectories.base import Trajectory


@dataclass(frozen=True)
class TrajectoryContext:
    """robot: the plant (``robot.p`` is the task dimension); folder: the scenario's folder."""

    robot: Robot
    folder: Path


@dataclass(frozen=True)
class EnvironmentContext(TrajectoryContext):
    """trajectory: the trajectory as the scenario gives it, before the environment presses it."""

    trajectory: Trajectory


@dataclass(frozen=True)
class ControllerContext(EnvironmentContext):
    """environment: the environment (a force sensor's model); model: the controller's own
    model of the robot, a copy with its own data and its masses scaled if the scenario has
    model error; q0: the start configuration (nq,) [rad]. ``trajectory`` is the pressed one."""

    environment: Environment
    model: Robot
    q0: np.ndarray


@dataclass(frozen=True)
class PlantContext(ControllerContext):
    """simulation: the checked [simulation] table (``dt`` [s], ``integrator``, ``control_period``
    [s], ``duration`` [s]), which a simulated plant steps by."""

    simulation: Params
