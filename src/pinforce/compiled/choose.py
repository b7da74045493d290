"""Which backend runs a scenario: the compiled one wherever every part of the run has a form there and
a C compiler exists, else the Python reference path, with the reason it fell back.

A run's choice is its own: a sweep makes it per group of runs (:func:`pinforce.study.batches.plan`),
so one run that has no compiled form takes the Python path alone.
"""

from __future__ import annotations

from typing import NamedTuple

from pinforce.compiled.codegen import compiler
from pinforce.compiled.run import unsupported
from pinforce.errors import PinforceError
from pinforce.simulation.loop import ClosedLoop

BACKENDS = ("compiled", "python")


class Choice(NamedTuple):
    """The backend a run takes, and why it is the Python path ("" if compiled, or if asked for)."""

    backend: str
    reason: str = ""


def choose(loop: ClosedLoop, asked: str | None) -> Choice:
    """The backend of a run of ``loop``: ``asked`` ("compiled", "python" or None for the best one).

    Asked for "compiled", a run without a compiled form is a :class:`PinforceError` naming why."""
    if asked is not None and asked not in BACKENDS:
        raise PinforceError(f"unknown backend '{asked}'; choose one of {', '.join(BACKENDS)}")
    if asked == "python":
        return Choice("python")
    reason = unsupported(loop)
    if not reason and compiler() is None:
        reason = "no C compiler (cc or gcc on the PATH, or $CC)"
    if reason and asked == "compiled":
        raise PinforceError(f"cannot compile this run: {reason}; run it with --backend python")
    return Choice("python", reason) if reason else Choice("compiled")
