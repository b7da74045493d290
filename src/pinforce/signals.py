"""SIGINT (Ctrl-C), SIGTERM and SIGHUP (a closed terminal), handled alike at every phase of a command.

The first signal raises :class:`Interrupted` (a KeyboardInterrupt) where the program
is, so the stepping loop stops and keeps what it recorded; inside :func:`deferred`
(while files are written) it is only noted, and raised when the outermost block ends;
inside :func:`held` (a finished simulation being summed up) it is noted and left for
the next :func:`deferred` block or :func:`checkpoint` to raise. A signal that some
library swallows (as trimesh did, catching BaseException, while yourdfpy imported it) is still
noted: :func:`checkpoint` raises it. A second signal outside those blocks exits at
once. The exit status is 128 + the signal's number: 129 for SIGHUP, 130 for SIGINT,
143 for SIGTERM.

What the message of an interruption may say is kept here too (:func:`outcome`): files
written atomically (:mod:`pinforce.files`) note that results reached the disk, and a
run notes when its simulation starts (:func:`simulation_started`).
"""

from __future__ import annotations

import os
import signal
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
NAMES: dict[int, str] = {signal.SIGINT: "Ctrl-C", signal.SIGTERM: "SIGTERM", signal.SIGHUP: "SIGHUP"}
_received: int | None = None
_depth = 0  # how many deferred()/held() blocks the program is in
_pending = False  # a signal arrived inside one and is not raised yet
_started = False  # a simulation started since install()
_written: Path | None = None  # where results were last written since install()


class Interrupted(KeyboardInterrupt):
    """A SIGINT, SIGTERM or SIGHUP arrived; ``signum`` says which."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _handle(signum: int, frame: object) -> None:
    global _received, _pending
    again = _received is not None
    _received = signum
    if _depth:
        _pending = True
        return
    if again:
        os._exit(128 + signum)
    raise Interrupted(signum)


def install() -> None:
    """Handle SIGINT, SIGTERM and SIGHUP (also where the shell ignores SIGINT, as for a background job),
    and forget what earlier commands of this process received and wrote."""
    global _received, _pending, _depth, _started, _written
    _received, _pending, _depth, _started, _written = None, False, 0, False, None
    for s in SIGNALS:
        signal.signal(s, _handle)


@contextmanager
def handling() -> Iterator[None]:
    """The signals handled as by :func:`install` meanwhile, for code that may run outside the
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
    """Raise :class:`Interrupted` if a signal arrived and was swallowed on the way, or left pending."""
    global _pending
    if _received is not None:
        _pending = False
        raise Interrupted(_received)


def raise_pending() -> None:
    """Raise :class:`Interrupted` if a signal noted inside :func:`held` is still pending."""
    global _pending
    if _pending and not _depth and _received is not None:
        _pending = False
        raise Interrupted(_received)


def exit_status() -> int:
    """128 + the signal received (130 if none was: a KeyboardInterrupt raised by hand)."""
    return 128 + (_received or signal.SIGINT)


def name() -> str:
    """How the user stopped the program, for messages: Ctrl-C, SIGTERM or SIGHUP."""
    return NAMES.get(_received or signal.SIGINT, "Ctrl-C")


@contextmanager
def deferred() -> Iterator[None]:
    """Signals are noted, not raised, meanwhile; one noted meanwhile (or left pending by :func:`held`)
    is raised when the outermost block ends."""
    with held():
        yield
    raise_pending()


@contextmanager
def held() -> Iterator[None]:
    """Signals are noted, not raised, meanwhile, and one noted is left pending: the next
    :func:`deferred` block raises it when it ends (once the results are saved), or
    :func:`raise_pending` before other work."""
    global _depth
    _depth += 1
    try:
        yield
    finally:
        _depth -= 1


def simulation_started() -> None:
    """Note that a simulation started: an interruption from now on did not stop its start-up."""
    global _started
    _started = True


def started() -> bool:
    """Whether a simulation started since :func:`install` (:func:`simulation_started`)."""
    return _started


def wrote(folder: str | Path) -> None:
    """Note that results were written into ``folder`` (atomic writes call it)."""
    global _written
    _written = Path(folder)


def forget_written() -> None:
    """Forget what was written: the files were removed again (a run's staged files, discarded)."""
    global _written
    _written = None


def outcome() -> str:
    """What an interruption's message says: whether anything was written, and where."""
    if _written is not None:
        return f"interrupted ({name()}); results computed so far were written in {_written}"
    if _started:
        return f"interrupted ({name()}) before the results were written; nothing was written"
    return f"stopped before the simulation started ({name()}); nothing was written"
