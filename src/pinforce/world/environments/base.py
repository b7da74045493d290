"""The environment interface: the contact force F of model (1) from the end-effector state, and its registry.

An environment type declares the keys of its ``[environment]`` table (``KEYS``), a
``title`` and ``from_params(params, context)``, and registers itself with
``@ENVIRONMENTS.register("name")``. It owns its geometry: the figures, the scene,
the metrics and the saved run ask it what to draw (:meth:`Environment.surface`,
:meth:`Environment.penetration`), the force a designer expects
(:meth:`Environment.expected_force`), how it presses the reference
(:meth:`Environment.press`) and how to rebuild it (:meth:`Environment.to_params`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, TypeVar

import numpy as np

from pinforce.errors import PinforceError
from pinforce.matrices import as_matrix
from pinforce.parameters import Models, parameters, with_parameters
from pinforce.registry import Registry
from pinforce.schema import Key, Params
from pinforce.world.trajectories.base import Reference, Trajectory

if TYPE_CHECKING:
    from pinforce.context import EnvironmentContext

KE = Key("Ke", "gain", 0.0, "N/m", "nominal stiffness, known to the designer", minimum=0.0, maximum=1e9)
DELTA_KE = Key(
    "delta_Ke",
    "gain",
    0.0,
    "N/m",
    "stiffness uncertainty ΔKe, known only to the simulation",
    minimum=-1e9,
    maximum=1e9,
)


E = TypeVar("E", bound="Environment")


class Surface(NamedTuple):
    """An environment's surface for drawing, in task coordinates.

    vertices (m, p) [m]; faces (f, p) vertex indices: segments when p = 2 (the
    viewer sweeps them across the task plane), triangles when p = 3.
    """

    vertices: np.ndarray
    faces: np.ndarray

    def to_json(self) -> dict[str, Any]:
        return {"vertices": self.vertices.tolist(), "faces": self.faces.tolist()}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Surface:
        return cls(np.asarray(data["vertices"], dtype=float), np.asarray(data["faces"], dtype=int))


class Environment(ABC):
    """Computes F, the force the manipulator exerts on the environment (model (1)).

    The robot feels −F, so model (1) carries −Jᵀ F. Every environment has a
    stiffness Ke + ΔKe (p, p) [N/m]: Ke the nominal value that a designer knows,
    ΔKe the uncertainty that only the simulation knows. ``passive`` says whether it
    can only store and dissipate energy (a wall), or may supply it (model (7)).
    """

    KEYS: ClassVar[tuple[Key, ...]] = ()
    title: ClassVar[str] = "environment"
    type_name: ClassVar[str] = ""  # set by the registry
    passive: ClassVar[bool] = True

    def __init__(self, Ke: object, delta_Ke: object, p: int) -> None:
        self.Ke = as_matrix("Ke", Ke, p)
        self.delta_Ke = as_matrix("delta_Ke", delta_Ke, p)
        self.stiffness = self.Ke + self.delta_Ke
        if float(np.linalg.eigvalsh(0.5 * (self.stiffness + self.stiffness.T)).min()) < 0.0:
            raise PinforceError(
                f"Ke + delta_Ke must be a stiffness (positive semidefinite), got {self.stiffness.tolist()} "
                "N/m; a negative delta_Ke may not exceed Ke"
            )

    @classmethod
    def from_params(cls, params: Params, context: EnvironmentContext) -> Environment:
        """Build from the checked table and the trajectory; every registered type defines it."""
        raise NotImplementedError(f"{cls.__name__} does not define from_params")

    @classmethod
    def check_params(cls, params: Params) -> None:
        """Checks across keys of the table, at load time (raise ScenarioError); none by default."""

    @property
    def p(self) -> int:
        return int(self.Ke.shape[0])

    @abstractmethod
    def compute_force(self, X: np.ndarray, Xdot: np.ndarray, ref: Reference) -> np.ndarray:
        """F (p,) [N] at task position X (p,) [m] and velocity Ẋ (p,) [m/s]. Written with numpy's
        operators and :mod:`pinforce.ops`, it also runs on CasADi symbols (the compiled backend)."""

    PARAMETER_KEYS: ClassVar[tuple[str, ...]] = ()
    """The keys of its table that change only its parameters (:mod:`pinforce.parameters`), not the
    reference it presses nor its structure: a sweep over them reuses one compiled code."""

    @classmethod
    def parameter_keys(cls) -> tuple[str, ...]:
        return cls.PARAMETER_KEYS

    def parameters(self) -> dict[str, np.ndarray]:
        """Its numbers by name (:func:`pinforce.parameters.parameters`)."""
        return parameters(self)

    def with_parameters(self: E, values: Mapping[str, Any], models: Models | None = None) -> E:
        """A copy with these numbers (or symbols) in place of its own."""
        return with_parameters(self, values, models)

    def stiffness_at(self, X: np.ndarray, ref: Reference) -> np.ndarray:
        """The true stiffness Ke + ΔKe (p, p) [N/m] acting at X (p,) [m] and the reference; the
        constant :attr:`stiffness` unless the environment varies (for monitors to compare against)."""
        return self.stiffness

    def to_params(self) -> dict[str, Any]:
        """The table that rebuilds this environment with ``from_params``, every value explicit."""
        return {"Ke": self.Ke.tolist(), "delta_Ke": self.delta_Ke.tolist()}

    def press(self, trajectory: Trajectory) -> Trajectory:
        """The reference the run tracks: the trajectory as given, or moved into the surface."""
        return trajectory

    def penetration(self, X: np.ndarray) -> np.ndarray | None:
        """Signed depth inside the solid (N,) [m] of points X (N, p), positive inside; None
        for an environment without a surface."""
        return None

    def normal(self, X: np.ndarray) -> np.ndarray | None:
        """The unit normal (p,) out of the solid, at the surface point nearest X (p,) [m];
        None for an environment without a surface."""
        return None

    def surface(self, near: np.ndarray) -> Surface | None:
        """The surface to draw around points ``near`` (k, p) [m] (the path); None if there is none."""
        return None

    def expected_force(self, Xd: np.ndarray) -> np.ndarray | None:
        """The normal force (N,) [N] a designer who knows only Ke expects at the references Xd (N, p):
        nᵀ Ke n × depth for a wall; None where the environment has no surface."""
        return None


ENVIRONMENTS: Registry[Environment] = Registry(
    "environment", Environment, "pinforce.environments", "pinforce.world.environments"
)
