"""A plug-in's own failure inside a sweep: which plug-in raised, so that its run is an error row naming it.

A law, environment or trajectory of the user's (``module:Class``, or registered by an entry
point) may raise anything in its constructor or its ``compute``, ``SystemExit(0)`` included.
In a sweep that is the run's outcome, not the sweep's: :func:`guarded` turns it into a
:class:`PluginFailure` (a :class:`~pinforce.errors.PinforceError`), and anything raised by
pinforce's own code stays a bug (exit 3), a stray ``SystemExit`` made a RuntimeError so that it
can never end the sweep with its status.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from types import TracebackType
from typing import Any, TypeVar

from pinforce.errors import PinforceError

KINDS = ("controller", "environment", "trajectory")
T = TypeVar("T")


class PluginFailure(PinforceError):
    """A plug-in raised something else than a PinforceError; the message names it."""


def plugin_packages(table: dict[str, Any], scenario: Any = None) -> dict[str, str]:
    """The top-level package of each plug-in type the run names, and how to name it: ``{"mylaws": "controller
    type 'mylaws.pid:Pid'"}``. From the checked scenario's classes if there is one, else from the
    ``module:Class`` names of the table."""
    packages: dict[str, str] = {}
    for kind in KINDS:
        typed = getattr(scenario, kind, None)
        if typed is not None:
            module, name = str(getattr(typed.cls, "__module__", "")), typed.name
        else:
            name = str(table.get(kind, {}).get("type", ""))
            module = name.partition(":")[0] if ":" in name else ""
        top = module.split(".")[0]
        if top and top != "pinforce":
            packages.setdefault(top, f"{kind} type '{name}'")
    return packages


def culprit(exc: BaseException, packages: dict[str, str]) -> str | None:
    """How to name the plug-in in whose code ``exc`` was raised (the innermost frame of one), or None."""
    found = None
    tb: TracebackType | None = exc.__traceback__
    while tb is not None:
        top = str(tb.tb_frame.f_globals.get("__name__", "")).split(".")[0]
        found = packages.get(top, found)
        tb = tb.tb_next
    return found


@contextmanager
def guarded(table: dict[str, Any], scenario: Callable[[], Any] = lambda: None) -> Iterator[None]:
    """Meanwhile, an exception raised in a plug-in's code becomes a :class:`PluginFailure` naming it;
    ``scenario`` gives the checked scenario if there is one yet (its classes name registered plug-ins)."""
    try:
        yield
    except PinforceError:
        raise
    except (Exception, SystemExit) as exc:
        name = culprit(exc, plugin_packages(table, scenario()))
        if name is not None:
            raise PluginFailure(f"{name} failed: {type(exc).__name__}: {exc}") from None
        if isinstance(exc, SystemExit):
            raise RuntimeError(f"SystemExit({exc.code!r}) raised inside a run") from exc
        raise
