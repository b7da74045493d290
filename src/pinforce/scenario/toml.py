"""TOML tables of scenarios and sweep specs: read from a file, and overridden by dotted key.

``controller.Kp=[400, 600]`` sets table["controller"]["Kp"]. The sweep
(:mod:`pinforce.study.spec`) and ``--set KEY=VALUE`` use overrides on scenario tables,
before the scenario is validated, so a key that does not exist is still refused.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from pinforce.errors import PinforceError, ScenarioError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def read_toml(path: Path, what: str, error: type[PinforceError]) -> dict[str, Any]:
    """The table in a TOML file; ``error`` (one line, naming ``what`` and the file) if it is
    missing or not valid TOML."""
    if not path.is_file():
        raise error(f"{what} not found: {path}")
    try:
        return tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise error(f"{what} {path} is not valid TOML: {exc}") from None


def set_dotted(table: dict[str, Any], key: str, value: Any) -> None:
    """table["a"]["b"]["c"] = value for key "a.b.c", creating missing tables."""
    *heads, last = key.split(".")
    node = table
    for i, head in enumerate(heads):
        child = node.setdefault(head, {})
        if not isinstance(child, dict):
            raise ScenarioError(f"cannot set '{key}': '{'.'.join(heads[: i + 1])}' is a value, not a table")
        node = child
    node[last] = value


def parse_override(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` into (KEY, VALUE): the value read as TOML (``2.5``, ``[20, 50]``, ``true``),
    else taken as a string (``controller.type=impedance``)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"override '{text}' is not KEY=VALUE, e.g. controller.type=impedance")
    try:
        return key.strip(), tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        return key.strip(), value.strip()
