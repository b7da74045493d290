"""The controller interface: a command U from the robot's state and the reference, with named terms.

A controller type declares, in its own module:

- ``KEYS``: the keys of its ``[controller]`` table (:class:`~pinforce.schema.Key`);
- ``title``: what it is, for figures and summaries (``"law (8)"``);
- ``TERMS``: the terms and diagnostics it returns beside U, each with a name and a unit;
- ``from_params(params, context)``: how it is built from its checked table;
- ``preconditions(environment)``: the stability conditions it needs (law (8): condition (10));
- optionally ``linear_part()``: what the step-size preflight linearises, if not the law itself;

and registers itself with ``@CONTROLLERS.register("name")``. The loop, the
recorder, the figures and the summaries ask it for these; none tests its type.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple, TypeVar

import numpy as np

from pinforce.parameters import Models, parameters, with_parameters
from pinforce.registry import Registry
from pinforce.robot.model import KinematicState
from pinforce.schema import Key, Params
from pinforce.world.trajectories.base import Reference

if TYPE_CHECKING:
    from pinforce.context import ControllerContext
    from pinforce.control.lyapunov import Lyapunov
    from pinforce.world.environments.base import Environment

C = TypeVar("C", bound="Controller")
SIZES = ("n", "p", "task", "1")  # a term per joint, per position axis, per task row, or a scalar


class Term(NamedTuple):
    """A term or diagnostic a controller computes beside U: its name (an array of the run's
    ``trajectory.npz``), unit, a one-line doc, and its size: ``"n"`` (per joint),
    ``"p"`` (per position axis), ``"task"`` (per task row, p + r: a pose task's rotation
    rows too) or ``"1"`` (a scalar)."""

    name: str
    unit: str
    doc: str
    size: str = "n"


class ControlOutput(NamedTuple):
    """A joint command U (n,) [N·m] and the values of the controller's :attr:`Controller.terms`,
    in their order (arrays of shape (n,) or (p,), or floats)."""

    U: np.ndarray
    terms: tuple[Any, ...] = ()


class Precondition(NamedTuple):
    """The outcome of a stability condition a law declares, e.g. condition (10).

    ``margin`` is the smallest eigenvalue of the matrix that must be positive
    definite [``unit``]; ``eigenvalues`` all of them, ascending.
    """

    key: str  # summary key, e.g. "condition_10"
    title: str  # e.g. "condition (10)"
    holds: bool
    margin: float
    eigenvalues: np.ndarray
    detail: str  # what is tested, with the numbers
    hint: str  # how to make it hold
    extra: tuple[tuple[str, float | None], ...] = ()  # more summary fields, e.g. (10)'s per block

    def describe(self) -> str:
        """One line for messages and logs."""
        return f"{self.title} {'holds' if self.holds else 'is broken'}: {self.detail}"

    def summary(self) -> dict[str, Any]:
        return {
            "holds": self.holds,
            "margin": self.margin,
            "eigenvalues": self.eigenvalues.tolist(),
            **dict(self.extra),
        }


class Controller(ABC):
    """Computes joint torques U from a kinematic state and a reference sample."""

    KEYS: ClassVar[tuple[Key, ...]] = ()
    TERMS: ClassVar[tuple[Term, ...]] = ()
    title: ClassVar[str] = "controller"
    type_name: ClassVar[str] = ""  # set by the registry
    STATE: ClassVar[tuple[str, ...]] = ()
    """The attributes that one call of :meth:`compute` leaves for the next (its state across calls,
    :func:`pinforce.parameters.states`); none: a function of the state and the reference alone."""
    PARAMETER_KEYS: ClassVar[tuple[str, ...] | None] = None
    """The keys of its table that change only its parameters (:mod:`pinforce.parameters`), so that a
    sweep over them reuses one compiled code; None: its keys of kind "number" and "gain"."""

    @classmethod
    def from_params(cls, params: Params, context: ControllerContext) -> Controller:
        """Build from the checked table and what is built before it; every registered type defines it."""
        raise NotImplementedError(f"{cls.__name__} does not define from_params")

    @classmethod
    def check_params(cls, params: Params) -> None:
        """Checks across keys of the table, at load time (raise ScenarioError); none by default."""

    @property
    def terms(self) -> tuple[Term, ...]:
        """The terms of :attr:`ControlOutput.terms`, in order."""
        return self.TERMS

    @property
    def label(self) -> str:
        """What runs, for titles: the law, with what wraps it."""
        return self.title

    def preconditions(self, environment: Environment) -> list[Precondition]:
        """The stability conditions this law needs against ``environment``; none by default."""
        return []

    def lyapunov(self, environment: Environment) -> Lyapunov | None:
        """A Lyapunov function to record along the run, if the law has one; None by default."""
        return None

    def force_target(self) -> float | None:
        """The normal force [N] this law regulates to, if it regulates one; None by default."""
        return None

    def linear_part(self) -> Controller:
        """The law the step-size preflight linearises (:mod:`pinforce.scenario.preflight`): the law
        itself by default. A law with a bounded switching term returns the law without it: a
        bounded term can make the loop chatter but not diverge, and its slope inside a thin
        boundary layer would stand for a stiffness it does not have."""
        return self

    def torque_limits(self) -> np.ndarray | None:
        """The actuator limits (n,) [N·m] the command is clipped to, if any."""
        return None

    @classmethod
    def parameter_keys(cls) -> tuple[str, ...]:
        """:attr:`PARAMETER_KEYS`, or its keys of kind "number" and "gain" if it declares none."""
        if cls.PARAMETER_KEYS is not None:
            return cls.PARAMETER_KEYS
        return tuple(key.name for key in cls.KEYS if key.kind in ("number", "gain"))

    def parameters(self) -> dict[str, np.ndarray]:
        """Its numbers by name (:func:`pinforce.parameters.parameters`)."""
        return parameters(self)

    def with_parameters(self: C, values: Mapping[str, Any], models: Models | None = None) -> C:
        """A copy with these numbers (or symbols) in place of its own (:mod:`pinforce.parameters`)."""
        return with_parameters(self, values, models)

    @abstractmethod
    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        """The command at this state; must not keep references to the state's arrays. Written with
        numpy's operators and :mod:`pinforce.ops`, it also runs on CasADi symbols (the compiled
        backend: docs/extending.md)."""


class ControllerDecorator(Controller):
    """A controller wrapped around another one (model error, noise, delay, saturation, posture).

    It answers every question by asking the controller inside; subclasses change
    :meth:`compute` and whatever they add.
    """

    def __init__(self, inner: Controller) -> None:
        self.inner = inner

    @property
    def terms(self) -> tuple[Term, ...]:
        return self.inner.terms

    @property
    def label(self) -> str:
        return self.inner.label

    def preconditions(self, environment: Environment) -> list[Precondition]:
        return self.inner.preconditions(environment)

    def lyapunov(self, environment: Environment) -> Lyapunov | None:
        return self.inner.lyapunov(environment)

    def force_target(self) -> float | None:
        return self.inner.force_target()

    def torque_limits(self) -> np.ndarray | None:
        return self.inner.torque_limits()

    def compute(self, state: KinematicState, ref: Reference) -> ControlOutput:
        return self.inner.compute(state, ref)


CONTROLLERS: Registry[Controller] = Registry(
    "controller", Controller, "pinforce.controllers", "pinforce.control"
)
