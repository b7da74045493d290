"""The typed tables of a scenario, [trajectory], [controller], [environment] and [plant]: the type each
names, its keys checked against the type's own, and the keys it does not read.

A key that the chosen type does not read but another type of the same kind declares
(a registered one, or a plug-in type the file names as ``module:Class``) is allowed, so
that ``--set controller.type=...`` works on one file, and listed as ignored, with the
types that would read it. A key that no type of the kind declares is refused.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pinforce.control import CONTROLLERS
from pinforce.errors import ScenarioError
from pinforce.plants.base import PLANTS
from pinforce.registry import Registry
from pinforce.schema import Params, check_table
from pinforce.world.environments import ENVIRONMENTS
from pinforce.world.trajectories import TRAJECTORIES

DEFAULT_TYPES = {"trajectory": "circle", "controller": "robust", "environment": "wall", "plant": "pinforce"}
KINDS: dict[str, Registry[Any]] = {
    "trajectory": TRAJECTORIES,
    "controller": CONTROLLERS,
    "environment": ENVIRONMENTS,
    "plant": PLANTS,
}
SUBTABLES = {"controller": ("nullspace",), "trajectory": ("orientation",)}


class IgnoredKeyWarning(UserWarning):
    """A key of the scenario that the chosen type does not read (another type of its kind does)."""


@dataclass(frozen=True)
class Typed:
    """A [trajectory], [controller], [environment] or [plant] table: its type as written, the class, its
    values."""

    name: str
    cls: Any  # a subclass of the kind's base class
    params: Params


def named_types(kind: str, *tables: Mapping[str, Any] | None) -> list[str]:
    """The ``module:Class`` types of ``kind`` that the tables name (the file's, the overridden)."""
    found = []
    for table in tables:
        section = table.get(kind) if table is not None else None
        name = section.get("type") if isinstance(section, dict) else None
        if isinstance(name, str) and ":" in name and name not in found:
            found.append(name)
    return found


def typed(
    table: dict[str, Any], kind: str, folder: Path, named: dict[str, list[str]], ignored: dict[str, list[str]]
) -> Typed:
    """The type a table names, and its keys checked against the type's declaration; the keys it
    does not read but other types of its kind do (registered ones, and the plug-in types in
    ``named``) are added to ``ignored``, each with those types."""
    registry = KINDS[kind]
    name = table.get("type", DEFAULT_TYPES[kind])
    if not isinstance(name, str):
        raise ScenarioError(f"{kind}.type must be a string, got {name!r}")
    cls = registry.get(name, search=[folder])
    readers: dict[str, list[str]] = {}
    for other_name, other in [*registry, *_importable(registry, named[kind], folder)]:
        if other is not cls:
            for key in other.KEYS:
                readers.setdefault(key.name, []).append(other_name)
    rest = {k: v for k, v in table.items() if k != "type"}
    subtables = SUBTABLES.get(kind, ())
    params = check_table(cls.KEYS, rest, kind, tolerated=frozenset(readers), subtables=subtables)
    own = {key.name for key in cls.KEYS}
    for key in rest:
        if key not in own and key not in subtables:
            ignored[f"{kind}.{key}"] = readers[key]
    cls.check_params(params)
    return Typed(name, cls, params)


def _importable(registry: Registry[Any], names: list[str], folder: Path) -> list[tuple[str, Any]]:
    """(name, class) of each ``module:Class`` in ``names`` that imports; one that does not declares
    nothing (it is not the chosen type, whose failure to import is refused on its own)."""
    found = []
    for name in names:
        try:
            found.append((name, registry.get(name, search=[folder])))
        except ScenarioError:
            continue
    return found
