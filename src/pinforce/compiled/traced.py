"""A law or an environment on CasADi symbols: its own code, its parameters as symbols.

:func:`pinforce.parameters.with_parameters` gives a copy of the object whose numbers are
slices of one symbol vector P (:class:`Packing`), and whose robot (a law's own model) is
a :class:`SymbolicModel`; the copy's own ``compute`` or ``compute_force`` then builds
its expression. Nothing here holds a formula of a law or a wall: a change to one is a
change to its type's module, and the compiled code follows (docs/performance.md).
"""

from __future__ import annotations

import copy
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, NamedTuple

import casadi as ca
import numpy as np
import pinocchio as pin

from pinforce.compiled.symbolic import Kinematics, SymbolicRobot
from pinforce.errors import PinforceError
from pinforce.parameters import generators, set_states, states
from pinforce.robot.model import KinematicState, Pose, Robot

Sym = Any  # a CasADi SX expression (CasADi's own annotations do not cover its operators)


@contextmanager
def on_symbols(what: str) -> Iterator[None]:
    """A :class:`PinforceError` of one line naming ``what`` (a law, an environment) if its code fails on
    symbols meanwhile: an ``if`` on a value, a numpy function CasADi does not take, ... CasADi's
    numpy mode is its legacy one meanwhile, silently (its notice of a numpy function called on a
    symbol would reach the terminal; the check of :func:`~pinforce.compiled.run.trace` says it)."""
    mode = ca.GlobalOptions.getNumpyMode()
    ca.GlobalOptions.setNumpyMode(-1)
    try:
        yield
    except PinforceError:
        raise
    except Exception as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise PinforceError(f"{what} did not run on CasADi symbols ({type(exc).__name__}: {first})") from None
    finally:
        ca.GlobalOptions.setNumpyMode(mode)


def check_state(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """The (q, q̇) a form on symbols is checked at against its Python code: away from zero, so that
    no term vanishes there."""
    q = pin.neutral(robot.model) + np.linspace(0.1, 0.3, robot.model.nq)
    return q, np.linspace(-0.2, 0.2, robot.n)


def agrees(value: np.ndarray, number: np.ndarray) -> bool:
    """Whether a form's value on symbols is its Python value, to 1e-9 of the latter's magnitude."""
    return bool(np.abs(value - number).max() <= 1e-9 * (1.0 + float(np.abs(number).max())))


@contextmanager
def untouched(obj: Any) -> Iterator[None]:
    """``obj``'s states (:func:`~pinforce.parameters.states`) and random generators as they were before
    the block, whatever the calls in it moved."""
    kept = {name: np.array(value, dtype=float) for name, value in states(obj).items()}
    drawn = {path: copy.deepcopy(g.bit_generator.state) for path, g in generators(obj).items()}
    try:
        yield
    finally:
        set_states(obj, {name: value.copy() for name, value in kept.items()})
        for path, g in generators(obj).items():
            g.bit_generator.state = copy.deepcopy(drawn[path])


class Packing(NamedTuple):
    """Where each parameter (:mod:`pinforce.parameters`) lies in the flat vector P: names and shapes,
    in order; a matrix column by column, as CasADi stores it."""

    names: tuple[str, ...]
    shapes: tuple[tuple[int, ...], ...]

    @classmethod
    def of(cls, values: dict[str, np.ndarray]) -> Packing:
        return cls(tuple(values), tuple(np.shape(v) for v in values.values()))

    def describe(self) -> str:
        return ", ".join(f"{name} {shape}" for name, shape in zip(self.names, self.shapes, strict=True))

    @property
    def size(self) -> int:
        return sum(int(np.prod(shape)) for shape in self.shapes)

    def pack(self, values: dict[str, np.ndarray], what: str) -> np.ndarray:
        """P of these values; a :class:`PinforceError` if they are not of this packing's names and shapes."""
        given = Packing.of(values)
        if given != self:
            raise PinforceError(
                f"the {what}'s parameters {given.describe()} differ from those it was compiled for, "
                f"{self.describe()}"
            )
        if not values:
            return np.zeros(0)
        return np.concatenate([np.ravel(v, order="F") for v in values.values()])

    def symbols(self, P: Sym) -> dict[str, Sym]:
        """Each parameter as a slice of P, in its shape: a scalar 1 × 1, a vector a column."""
        out, start = {}, 0
        for name, shape in zip(self.names, self.shapes, strict=True):
            size = int(np.prod(shape))
            part = P[start : start + size]
            out[name] = ca.reshape(part, shape[0], shape[1]) if len(shape) == 2 else part
            start += size
        return out


class SymbolicModel:
    """A :class:`~pinforce.robot.model.Robot`'s answers on symbols, for a type that asks its own model:
    the kinematic state, G(q), M(q)⁻¹ B, q1 ⊖ q0 (one-axis joints: q1 − q0)."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.symbolic = SymbolicRobot(robot)
        self.model, self.n, self.p, self.r = robot.model, robot.n, robot.p, robot.r
        self._last: tuple[Sym, Kinematics] | None = None
        self._T: Sym = None

    def kinematics(self, q: Sym) -> Kinematics:
        """The kinematics pass at q, computed once for the same symbol."""
        if self._last is None or self._last[0] is not q:
            self._last = (q, self.symbolic.kinematics(q))
        return self._last[1]

    def update(self, q: Sym, v: Sym) -> KinematicState:
        """The kinematic state (2)-(3) at (q, q̇), as :meth:`Robot.update` gives it; a pose task's
        rotation rows in its ``pose``."""
        kin = self.kinematics(q)
        G = self.symbolic.gravity_torque(kin)
        if not self.r:
            X, J = self.symbolic.task(kin)
            return KinematicState(q, v, X, J @ v, J, G)
        position, J6, R = self.symbolic.frame(kin)
        J_task = J6[[int(row) for row in self.robot.task_rows], :]
        velocity, p = J_task @ v, self.p
        pose = Pose(R, velocity[p:], J_task, self.symbolic.rotation_rows)
        axes = [int(a) for a in self.robot.axes]
        return KinematicState(q, v, position[axes], velocity[:p], J_task[:p, :], G, pose)

    def forward_dynamics(self, q: Sym, v: Sym, tau: Sym) -> Sym:
        """q̈ = ABA(q, q̇, τ) (1); its state's kinetic energy is :meth:`last_kinetic_energy`."""
        a, self._T = self.symbolic.forward_dynamics(self.kinematics(q), v, tau)
        return a

    def last_kinetic_energy(self) -> Sym:
        """T = ½ q̇ᵀ M q̇ [J] at the last :meth:`forward_dynamics`' state."""
        return self._T

    def nonlinear_effects(self, q: Sym, v: Sym) -> Sym:
        return self.symbolic.nonlinear_effects(self.kinematics(q), v)

    def task_bias_acceleration(self, q: Sym, v: Sym) -> Sym:
        return self.symbolic.bias_acceleration(self.kinematics(q), v)

    def gravity(self, q: Sym) -> Sym:
        return self.symbolic.gravity_torque(self.kinematics(q))

    def solve_mass(self, q: Sym, B: Sym) -> Sym:
        return self.symbolic.solve_mass(self.kinematics(q), ca.SX(B))

    def position(self, q: Sym) -> Sym:
        """X (p,) of the task at q (2)."""
        return self.symbolic.task(self.kinematics(q))[0]

    def jacobian(self, q: Sym) -> Sym:
        """J (p, n) of the task at q (3)."""
        return self.symbolic.task(self.kinematics(q))[1]

    def integrate(self, q: Sym, v: Sym) -> Sym:
        return q + v

    def difference(self, q0: Sym, q1: Sym) -> Sym:
        return q1 - q0


class Draw(NamedTuple):
    """One call of a random generator on symbols: the generator's path in the law, the draw's size,
    and its symbol (k,), an input of the compiled step."""

    path: str
    size: int
    symbol: Sym


class SymbolicDraws:
    """A random generator's stand-in on symbols: each ``standard_normal(k)`` is a fresh symbol,
    recorded in the order of the calls, that the compiled run feeds with the generator's own draws
    (:meth:`~pinforce.compiled.run.CompiledRun.run`), computed ahead in the same order."""

    def __init__(self, path: str, calls: list[Draw]) -> None:
        self.path, self.calls = path, calls

    def standard_normal(self, size: int) -> Sym:
        symbol = ca.SX.sym(f"w{len(self.calls)}", size)
        self.calls.append(Draw(self.path, int(size), symbol))
        return symbol


class Traced:
    """Objects put on symbols: each robot's :class:`SymbolicModel` made once, each random generator's
    :class:`SymbolicDraws` (``paths``: the generators' paths in the law, by id)."""

    def __init__(self, paths: dict[int, str] | None = None) -> None:
        self._models: dict[int, Any] = {}
        self.paths = paths or {}
        self.draws: list[Draw] = []  # the calls of the generators, in order

    def model(self, robot: Any) -> Any:
        """The stand-in of a robot, or of a random generator."""
        if id(robot) not in self._models:
            if isinstance(robot, np.random.Generator):
                self._models[id(robot)] = SymbolicDraws(self.paths.get(id(robot), "?"), self.draws)
            else:
                self._models[id(robot)] = SymbolicModel(robot)
        return self._models[id(robot)]

    def on(self, obj: Any, packing: Packing, P: Sym) -> Any:
        """A copy of ``obj`` (a law or an environment) with its parameters the slices of P."""
        return obj.with_parameters(packing.symbols(P), self.model)
