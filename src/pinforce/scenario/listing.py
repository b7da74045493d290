"""The listing of ``pinforce types``: every registered type with its keys, generated from the declarations."""

from __future__ import annotations

from collections.abc import Sequence

from pinforce.control import nullspace, uncertainty
from pinforce.monitoring.estimators import ESTIMATORS
from pinforce.monitoring.keys import TABLES
from pinforce.scenario import sections
from pinforce.scenario.typed import DEFAULT_TYPES, KINDS
from pinforce.schema import Key

FIXED = {
    "robot": sections.ROBOT,
    "simulation": sections.SIMULATION,
    "uncertainty": uncertainty.KEYS,
    "controller.nullspace": nullspace.KEYS,
    **TABLES,
}


def _keys(keys: Sequence[Key], indent: str) -> list[str]:
    return [indent + key.describe() for key in keys] or [indent + "(no keys)"]


def list_types(kinds: Sequence[str] = ()) -> str:
    """The types of each kind (all kinds if none given), with their keys, and the fixed tables."""
    lines: list[str] = []
    for kind in kinds or (*KINDS, *FIXED):
        if kind in KINDS:
            lines.append(f'[{kind}] type = ...   (default "{DEFAULT_TYPES[kind]}"; or "module:Class")')
            for name, cls in KINDS[kind]:
                origin = f"{cls.__module__}:{cls.__qualname__}"
                lines.append(f'  "{name}": {cls.title}  ({origin})')
                lines += _keys(cls.KEYS, "      ")
        else:
            lines.append(f"[{kind}]")
            lines += _keys(FIXED[kind], "  ")
            if kind == "robot":
                lines.append("  " + sections.LOCKED_JOINTS_DOC)
            if kind == "monitor":
                lines += [
                    f'  estimator "{n}": {c.title}  ({c.__module__}:{c.__qualname__})' for n, c in ESTIMATORS
                ]
        lines.append("")
    return "\n".join(lines).rstrip()


def known_kinds() -> list[str]:
    return [*KINDS, *FIXED]
