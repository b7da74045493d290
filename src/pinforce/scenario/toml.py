"""TOML tables of scenarios and sweep specs: read from a file, and overridden by dotted key.

``controller.Kp=[400, 600]`` sets table["controller"]["Kp"]. The sweep
(:mod:`pinforce.study.spec`) and ``--set KEY=VALUE`` use overrides on scenario tables,
before the scenario is validated, so a key that does not exist is still refused.

Files are read as UTF-8 (TOML's encoding), whatever the locale. A table nested deeper than
:data:`MAX_DEPTH` tables and arrays (no scenario needs more than four) is refused, before
anything recurses into it.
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

MAX_DEPTH = 32  # tables and arrays within one another


def check_depth(value: Any, what: str, error: type[PinforceError]) -> None:
    """``error`` (one line naming ``what``) if ``value`` nests tables and arrays deeper than
    :data:`MAX_DEPTH`; walked without recursion, so any depth is measured."""
    stack: list[tuple[Any, int]] = [(value, 0)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise error(_too_deep(what))
        children = node.values() if isinstance(node, dict) else node if isinstance(node, list) else ()
        stack.extend((child, depth + 1) for child in children if isinstance(child, (dict, list)))


def loads(text: str, what: str, error: type[PinforceError]) -> dict[str, Any]:
    """The table of a TOML text; ``error`` naming ``what`` if it is not valid TOML or nests too deep
    (tomllib itself recurses once per level of an inline array or table)."""
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{what} is not valid TOML: {exc}") from None
    except RecursionError:
        raise error(_too_deep(what)) from None
    check_depth(table, what, error)
    return table


def _too_deep(what: str) -> str:
    return f"{what} nests tables and arrays more than {MAX_DEPTH} deep; no scenario needs that many"


def read_toml(path: Path, what: str, error: type[PinforceError]) -> dict[str, Any]:
    """The table in a TOML file; ``error`` (one line, naming ``what`` and the file) if it is
    missing or not valid TOML."""
    if not path.is_file():
        raise error(f"{what} not found: {path}")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{what} {path} is not valid TOML, which is UTF-8: {exc}") from None
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    return loads(text, f"{what} {path}", error)


def set_dotted(table: dict[str, Any], key: str, value: Any) -> None:
    """table["a"]["b"]["c"] = value for key "a.b.c", creating missing tables."""
    *heads, last = key.split(".")
    if len(heads) > MAX_DEPTH:
        raise ScenarioError(_too_deep(f"key '{key[:40]}...'"))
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
    name, written = key.strip(), value.strip()
    try:
        parsed = tomllib.loads(f"v = {written}")
    except tomllib.TOMLDecodeError:
        return name, written
    except RecursionError:
        raise ScenarioError(_too_deep(f"override '{name}'")) from None
    check_depth(parsed, f"override '{name}'", ScenarioError)
    return name, parsed["v"]
