"""The plant seam: a plant applies the command U for one control period and reports what it measures.

The loop that drives a plant (one control period at a time) is, per period k:

    state_k = the law's kinematics at the measured (q_k, q̇_k);  U_k = law(state_k, Xd(t_k))
    measurement_{k+1} = plant.step(U_k, period)                  (U held over the period)

so the law never knows which plant it acts on. A plant type declares the keys of its
``[plant]`` table (``KEYS``), a ``title``, ``from_params(params, context)``, and registers
itself with ``@PLANTS.register("name")``; ``pinforce types`` lists them.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np

from pinforce.errors import PinforceError
from pinforce.registry import Registry
from pinforce.schema import Key, Params

if TYPE_CHECKING:
    from pinforce.context import PlantContext


LAW = Key(
    "law",
    "string",
    "python",
    doc="the law the driver calls once per control period: python (its compute), compiled (native code) "
    "or auto (compiled where the law has a form, else python)",
    choices=("python", "compiled", "auto"),
)


class Measurement(NamedTuple):
    """What a plant reports after a step: time t [s], q (nq,) [rad], q̇ (n,) [rad/s], and the contact
    force F (p,) [N] the tool exerts, in task coordinates, where the plant measures one (else None:
    the loop then records the environment's model of it)."""

    t: float
    q: np.ndarray
    v: np.ndarray
    F: np.ndarray | None = None


class PlantDiverged(PinforceError):
    """The plant's own state broke down in a step (a simulator's accelerations became non-finite, say):
    the run diverged there, and its driver keeps the samples before it."""


class Plant(ABC):
    """Applies joint torques and measures the arm; one instance per run (:meth:`close` ends it)."""

    KEYS: ClassVar[tuple[Key, ...]] = ()
    title: ClassVar[str] = "plant"
    type_name: ClassVar[str] = ""  # set by the registry
    supervised: ClassVar[bool] = False  # a robot's: its supervisor is handed every command, one that is
    # no command (NaN, inf) too, and stops the run itself (SupervisorStop, exit status 4)

    @classmethod
    def from_params(cls, params: Params, context: PlantContext) -> Plant:
        """Build from the checked ``[plant]`` table and the run built so far."""
        raise NotImplementedError(f"{cls.__name__} does not define from_params")

    @classmethod
    def check_params(cls, params: Params) -> None:
        """Checks across keys of the table, at load time (raise ScenarioError); none by default."""

    @abstractmethod
    def start(self, q0: np.ndarray, v0: np.ndarray) -> Measurement:
        """Put the plant at (q0, q̇0) (a simulator) or check it is there (a robot); the first measurement."""

    @abstractmethod
    def step(self, U: np.ndarray, period: float) -> Measurement:
        """Apply U (n,) [N·m] held for ``period`` [s]; the measurement at the period's end."""

    @property
    def integrator(self) -> str:
        """How the plant steps, for the summary's ``integrator``: its type name unless it says more."""
        return self.type_name

    def write(self, out: Path) -> None:
        """Write the plant's own files of the run into the folder ``out`` (each atomically, each named in
        :data:`pinforce.scenario.folder.RUN_FILES`); none by default."""

    def describe(self) -> dict[str, Any]:
        """What summary.json records of the plant beside its name (``plant``); nothing by default."""
        return {}

    def close(self) -> None:
        """Release what the plant holds (a connection, a model); called once, also after an error."""


PLANTS: Registry[Plant] = Registry("plant", Plant, "pinforce.plants", "pinforce.plants")
