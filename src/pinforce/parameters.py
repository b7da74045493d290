"""The parameters protocol: an object's numbers by name, and a copy of it with others in their place.

A law's gains, a wall's stiffness, a wrapper's limits are its *parameters*: the
float arrays and floats among its public attributes, and those of the laws,
environments and value objects (dataclasses) it holds, named by their path
(``"gains.Kp"``, ``"inner.limits"``). Integers, booleans, strings and other
objects are its *structure*. The attributes a type names in its ``STATE`` (a tuple of
names, e.g. a law's reference posture that each call moves) are its *state*: what
one call of ``compute`` leaves for the next (:func:`states`, :func:`set_states`); the
compiled backend carries them in the loop's state vector.

The compiled backend (:mod:`pinforce.compiled.traced`) replaces every parameter by a
CasADi symbol of its shape and calls the object's own ``compute`` on symbols: one
source for both engines, and a run with other numbers reuses the compiled code. A
:class:`~pinforce.robot.model.Robot` the object holds (a law's own model) is replaced
too, by the symbolic model ``models`` gives, and so is a random generator it draws from
(``numpy.random.Generator``), by what ``models`` gives for it (the compiled run's draws,
computed ahead by the generator itself).

:class:`~pinforce.control.base.Controller` and
:class:`~pinforce.world.environments.base.Environment` implement the protocol with
these functions (``parameters()`` / ``with_parameters(values)``); a type whose numbers
live elsewhere overrides them.
"""

from __future__ import annotations

import copy
import dataclasses
from collections.abc import Callable, Iterator, Mapping
from typing import Any, TypeVar

import numpy as np

T = TypeVar("T")
Models = Callable[[Any], Any]  # a Robot -> the model that takes its place (its symbolic model)


def parameters(obj: object) -> dict[str, np.ndarray]:
    """The object's parameters by name (see the module), as float arrays; each held object once."""
    out: dict[str, np.ndarray] = {}
    _collect(obj, "", out, set())
    return out


def with_parameters(obj: T, values: Mapping[str, Any], models: Models | None = None) -> T:
    """A shallow copy of ``obj`` whose parameters named in ``values`` are those values (numbers or
    symbols) and whose robots and random generators are ``models(them)``; an object held twice stays
    one object."""
    return _replace(obj, "", values, models, {})


def states(obj: object) -> dict[str, np.ndarray]:
    """The object's states by path (its ``STATE`` attributes, and those of the objects it holds), as
    they are (the arrays themselves, or symbols)."""
    out: dict[str, Any] = {}
    _collect(obj, "", out, set(), state=True)
    return out


def generators(obj: object) -> dict[str, np.random.Generator]:
    """The random generators the object and the objects it holds draw from, by path."""
    out: dict[str, np.random.Generator] = {}
    _walk_generators(obj, "", out, set())
    return out


def _walk_generators(obj: object, prefix: str, out: dict[str, np.random.Generator], seen: set[int]) -> None:
    if id(obj) in seen:
        return
    seen.add(id(obj))
    for name, value in _fields(obj):
        if isinstance(value, np.random.Generator):
            out[prefix + name] = value
        elif _nested(value):
            _walk_generators(value, f"{prefix}{name}.", out, seen)


def set_states(obj: object, values: Mapping[str, Any]) -> None:
    """Set the object's states (by path, as :func:`states` names them) to these values, in place."""
    for path, value in values.items():
        *held, name = path.split(".")
        target = obj
        for part in held:
            target = getattr(target, part)
        object.__setattr__(target, name, value)


def _robot_type() -> type:
    from pinforce.robot.model import Robot

    return Robot


def _nested(value: object) -> bool:
    """Whether a held value's own parameters count: an object of the protocol (a law, an environment)
    or a value object (a dataclass)."""
    if not isinstance(value, type) and callable(getattr(value, "with_parameters", None)):
        return True
    return dataclasses.is_dataclass(value) and not isinstance(value, type)


def _fields(obj: object) -> Iterator[tuple[str, Any]]:
    """The public attributes of obj, in the order they were set."""
    for name, value in vars(obj).items():
        if not name.startswith("_"):
            yield name, value


def _number(value: object) -> np.ndarray | None:
    """The value as a float array if it is a parameter, else None."""
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, (float, np.floating)):
        return np.asarray(value, dtype=float)
    if isinstance(value, np.ndarray) and value.dtype.kind == "f":
        return value
    return None


def _collect(obj: object, prefix: str, out: dict[str, Any], seen: set[int], state: bool = False) -> None:
    """Its parameters into ``out`` (or, if ``state``, its states), and those of the objects it holds."""
    if id(obj) in seen:
        return
    seen.add(id(obj))
    named = getattr(type(obj), "STATE", ())
    for name, value in _fields(obj):
        if name in named:
            if state:
                out[prefix + name] = value
            continue
        number = _number(value)
        if number is not None and not state:
            out[prefix + name] = number
        elif number is None and _nested(value):
            _collect(value, f"{prefix}{name}.", out, seen, state)


def _replace(
    obj: T, prefix: str, values: Mapping[str, Any], models: Models | None, memo: dict[int, Any]
) -> T:
    if id(obj) in memo:
        return memo[id(obj)]
    new = copy.copy(obj)
    memo[id(obj)] = new
    robot = _robot_type()
    for name, value in _fields(obj):
        key = prefix + name
        if key in values:
            object.__setattr__(new, name, values[key])
        elif models is not None and isinstance(value, (robot, np.random.Generator)):
            object.__setattr__(new, name, models(value))
        elif _nested(value):
            object.__setattr__(new, name, _replace(value, key + ".", values, models, memo))
    return new
