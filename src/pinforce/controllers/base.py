"""The controller interface: a command U from the robot's state and the reference."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import NamedTuple

import numpy as np

from pinforce.robot import KinematicState
from pinforce.trajectory import Reference


class ControlOutput(NamedTuple):
    """A joint command with the terms it is made of, for plots and checks.

    U = U_pd + U_robust + G, each of shape (n,) [N·m]; sigma is the sliding
    variable (9) (0 for controllers that have none).
    """

    U: np.ndarray
    U_pd: np.ndarray
    U_robust: np.ndarray
    G: np.ndarray
    sigma: float


class Controller(ABC):
    """Computes joint torques U from a kinematic state and a reference sample."""

    @abstractmethod
    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        """The command at this state; must not keep references to the state's arrays."""
