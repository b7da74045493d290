"""Ctrl-C (SIGINT) and SIGTERM, handled alike at every phase of a command.

The first signal raises :class:`Interrupted` (a KeyboardInterrupt) where the program
is, so the stepping loop stops and keeps what it recorded; inside :func:`deferred`
(while files are written) it is only noted, and raised when the block ends. A
signal that some library swallows (trimesh catches BaseException while yourdfpy
imports it) is still noted: :func:`checkpoint` raises it. A second signal outside
:func:`deferred` exits at once. The exit status is 128 + the signal's number:
130 for SIGINT, 143 for SIGTERM.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
_received: int | None = None
_deferring = False
_pending = False  # a signal arrived while deferring


class Interrupted(KeyboardInterrupt):
    """A SIGINT or SIGTERM arrived; ``signum`` says which."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _handle(signum: int, frame: object) -> None:
    global _received, _pending
    again = _received is not None
    _received = signum
    if _deferring:
        _pending = True
        return
    if again:
        os._exit(128 + signum)
    raise Interrupted(signum)


def install() -> None:
    """Handle SIGINT and SIGTERM (also where the shell ignores SIGINT, as for a background job)."""
    global _received
    _received = None
    for s in SIGNALS:
        signal.signal(s, _handle)


@contextmanager
def handling() -> Iterator[None]:
    """SIGINT and SIGTERM handled as by :func:`install` meanwhile, for code that may run outside the
    command line (the viewer's playback); the previous handlers come back after. Outside the main
    thread, where signals cannot be handled, it does nothing."""
    try:
        previous = {s: signal.signal(s, _handle) for s in SIGNALS}
    except ValueError:
        previous = {}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


def received() -> int | None:
    """The number of the last signal received since :func:`install`, or None."""
    return _received


def checkpoint() -> None:
    """Raise :class:`Interrupted` if a signal arrived and was swallowed on the way."""
    if _received is not None:
        raise Interrupted(_received)


def exit_status() -> int:
    """128 + the signal received (130 if none was: a KeyboardInterrupt raised by hand)."""
    return 128 + (_received or signal.SIGINT)


def name() -> str:
    """How the user stopped the program, for messages."""
    return "SIGTERM" if _received == signal.SIGTERM else "Ctrl-C"


@contextmanager
def deferred() -> Iterator[None]:
    """Signals are noted, not raised, meanwhile; one that arrived meanwhile is raised at the end."""
    global _deferring, _pending
    _deferring, _pending = True, False
    try:
        yield
    finally:
        _deferring = False
    if _pending and _received is not None:
        raise Interrupted(_received)
