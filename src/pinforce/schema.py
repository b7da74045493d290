"""Declared TOML keys: each type names the keys of its table, and a table is checked against them.

A :class:`Key` gives a key's kind, default, unit, valid range and a one-line doc.
:func:`check_table` checks a whole table at load time and returns its :class:`Params`,
so that building a run only builds; ``pinforce types`` lists the same declarations.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pinforce.errors import ScenarioError

REQUIRED: Any = object()  # the default of a key that must be given

KINDS = ("number", "integer", "bool", "string", "vector", "strings", "gain")
_KIND_TEXT = {
    "number": "a number",
    "integer": "a whole number",
    "bool": "true or false",
    "string": "a string",
    "vector": "a list of numbers",
    "strings": "a list of strings",
    "gain": "a number, a list of numbers or a matrix",
}


@dataclass(frozen=True)
class Key:
    """One key of a TOML table.

    Attributes:
        name: the key.
        kind: one of :data:`KINDS`; a ``gain`` is a scalar (times I), a list (a
            diagonal) or a matrix, its shape checked once the robot is known.
        default: its value when absent; :data:`REQUIRED` if it must be given.
        unit: SI unit, e.g. ``"N/m"``; ``""`` for none.
        doc: one line.
        minimum: smallest value allowed (numbers, integers, every entry of a
            vector; for a gain, its smallest eigenvalue), or None.
        exclusive: the minimum itself is not allowed.
        maximum: largest value allowed, the same way (for a gain, its largest
            eigenvalue): the bound past which no real arm, wall or run lies; or None.
        choices: the values a string may take, or None for any.
        length: the number of entries a vector must have, or None.
    """

    name: str
    kind: str
    default: Any = REQUIRED
    unit: str = ""
    doc: str = ""
    minimum: float | None = None
    exclusive: bool = False
    maximum: float | None = None
    choices: tuple[str, ...] | None = None
    length: int | None = None

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"key {self.name}: kind '{self.kind}' is not one of {', '.join(KINDS)}")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def describe(self) -> str:
        """One line for listings: name, kind, unit, default, range and doc."""
        unit = f" [{self.unit}]" if self.unit else ""
        default = "required" if self.required else f"default {_show(self.default)}"
        limits = []
        if self.minimum is not None:
            limits.append(f"{'>' if self.exclusive else '>='} {self.minimum:g}")
        if self.maximum is not None:
            limits.append(f"<= {self.maximum:g}")
        if self.choices is not None:
            limits.append("one of " + ", ".join(self.choices))
        bounds = f"; {'; '.join(limits)}" if limits else ""
        return f"{self.name}{unit}: {self.kind}, {default}{bounds}. {self.doc}".rstrip()

    def check(self, value: Any, where: str) -> Any:
        """The value, checked and normalised (ints to floats for numbers, lists of floats),
        or a :class:`ScenarioError` naming ``where`` (the dotted key)."""
        kind = self.kind
        if kind == "number":
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise _wrong(where, kind, value)
            value = float(value)
        elif kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise _wrong(where, kind, value)
        elif kind == "bool":
            if not isinstance(value, bool):
                raise _wrong(where, kind, value)
        elif kind == "string":
            if not isinstance(value, str):
                raise _wrong(where, kind, value)
            if self.choices is not None and value not in self.choices:
                raise ScenarioError(f"{where} must be one of {', '.join(self.choices)}, got {value!r}")
        elif kind == "strings":
            if not isinstance(value, list) or any(not isinstance(x, str) for x in value):
                raise _wrong(where, kind, value)
            value = list(value)
        elif kind == "vector":
            if not isinstance(value, list) or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) for x in value
            ):
                raise _wrong(where, kind, value)
            value = [float(x) for x in value]
            if self.length is not None and len(value) != self.length:
                raise ScenarioError(f"{where} needs {self.length} numbers, got {len(value)}")
        else:
            value = _gain(value, where)
        self._check_range(value, where)
        return value

    def _check_range(self, value: Any, where: str) -> None:
        if self.kind in ("number", "integer"):
            low = high = float(value)
            what = ("got", "got")
        elif self.kind == "vector" and value:
            low, high = min(value), max(value)
            what = ("its smallest entry is", "its largest entry is")
        elif self.kind == "gain":
            low, high = _eigenvalue_range(value)
            what = ("its smallest eigenvalue is", "its largest eigenvalue is")
        else:
            return
        unit = f" {self.unit}" if self.unit else ""
        if self.minimum is not None and (low < self.minimum or (self.exclusive and low == self.minimum)):
            relation = ">" if self.exclusive else ">="
            raise ScenarioError(f"{where} must be {relation} {self.minimum:g}{unit}, {what[0]} {low:g}")
        if self.maximum is not None and high > self.maximum:
            raise ScenarioError(f"{where} must be <= {self.maximum:g}{unit}, {what[1]} {high:g}")


def _wrong(where: str, kind: str, value: Any) -> ScenarioError:
    return ScenarioError(f"{where} must be {_KIND_TEXT[kind]}, got {value!r}")


def _numbers_only(value: Any) -> bool:
    """True for a number or nested lists of numbers (no strings, no booleans)."""
    if isinstance(value, list):
        return all(_numbers_only(x) for x in value)
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _gain(value: Any, where: str) -> Any:
    """A scalar, a vector (a diagonal) or a square symmetric matrix of finite numbers, as floats."""
    if not _numbers_only(value):
        raise _wrong(where, "gain", value)
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):  # ragged lists
        raise _wrong(where, "gain", value) from None
    if a.ndim > 2 or not np.all(np.isfinite(a)):
        raise _wrong(where, "gain", value)
    if a.ndim == 2:
        if a.shape[0] != a.shape[1]:
            raise ScenarioError(f"{where} is a {a.shape[0]}x{a.shape[1]} matrix; a gain matrix is square")
        if not np.allclose(a, a.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(a).max(initial=0.0)))):
            raise ScenarioError(f"{where} must be a symmetric matrix, got {a.tolist()}")
    return a.tolist()


def _eigenvalue_range(value: Any) -> tuple[float, float]:
    """The smallest and largest eigenvalue of a gain (its entries, for a scalar or a diagonal)."""
    a = np.asarray(value, dtype=float)
    eig = a.ravel() if a.ndim < 2 else np.linalg.eigvalsh(a)
    return float(eig.min(initial=math.inf)), float(eig.max(initial=-math.inf))


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    return repr(value)


class Params(Mapping[str, Any]):
    """The checked values of one table, every declared key present (defaults filled in).

    Read as a mapping (``params["Kp"]``) or by attribute (``params.Kp``).
    """

    def __init__(self, values: Mapping[str, Any]) -> None:
        object.__setattr__(self, "_values", dict(values))

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError(f"checked values are read-only; set '{key}' through an override before loading")

    def __getitem__(self, key: str) -> Any:
        return self._values[key]

    def __getattr__(self, key: str) -> Any:
        try:
            return self._values[key]
        except KeyError:
            raise AttributeError(key) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Params({self._values!r})"


def check_table(
    keys: Sequence[Key],
    table: Mapping[str, Any],
    where: str,
    *,
    tolerated: frozenset[str] = frozenset(),
    subtables: Sequence[str] = (),
) -> Params:
    """Check ``table`` against ``keys``: unknown keys refused (naming the allowed ones),
    required keys present, every value of the right kind and in range.

    Args:
        where: the table's dotted name for messages (``"controller"``).
        tolerated: keys that other types of the same kind declare; they are allowed
            and ignored, so that switching ``type`` on one file works.
        subtables: keys checked elsewhere (nested tables such as ``nullspace``).
    """
    declared = {k.name: k for k in keys}
    for name in table:
        if name not in declared and name not in tolerated and name not in subtables:
            allowed = ", ".join([*declared, *subtables]) or "none"
            raise ScenarioError(f"unknown key '{where}.{name}'; the keys allowed in [{where}] are: {allowed}")
    values = {}
    for key in keys:
        if key.name in table:
            values[key.name] = key.check(table[key.name], f"{where}.{key.name}")
        elif key.required:
            raise ScenarioError(f"missing key '{where}.{key.name}' ({key.doc or key.kind})")
        else:
            values[key.name] = key.default
    return Params(values)
